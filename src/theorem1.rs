//! Theorem 1 (Section II): the scalar AVA on the integrator ξ̇ = v (1),
//!
//! ```text
//! v = −k1 e^{−V(ξ, σ)} ξ                  (2a)
//! σ̇ = (k3 − k2 e^{−V(ξ, σ)}) σ            (2b)
//! V(ξ, σ) = ξ² / (2(σ̄² + σ²))             (3)
//! ```
//!
//! GAS for k1 > 0, k2 > k3 > 0 (obligation `T1.gas`; the proof is in `proofs/theorem-1.md`).
//! This reference system is the downstream subsystem of the cascade with one
//! joint, s ≡ 0 and no global controller, so it shares every line of its vector field with the
//! uniting controller.

use crate::cascade::Downstream;
use crate::error::{Input, StateError, check_vector};
use crate::global::NoGlobal;
use crate::params::{ParamError, Parameter, PerJoint};
use crate::window::{AdaptiveWindow, WindowRole};
use differential_equations::prelude::*;
use std::fmt;

/// A solved run of (1)–(3): the old name of [`Solution`] (a desired trajectory is
/// [`crate::desired::Trajectory`]).
#[deprecated(note = "renamed `Solution`: `Trajectory` is the desired trajectory's name")]
pub type Trajectory = Solution;

/// The summary of a [`Solution`]: the old name of [`SolutionSummary`].
#[deprecated(note = "renamed `SolutionSummary`")]
pub type TrajectorySummary = SolutionSummary;

/// The closed loop (1)–(3) of Theorem 1.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarAva {
    law: Downstream<NoGlobal>,
}

/// A sampled solution of (1)–(3).
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Times.
    pub t: Vec<f64>,
    /// ξ(t).
    pub xi: Vec<f64>,
    /// σ(t).
    pub sigma: Vec<f64>,
}

/// What a solution shows about the claims of Theorem 1 and Section II.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolutionSummary {
    /// ξ(0).
    pub xi0: f64,
    /// σ(0).
    pub sigma0: f64,
    /// Largest |σ(t)| and when.
    pub sigma_peak: f64,
    /// Time of the peak of σ.
    pub sigma_peak_time: f64,
    /// ξ at the end.
    pub xi_final: f64,
    /// σ at the end.
    pub sigma_final: f64,
    /// The derived bound max(|σ0|, σ*(ξ0)) on |σ(t)| (obligation `T1.sigma-bound`).
    pub sigma_bound: f64,
    /// Smallest effective gain k1·E(ξ, σ) over the trajectory.
    pub min_effective_gain: f64,
    /// First time after which |ξ| stays below `tolerance`, if it does by the end.
    pub settling_time: Option<f64>,
    /// The tolerance of `settling_time`.
    pub tolerance: f64,
}

/// Why a simulation of (1)–(3) failed.
#[derive(Clone, Debug, PartialEq)]
pub enum IntegrationError {
    /// An argument is out of its domain: the initial state, horizon, output step or tolerance.
    Argument(StateError),
    /// The integrator gave up (step size or step count), with its message.
    Solver(String),
    /// The solution breaks what (2b) guarantees exactly: σ keeps its sign (σ0 ≥ 0 gives
    /// σ ≥ 0) and stays finite. The integration is wrong at this tolerance (too loose), and
    /// any summary of it would be too.
    Inaccurate {
        /// The time of the first bad sample (s).
        t: f64,
        /// σ there.
        sigma: f64,
        /// The tolerance used.
        tol: f64,
    },
}

impl fmt::Display for IntegrationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IntegrationError::Argument(e) => e.fmt(f),
            IntegrationError::Solver(m) => write!(f, "integration failed: {m}"),
            IntegrationError::Inaccurate { t, sigma, tol } => write!(
                f,
                "integration failed: sigma = {sigma:e} at t = {t} s, but (2b) keeps sigma >= 0: \
                 the tolerance {tol:e} is too loose for this run (try 1e-10)"
            ),
        }
    }
}

impl std::error::Error for IntegrationError {}

impl ScalarAva {
    /// The scalar AVA with gain k1, window rates k2 (contraction), k3 (expansion) and base
    /// width σ̄.
    ///
    /// # Errors
    /// [`ParamError`] unless k1 > 0, k2 > k3 > 0, σ̄ > 0, all finite (obligation `T1.gains`).
    // obligation: T1.gains
    pub fn new(k1: f64, k2: f64, k3: f64, sigma_bar: f64) -> Result<Self, ParamError> {
        let k1 = PerJoint::All(k1).expand_positive(Parameter::LocalGain, 1)?;
        let window = AdaptiveWindow::new(WindowRole::Downstream, 0, sigma_bar, k2, k3)?;
        Ok(Self {
            law: Downstream::from_parts(k1, vec![window], NoGlobal),
        })
    }

