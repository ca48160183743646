//! Lemma 1's bounds on the downstream (ξ̃, σ) along a trajectory, driven by the s it sees.

use super::report::MonitorReport;
use crate::controller::ControlOutput;
use crate::error::{Input, StateError, check_length, check_time_step, check_vector};
use crate::window::AdaptiveWindow;

/// One joint's downstream bounds at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DownstreamJointReport {
    /// |ξ̃_i| ≤ |ξ̃_i(0)| + ∫|s_i| (obligation `L1.error-bound`).
    pub error: MonitorReport,
    /// |σ_i| ≤ max(|σ_i(0)|, σ*(|ξ̃_i(0)| + ∫|s_i|)) (obligation `L1.sigma-ceiling`).
    pub sigma: MonitorReport,
    /// Whether σ_i may grow here: V_σ > ln(K2/K3).
    pub may_grow: bool,
    /// The ceiling σ*(ξ̃_i) at the current error.
    pub ceiling: f64,
}

/// Tracks the downstream bounds of Lemma 1 along a trajectory.
#[derive(Clone, Debug, PartialEq)]
// obligation: T2.sector-g1
// obligation: L1.error-bound
// obligation: L1.sigma-ceiling
// obligation: T2.ugb
// obligation: L4.integrable
// obligation: E7.explicit-bounds
pub struct DownstreamMonitor {
    windows: Vec<AdaptiveWindow>,
    initial_error: Vec<f64>,
    initial_sigma: Vec<f64>,
    integral: Vec<f64>,
    last_s: Vec<f64>,
    tolerance: f64,
    /// Samples where a bound failed beyond tolerance, over all joints.
    pub violations: usize,
    /// The smallest margin seen, over all joints and both bounds.
    pub worst_margin: f64,
}

impl DownstreamMonitor {
    /// Starts at ξ̃(0) = `error0`, σ(0) = `sigma0`, s(0) = `s0`, with the σ `windows` and an
    /// absolute `tolerance` (rounding and the trapezoidal rule's error on ∫|s|).
    ///
    /// # Errors
    /// [`StateError`] if a slice does not have one finite entry per window.
    pub fn new(
        windows: &[AdaptiveWindow],
        error0: &[f64],
        sigma0: &[f64],
        s0: &[f64],
        tolerance: f64,
    ) -> Result<Self, StateError> {
        let n = windows.len();
        check_vector(Input::TrackingError, error0, n)?;
        check_vector(Input::Sigma, sigma0, n)?;
        check_vector(Input::Sliding, s0, n)?;
        Ok(Self {
            windows: windows.to_vec(),
            initial_error: error0.iter().map(|e| e.abs()).collect(),
            initial_sigma: sigma0.iter().map(|s| s.abs()).collect(),
            integral: vec![0.0; windows.len()],
            last_s: s0.to_vec(),
            tolerance,
            violations: 0,
            worst_margin: f64::INFINITY,
        })
    }

    /// Advances ∫|s| by `dt` to the new sample (ξ̃, σ, σ̇, s) and checks joint `joint`'s bounds;
    /// call [`DownstreamMonitor::update`] for all joints at once.
    fn check_joint(
        &mut self,
        joint: usize,
        error: f64,
        sigma: f64,
        sigma_rate: f64,
    ) -> DownstreamJointReport {
        let w = &self.windows[joint];
        let reach = self.initial_error[joint] + self.integral[joint];
        let sigma_bound = self.initial_sigma[joint].max(w.ceiling(reach));
        let error_report = MonitorReport {
            value: error.abs(),
            rate: f64::NAN,
            bound: reach,
            margin: reach - error.abs(),
            tolerance: self.tolerance,
            scale: 0.0,
        };
        let sigma_report = MonitorReport {
            value: sigma.abs(),
            rate: sigma_rate,
            bound: sigma_bound,
            margin: sigma_bound - sigma.abs(),
            tolerance: self.tolerance,
            scale: 0.0,
        };
        for r in [&error_report, &sigma_report] {
            if !r.holds() {
                self.violations += 1;
            }
            self.worst_margin = self.worst_margin.min(r.margin);
        }
        DownstreamJointReport {
            error: error_report,
            sigma: sigma_report,
            may_grow: w.energy(error, sigma) > w.growth_threshold(),
            ceiling: w.ceiling(error),
        }
    }

