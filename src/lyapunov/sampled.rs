//! Lemma 4's decrease measured along a sampled trajectory of the plant: between two samples,
//! U(t_k) − U(t_{k−1}) ≤ ∫ −sᵀ E_ρ H1 s dt (trapezoid over the two samples' bounds).
//!
//! The pointwise (17) holds on the controller's output whatever the plant does; this check
//! compares the *increment* of U along the motion with what (17) allows, so it fails where the
//! plant differs from the controller's model (a payload, friction) or the applied torque is not
//! the law's (saturation). On the nominal model the only gaps are the integrator's error and the
//! zero-order hold, which the tolerance covers (see [`SampledDecrease::check`]).

use super::report::MonitorReport;
use crate::error::{Input, StateError, check_length, check_time_step, check_vector};

/// Below this U (J) increments are rounding: the absolute floor of the decrease check.
const U_FLOOR: f64 = 1e-20;

/// The sampled decrease check of U along a run, sample by sample; counts its violations.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledDecrease {
    rel_tol: f64,
    previous: Option<MonitorReport>,
    prev_s: Vec<f64>,
    prev_command: Vec<f64>,
    prev_clipped: Vec<bool>,
    /// Increments checked.
    pub checked: usize,
    /// Increments beyond the allowance.
    pub violations: usize,
    /// The smallest margin seen (+∞ before the second sample).
    pub worst_margin: f64,
}

impl SampledDecrease {
    /// A check for `dof` joints with relative tolerance `rel_tol` on the size of the terms
    /// (the sampling error of the trapezoid; the simulator's default is 0.05). Allocates once.
    pub fn new(dof: usize, rel_tol: f64) -> Self {
        Self {
            rel_tol,
            previous: None,
            prev_s: vec![0.0; dof],
            prev_command: vec![0.0; dof],
            prev_clipped: vec![false; dof],
            checked: 0,
            violations: 0,
            worst_margin: f64::INFINITY,
        }
    }

    /// Forgets the previous sample (a controller hand-over, or a sample without a Lyapunov
    /// function): the next call starts a new chain of increments.
    pub fn restart(&mut self) {
        self.previous = None;
    }

