//! The law's per-joint algebra as passes over the joint arrays, with the gains in flat arrays
//! over the joints (K1, K2, K3 and σ̄², H1, H2, H3 and ρ̄², one array each; for the window
//! update, each window's six numbers, [`WindowColumns`]), so that each pass is branch-free and
//! vectorizes. Each pass takes the joints in whole chunks of W
//! ([`crate::kernels::chunks`]: 4 in the control step's AVX2 form, 2 in its baseline form; the
//! last chunk overlaps the one before where n is not a multiple of W), reads a chunk of every
//! input before it writes its outputs, and has no scalar remainder. For fewer joints than W the
//! controller runs the same passes in one chunk of n (1, 2 or 3 lanes).
//!
//! Each pass calls the very functions of the per-joint law ([`energy_in_spread`],
//! [`partials_in_spread`], the cascade's `terms_at`), so that every equation is still written
//! once and the outputs are the per-joint law's bit for bit (`tests/controller_batched.rs`).
//! What the lanes leave out is the windows' rare branch: a spread w̄² + w² that is not a normal
//! number (a state beyond about 1e154, or a width below about 1e-154), where
//! [`crate::window::AdaptiveWindow::energy`] rescales. A pass reports it, and the caller then
//! evaluates the whole law joint by joint instead.

use crate::cascade::{DownstreamTerms, UpstreamTerms, downstream_terms_at, upstream_terms_at};
use crate::error::non_finite_bit;
use crate::kernels::chunks::{Chunk, chunks};
use crate::kernels::exp;
use crate::window::{
    AdaptiveWindow, WINDOW_FIELDS, WindowValue, energy_in_spread, partials_in_spread,
};

/// The law's gains in flat arrays over the joints (the per-joint windows hold them with the
/// rest of their state), one array per gain, so that a chunk of each is one vector load.
#[derive(Clone, Debug)]
pub(super) struct LaneGains {
    /// K1, K2, K3, each per joint.
    down: [Vec<f64>; 3],
    /// σ̄² per joint, with the bits of `width * width` in [`AdaptiveWindow::energy`].
    sigma_width_sq: Vec<f64>,
    /// H1, H2, H3, each per joint.
    up: [Vec<f64>; 3],
    /// ρ̄² per joint.
    rho_width_sq: Vec<f64>,
    /// The σ windows field by field, for their update.
    pub(super) sigma_windows: WindowColumns,
    /// The ρ windows field by field.
    pub(super) rho_windows: WindowColumns,
}

/// One subsystem's windows field by field ([`AdaptiveWindow::to_fields`]), one array per
/// field over the joints: a chunk of windows is then one vector load per field, where
/// `&[AdaptiveWindow]` costs a transpose of W structs in every chunk of the update.
#[derive(Clone, Debug)]
pub(super) struct WindowColumns {
    fields: [Vec<f64>; WINDOW_FIELDS],
}

impl WindowColumns {
    /// The columns of `windows`, one entry per joint in each.
    pub(super) fn new(windows: &[AdaptiveWindow]) -> Self {
        Self {
            fields: std::array::from_fn(|k| windows.iter().map(|w| w.to_fields()[k]).collect()),
        }
    }

    /// Window `j`.
    fn window(&self, j: usize) -> AdaptiveWindow {
        AdaptiveWindow::from_fields(std::array::from_fn(|k| self.fields[k][j]))
    }

