//! Lemma 4's decrease measured along a sampled trajectory of the plant, for the loop a robot
//! runs: the torque of sample k held over the period T (zero-order hold), σ and ρ advanced at
//! the samples. Derived in `proofs/verification.md` ("The sampled loop"):
//!
//! ```text
//! U_k − U_{k−1} = ∫ U̇ ≤ ½T(b_{k−1} + b_k) + ½T·s_kᵀ(u_{k−1} − u_k) + R_k,
//! ```
//!
//! b = −sᵀE_ρH1 s the bound of (17) at the samples, the second term the energy the hold puts in
//! (to second order: the held torque u_{k−1} against the law's u(t), which reaches u_k at the
//! end of the period), and R_k the trapezoid's remainder, (T³/12)·f″ for the integrand f,
//! estimated from the second differences of the samples. The hold term is signed: a hold
//! that injects energy is counted as such, not covered by a slack that grows with the period.
//!
//! The pointwise (17) holds on the controller's output whatever the plant does; this check
//! compares the *increment* of U along the motion with what (17) and the hold allow, so it fails
//! where the plant differs from the controller's model (a payload, friction), where the applied
//! torque is not the law's (saturation, a torque applied late), and where the period does not
//! resolve the loop: a period whose remainder estimate is not small against the terms it
//! corrects ([`RESOLVED`]) is a violation too, since the expansion the allowance rests on does
//! not hold there. So a loop sampled too slowly to converge cannot report zero violations.

use super::report::MonitorReport;
use crate::error::{Input, StateError, check_length, check_time_step, check_vector};

/// Below this U (J) increments are rounding: the absolute floor of the decrease check.
const U_FLOOR: f64 = 1e-20;

/// The largest remainder estimate R_k, relative to the size of the terms of the period
/// (½T(|b_{k−1}| + |b_k|) + |hold|), at which the period counts as resolved. The remainder is
/// (T·ω)²/12 relative for a loop of rate ω, so 1/8 admits T·ω up to about 1.2.
pub const RESOLVED: f64 = 0.125;

/// One sample's part of the check: U, the bound b, s and the commanded torque.
#[derive(Clone, Debug, PartialEq)]
struct Sample {
    storage: f64,
    bound: f64,
    s: Vec<f64>,
    command: Vec<f64>,
}

/// The sampled decrease check of U along a run, sample by sample; counts its violations.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledDecrease {
    rel_tol: f64,
    /// The last two samples (the newest last), for the increments and the second differences.
    history: Vec<Sample>,
    /// Increments checked.
    pub checked: usize,
    /// Increments beyond the allowance, or in a period that does not resolve the loop.
    pub violations: usize,
    /// Of the violations, the periods that do not resolve the loop (remainder beyond
    /// [`RESOLVED`] of the terms).
    pub unresolved: usize,
    /// The smallest margin seen (+∞ before the second sample).
    pub worst_margin: f64,
    /// Samples of the current chain in `history` (0, 1 or 2).
    seen: usize,
    /// Whether the torque is held over the periods (a sampled loop) or not (samples of a
    /// continuous loop, where there is no hold to account for).
    held: bool,
}

impl SampledDecrease {
    /// A check for `dof` joints with relative tolerance `rel_tol` on the size of the terms of a
    /// period (on top of the remainder, for what the estimate of the remainder misses; the
    /// simulator's default is 0.05). Allocates once.
    pub fn new(dof: usize, rel_tol: f64) -> Self {
        let sample = Sample {
            storage: 0.0,
            bound: 0.0,
            s: vec![0.0; dof],
            command: vec![0.0; dof],
        };
        Self {
            rel_tol,
            history: vec![sample; 2],
            checked: 0,
            violations: 0,
            unresolved: 0,
            worst_margin: f64::INFINITY,
            seen: 0,
            held: true,
        }
    }

