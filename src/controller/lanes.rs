//! The law's per-joint algebra as passes over the joint arrays, with the gains in flat arrays
//! over the joints ([K1, K2, K3] and σ̄², [H1, H2, H3] and ρ̄² per joint), so that each pass is a
//! branch-free loop the compiler vectorizes.
//!
//! Each pass calls the very functions of the per-joint law ([`energy_in_spread`],
//! [`partials_in_spread`], the cascade's `terms_at`), so that every equation is still written
//! once and the outputs are the per-joint law's bit for bit (`tests/controller_batched.rs`).
//! What the lanes leave out is the windows' rare branch: a spread w̄² + w² that is not a normal
//! number (a state beyond about 1e154, or a width below about 1e-154), where
//! [`crate::window::AdaptiveWindow::energy`] rescales. A pass reports it, and the caller then
//! evaluates the whole law joint by joint instead.

use crate::cascade::{DownstreamTerms, UpstreamTerms, downstream_terms_at, upstream_terms_at};
use crate::window::{AdaptiveWindow, WindowValue, energy_in_spread, partials_in_spread};

/// The law's gains in flat arrays over the joints (the per-joint windows hold them with the
/// rest of their state). A separate array for each of K1, K2, K3 measured no faster.
#[derive(Clone, Debug)]
pub(super) struct LaneGains {
    /// [K1, K2, K3] per joint.
    down: Vec<[f64; 3]>,
    /// σ̄² per joint, with the bits of `width * width` in [`AdaptiveWindow::energy`].
    sigma_width_sq: Vec<f64>,
    /// [H1, H2, H3] per joint.
    up: Vec<[f64; 3]>,
    /// ρ̄² per joint.
    rho_width_sq: Vec<f64>,
}

/// Whether x is zero, subnormal, infinite or NaN: not a normal number (two comparisons, which
/// vectorize on SSE2, unlike 64-bit integer tests of the exponent bits).
#[inline(always)]
fn not_normal(x: f64) -> bool {
    let magnitude = x.abs();
    // NaN fails both comparisons.
    let normal = (f64::MIN_POSITIVE..=f64::MAX).contains(&magnitude);
    !normal
}

/// The gains of one window as the lanes use them: [gain, c₂, c₃] and w̄².
fn window_gains(gain: f64, w: &AdaptiveWindow) -> ([f64; 3], f64) {
    (
        [gain, w.contraction_rate(), w.expansion_rate()],
        w.width() * w.width(),
    )
}

/// The inputs of the downstream pass for `n` joints, each re-sliced to n.
pub(super) struct DownstreamInputs<'a> {
    pub v: &'a [f64],
    pub desired_velocity: &'a [f64],
    pub desired_acceleration: &'a [f64],
    pub sigma: &'a [f64],
    pub rho: &'a [f64],
    pub xi_tilde: &'a [f64],
    pub energy: &'a [f64],
    pub e_sigma: &'a [f64],
    pub v_g1: &'a [f64],
    pub slope: &'a [f64],
}

/// The outputs of the downstream pass, each of length n.
pub(super) struct DownstreamOutputs<'a> {
    pub s: &'a mut [f64],
    pub v_r: &'a mut [f64],
    pub a_r: &'a mut [f64],
    pub sigma_dot: &'a mut [f64],
    /// −V_ρ(s, ρ), E_ρ once exponentiated.
    pub neg_rho_energy: &'a mut [f64],
}

impl LaneGains {
    /// The gains of the per-joint windows and gains, rearranged.
    pub(super) fn new(
        local_gain: &[f64],
        sigma_windows: &[AdaptiveWindow],
        damping: &[f64],
        rho_windows: &[AdaptiveWindow],
    ) -> Self {
        let (down, sigma_width_sq) = local_gain
            .iter()
            .zip(sigma_windows)
            .map(|(k, w)| window_gains(*k, w))
            .unzip();
        let (up, rho_width_sq) = damping
            .iter()
            .zip(rho_windows)
            .map(|(h, w)| window_gains(*h, w))
            .unzip();
        Self {
            down,
            sigma_width_sq,
            up,
            rho_width_sq,
        }
    }