    /// The windows of chunk `c` of `fields` (this struct's fields, cut to the joint count),
    /// lane by lane.
    // obligation: W.update
    #[inline(always)]
    fn chunk<const W: usize>(fields: &[&[f64]; WINDOW_FIELDS], c: Chunk<W>) -> [AdaptiveWindow; W] {
        // Loops, not `from_fn`: a closure may be compiled apart, without the caller's target
        // features.
        let mut columns = [[0.0; W]; WINDOW_FIELDS];
        for k in 0..WINDOW_FIELDS {
            columns[k] = c.get(fields[k]);
        }
        let mut lanes = [AdaptiveWindow::from_fields([0.0; WINDOW_FIELDS]); W];
        for (l, lane) in lanes.iter_mut().enumerate() {
            let mut window = [0.0; WINDOW_FIELDS];
            for k in 0..WINDOW_FIELDS {
                window[k] = columns[k][l];
            }
            *lane = AdaptiveWindow::from_fields(window);
        }
        lanes
    }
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

/// The gains of one subsystem as the lanes use them: [gain, c₂, c₃] per joint, and w̄².
fn subsystem_gains(gain: &[f64], windows: &[AdaptiveWindow]) -> ([Vec<f64>; 3], Vec<f64>) {
    (
        [
            gain.to_vec(),
            windows
                .iter()
                .map(AdaptiveWindow::contraction_rate)
                .collect(),
            windows.iter().map(AdaptiveWindow::expansion_rate).collect(),
        ],
        windows.iter().map(|w| w.width() * w.width()).collect(),
    )
}

/// The three gains of joint `l` of a chunk.
#[inline(always)]
fn lane_gains<const W: usize>(chunk: &[[f64; W]; 3], l: usize) -> [f64; 3] {
    [chunk[0][l], chunk[1][l], chunk[2][l]]
}

/// Chunk `c` of three gain arrays.
#[inline(always)]
fn gains_at<const W: usize>(gains: &[&[f64]; 3], c: Chunk<W>) -> [[f64; W]; 3] {
    [c.get(gains[0]), c.get(gains[1]), c.get(gains[2])]
}

/// Every slice cut to its first n entries: a pass cuts its arrays once, so that a chunk's
/// bounds check is the same for all of them (one check, not one per array).
#[inline(always)]
fn first<const K: usize>(mut xs: [&[f64]; K], n: usize) -> [&[f64]; K] {
    // A loop, not `map`: `map` may be compiled apart, without the caller's target features.
    for x in &mut xs {
        *x = &x[..n];
    }
    xs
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
    /// E_ρ = exp(−V_ρ(s, ρ)), with V_ρ (5).
    pub e_rho: &'a mut [f64],
}

impl LaneGains {
    /// The gains of the per-joint windows and gains, rearranged.
    pub(super) fn new(
        local_gain: &[f64],
        sigma_windows: &[AdaptiveWindow],
        damping: &[f64],
        rho_windows: &[AdaptiveWindow],
    ) -> Self {
        let (down, sigma_width_sq) = subsystem_gains(local_gain, sigma_windows);
        let (up, rho_width_sq) = subsystem_gains(damping, rho_windows);
        Self {
            down,
            sigma_width_sq,
            up,
            rho_width_sq,
            sigma_windows: WindowColumns::new(sigma_windows),
            rho_windows: WindowColumns::new(rho_windows),
        }
    }

    /// ξ̃ = q − q_d, V_σ(ξ̃, σ) (3) into `energy` and E_σ = exp(−V_σ) into `value`. False if
    /// a spread σ̄² + σ² is not normal: the outputs are then not V and E.
    #[inline(always)]
    pub(super) fn downstream_energies<const W: usize>(
        &self,
        [q, qd, sigma]: [&[f64]; 3],
        [xi_tilde, energy, value]: [&mut [f64]; 3],
    ) -> bool {
        energy_pass::<W>(
            q,
            qd,
            sigma,
            &self.sigma_width_sq,
            [xi_tilde, energy, value],
        )
    }

    /// The downstream terms (6), (7), ξ̈_r, σ̇ (10d) with E_σ's partials, and E_ρ = exp(−V_ρ)
    /// with V_ρ(s, ρ) (5).
    /// False if a spread ρ̄² + ρ² is not normal (the σ spreads were checked by
    /// [`LaneGains::downstream_energies`]).
    #[inline(always)]
    pub(super) fn downstream_terms<const W: usize>(
        &self,
        input: &DownstreamInputs<'_>,
        out: &mut DownstreamOutputs<'_>,
    ) -> bool {
        downstream_pass::<W>(
            &self.down,
            &self.sigma_width_sq,
            &self.rho_width_sq,
            input,
            out.s,
            out.v_r,
            out.a_r,
            out.sigma_dot,
            out.e_rho,
        )
    }

