//! What a check reports and how it is configured: the [`InitialCondition`] of a case, the
//! [`CheckOptions`], one [`Outcome`] per obligation, the [`CaseReport`] of a case, and why a
//! case could not be checked ([`CheckError`]).

use super::envelope::Tolerances;
use crate::controller::ControlError;
use crate::desired::TrajectoryError;
use crate::error::{DofMismatch, ParamError, StateError};
use crate::obligation::ObligationId;
use serde::{Deserialize, Serialize};
use std::fmt;

/// An initial condition of the closed loop, one value per joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialCondition {
    /// Tracking error ξ̃(0) = ξ(0) − ξ_d(0) (rad or m).
    pub error: Vec<f64>,
    /// Joint velocity ξ̇(0) (rad/s or m/s).
    pub velocity: Vec<f64>,
    /// Downstream window state σ(0) ≥ 0.
    pub sigma: Vec<f64>,
    /// Upstream window state ρ(0) ≥ 0.
    pub rho: Vec<f64>,
}

/// How a case is integrated and judged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckOptions {
    /// The ball that "converged" means.
    pub tolerances: Tolerances,
    /// The integrator's (DOP853) relative tolerance.
    pub rtol: f64,
    /// The integrator's absolute tolerance.
    pub atol: f64,
    /// The largest step of the integrator (s). The checks run at every accepted step, where
    /// the solution has the solver's accuracy (its interpolant between steps has less).
    pub max_step: f64,
    /// The simulation budget (s): a case not converged by then, with a derived horizon beyond
    /// it, is reported as not converged.
    pub max_time: f64,
    /// A bound `value ≤ bound` holds if value ≤ bound + `abs_slack` + `rel_slack`·(bound +
    /// `abs_slack`): the integrator's error.
    pub rel_slack: f64,
    /// See `rel_slack`.
    pub abs_slack: f64,
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self {
            tolerances: Tolerances::default(),
            rtol: 1e-10,
            atol: 1e-13,
            max_step: 0.1,
            max_time: 100.0,
            rel_slack: 1e-6,
            abs_slack: 1e-8,
        }
    }
}

/// The result of one obligation on one case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The obligation ID (`proofs/register.toml`).
    pub id: ObligationId,
    /// Whether it held at every sample (a convergence not yet seen when the simulation budget
    /// ran out before the derived horizon counts as held, and `inconclusive`).
    pub holds: bool,
    /// A convergence neither seen nor refuted: the budget ended before the derived horizon.
    pub inconclusive: bool,
    /// The smallest relative margin seen: (bound − value + abs)/(bound + abs) for a bound, the
    /// relative slack of the horizon for a convergence; ≥ −rel_slack where it holds. In
    /// JSON a number, or `"inf"`, `"-inf"`, `"NaN"`.
    #[serde(with = "super::json_float")]
    pub margin: f64,
    /// Time of the smallest margin (s).
    pub at: f64,
    /// What the smallest margin was about.
    pub detail: String,
}

/// Everything checked on one case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseReport {
    /// One per obligation, in a fixed order.
    pub outcomes: Vec<Outcome>,
    /// The time from which the state stayed inside the tolerances, if it did (s).
    pub convergence_time: Option<f64>,
    /// The derived horizon by which it must be inside (s).
    pub horizon: f64,
    /// The derived horizon of the upstream (s, ρ) (s).
    pub upstream_horizon: f64,
    /// Simulated time (s).
    pub simulated: f64,
    /// Samples checked.
    pub samples: usize,
    /// The range of M's eigenvalues along the motion.
    pub inertia: (f64, f64),
}

impl CaseReport {
    /// Whether every obligation held.
    pub fn holds(&self) -> bool {
        self.outcomes.iter().all(|o| o.holds)
    }

    /// Whether every convergence was seen (none left open by the simulation budget).
    pub fn conclusive(&self) -> bool {
        self.outcomes.iter().all(|o| !o.inconclusive)
    }

    /// The outcome of `id`, if checked.
    pub fn outcome(&self, id: &str) -> Option<&Outcome> {
        self.outcomes.iter().find(|o| o.id == id)
    }
}

/// Why a case could not be checked at all.
#[derive(Clone, Debug, PartialEq)]
pub enum CheckError {
    /// A gain or global-controller parameter violates a hypothesis.
    Param(ParamError),
    /// The gains and a global controller were made for different numbers of joints.
    Dof(DofMismatch),
    /// The controller refused the model, the gains, the globals or the initial window state.
    Control(ControlError),
    /// An entry of the initial condition is missing or not finite (`Input::TrackingError`,
    /// `Velocity`, `Sigma` or `Rho` names which).
    InitialCondition(StateError),
    /// The desired trajectory does not fit the model.
    Trajectory(TrajectoryError),
    /// A wrong law of the catalogue could not be run (`super::faults`).
    Fault(String),
    /// M(ξ(0)) is not positive definite: its eigenvalues span [min, max].
    NotPositiveDefinite {
        /// The smallest eigenvalue.
        min: f64,
        /// The largest.
        max: f64,
    },
}

impl fmt::Display for CheckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CheckError::Param(e) => write!(f, "case setup: {e}"),
            CheckError::Dof(e) => write!(f, "case setup: {e}"),
            CheckError::Control(e) => write!(f, "case setup: {e}"),
            CheckError::InitialCondition(e) => write!(f, "case setup: initial condition: {e}"),
            CheckError::Trajectory(e) => write!(f, "case setup: {e}"),
            CheckError::Fault(what) => write!(f, "case setup: {what}"),
            CheckError::NotPositiveDefinite { min, max } => write!(
                f,
                "case setup: M(q0) is not positive definite: eigenvalues in [{min}, {max}]"
            ),
        }
    }
}

impl std::error::Error for CheckError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            CheckError::Param(e) => Some(e),
            CheckError::Dof(e) => Some(e),
            CheckError::Control(e) => Some(e),
            CheckError::InitialCondition(e) => Some(e),
            CheckError::Trajectory(e) => Some(e),
            CheckError::Fault(_) | CheckError::NotPositiveDefinite { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error;

    /// A setup error says "case setup" and keeps its cause as its source; the harness's own
    /// errors (a wrong law that cannot run, an M that is not positive definite) have none.
    #[test]
    fn a_setup_error_keeps_its_cause() {
        let refused = crate::params::GainSpec {
            k1: (-1.0).into(),
            k2: 20.0.into(),
            k3: 5.0.into(),
            h1: 30.0.into(),
            h2: 10.0.into(),
            h3: 2.0.into(),
            sigma_bar: 0.1.into(),
            rho_bar: 0.5.into(),
        }
        .validate(1)
        .unwrap_err();
        let param = CheckError::Param(refused.clone());
        assert_eq!(param.to_string(), format!("case setup: {refused}"));
        assert_eq!(param.source().unwrap().to_string(), refused.to_string());
        let dof = DofMismatch {
            what: "gains",
            expected: 2,
            found: 3,
        };
        let mismatch = CheckError::Dof(dof);
        assert_eq!(mismatch.source().unwrap().to_string(), dof.to_string());
        let fault = CheckError::Fault("late-torque has no continuous-time law".into());
        assert!(fault.source().is_none());
        let not_pd = CheckError::NotPositiveDefinite {
            min: -1.0,
            max: 2.0,
        };
        assert!(not_pd.source().is_none());
        assert_eq!(
            not_pd.to_string(),
            "case setup: M(q0) is not positive definite: eigenvalues in [-1, 2]"
        );
    }
}