    /// The same system with any positive rates k2, k3, the hypothesis k2 > k3 not checked:
    /// for showing that the hypothesis matters (with k3 ≥ k2 the window never contracts,
    /// obligation `T1.necessity`). Not for control.
    ///
    /// # Errors
    /// [`ParamError`] unless k1, k2, k3, σ̄ are finite and > 0.
    // obligation: T1.necessity
    pub fn with_unchecked_rates(
        k1: f64,
        k2: f64,
        k3: f64,
        sigma_bar: f64,
    ) -> Result<Self, ParamError> {
        let k1 = PerJoint::All(k1).expand_positive(Parameter::LocalGain, 1)?;
        let window =
            AdaptiveWindow::with_unchecked_rates(WindowRole::Downstream, 0, sigma_bar, k2, k3)?;
        Ok(Self {
            law: Downstream::from_parts(k1, vec![window], NoGlobal),
        })
    }

    /// The window (σ̄, k2, k3).
    pub fn window(&self) -> &AdaptiveWindow {
        &self.law.windows()[0]
    }

    /// k1.
    pub fn gain(&self) -> f64 {
        self.law.local_gain()[0]
    }

    /// The vector field (ξ̇, σ̇) of (1)–(3).
    // obligation: T1.error-monotone
    pub fn derivative(&self, xi: f64, sigma: f64) -> [f64; 2] {
        [
            self.law.drift(0, xi, sigma),
            self.law.sigma_rate(0, xi, sigma),
        ]
    }

    /// The bound max(|σ0|, σ*(ξ0)) on |σ(t)|, with σ* the window's ceiling: |ξ(t)| is
    /// nonincreasing and |σ| can grow only below σ*(ξ(t)) ≤ σ*(ξ0) (obligation `T1.sigma-bound`,
    /// derived in `proofs/theorem-1.md`).
    // obligation: T1.sigma-bound
    pub fn sigma_bound(&self, xi0: f64, sigma0: f64) -> f64 {
        sigma0.abs().max(self.window().ceiling(xi0))
    }