    /// The same check on the samples of a continuous loop (torque not held, σ and ρ integrated
    /// with the plant): no hold term, U_k − U_{k−1} ≤ ½T(b_{k−1} + b_k) + R_k.
    pub fn continuous(dof: usize, rel_tol: f64) -> Self {
        Self {
            held: false,
            ..Self::new(dof, rel_tol)
        }
    }

    /// Forgets the previous samples (a controller hand-over, or a sample without a Lyapunov
    /// function): the next call starts a new chain of increments.
    pub fn restart(&mut self) {
        self.seen = 0;
    }

    /// Takes the sample whose pointwise report of (17) is `report` (its `value` U, its `bound`
    /// −sᵀE_ρH1 s and its `scale`), with the controller's `s` and the `commanded` torque, `dt`
    /// after the previous sample; returns the check of the increment since the previous sample
    /// (`None` at the first): value ΔU − H (H = ½dt·s_kᵀ(u_{k−1} − u_k), the hold's energy),
    /// bound the trapezoid ½dt(b_{k−1} + b_k), margin bound − value, and as tolerance twice the
    /// remainder estimate R_k (the second differences estimate f″ to first order), `rel_tol`
    /// times the size of the terms ½dt(|b_{k−1}| + |b_k|) + |H|, and rounding, 1e-12
    /// (|U_k| + |U_{k−1}|) and 1e-20 J. The first increment of a chain has no second difference
    /// and gets the first-order remainder ½dt·|Δb| + |H| instead, and is not judged resolved or
    /// not. A period counts as a violation if the increment exceeds the allowance, or if
    /// R_k > [`RESOLVED`] times the size of its terms (the period does not resolve the loop).
    ///
    /// The check assumes the commanded torque is the one applied: `clipped` (the joints the
    /// plant saturated) is not forgiven, since the gap between the applied torque and the law's
    /// is the saturation's, which the check must report.
    ///
    /// # Errors
    /// [`StateError`] if `dt` is not positive and finite or a slice does not have one (finite,
    /// for `s` and `commanded`) entry per joint; nothing is then changed.
    // obligation: L4.decrease
    // obligation: C.sampled-loop
    pub fn check(
        &mut self,
        report: &MonitorReport,
        s: &[f64],
        commanded: &[f64],
        clipped: &[bool],
        dt: f64,
    ) -> Result<Option<MonitorReport>, StateError> {
        self.check_with_window(report, s, commanded, clipped, 0.0, dt)
    }