    /// Advances ∫|s| over `dt` (trapezoid between the last and this s) and checks every joint at
    /// the new sample of the controller's output and window state σ (before or after the
    /// controller's step: both satisfy the bound); writes one report per joint.
    ///
    /// # Errors
    /// [`StateError`] if `dt` is not positive and finite, or the output's ξ̃, s, σ̇, `sigma` or
    /// `reports` do not have one (finite) entry per joint; nothing is then changed.
    pub fn update(
        &mut self,
        dt: f64,
        output: &ControlOutput,
        sigma: &[f64],
        reports: &mut [DownstreamJointReport],
    ) -> Result<(), StateError> {
        let n = self.windows.len();
        check_time_step(dt)?;
        check_vector(Input::TrackingError, &output.xi_tilde, n)?;
        check_vector(Input::Sliding, &output.s, n)?;
        check_vector(Input::Sigma, &output.sigma_dot, n)?;
        check_vector(Input::Sigma, sigma, n)?;
        check_length(Input::Output, reports.len(), n)?;
        for j in 0..n {
            self.integral[j] += 0.5 * dt * (self.last_s[j].abs() + output.s[j].abs());
            self.last_s[j] = output.s[j];
            reports[j] = self.check_joint(j, output.xi_tilde[j], sigma[j], output.sigma_dot[j]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::window::WindowRole;

    /// `L1.error-bound`, `L1.sigma-ceiling`: a sample beyond the bounds is reported: the margin
    /// is bound − |value|, negative there, and counted as a violation.
    #[test]
    fn downstream_monitor_reports_samples_beyond_the_bounds() {
        let w = [AdaptiveWindow::new(WindowRole::Downstream, 0, 0.5, 2.0, 1.0).unwrap()];
        // |ξ̃(0)| = 0.1 and s ≡ 0: |ξ̃| ≤ 0.1; σ* (0.1) = 0, so |σ| ≤ |σ(0)| = 0.2.
        assert_eq!(w[0].ceiling(0.1), 0.0);
        let mut mon = DownstreamMonitor::new(&w, &[0.1], &[0.2], &[0.0], 1e-9).unwrap();
        let mut out = ControlOutput::zeros(1);
        let mut reports = [DownstreamJointReport::default()];
        out.xi_tilde = vec![-0.05];
        mon.update(1e-3, &out, &[0.15], &mut reports).unwrap();
        assert!(reports[0].error.holds() && reports[0].sigma.holds());
        assert!(!reports[0].may_grow);
        assert_eq!(mon.violations, 0);
        assert!((reports[0].error.margin - 0.05).abs() < 1e-15);
        assert!((reports[0].sigma.margin - 0.05).abs() < 1e-15);
        out.xi_tilde = vec![-1.0];
        mon.update(1e-3, &out, &[-2.0], &mut reports).unwrap();
        assert!((reports[0].error.margin + 0.9).abs() < 1e-15);
        assert!((reports[0].sigma.margin + 1.8).abs() < 1e-15);
        assert!(!reports[0].error.holds() && !reports[0].sigma.holds());
        assert_eq!(mon.violations, 2);
        assert_eq!(mon.worst_margin, reports[0].sigma.margin);
        // Here V < ln(K2/K3): the window may not grow; at the next sample V > ln(K2/K3).
        assert!(!reports[0].may_grow);
        // ∫|s| by the trapezoid: s goes from 0 to 2 over dt = 0.5, so |ξ̃| ≤ 0.1 + 0.5.
        out.s = vec![2.0];
        out.xi_tilde = vec![3.0];
        mon.update(0.5, &out, &[0.1], &mut reports).unwrap();
        assert!(
            (reports[0].error.bound - 0.6).abs() < 1e-15,
            "{:?}",
            reports[0]
        );
        assert!(reports[0].may_grow);
        assert_eq!(mon.violations, 3);
        // At V = ln(K2/K3) exactly, E = K3/K2 and σ̇ = 0: the window does not grow there.
        let x = (w[0].growth_threshold() / 2.0).sqrt();
        assert_eq!(w[0].energy(x, 0.0), w[0].growth_threshold());
        out.xi_tilde = vec![x];
        mon.update(1e-3, &out, &[0.0], &mut reports).unwrap();
        assert!(!reports[0].may_grow);
    }
}