    /// ξ̃ = q − q_d, V_σ(ξ̃, σ) (3) into `energy` and −V_σ into `neg_energy` (E_σ once
    /// exponentiated). False if a spread σ̄² + σ² is not normal: the outputs are then not V.
    pub(super) fn downstream_energies(
        &self,
        [q, qd, sigma]: [&[f64]; 3],
        xi_tilde: &mut [f64],
        energy: &mut [f64],
        neg_energy: &mut [f64],
    ) -> bool {
        let n = xi_tilde.len();
        energy_pass(
            &q[..n],
            &qd[..n],
            &sigma[..n],
            &self.sigma_width_sq[..n],
            xi_tilde,
            &mut energy[..n],
            &mut neg_energy[..n],
        )
    }

    /// The downstream terms (6), (7), ξ̈_r, σ̇ (10d) with E_σ's partials, and −V_ρ(s, ρ) (5).
    /// False if a spread ρ̄² + ρ² is not normal (the σ spreads were checked by
    /// [`LaneGains::downstream_energies`]).
    pub(super) fn downstream_terms(
        &self,
        input: &DownstreamInputs<'_>,
        out: &mut DownstreamOutputs<'_>,
    ) -> bool {
        let n = out.s.len();
        downstream_pass(
            &self.down[..n],
            &self.sigma_width_sq[..n],
            &self.rho_width_sq[..n],
            input,
            &mut out.s[..n],
            &mut out.v_r[..n],
            &mut out.a_r[..n],
            &mut out.sigma_dot[..n],
            &mut out.neg_rho_energy[..n],
        )
    }

    /// The feedback (9) and ρ̇ (10b) from s, ρ, E_ρ and v_g2(s).
    pub(super) fn upstream_terms(
        &self,
        [s, rho, e_rho, v_g2]: [&[f64]; 4],
        feedback: &mut [f64],
        rho_dot: &mut [f64],
    ) {
        let n = feedback.len();
        let (s, rho, e_rho, v_g2) = (&s[..n], &rho[..n], &e_rho[..n], &v_g2[..n]);
        let (gains, rho_dot) = (&self.up[..n], &mut rho_dot[..n]);
        for j in 0..n {
            let up: UpstreamTerms = upstream_terms_at(gains[j], s[j], rho[j], e_rho[j], v_g2[j]);
            feedback[j] = up.feedback;
            rho_dot[j] = up.rho_rate;
        }
    }
}

/// The loop of [`LaneGains::downstream_energies`], every slice an argument of its own (see
/// [`downstream_pass`]).
#[inline(always)]
fn energy_pass(
    q: &[f64],
    qd: &[f64],
    sigma: &[f64],
    width_sq: &[f64],
    xi_tilde: &mut [f64],
    energy: &mut [f64],
    neg_energy: &mut [f64],
) -> bool {
    let n = xi_tilde.len();
    let (q, qd, sigma, width_sq) = (&q[..n], &qd[..n], &sigma[..n], &width_sq[..n]);
    let (energy, neg_energy) = (&mut energy[..n], &mut neg_energy[..n]);
    let mut rare = false;
    for j in 0..n {
        let error = q[j] - qd[j];
        // The operands in the order of `AdaptiveWindow::energy`: w² + w̄².
        let spread = sigma[j] * sigma[j] + width_sq[j];
        rare |= not_normal(spread);
        let v_sigma = energy_in_spread(error, spread);
        xi_tilde[j] = error;
        energy[j] = v_sigma;
        neg_energy[j] = -v_sigma;
    }
    !rare
}