    /// [`SampledDecrease::check`] with the frozen window's part of the hold at this sample,
    /// `window_hold` = s_kᵀM_k((∂w/∂σ)·K2·(E_σ,k−1 − E_σ,k)·σ_k) (what the monitors of
    /// [`crate::sim::UnitingWithMonitors`] report): over the period σ followed the previous
    /// sample's E_σ, while the law's ξ̈_r at this sample uses the present one, so the hold's
    /// energy is ½T(s_kᵀ(u_{k−1} − u_k) + `window_hold`) to second order.
    ///
    /// # Errors
    /// As [`SampledDecrease::check`]; also if `window_hold` is not finite.
    // obligation: C.sampled-loop
    pub fn check_with_window(
        &mut self,
        report: &MonitorReport,
        s: &[f64],
        commanded: &[f64],
        clipped: &[bool],
        window_hold: f64,
        dt: f64,
    ) -> Result<Option<MonitorReport>, StateError> {
        let n = self.history[0].s.len();
        check_vector(Input::Output, &[window_hold], 1)?;
        check_time_step(dt)?;
        check_vector(Input::Sliding, s, n)?;
        check_vector(Input::Torque, commanded, n)?;
        check_length(Input::Output, clipped.len(), n)?;
        let result = (self.seen >= 1).then(|| {
            let p = &self.history[1];
            let increment = report.value - p.storage;
            let allowed = 0.5 * dt * (p.bound + report.bound);
            let hold = if self.held {
                0.5 * dt
                    * ((0..n)
                        .map(|j| s[j] * (p.command[j] - commanded[j]))
                        .sum::<f64>()
                        + window_hold)
            } else {
                0.0
            };
            let size = 0.5 * dt * (p.bound.abs() + report.bound.abs()) + hold.abs();
            let remainder = if self.seen >= 2 {
                // (T³/12)·f″ for f = b + B: b″ ≈ Δ²b/T², and B(t) = s(t)ᵀ(u_{k−1} − u(t)) has
                // B″ ≈ −(sᵀü + 2ṡᵀu̇) ≈ −(s_kᵀΔ²u + 2Δsᵀ Δu)/T².
                let q = &self.history[0];
                let db = report.bound - 2.0 * p.bound + q.bound;
                let dhold: f64 = if self.held {
                    (0..n)
                        .map(|j| {
                            let d2u = commanded[j] - 2.0 * p.command[j] + q.command[j];
                            let du = commanded[j] - p.command[j];
                            s[j] * d2u + 2.0 * (s[j] - p.s[j]) * du
                        })
                        .sum()
                } else {
                    0.0
                };
                dt / 12.0 * (db.abs() + dhold.abs())
            } else {
                0.5 * dt * (report.bound - p.bound).abs() + hold.abs()
            };
            let rounding = 1e-12 * (report.value.abs() + p.storage.abs()) + U_FLOOR;
            let resolved = self.seen < 2 || remainder <= RESOLVED * size + rounding;
            let report = MonitorReport {
                value: increment - hold,
                rate: f64::NAN,
                bound: allowed,
                margin: allowed - (increment - hold),
                tolerance: 2.0 * remainder + self.rel_tol * size + rounding,
                scale: size,
            };
            (report, resolved)
        });
        let result = result.map(|(r, resolved)| {
            self.checked += 1;
            self.worst_margin = self.worst_margin.min(r.margin);
            if !r.holds() || !resolved {
                self.violations += 1;
            }
            if !resolved {
                self.unresolved += 1;
            }
            r
        });
        self.history.swap(0, 1);
        let newest = &mut self.history[1];
        newest.storage = report.value;
        newest.bound = report.bound;
        newest.s.copy_from_slice(s);
        newest.command.copy_from_slice(commanded);
        self.seen = (self.seen + 1).min(2);
        Ok(result)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pointwise(value: f64, bound: f64) -> MonitorReport {
        MonitorReport {
            value,
            rate: bound,
            bound,
            margin: 0.0,
            tolerance: 0.0,
            scale: bound.abs(),
        }
    }

    /// Feeds `(U, bound, s, command)` samples `dt` apart; returns the last increment's report.
    fn chain(check: &mut SampledDecrease, samples: &[(f64, f64, f64, f64)]) -> MonitorReport {
        let mut last = None;
        for &(u, b, s, command) in samples {
            last = check
                .check(&pointwise(u, b), &[s], &[command], &[false], 0.1)
                .unwrap();
        }
        last.unwrap()
    }

    /// `C.sampled-loop`: the allowance is the documented one, term for term, on two joints
    /// whose s, torque and bound all move (so that every product of the remainder estimate and
    /// the hold, and the window's part of the hold, counts): the numbers below are worked out by
    /// hand from the formulas of [`SampledDecrease::check`] and
    /// [`SampledDecrease::check_with_window`].
    #[test]
    fn the_allowance_is_the_derived_one_term_for_term() {
        let (dt, rel) = (0.05, 0.01);
        let mut check = SampledDecrease::new(2, rel);
        let samples = [
            (2.0, -1.0, [0.5, -0.3], [1.0, 2.0], 0.0),
            (1.9, -1.5, [0.4, -0.1], [1.5, 1.0], 0.0),
            (1.85, -0.7, [0.2, 0.3], [0.5, 1.8], 0.3),
        ];
        let mut reports = Vec::new();
        for (u, b, sk, cmd, window) in samples {
            let r = check
                .check_with_window(&pointwise(u, b), &sk, &cmd, &[false; 2], window, dt)
                .unwrap();
            reports.push(r);
        }
        assert_eq!(reports[0], None);
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-14 * y.abs().max(1e-3);
        // First increment: H = ½T·s₁ᵀ(u₀ − u₁) = 0.025·(0.4·(−0.5) − 0.1·1) = −0.0075; size
        // ½T(|b₀| + |b₁|) + |H| = 0.0625 + 0.0075; first-order remainder ½T|Δb| + |H| = 0.02.
        let r1 = reports[1].unwrap();
        let rounding1 = 1e-12 * (1.9 + 2.0) + 1e-20;
        assert!(close(r1.value, -0.1 + 0.0075), "{r1:?}");
        assert!(close(r1.bound, 0.025 * -2.5), "{r1:?}");
        assert!(close(r1.scale, 0.07), "{r1:?}");
        assert!(
            close(r1.tolerance, 2.0 * 0.02 + rel * 0.07 + rounding1),
            "{r1:?}"
        );
        // Second: H = 0.025·(0.2·1.0 + 0.3·(−0.8) + 0.3) = 0.0065 (the window's part 0.3);
        // size 0.025·2.2 + 0.0065 = 0.0615; Δ²b = 1.3; the hold's second difference
        // Σ s₂Δ²u + 2Δs·Δu = (0.2·(−1.5) + 2·(−0.2)·(−1)) + (0.3·1.8 + 2·0.4·0.8) = 1.28;
        // remainder T/12·(1.3 + 1.28).
        let r2 = reports[2].unwrap();
        let remainder = dt / 12.0 * (1.3 + 1.28);
        let rounding2 = 1e-12 * (1.85 + 1.9) + 1e-20;
        assert!(close(r2.value, -0.05 - 0.0065), "{r2:?}");
        assert!(close(r2.bound, 0.025 * -2.2), "{r2:?}");
        assert!(close(r2.scale, 0.0615), "{r2:?}");
        assert!(
            close(r2.tolerance, 2.0 * remainder + rel * 0.0615 + rounding2),
            "{r2:?}"
        );
        // R = 0.0108 > RESOLVED · 0.0615: the period does not resolve the loop.
        assert_eq!((check.checked, check.unresolved), (2, 1));
    }

    /// `C.sampled-loop`: a remainder above [`RESOLVED`] times the size of the terms by less
    /// than the rounding allowance (1e-12 of |U|) still resolves the period; one above it by
    /// more does not. Here size = ½T(|b₁| + |b₂|) = 0.125 and R = T/12·|Δ²b|.
    #[test]
    fn resolution_allows_for_rounding_and_no_more() {
        let dt = 0.125;
        let u = 1e6; // rounding allowance 1e-12·2u = 2e-6
        for (excess, unresolved) in [(1e-6, 0), (3e-6, 1)] {
            let mut check = SampledDecrease::continuous(1, 0.0);
            let second = 1.5 + excess * 12.0 / dt;
            for b in [second - 1.0, -1.0, -1.0] {
                check
                    .check(&pointwise(u, b), &[1.0], &[0.0], &[false], dt)
                    .unwrap();
            }
            assert_eq!(check.unresolved, unresolved, "excess {excess}");
        }
    }

    /// `L4.decrease` along the motion, `C.sampled-loop`: an increment within the trapezoid of
    /// the bounds holds, an increase does not; the hold term is signed (a held torque that put
    /// energy in is counted as such, one that took energy out is not forgiven), and a period
    /// whose remainder estimate exceeds [`RESOLVED`] of its terms is a violation even where U
    /// fell.
    #[test]
    fn increments_are_judged_against_the_trapezoid_of_the_bounds() {
        let mut check = SampledDecrease::new(1, 0.0);
        // First sample: nothing to compare with.
        let first = check
            .check(&pointwise(1.0, -2.0), &[1.0], &[0.0], &[false], 0.1)
            .unwrap();
        assert_eq!(first, None);
        // U falls by 0.2 = ½·0.1·(2 + 2): on the allowance exactly.
        let r = chain(&mut check, &[(0.8, -2.0, 1.0, 0.0)]);
        assert!((r.bound + 0.2).abs() < 1e-15 && r.holds(), "{r:?}");
        // U rises: a violation, well beyond the rounding floor.
        let r = chain(&mut check, &[(0.9, -2.0, 1.0, 0.0)]);
        assert!(!r.holds(), "{r:?}");
        assert_eq!(
            (check.checked, check.violations, check.unresolved),
            (2, 1, 0)
        );
        assert_eq!(check.worst_margin, r.margin);

        // U flat over the third period while the command moves by 4. From 0 to −4 the held
        // torque (0) exceeded the law's along s = 1: the hold put H = ½·0.1·1·4 = 0.2 in, so
        // ΔU − H = −0.2 meets the allowance −0.2.
        let start = [(1.0, -2.0, 1.0, 0.0), (0.8, -2.0, 1.0, 0.0)];
        let mut down = SampledDecrease::new(1, 0.0);
        let r = chain(&mut down, &[start[0], start[1], (0.8, -2.0, 1.0, -4.0)]);
        assert!(r.holds() && (r.value + 0.2).abs() < 1e-15, "{r:?}");
        // From 0 to +4 the hold took 0.2 out: ΔU − H = +0.2, margin −0.4, beyond the tolerance
        // 2·R + rounding with R = (0.1/12)·|s·Δ²u| = 1/30 (resolved: R ≤ 0.4/8).
        let mut up = SampledDecrease::new(1, 0.0);
        let r = chain(&mut up, &[start[0], start[1], (0.8, -2.0, 1.0, 4.0)]);
        assert!(!r.holds() && (r.margin + 0.4).abs() < 1e-15, "{r:?}");
        assert!((r.tolerance - 2.0 / 30.0).abs() < 1e-11, "{r:?}");
        assert_eq!((up.violations, up.unresolved), (1, 0));

        // A bound that jumps from −2 to −20 within a period: R = (0.1/12)·18 = 0.15 against
        // RESOLVED·½·0.1·(2 + 20) = 0.1375. U falls within the allowance, but the period does
        // not resolve the loop: a violation, counted as unresolved.
        let mut coarse = SampledDecrease::new(1, 0.0);
        let r = chain(&mut coarse, &[start[0], start[1], (0.0, -20.0, 1.0, 0.0)]);
        assert!(r.holds(), "{r:?}");
        assert_eq!((coarse.violations, coarse.unresolved), (1, 1));

        // The samples of a continuous loop have no hold: the same moving command changes
        // nothing, and the rise of U is not excused by it.
        let mut continuous = SampledDecrease::continuous(1, 0.0);
        let r = chain(
            &mut continuous,
            &[start[0], start[1], (0.8, -2.0, 1.0, -4.0)],
        );
        assert!(!r.holds() && r.value == 0.0, "{r:?}");
    }

    /// A restart forgets the chain; a bad input changes nothing.
    #[test]
    fn restart_and_refusals_leave_no_trace() {
        let mut check = SampledDecrease::new(2, 0.05);
        let held = [false, false];
        check
            .check(&pointwise(1.0, -1.0), &[0.0; 2], &[0.0; 2], &held, 0.1)
            .unwrap();
        let before = check.clone();
        assert!(
            check
                .check(&pointwise(5.0, -1.0), &[0.0], &[0.0; 2], &held, 0.1)
                .is_err()
        );
        assert!(
            check
                .check(&pointwise(5.0, -1.0), &[0.0; 2], &[0.0; 2], &held, 0.0)
                .is_err()
        );
        assert_eq!(check, before);
        check.restart();
        assert_eq!(
            check
                .check(&pointwise(5.0, -1.0), &[0.0; 2], &[0.0; 2], &held, 0.1)
                .unwrap(),
            None
        );
        assert_eq!(check.violations, 0);
    }
}