    /// Integrates (1)–(3) from (ξ0, σ0) over [0, horizon] with the adaptive Dormand–Prince
    /// method (relative and absolute tolerance `tol`), sampled every `output_dt`.
    ///
    /// The samples are at k·`output_dt` and at the horizon; a last sample closer than
    /// 1e-9·`output_dt` to the one before (a rounding artifact of the sampling) is dropped.
    ///
    /// # Errors
    /// [`IntegrationError::Argument`] unless ξ0, σ0 are finite and horizon, output_dt, tol are
    /// finite and > 0; [`IntegrationError::Solver`] if the integrator gives up;
    /// [`IntegrationError::Inaccurate`] if a sample has a non-finite ξ or σ, or σ of the sign
    /// opposite to σ0's by more than 10·tol·(1 + |σ0|) (the exact solution keeps the sign).
    // obligation: T1.gas
    pub fn simulate(
        &self,
        xi0: f64,
        sigma0: f64,
        horizon: f64,
        output_dt: f64,
        tol: f64,
    ) -> Result<Solution, IntegrationError> {
        let positive = |input, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(IntegrationError::Argument(StateError::OutOfDomain {
                    input,
                    value,
                    condition: "finite and > 0",
                }))
            }
        };
        check_vector(Input::TrackingError, &[xi0], 1).map_err(IntegrationError::Argument)?;
        check_vector(Input::Sigma, &[sigma0], 1).map_err(IntegrationError::Argument)?;
        positive(Input::Time, horizon)?;
        positive(Input::TimeStep, output_dt)?;
        positive(Input::Tolerance, tol)?;
        let solution = IVP::ode(self, 0.0, horizon, [xi0, sigma0])
            .method(
                ExplicitRungeKutta::dopri5()
                    .rtol(tol)
                    .atol(tol)
                    .max_steps(10_000_000),
            )
            .even(output_dt)
            .solve()
            .map_err(|e| IntegrationError::Solver(format!("{e:?}")))?;
        let mut trajectory = Solution {
            xi: solution.y.iter().map(|y| y[0]).collect(),
            sigma: solution.y.iter().map(|y| y[1]).collect(),
            t: solution.t,
        };
        let slack = 10.0 * tol * (1.0 + sigma0.abs());
        let sign = if sigma0 < 0.0 { -1.0 } else { 1.0 };
        let bad = trajectory
            .xi
            .iter()
            .zip(&trajectory.sigma)
            .position(|(x, s)| !x.is_finite() || !s.is_finite() || sign * s < -slack);
        if let Some(k) = bad {
            return Err(IntegrationError::Inaccurate {
                t: trajectory.t[k],
                sigma: trajectory.sigma[k],
                tol,
            });
        }
        let k = trajectory.t.len();
        if k >= 2 && trajectory.t[k - 1] - trajectory.t[k - 2] < 1e-9 * output_dt {
            // Keep the sample at the horizon itself.
            trajectory.t.remove(k - 2);
            trajectory.xi.remove(k - 2);
            trajectory.sigma.remove(k - 2);
        }
        Ok(trajectory)
    }

    /// The summary of a trajectory of this system, with settling tolerance `tolerance` on |ξ|.
    pub fn summarize(&self, trajectory: &Solution, tolerance: f64) -> SolutionSummary {
        let (t, xi, sigma) = (&trajectory.t, &trajectory.xi, &trajectory.sigma);
        // The peak of |σ|, which the bound is about; the first of equal maxima: a constant σ
        // peaks at t = 0.
        let (peak_index, sigma_peak) =
            sigma
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |best, (k, &s)| {
                    if s.abs() > best.1 { (k, s.abs()) } else { best }
                });
        let sigma_peak = if sigma.is_empty() { 0.0 } else { sigma_peak };
        let settled_from = xi.iter().rposition(|x| x.abs() >= tolerance);
        let settling_time = match settled_from {
            None => t.first().copied(),
            Some(k) if k + 1 < t.len() => Some(t[k + 1]),
            Some(_) => None,
        };
        let min_effective_gain = xi
            .iter()
            .zip(sigma)
            .map(|(&x, &s)| self.gain() * self.window().value(x, s))
            .fold(f64::INFINITY, f64::min);
        SolutionSummary {
            xi0: xi.first().copied().unwrap_or(0.0),
            sigma0: sigma.first().copied().unwrap_or(0.0),
            sigma_peak,
            sigma_peak_time: t.get(peak_index).copied().unwrap_or(0.0),
            xi_final: xi.last().copied().unwrap_or(0.0),
            sigma_final: sigma.last().copied().unwrap_or(0.0),
            sigma_bound: self.sigma_bound(
                xi.first().copied().unwrap_or(0.0),
                sigma.first().copied().unwrap_or(0.0),
            ),
            min_effective_gain,
            settling_time,
            tolerance,
        }
    }
}

impl ODE<f64, [f64; 2]> for ScalarAva {
    fn diff(&self, _t: f64, y: &[f64; 2], dydt: &mut [f64; 2]) {
        *dydt = self.derivative(y[0], y[1]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `T1.gains`, `T1.sigma-bound`: the gain is the validated k1, and the summary of a
    /// hand-made trajectory gives k1·min E with E = exp(−ξ²/(2(σ̄² + σ²))) from (3), the
    /// first of equal peaks of σ, the settling time after the last sample at or above the
    /// tolerance, and the bound from (ξ(0), σ(0)).
    #[test]
    fn summary_of_a_hand_made_trajectory() {
        let ava = ScalarAva::new(2.0, 3.0, 1.0, 0.5).unwrap();
        assert_eq!(ava.gain(), 2.0);
        let trajectory = Solution {
            t: vec![0.0, 1.0, 2.0, 3.0, 4.0],
            xi: vec![1.0, -0.6, 0.1, 0.05, 0.01],
            sigma: vec![0.2, 0.4, 0.4, 0.3, 0.1],
        };
        let summary = ava.summarize(&trajectory, 0.1);
        let window = |xi: f64, sigma: f64| (-xi * xi / (2.0 * (0.25 + sigma * sigma))).exp();
        // The smallest window is at the first sample: 1/(2·0.29) > 0.36/(2·0.41).
        assert!((summary.min_effective_gain - 2.0 * window(1.0, 0.2)).abs() <= 1e-15);
        assert!(window(1.0, 0.2) < window(-0.6, 0.4));
        assert_eq!(summary.sigma_peak, 0.4);
        assert_eq!(summary.sigma_peak_time, 1.0);
        // |ξ| = 0.1 at t = 2 is not below the tolerance: settled from t = 3.
        assert_eq!(summary.settling_time, Some(3.0));
        assert_eq!((summary.xi0, summary.sigma0), (1.0, 0.2));
        assert_eq!((summary.xi_final, summary.sigma_final), (0.01, 0.1));
        assert_eq!(summary.sigma_bound, ava.sigma_bound(1.0, 0.2));
        assert_eq!(summary.tolerance, 0.1);
    }
}