/// The loop of [`LaneGains::downstream_terms`], its outputs as arguments of their own, so that
/// the compiler knows they overlap nothing and vectorizes it.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn downstream_pass(
    gains: &[[f64; 3]],
    sigma_width_sq: &[f64],
    rho_width_sq: &[f64],
    input: &DownstreamInputs<'_>,
    s: &mut [f64],
    v_r: &mut [f64],
    a_r: &mut [f64],
    sigma_dot: &mut [f64],
    neg_rho_energy: &mut [f64],
) -> bool {
    let n = s.len();
    let (v, vd, ad) = (
        &input.v[..n],
        &input.desired_velocity[..n],
        &input.desired_acceleration[..n],
    );
    let (sigma, rho, error) = (&input.sigma[..n], &input.rho[..n], &input.xi_tilde[..n]);
    let (energy, value) = (&input.energy[..n], &input.e_sigma[..n]);
    let (v_g1, slope) = (&input.v_g1[..n], &input.slope[..n]);
    let (gains, sigma_width_sq, rho_width_sq) =
        (&gains[..n], &sigma_width_sq[..n], &rho_width_sq[..n]);
    let (v_r, a_r, sigma_dot) = (&mut v_r[..n], &mut a_r[..n], &mut sigma_dot[..n]);
    let neg_rho_energy = &mut neg_rho_energy[..n];
    let mut rare = false;
    for j in 0..n {
        // `AdaptiveWindow::partials` on its common branch: the spread in its order
        // (w̄² + w², the same bits as the energy's), and 0 where E underflowed.
        let spread = sigma_width_sq[j] + sigma[j] * sigma[j];
        let (d_error, d_state) =
            partials_in_spread(error[j], sigma[j], energy[j], value[j], spread);
        let underflowed = value[j] == 0.0;
        let ev = WindowValue {
            energy: energy[j],
            value: value[j],
            d_error: if underflowed { 0.0 } else { d_error },
            d_state: if underflowed { 0.0 } else { d_state },
        };
        let down: DownstreamTerms = downstream_terms_at(
            gains[j],
            [error[j], v[j] - vd[j], sigma[j], vd[j], ad[j]],
            ev,
            v_g1[j],
            slope[j],
        );
        s[j] = down.sliding;
        v_r[j] = down.reference_velocity;
        a_r[j] = down.reference_acceleration;
        sigma_dot[j] = down.sigma_rate;
        let rho_spread = rho[j] * rho[j] + rho_width_sq[j];
        rare |= not_normal(rho_spread);
        neg_rho_energy[j] = -energy_in_spread(down.sliding, rho_spread);
    }
    !rare
}

