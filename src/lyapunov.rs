//! Lyapunov functions and runtime monitors of the cascade (10), each returning a typed report
//! (value, rate, bound, margin, tolerance) rather than a boolean.
//!
//! **Upstream** (Lemma 4): U(t, s) = ½ sᵀ M(ξ(t)) s, (16). Along (10a), with Ṁ = C + Cᵀ,
//! U̇ = sᵀ v = sᵀ[(I − E_ρ) v_g2(s) − E_ρ H1 s] ≤ −sᵀ E_ρ H1 s, (17): the margin
//! −sᵀ(I − E_ρ) v_g2(s) is ≥ 0 exactly when v_g2 satisfies the sector condition, so a negative
//! margin at run time reports a global controller that breaks Theorem 2's hypothesis
//! (obligations `L4.decrease`, `T2.sector-g2`). Along a sampled trajectory the monitor also
//! reports the increment of U since the last sample.
//!
//! **Downstream** (Lemma 1, derived in `proofs/lemma-1.md`): from (10c) and the sector
//! condition, d|ξ̃_i|/dt ≤ |s_i|, so |ξ̃_i(t)| ≤ |ξ̃_i(0)| + ∫₀ᵗ |s_i| (obligation `L1.error-bound`);
//! σ_i may grow only where V_σ > ln(K2/K3), i.e. below the ceiling σ*(ξ̃_i), so
//! |σ_i(t)| ≤ max(|σ_i(0)|, σ*(|ξ̃_i(0)| + ∫₀ᵗ |s_i|)) (obligation `L1.sigma-ceiling`).
//! Both hold along any trajectory on which s is computed by (6) and σ follows (10d) or the
//! window's exact update; ∫|s| is accumulated by the trapezoidal rule.

use crate::controller::ControlOutput;
use crate::controller::UnitingController;
use crate::error::{
    Input, StateError, check_length, check_square_matrix, check_time_step, check_vector,
};
use crate::global::GlobalController;
use crate::model::RobotModel;
use crate::window::AdaptiveWindow;
use nalgebra::DMatrix;

/// A checked inequality `rate ≤ bound` or `value ≤ bound`, with its slack.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonitorReport {
    /// The monitored quantity (U, |ξ̃_i| or |σ_i|).
    pub value: f64,
    /// Its rate of change, where the monitor knows it (U̇, σ̇_i), else NaN.
    pub rate: f64,
    /// The bound the theory gives (on the rate for U, on the value otherwise).
    pub bound: f64,
    /// bound − (rate or value): ≥ 0 when the inequality holds.
    pub margin: f64,
    /// The slack allowed for rounding and sampling.
    pub tolerance: f64,
}

impl MonitorReport {
    /// Whether the inequality holds: margin ≥ −tolerance.
    pub fn holds(&self) -> bool {
        self.margin >= -self.tolerance
    }
}

/// U(t, s) = ½ sᵀ M s, equation (16).
///
/// # Errors
/// [`StateError`] if `mass` is not `s.len() × s.len()` or an entry is not finite.
pub fn storage(mass: &DMatrix<f64>, s: &[f64]) -> Result<f64, StateError> {
    let n = s.len();
    check_square_matrix(Input::MassMatrix, mass, n)?;
    check_vector(Input::Sliding, s, n)?;
    Ok(quadratic_form(mass, s))
}

/// ½ sᵀ M s on checked inputs.
fn quadratic_form(mass: &DMatrix<f64>, s: &[f64]) -> f64 {
    let n = s.len();
    let mut acc = 0.0;
    for i in 0..n {
        let mut row = 0.0;
        for j in 0..n {
            row += mass[(i, j)] * s[j];
        }
        acc += s[i] * row;
    }
    0.5 * acc
}

/// The upstream inequality (17) at one instant from the controller's output: rate U̇ = sᵀ v
/// (along (10a) with Ṁ = C + Cᵀ), bound −sᵀ E_ρ H1 s, value U = ½ sᵀ M s.
///
/// The tolerance is `rel_tol` times the size of the terms, Σ|s_i|(|v_i| + E_ρ,i H1,i |s_i|).
///
/// # Errors
/// [`StateError`] if `mass`, the output's s, E_ρ, v or `damping` do not agree in size or have
/// non-finite entries.
// obligation: L4.decrease
pub fn upstream_report(
    mass: &DMatrix<f64>,
    output: &ControlOutput,
    damping: &[f64],
    rel_tol: f64,
) -> Result<MonitorReport, StateError> {
    let s = &output.s;
    let n = s.len();
    check_square_matrix(Input::MassMatrix, mass, n)?;
    check_vector(Input::Sliding, s, n)?;
    check_vector(Input::Output, &output.e_rho, n)?;
    check_vector(Input::Output, &output.feedback, n)?;
    check_vector(Input::Output, damping, n)?;
    let mut rate = 0.0;
    let mut bound = 0.0;
    let mut size = 0.0;
    for i in 0..s.len() {
        let local = output.e_rho[i] * damping[i] * s[i] * s[i];
        rate += s[i] * output.feedback[i];
        bound -= local;
        size += s[i].abs() * output.feedback[i].abs() + local;
    }
    Ok(MonitorReport {
        value: quadratic_form(mass, s),
        rate,
        bound,
        margin: bound - rate,
        tolerance: rel_tol * size.max(f64::MIN_POSITIVE),
    })
}