    /// The feedback (9) and ρ̇ (10b) from s, ρ, E_ρ and v_g2(s).
    #[inline(always)]
    pub(super) fn upstream_terms<const W: usize>(
        &self,
        [s, rho, e_rho, v_g2]: [&[f64]; 4],
        feedback: &mut [f64],
        rho_dot: &mut [f64],
    ) {
        let n = feedback.len();
        let [s, rho, e_rho, v_g2] = first([s, rho, e_rho, v_g2], n);
        let up = first([&self.up[0], &self.up[1], &self.up[2]], n);
        let rho_dot = &mut rho_dot[..n];
        for c in chunks::<W>(n) {
            let (s, rho) = (c.get(s), c.get(rho));
            let (e_rho, v_g2) = (c.get(e_rho), c.get(v_g2));
            let gains = gains_at(&up, c);
            let (mut f, mut r) = ([0.0; W], [0.0; W]);
            for l in 0..W {
                let up: UpstreamTerms =
                    upstream_terms_at(lane_gains(&gains, l), s[l], rho[l], e_rho[l], v_g2[l]);
                f[l] = up.feedback;
                r[l] = up.rho_rate;
            }
            c.put(feedback, f);
            c.put(rho_dot, r);
        }
    }
}

/// The pass of [`LaneGains::downstream_energies`], over chunks of joints, every slice an
/// argument of its own (see [`downstream_pass`]).
// obligation: F.exp
#[inline(always)]
fn energy_pass<const W: usize>(
    q: &[f64],
    qd: &[f64],
    sigma: &[f64],
    width_sq: &[f64],
    [xi_tilde, energy, value]: [&mut [f64]; 3],
) -> bool {
    let n = xi_tilde.len();
    let [q, qd, sigma, width_sq] = first([q, qd, sigma, width_sq], n);
    let (energy, value) = (&mut energy[..n], &mut value[..n]);
    let mut rare = false;
    for c in chunks::<W>(n) {
        let (q, qd) = (c.get(q), c.get(qd));
        let (sigma, width_sq) = (c.get(sigma), c.get(width_sq));
        let (mut x, mut e, mut ev) = ([0.0; W], [0.0; W], [0.0; W]);
        for l in 0..W {
            let error = q[l] - qd[l];
            // The operands in the order of `AdaptiveWindow::energy`: w² + w̄².
            let spread = sigma[l] * sigma[l] + width_sq[l];
            rare |= not_normal(spread);
            let v_sigma = energy_in_spread(error, spread);
            x[l] = error;
            e[l] = v_sigma;
        }
        // The exp in a loop of its own: in the loop above, this exp and E_ρ's cost a chunk of
        // three joints 176 instructions more a step.
        for l in 0..W {
            ev[l] = exp(-e[l]);
        }
        c.put(xi_tilde, x);
        c.put(energy, e);
        c.put(value, ev);
    }
    !rare
}

/// The pass of [`LaneGains::downstream_terms`], over chunks of joints, its outputs as arguments
/// of their own.
// obligation: F.exp
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn downstream_pass<const W: usize>(
    gains: &[Vec<f64>; 3],
    sigma_width_sq: &[f64],
    rho_width_sq: &[f64],
    input: &DownstreamInputs<'_>,
    s: &mut [f64],
    v_r: &mut [f64],
    a_r: &mut [f64],
    sigma_dot: &mut [f64],
    e_rho: &mut [f64],
) -> bool {
    let n = s.len();
    let [v, vd, ad, sigma, rho, error, energy, value, v_g1, slope] = first(
        [
            input.v,
            input.desired_velocity,
            input.desired_acceleration,
            input.sigma,
            input.rho,
            input.xi_tilde,
            input.energy,
            input.e_sigma,
            input.v_g1,
            input.slope,
        ],
        n,
    );
    let gains = first([&gains[0], &gains[1], &gains[2]], n);
    let [sigma_width_sq, rho_width_sq] = first([sigma_width_sq, rho_width_sq], n);
    let (v_r, a_r) = (&mut v_r[..n], &mut a_r[..n]);
    let (sigma_dot, e_rho) = (&mut sigma_dot[..n], &mut e_rho[..n]);
    let mut rare = false;
    for c in chunks::<W>(n) {
        let (v, vd, ad) = (c.get(v), c.get(vd), c.get(ad));
        let (sigma, rho) = (c.get(sigma), c.get(rho));
        let (error, energy) = (c.get(error), c.get(energy));
        let (value, v_g1, slope) = (c.get(value), c.get(v_g1), c.get(slope));
        let gains = gains_at(&gains, c);
        let (sigma_width_sq, rho_width_sq) = (c.get(sigma_width_sq), c.get(rho_width_sq));
        let mut o = [[0.0; W]; 5];
        for l in 0..W {
            // `AdaptiveWindow::partials` on its common branch: the spread in its order
            // (w̄² + w², the same bits as the energy's), and 0 where E underflowed.
            let spread = sigma_width_sq[l] + sigma[l] * sigma[l];
            let (d_error, d_state) =
                partials_in_spread(error[l], sigma[l], energy[l], value[l], spread);
            let underflowed = value[l] == 0.0;
            let ev = WindowValue {
                energy: energy[l],
                value: value[l],
                d_error: if underflowed { 0.0 } else { d_error },
                d_state: if underflowed { 0.0 } else { d_state },
            };
            let down: DownstreamTerms = downstream_terms_at(
                lane_gains(&gains, l),
                [error[l], v[l] - vd[l], sigma[l], vd[l], ad[l]],
                ev,
                v_g1[l],
                slope[l],
            );
            o[0][l] = down.sliding;
            o[1][l] = down.reference_velocity;
            o[2][l] = down.reference_acceleration;
            o[3][l] = down.sigma_rate;
            let rho_spread = rho[l] * rho[l] + rho_width_sq[l];
            rare |= not_normal(rho_spread);
            o[4][l] = energy_in_spread(down.sliding, rho_spread);
        }
        for v_rho in &mut o[4] {
            *v_rho = exp(-*v_rho);
        }
        let [sliding, velocity, acceleration, rate, value] = o;
        c.put(s, sliding);
        c.put(v_r, velocity);
        c.put(a_r, acceleration);
        c.put(sigma_dot, rate);
        c.put(e_rho, value);
    }
    !rare
}

/// The window update of one subsystem over a period, all joints at once (the windows given
/// field by field, [`WindowColumns`]): `next[j]` is
/// [`AdaptiveWindow::advance_ln`]`(error[j], ln[j], value[j], dt)` for window j, bit for bit. One
/// branch-free pass of [`AdaptiveWindow::advance_ln_without_ceiling`] (it vectorizes) marks the
/// joints that need the ceiling's `ln` (a window growing or contracting near its ceiling) with
/// NaN, and only those are then advanced through the ceiling
/// ([`AdaptiveWindow::advance_ln_to_ceiling`], `advance_ln`'s own branch there). A result that
/// is NaN on its own is recomputed the same way, to the same NaN.
// obligation: W.update
#[inline(always)]
pub(super) fn advance_windows<const W: usize>(
    columns: &WindowColumns,
    [error, ln, value]: [&[f64]; 3],
    dt: f64,
    next: &mut [f64],
) {
    let n = next.len();
    let (error, ln, value) = (&error[..n], &ln[..n], &value[..n]);
    if n < W {
        for j in 0..n {
            next[j] = columns.window(j).advance_ln(error[j], ln[j], value[j], dt);
        }
        return;
    }
    let mut fields = [&[][..]; WINDOW_FIELDS];
    for (cut, field) in fields.iter_mut().zip(&columns.fields) {
        *cut = &field[..n];
    }
    let mut all_decided = true;
    for c in chunks::<W>(n) {
        let lanes = WindowColumns::chunk(&fields, c);
        let (error, ln, value) = (c.get(error), c.get(ln), c.get(value));
        let mut advanced = [0.0; W];
        for l in 0..W {
            let (ln_next, decided) =
                lanes[l].advance_ln_without_ceiling(error[l], ln[l], value[l], dt);
            advanced[l] = if decided { ln_next } else { f64::NAN };
            all_decided &= decided;
        }
        c.put(next, advanced);
    }
    if all_decided {
        return;
    }
    for j in 0..n {
        if next[j].is_nan() {
            next[j] = columns
                .window(j)
                .advance_ln_to_ceiling(error[j], ln[j], value[j], dt);
        }
    }
}

/// Whether every entry of `K` slices of `n` entries each is finite (false if a length is
/// not n): one pass over all of them in chunks of W joints, for the control step's inputs and
/// outputs, whose first failure is then named slice by slice by [`crate::error::check_vector`].
#[inline(always)]
pub(super) fn all_finite_together<const K: usize, const W: usize>(
    xs: [&[f64]; K],
    n: usize,
) -> bool {
    if xs.iter().any(|x| x.len() != n) {
        return false;
    }
    if n < W {
        let mut any = 0;
        for x in &xs {
            for v in *x {
                any |= non_finite_bit(*v);
            }
        }
        return any == 0;
    }
    // In chunks of joints (the overlap of the last is harmless here), one accumulator per lane.
    let mut any = [0; W];
    for c in chunks::<W>(n) {
        for x in &xs {
            let chunk = c.get(x);
            for l in 0..W {
                any[l] |= non_finite_bit(chunk[l]);
            }
        }
    }
    any.iter().fold(0, |all, a| all | a) == 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::chunks::{BASELINE, WIDE};
    use crate::window::WindowRole;

    /// `all_finite_together` is `all_finite` of each slice, and false on a wrong length: on
    /// fewer joints than a chunk, one chunk, and chunks with and without an overlap.
    #[test]
    fn all_finite_together_is_all_finite_of_each() {
        assert!(all_finite_together::<2, 4>([&[], &[]], 0));
        check_together::<4>();
        check_together::<2>();
    }

    fn check_together<const W: usize>() {
        for n in [1, 3, 4, 6, 8, 9] {
            let good: Vec<f64> = (0..n).map(|j| j as f64 - 2.5).collect();
            assert!(all_finite_together::<2, W>([&good, &good], n));
            assert!(!all_finite_together::<2, W>([&good, &good[..n - 1]], n));
            assert!(!all_finite_together::<2, W>(
                [&good[..n - 1], &good[..n - 1]],
                n
            ));
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for slot in 0..n {
                    let mut x = good.clone();
                    x[slot] = bad;
                    assert!(
                        !all_finite_together::<2, W>([&good, &x], n),
                        "{n}: {bad} at {slot}"
                    );
                    assert!(
                        !all_finite_together::<3, W>([&x, &good, &good], n),
                        "{n}: {bad} at {slot}"
                    );
                }
            }
        }
    }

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

