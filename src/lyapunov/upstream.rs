//! Lemma 4's inequality (17) at one instant, U̇ = sᵀ v ≤ −sᵀ E_ρ H1 s, on the controller's
//! output, and the constant c of (18).

use super::report::MonitorReport;
use super::storage::quadratic_form;
use crate::controller::{ControlOutput, UnitingController};
use crate::error::{Input, StateError, check_square_matrix, check_vector};
use crate::global::GlobalController;
use crate::kernels::tolerance::upstream_margin;
use crate::model::RobotModel;
use crate::window::AdaptiveWindow;
use nalgebra::DMatrix;

/// The upstream inequality (17) at one instant from the controller's output: rate U̇ = sᵀ v
/// (along (10a) with Ṁ = C + Cᵀ), bound −sᵀ E_ρ H1 s, value U = ½ sᵀ M s.
///
/// The tolerance is the derived rounding bound τ of [`upstream_margin`] (certified per term
/// in `proofs/fp/monitor.g`; obligation `F.monitor-rounding`) plus `rel_tol` times the size
/// of the terms, Σ|s_i|(|v_i| + E_ρ,i H1,i |s_i|) (the report's `scale`): with `rel_tol = 0`
/// the verdict is a statement about real numbers, rounding included. If every v_g2(s_i) the
/// controller computed satisfies the sector condition, the report holds; if it does not hold,
/// Σ(1 − E_ρ,i) s_i v_g2(s_i) > 0 exactly, on the controller's own values. A positive
/// `rel_tol` adds an allowance for errors outside the monitor (an integrator's, in
/// `verification`).
///
/// # Errors
/// [`StateError`] if `mass`, the output's s, E_ρ, v or `damping` do not agree in size or have
/// non-finite entries.
// obligation: L4.decrease
// obligation: T2.sector-g2
// obligation: F.monitor-rounding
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
    check_vector(Input::Output, &output.v_g2, n)?;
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
    let margin = bound - rate;
    let rounding = upstream_margin(
        s,
        &output.feedback,
        &output.e_rho,
        damping,
        &output.v_g2,
        margin,
    );
    Ok(MonitorReport {
        value: quadratic_form(mass, s),
        rate,
        bound,
        margin,
        tolerance: rounding + rel_tol * size,
        scale: size,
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
// obligation: T2.inertia-bounds
// obligation: T2.ugb
// obligation: M.eigen-bounds
// obligation: L4.ugb
// obligation: L4.exponential
// obligation: E9.explicit-c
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

/// Runs Lemma 4's monitor beside a controller: evaluates M(q) in its own workspace and checks
/// (17) on the controller's last output. (The decrease of U along the plant's motion is
/// [`SampledDecrease`](super::SampledDecrease)'s.)
// obligation: T2.sector-g2
// obligation: L4.decrease
// obligation: L4.ugb
pub struct UpstreamMonitor<R: RobotModel> {
    workspace: R::Workspace,
    mass: DMatrix<f64>,
    rel_tol: f64,
    /// Samples checked.
    pub samples: usize,
    /// Samples where (17) failed beyond tolerance.
    pub violations: usize,
    /// The smallest margin seen.
    pub worst_margin: f64,
}

impl<R: RobotModel> UpstreamMonitor<R> {
    /// A monitor for `model` with relative tolerance `rel_tol` on (17). Allocates once.
    pub fn new(model: &R, rel_tol: f64) -> Self {
        let n = model.dof();
        Self {
            workspace: model.workspace(),
            mass: DMatrix::zeros(n, n),
            rel_tol,
            samples: 0,
            violations: 0,
            worst_margin: f64::INFINITY,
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
    ) -> Result<MonitorReport, StateError> {
        let model = controller.model();
        check_vector(Input::Position, q, model.dof())?;
        model.do_mass_matrix(&mut self.workspace, q, &mut self.mass);
        let report = upstream_report(
            &self.mass,
            controller.output(),
            controller.upstream().damping(),
            self.rel_tol,
        )?;
        self.samples += 1;
        if !report.holds() {
            self.violations += 1;
        }
        self.worst_margin = self.worst_margin.min(report.margin);
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::window::WindowRole;

    /// `F.monitor-rounding`: the tolerance is the derived rounding bound plus the relative
    /// allowance. `L4.uniform-c`: the floor is a number in (0, 1] for valid input and 0
    /// otherwise.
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
        assert_eq!(report.scale, 9.0);
        // The rounding bound τ is tiny beside these terms (a few ulps of 9).
        let rounding = upstream_report(&mass, &out, &damping, 0.0)
            .unwrap()
            .tolerance;
        assert!(rounding > 0.0 && rounding < 1e-14, "{rounding}");
        assert!(
            (report.tolerance - (0.9 + rounding)).abs() < 1e-15,
            "{report:?}"
        );
        assert!(!report.holds());
        let report = upstream_report(&mass, &out, &damping, 0.2).unwrap();
        assert!(
            (report.tolerance - (1.8 + rounding)).abs() < 1e-15,
            "{report:?}"
        );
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