/// The constant c > 0 of (18): a lower bound of every entry of E_ρ along the upstream
/// trajectory from s(0), c = minᵢ exp(−(λ_M/λ_m)|s(0)|² / (2 ρ̄ᵢ²)), derived in
/// `proofs/lemma-4.md` from U(t) ≤ U(0) and (16) (obligation `L4.uniform-c`).
///
/// `lambda_min`, `lambda_max` are bounds of the eigenvalues of M over the configurations
/// visited (for a constant M, its extreme eigenvalues). Unless 0 < λ_m ≤ λ_M and every s(0)
/// entry are finite it returns 0, the trivial floor (E ≥ 0 always), never a claim it cannot
/// back.
// obligation: L4.uniform-c
pub fn lemma4_window_floor(
    windows: &[AdaptiveWindow],
    s0: &[f64],
    lambda_min: f64,
    lambda_max: f64,
) -> f64 {
    let valid = lambda_min > 0.0
        && lambda_min <= lambda_max
        && lambda_max.is_finite()
        && s0.iter().all(|x| x.is_finite());
    if !valid {
        return 0.0;
    }
    let s0_sq: f64 = s0.iter().map(|x| x * x).sum();
    let reach = lambda_max / lambda_min * s0_sq;
    windows
        .iter()
        .map(|w| (-reach / (2.0 * w.width() * w.width())).exp())
        // A NaN (from an overflowing reach) must not be skipped by `min`: it gives 0.
        .fold(1.0, |c: f64, e| if e.is_nan() { 0.0 } else { c.min(e) })
}

/// The upstream report of one sample together with the increment of U since the last one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpstreamSample {
    /// The inequality (17) at this instant.
    pub report: MonitorReport,
    /// U(t_k) − U(t_{k−1}), `None` at the first sample.
    pub increment: Option<f64>,
}

/// Runs Lemma 4's monitor beside a controller: evaluates M(q) in its own workspace and checks
/// (17) on the controller's last output; tracks the increments of U along the samples.
pub struct UpstreamMonitor<R: RobotModel> {
    workspace: R::Workspace,
    mass: DMatrix<f64>,
    previous: Option<f64>,
    rel_tol: f64,
    /// Samples checked.
    pub samples: usize,
    /// Samples where (17) failed beyond tolerance.
    pub violations: usize,
    /// The smallest margin seen.
    pub worst_margin: f64,
    /// The largest increment of U seen between two samples.
    pub largest_increment: f64,
}

impl<R: RobotModel> UpstreamMonitor<R> {
    /// A monitor for `model` with relative tolerance `rel_tol` on (17). Allocates once.
    pub fn new(model: &R, rel_tol: f64) -> Self {
        let n = model.dof();
        Self {
            workspace: model.workspace(),
            mass: DMatrix::zeros(n, n),
            previous: None,
            rel_tol,
            samples: 0,
            violations: 0,
            worst_margin: f64::INFINITY,
            largest_increment: f64::NEG_INFINITY,
        }
    }

    /// Checks (17) at the measured position `q` on the controller's last output (call it right
    /// after [`UnitingController::evaluate`] or [`UnitingController::step`] at the same `q`).
    ///
    /// # Errors
    /// [`StateError`] if `q` is not of the model's size with finite entries.
    pub fn check<G1: GlobalController, G2: GlobalController>(
        &mut self,
        controller: &UnitingController<R, G1, G2>,
        q: &[f64],
    ) -> Result<UpstreamSample, StateError> {
        let model = controller.model();
        check_vector(Input::Position, q, model.dof())?;
        model.do_mass_matrix(&mut self.workspace, q, &mut self.mass);
        let report = upstream_report(
            &self.mass,
            controller.output(),
            controller.upstream().damping(),
            self.rel_tol,
        )?;
        let increment = self.previous.map(|u| report.value - u);
        self.previous = Some(report.value);
        self.samples += 1;
        if !report.holds() {
            self.violations += 1;
        }
        self.worst_margin = self.worst_margin.min(report.margin);
        if let Some(d) = increment {
            self.largest_increment = self.largest_increment.max(d);
        }
        Ok(UpstreamSample { report, increment })
    }
}

