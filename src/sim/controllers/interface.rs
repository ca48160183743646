//! The interface a simulation drives a controller through ([`Controller`]), and what a
//! controller exposes for recording ([`Telemetry`]) and monitoring ([`LyapunovSample`]).

use crate::controller::ControlError;
use crate::desired::Desired;
use crate::lyapunov::MonitorReport;

/// What a controller exposes for recording, per joint; `None` where it has no such quantity.
#[derive(Clone, Copy, Debug, Default)]
pub struct Telemetry<'a> {
    /// σ at the last evaluation.
    pub sigma: Option<&'a [f64]>,
    /// ρ at the last evaluation.
    pub rho: Option<&'a [f64]>,
    /// E_σ̄(ξ̃, σ) at the last evaluation.
    pub e_sigma: Option<&'a [f64]>,
    /// E_ρ̄(s, ρ) at the last evaluation.
    pub e_rho: Option<&'a [f64]>,
    /// The sliding variable s of the last evaluation (controllers with a Lyapunov function).
    pub s: Option<&'a [f64]>,
}

/// One sample of the Lyapunov monitors of a controller that has them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LyapunovSample {
    /// Lemma 4's inequality (17) at this instant, on the controller's output: its `value` is
    /// U = ½ sᵀ M s, its `bound` −sᵀ E_ρ H1 s.
    pub upstream: MonitorReport,
    /// The smallest margin of the downstream bounds of Lemma 1 over the joints at this sample
    /// (+∞ for a controller without them).
    pub downstream_margin: f64,
    /// Whether every downstream bound held at this sample.
    pub downstream_holds: bool,
    /// The frozen window's part of the zero-order hold at this sample (0 without windows, and
    /// at the first sample): s_kᵀ M_k ((∂w/∂σ)·K2·(E_σ,k−1 − E_σ,k)·σ_k), per joint in the
    /// brackets, the torque by which a σ̇ frozen at the previous sample's E_σ misses the law's
    /// at this one (`lyapunov::SampledDecrease::check_with_window`).
    pub window_hold: f64,
}

/// A controller in the loop: evaluates a torque at a measured state and a desired sample,
/// either advancing its internal state over a control period ([`Controller::step`], sampled
/// mode) or returning the rate of its internal state ([`Controller::evaluate`], continuous
/// mode, where the solver integrates it).
pub trait Controller {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// Degrees of freedom.
    fn dof(&self) -> usize;

    /// Length of the internal state (σ, ρ for the uniting controller; 0 for static laws).
    fn state_len(&self) -> usize {
        0
    }

    /// Writes the internal state into `x` (length [`Controller::state_len`]).
    fn state(&self, x: &mut [f64]) {
        let _ = x;
    }

    /// Sets the internal state (length [`Controller::state_len`]).
    ///
    /// # Errors
    /// [`ControlError`] if the state is invalid (negative σ, say).
    fn set_state(&mut self, x: &[f64]) -> Result<(), ControlError> {
        let _ = x;
        Ok(())
    }

    /// Evaluates the law at time `t` without changing the internal state; writes the torque
    /// and the rate of the internal state.
    ///
    /// # Errors
    /// [`ControlError`] on unusable inputs.
    fn evaluate(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        torque: &mut [f64],
        state_rate: &mut [f64],
    ) -> Result<(), ControlError>;

    /// One control period of length `dt` starting at `t`: the torque to hold, and the internal
    /// state advanced over the period.
    ///
    /// # Errors
    /// [`ControlError`] on unusable inputs.
    fn step(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        dt: f64,
        torque: &mut [f64],
    ) -> Result<(), ControlError>;

    /// The recorded quantities of the last evaluation.
    fn telemetry(&self) -> Telemetry<'_> {
        Telemetry::default()
    }

    /// Runs the controller's Lyapunov monitors on its last evaluation at position `q`, `dt`
    /// after the previous sample; `None` for a controller without a Lyapunov function.
    fn lyapunov(&mut self, q: &[f64], dt: f64) -> Option<LyapunovSample> {
        let _ = (q, dt);
        None
    }

    /// Called when a [`Switched`](super::Switched) controller hands over to this one (monitors restart).
    fn restart_monitors(&mut self) {}
}