    /// Takes the sample whose pointwise report of (17) is `report` (its `value` U, its `bound`
    /// −sᵀE_ρH1 s and its `scale`), with the controller's `s`, the `commanded` torque and which
    /// joints the plant `clipped`, `dt` after the previous sample; returns the check of the
    /// increment since the previous sample (`None` at the first): value ΔU, bound the
    /// trapezoid ½dt(bound_{k−1} + bound_k), margin bound − ΔU.
    ///
    /// The tolerance is the sum of
    /// - the hold slack, twice ½dt Σ(|s_k| + |s_{k−1}|)|τ_k − τ_{k−1}| over the joints clipped at
    ///   neither sample: on the nominal model the held torque differs from the one the law would
    ///   give within the period by at most the change of the command over it (twice, since the
    ///   law's torque need not move monotonically); a clipped joint gets none, since there the
    ///   gap between the applied and the law's torque is the saturation's, which the check must
    ///   report;
    /// - `rel_tol` times the size of the terms, ½dt(scale_{k−1} + scale_k) + ½dt(|bound_{k−1}| +
    ///   |bound_k|);
    /// - rounding: 1e-12 (|U_k| + |U_{k−1}|) and an absolute floor of 1e-20 J.
    ///
    /// # Errors
    /// [`StateError`] if `dt` is not positive and finite or a slice does not have one (finite,
    /// for `s` and `commanded`) entry per joint; nothing is then changed.
    // obligation: L4.decrease
    pub fn check(
        &mut self,
        report: &MonitorReport,
        s: &[f64],
        commanded: &[f64],
        clipped: &[bool],
        dt: f64,
    ) -> Result<Option<MonitorReport>, StateError> {
        let n = self.prev_s.len();
        check_time_step(dt)?;
        check_vector(Input::Sliding, s, n)?;
        check_vector(Input::Torque, commanded, n)?;
        check_length(Input::Output, clipped.len(), n)?;
        let result = self.previous.map(|p| {
            let increment = report.value - p.value;
            let allowed = 0.5 * dt * (p.bound + report.bound);
            let size = 0.5 * dt * (p.scale + report.scale)
                + 0.5 * dt * (p.bound.abs() + report.bound.abs());
            let hold: f64 = (0..n)
                .filter(|&j| !(clipped[j] || self.prev_clipped[j]))
                .map(|j| {
                    0.5 * dt
                        * (s[j].abs() + self.prev_s[j].abs())
                        * (commanded[j] - self.prev_command[j]).abs()
                })
                .sum();
            let tolerance = 2.0 * hold
                + self.rel_tol * size
                + 1e-12 * (report.value.abs() + p.value.abs())
                + U_FLOOR
                + 1e-300;
            MonitorReport {
                value: increment,
                rate: f64::NAN,
                bound: allowed,
                margin: allowed - increment,
                tolerance,
                scale: size,
            }
        });
        if let Some(r) = &result {
            self.checked += 1;
            self.worst_margin = self.worst_margin.min(r.margin);
            if !r.holds() {
                self.violations += 1;
            }
        }
        self.previous = Some(*report);
        self.prev_s.copy_from_slice(s);
        self.prev_command.copy_from_slice(commanded);
        self.prev_clipped.copy_from_slice(clipped);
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

    /// `L4.decrease` along the motion: an increment within the trapezoid of the bounds holds,
    /// an increase does not; the hold slack covers a changing command, except at a clipped
    /// joint, where the gap is the saturation's.
    #[test]
    fn increments_are_judged_against_the_trapezoid_of_the_bounds() {
        let mut check = SampledDecrease::new(1, 0.0);
        let held = [false];
        // First sample: nothing to compare with.
        let first = check
            .check(&pointwise(1.0, -2.0), &[1.0], &[0.0], &held, 0.1)
            .unwrap();
        assert_eq!(first, None);
        // U falls by 0.2 = ½·0.1·(2 + 2): on the allowance exactly.
        let r = check
            .check(&pointwise(0.8, -2.0), &[1.0], &[0.0], &held, 0.1)
            .unwrap()
            .unwrap();
        assert!((r.bound + 0.2).abs() < 1e-15 && r.holds(), "{r:?}");
        // U rises: a violation, well beyond the rounding floor.
        let r = check
            .check(&pointwise(0.9, -2.0), &[1.0], &[0.0], &held, 0.1)
            .unwrap()
            .unwrap();
        assert!(!r.holds(), "{r:?}");
        assert_eq!((check.checked, check.violations), (2, 1));
        assert_eq!(check.worst_margin, r.margin);
        // The same rise with the command moving by 2 over the period: the hold slack
        // 2·½·0.1·(1 + 1)·2 = 0.4, plus rounding 1e-12·(0.9 + 0.8), covers the margin −0.3.
        let mut slack = SampledDecrease::new(1, 0.0);
        slack
            .check(&pointwise(0.8, -2.0), &[1.0], &[0.0], &held, 0.1)
            .unwrap();
        let r = slack
            .check(&pointwise(0.9, -2.0), &[1.0], &[2.0], &held, 0.1)
            .unwrap()
            .unwrap();
        let expected = 0.4 + 1e-12 * 1.7;
        assert!(r.holds() && (r.tolerance - expected).abs() < 1e-15, "{r:?}");
        // Clipped at the new sample: no slack, a violation.
        let mut clipped = SampledDecrease::new(1, 0.0);
        clipped
            .check(&pointwise(0.8, -2.0), &[1.0], &[0.0], &held, 0.1)
            .unwrap();
        let r = clipped
            .check(&pointwise(0.9, -2.0), &[1.0], &[2.0], &[true], 0.1)
            .unwrap()
            .unwrap();
        assert!(!r.holds(), "{r:?}");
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