/// One joint's downstream bounds at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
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
        };
        let sigma_report = MonitorReport {
            value: sigma.abs(),
            rate: sigma_rate,
            bound: sigma_bound,
            margin: sigma_bound - sigma.abs(),
            tolerance: self.tolerance,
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

    /// `L4.uniform-c`: the floor is a number in (0, 1] for valid input and 0 otherwise.
    /// `L4.decrease`: the report's rate is sᵀv, its bound −Σ E_ρ H1 s², its margin bound − rate,
    /// and the margin is judged against rel_tol times the size of those terms,
    /// Σ (|s_i|·|v_i| + E_ρ,i H1_i s_i²): a margin of −1 on terms of size 9 is a violation at
    /// rel_tol = 0.1 and within tolerance at 0.2.
    #[test]
    fn upstream_report_judges_the_margin_relative_to_the_terms() {
        let mut out = ControlOutput::zeros(2);
        out.s = vec![1.0, -2.0];
        out.feedback = vec![-3.0, 0.5];
        out.e_rho = vec![0.5, 0.25];
        let damping = [2.0, 4.0];
        let mass = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0]);
        let report = upstream_report(&mass, &out, &damping, 0.1).unwrap();
        assert_eq!(report.value, 0.5 * (2.0 - 2.0 + 4.0));
        assert_eq!(report.rate, -4.0);
        assert_eq!(report.bound, -5.0);
        assert_eq!(report.margin, -1.0);
        assert!((report.tolerance - 0.9).abs() < 1e-15, "{report:?}");
        assert!(!report.holds());
        let report = upstream_report(&mass, &out, &damping, 0.2).unwrap();
        assert!((report.tolerance - 1.8).abs() < 1e-15, "{report:?}");
        assert!(report.holds());
    }

    /// `L4.uniform-c`: c = minᵢ exp(−(λ_M/λ_m)|s(0)|²/(2ρ̄ᵢ²)) with |s(0)|² summed over the
    /// joints and the minimum over the windows; invalid eigenvalue bounds give 0 even when
    /// there is no window to take a minimum over.
    #[test]
    fn window_floor_uses_the_norm_of_s0_and_the_narrowest_window() {
        let w = [
            AdaptiveWindow::new(WindowRole::Upstream, 0, 1.0, 2.0, 1.0).unwrap(),
            AdaptiveWindow::new(WindowRole::Upstream, 1, 0.5, 2.0, 1.0).unwrap(),
        ];
        // |s0|² = 0.25, λ_M/λ_m = 2, narrowest ρ̄ = 0.5: c = exp(−2·0.25/0.5) = exp(−1).
        let c = lemma4_window_floor(&w, &[0.3, -0.4], 0.5, 1.0);
        assert!((c - (-1.0f64).exp()).abs() < 1e-15, "{c}");
        assert_eq!(lemma4_window_floor(&[], &[], 0.0, 1.0), 0.0);
    }

    /// `L1.error-bound`, `L1.sigma-ceiling`: a sample beyond the bounds is reported: the margin
    /// is bound − |value|, negative there, and counted as a violation.
    #[test]
    fn downstream_monitor_reports_samples_beyond_the_bounds() {
        let w = [AdaptiveWindow::new(WindowRole::Downstream, 0, 0.5, 2.0, 1.0).unwrap()];
        // |ξ̃(0)| = 0.1 and s ≡ 0: |ξ̃| ≤ 0.1; σ* (0.1) = 0, so |σ| ≤ |σ(0)| = 0.2.
        assert_eq!(w[0].ceiling(0.1), 0.0);
        let mut mon = DownstreamMonitor::new(&w, &[0.1], &[0.2], &[0.0], 1e-9).unwrap();
        let mut out = ControlOutput::zeros(1);
        let mut reports = [DownstreamJointReport {
            error: MonitorReport {
                value: 0.0,
                rate: 0.0,
                bound: 0.0,
                margin: 0.0,
                tolerance: 0.0,
            },
            sigma: MonitorReport {
                value: 0.0,
                rate: 0.0,
                bound: 0.0,
                margin: 0.0,
                tolerance: 0.0,
            },
            may_grow: false,
            ceiling: 0.0,
        }];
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

    #[test]
    fn window_floor_never_claims_what_it_cannot_back() {
        let w = [AdaptiveWindow::new(WindowRole::Upstream, 0, 0.5, 2.0, 1.0).unwrap()];
        let c = lemma4_window_floor(&w, &[1.0], 1.0, 2.0);
        assert!((c - (-2.0f64 / (2.0 * 0.25)).exp()).abs() < 1e-15);
        assert_eq!(lemma4_window_floor(&w, &[f64::NAN], 1.0, 2.0), 0.0);
        assert_eq!(lemma4_window_floor(&w, &[1.0], 0.0, 2.0), 0.0);
        assert_eq!(lemma4_window_floor(&w, &[1.0], 3.0, 2.0), 0.0);
    }
}