    /// `W.update`: the update pass (in both chunk widths) is `advance_ln` per joint, bit for
    /// bit, on joints whose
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
            let (mut wide, mut narrow) = ([0.0; 7], [0.0; 7]);
            let columns = WindowColumns::new(&windows);
            let inputs = [&error[..], &ln, &value];
            advance_windows::<WIDE>(&columns, inputs, dt, &mut wide);
            advance_windows::<BASELINE>(&columns, inputs, dt, &mut narrow);
            for j in 0..7 {
                let want = windows[j].advance_ln(error[j], ln[j], value[j], dt);
                assert_eq!(wide[j].to_bits(), want.to_bits(), "round {round} joint {j}");
                assert_eq!(
                    narrow[j].to_bits(),
                    want.to_bits(),
                    "round {round} joint {j}"
                );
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
    /// 1e154 overflows w² + w̄². On five joints (chunks that overlap), at every joint, in both
    /// chunk widths.
    #[test]
    fn the_passes_report_the_windows_rare_branch() {
        rare_branch_is_reported::<WIDE>();
        rare_branch_is_reported::<BASELINE>();
    }

    fn rare_branch_is_reported<const W: usize>() {
        const N: usize = 5;
        let w = |role| AdaptiveWindow::new(role, 0, 0.5, 4.0, 1.0).unwrap();
        let lanes = LaneGains::new(
            &[2.0; N],
            &[w(WindowRole::Downstream); N],
            &[3.0; N],
            &[w(WindowRole::Upstream); N],
        );
        let at_joint = |j: usize, huge: bool, usual: f64| {
            let mut x = [usual; N];
            if huge {
                x[j] = 1e160;
            }
            x
        };
        for j in 0..N {
            let mut out = [[0.0; N]; 3];
            let [xi, energy, value] = &mut out;
            for huge in [false, true] {
                let sigma = at_joint(j, huge, 0.2);
                let normal = lanes
                    .downstream_energies::<W>([&[1.0; N], &[0.5; N], &sigma], [xi, energy, value]);
                assert_eq!(normal, !huge, "joint {j}");
            }
            let run = |rho: [f64; N]| {
                let mut o = [[0.0; N]; 5];
                let [s, v_r, a_r, sigma_dot, e_rho] = &mut o;
                let input = DownstreamInputs {
                    v: &[0.1; N],
                    desired_velocity: &[0.0; N],
                    desired_acceleration: &[0.0; N],
                    sigma: &[0.2; N],
                    rho: &rho,
                    xi_tilde: &[0.5; N],
                    energy: &[0.3; N],
                    e_sigma: &[0.3f64.exp().recip(); N],
                    v_g1: &[0.0; N],
                    slope: &[0.0; N],
                };
                let mut output = DownstreamOutputs {
                    s,
                    v_r,
                    a_r,
                    sigma_dot,
                    e_rho,
                };
                lanes.downstream_terms::<W>(&input, &mut output)
            };
            assert!(run(at_joint(j, false, 0.4)), "joint {j}");
            assert!(!run(at_joint(j, true, 0.4)), "joint {j}");
        }
    }
}