/// The window update of one subsystem over a period, all joints at once: `next[j]` is
/// [`AdaptiveWindow::advance_ln`]`(error[j], ln[j], value[j], dt)` for window j, bit for bit. One
/// branch-free pass of [`AdaptiveWindow::advance_ln_without_ceiling`] (it vectorizes) marks the
/// joints that need the ceiling's `ln` (a window growing or contracting near its ceiling) with
/// NaN, and only those are then advanced through the ceiling
/// ([`AdaptiveWindow::advance_ln_to_ceiling`], `advance_ln`'s own branch there). A result that
/// is NaN on its own is recomputed the same way, to the same NaN.
// obligation: W.update
pub(super) fn advance_windows(
    windows: &[AdaptiveWindow],
    [error, ln, value]: [&[f64]; 3],
    dt: f64,
    next: &mut [f64],
) {
    let n = next.len();
    let (windows, error, ln, value) = (&windows[..n], &error[..n], &ln[..n], &value[..n]);
    let mut all_decided = true;
    for j in 0..n {
        let (advanced, decided) =
            windows[j].advance_ln_without_ceiling(error[j], ln[j], value[j], dt);
        next[j] = if decided { advanced } else { f64::NAN };
        all_decided &= decided;
    }
    if all_decided {
        return;
    }
    for j in 0..n {
        if next[j].is_nan() {
            next[j] = windows[j].advance_ln_to_ceiling(error[j], ln[j], value[j], dt);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::window::WindowRole;

    /// The lanes' normality test against `f64::is_normal` at the edges of the normal range.
    #[test]
    fn not_normal_is_the_complement_of_is_normal() {
        for x in [
            0.0,
            -0.0,
            5e-324,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE * (1.0 - f64::EPSILON),
            1.0,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -2.5,
        ] {
            assert_eq!(not_normal(x), !x.is_normal(), "{x}");
        }
    }

    /// `W.update`: the update pass is `advance_ln` per joint, bit for bit, on joints whose
    /// updates the branch-free pass decides and joints it leaves to the ceiling's `ln`, side by
    /// side in one call (with a zero state and a state at f64::MIN among them).
    #[test]
    fn the_update_pass_is_advance_ln_per_joint() {
        let windows: Vec<AdaptiveWindow> = (0..7)
            .map(|j| {
                let width = 0.05 + 0.03 * j as f64;
                AdaptiveWindow::new(WindowRole::Upstream, j, width, 20.0 - j as f64, 5.0).unwrap()
            })
            .collect();
        let mut rng = crate::rng::SplitMix(0xADA);
        let (mut decided, mut undecided) = (0, 0);
        for round in 0..400 {
            let error: Vec<f64> = (0..7).map(|_| 3.0 * rng.symmetric()).collect();
            let ln: Vec<f64> = (0..7)
                .map(|j| match (round + j) % 9 {
                    0 => f64::NEG_INFINITY,
                    1 => f64::MIN,
                    // Within 0.3 of the ceiling, where the `ln` is needed...
                    2..=4 => windows[j].ln_ceiling(error[j]).max(-5.0) + 0.3 * rng.symmetric(),
                    // ... and anywhere.
                    _ => 10.0 * rng.unit() - 8.0,
                })
                .collect();
            let value: Vec<f64> = (0..7).map(|_| rng.unit()).collect();
            let dt = if round % 2 == 0 { 1e-3 } else { 0.05 };
            let mut next = [0.0; 7];
            advance_windows(&windows, [&error, &ln, &value], dt, &mut next);
            for j in 0..7 {
                let want = windows[j].advance_ln(error[j], ln[j], value[j], dt);
                assert_eq!(next[j].to_bits(), want.to_bits(), "round {round} joint {j}");
                if windows[j]
                    .advance_ln_without_ceiling(error[j], ln[j], value[j], dt)
                    .1
                {
                    decided += 1;
                } else {
                    undecided += 1;
                }
            }
        }
        assert!(decided > 1000 && undecided > 200, "{decided} / {undecided}");
    }

    /// A spread that is not normal is reported by the pass that meets it: a σ or ρ beyond
    /// 1e154 overflows w² + w̄².
    #[test]
    fn the_passes_report_the_windows_rare_branch() {
        let w = |role| AdaptiveWindow::new(role, 0, 0.5, 4.0, 1.0).unwrap();
        let lanes = LaneGains::new(
            &[2.0],
            &[w(WindowRole::Downstream)],
            &[3.0],
            &[w(WindowRole::Upstream)],
        );
        let mut out = [[0.0; 1]; 3];
        let [xi, energy, neg] = &mut out;
        assert!(lanes.downstream_energies([&[1.0], &[0.5], &[0.2]], xi, energy, neg));
        assert!(!lanes.downstream_energies([&[1.0], &[0.5], &[1e160]], xi, energy, neg));
        let run = |rho: f64| {
            let mut o = [[0.0; 1]; 5];
            let [s, v_r, a_r, sigma_dot, neg_rho_energy] = &mut o;
            let input = DownstreamInputs {
                v: &[0.1],
                desired_velocity: &[0.0],
                desired_acceleration: &[0.0],
                sigma: &[0.2],
                rho: &[rho],
                xi_tilde: &[0.5],
                energy: &[0.3],
                e_sigma: &[0.3f64.exp().recip()],
                v_g1: &[0.0],
                slope: &[0.0],
            };
            let mut output = DownstreamOutputs {
                s,
                v_r,
                a_r,
                sigma_dot,
                neg_rho_energy,
            };
            lanes.downstream_terms(&input, &mut output)
        };
        assert!(run(0.4));
        assert!(!run(1e160));
    }
}
