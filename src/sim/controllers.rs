//! The controllers a simulation can run, behind one interface ([`Controller`]): the uniting
//! controller of Theorem 2 ([`Ava`]), PD with gravity compensation and its variant with the
//! stiffness torque saturated per joint ([`PdGravity`], the baseline of the paper's second
//! experiment), Slotine–Li, which is also the uniting controller's local action alone
//! ([`SlotineLi`]), and a switch from one controller to another at a given time ([`Switched`]).

use crate::controller::{ControlError, ControlOutput, Desired, UnitingController};
use crate::error::{Input, check_length, check_vector};
use crate::global::Global;
use crate::lyapunov::{
    DownstreamJointReport, DownstreamMonitor, MonitorReport, UpstreamMonitor, upstream_report,
};
use crate::model::RobotModel;
use nalgebra::DMatrix;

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

    /// Called when a [`Switched`] controller hands over to this one (monitors restart).
    fn restart_monitors(&mut self) {}
}

/// Relative tolerance of the pointwise check of (17).
const MONITOR_REL_TOL: f64 = 1e-9;

/// The uniting controller of Theorem 2 with its Lyapunov monitors ([`UpstreamMonitor`] for
/// (17), [`DownstreamMonitor`] for Lemma 1's bounds).
pub struct Ava<R: RobotModel> {
    name: String,
    controller: UnitingController<R, Global, Global>,
    upstream: UpstreamMonitor<R>,
    downstream: Option<DownstreamMonitor>,
    reports: Vec<DownstreamJointReport>,
    sigma: Vec<f64>,
    rho: Vec<f64>,
}

impl<R: RobotModel> Ava<R> {
    /// Wraps `controller`.
    pub fn new(name: impl Into<String>, controller: UnitingController<R, Global, Global>) -> Self {
        let n = controller.dof();
        let blank = MonitorReport {
            value: 0.0,
            rate: 0.0,
            bound: 0.0,
            margin: 0.0,
            tolerance: 0.0,
        };
        Self {
            name: name.into(),
            upstream: UpstreamMonitor::new(controller.model(), MONITOR_REL_TOL),
            downstream: None,
            reports: vec![
                DownstreamJointReport {
                    error: blank,
                    sigma: blank,
                    may_grow: false,
                    ceiling: 0.0,
                };
                n
            ],
            sigma: controller.sigma().to_vec(),
            rho: controller.rho().to_vec(),
            controller,
        }
    }

    /// The wrapped controller.
    pub fn inner(&self) -> &UnitingController<R, Global, Global> {
        &self.controller
    }

    /// The output of the last evaluation.
    pub fn output(&self) -> &ControlOutput {
        self.controller.output()
    }
}

impl<R: RobotModel> Controller for Ava<R> {
    fn name(&self) -> &str {
        &self.name
    }

    fn dof(&self) -> usize {
        self.controller.dof()
    }

    fn state_len(&self) -> usize {
        2 * self.controller.dof()
    }

    fn state(&self, x: &mut [f64]) {
        // Writes what fits: x has state_len() entries when called by the simulator.
        let state = self.controller.sigma().iter().chain(self.controller.rho());
        for (slot, value) in x.iter_mut().zip(state) {
            *slot = *value;
        }
    }

    fn set_state(&mut self, x: &[f64]) -> Result<(), ControlError> {
        let n = self.dof();
        check_length(Input::Sigma, x.len(), 2 * n)?;
        self.controller.set_state(&x[..n], &x[n..])
    }

    fn evaluate(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        torque: &mut [f64],
        state_rate: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = self.dof();
        self.sigma.copy_from_slice(self.controller.sigma());
        self.rho.copy_from_slice(self.controller.rho());
        let out = self.controller.evaluate(q, v, desired)?;
        torque.copy_from_slice(&out.torque);
        state_rate[..n].copy_from_slice(&out.sigma_dot);
        state_rate[n..2 * n].copy_from_slice(&out.rho_dot);
        Ok(())
    }

    fn step(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        dt: f64,
        torque: &mut [f64],
    ) -> Result<(), ControlError> {
        self.sigma.copy_from_slice(self.controller.sigma());
        self.rho.copy_from_slice(self.controller.rho());
        let out = self.controller.step(q, v, desired, dt)?;
        torque.copy_from_slice(&out.torque);
        Ok(())
    }

    fn telemetry(&self) -> Telemetry<'_> {
        let out = self.controller.output();
        Telemetry {
            sigma: Some(&self.sigma),
            rho: Some(&self.rho),
            e_sigma: Some(&out.e_sigma),
            e_rho: Some(&out.e_rho),
            s: Some(&out.s),
        }
    }

    fn lyapunov(&mut self, q: &[f64], dt: f64) -> Option<LyapunovSample> {
        let up = self.upstream.check(&self.controller, q).ok()?.report;
        let out = self.controller.output();
        let (mut margin, mut holds) = (f64::INFINITY, true);
        match &mut self.downstream {
            None => {
                let windows = self.controller.downstream().windows();
                self.downstream =
                    DownstreamMonitor::new(windows, &out.xi_tilde, &self.sigma, &out.s, 1e-9).ok();
            }
            Some(m) => {
                if m.update(dt, out, &self.sigma, &mut self.reports).is_ok() {
                    for r in &self.reports {
                        for x in [&r.error, &r.sigma] {
                            margin = margin.min(x.margin);
                            holds &= x.holds();
                        }
                    }
                }
            }
        }
        Some(LyapunovSample {
            upstream: up,
            downstream_margin: margin,
            downstream_holds: holds,
        })
    }

    fn restart_monitors(&mut self) {
        self.upstream = UpstreamMonitor::new(self.controller.model(), MONITOR_REL_TOL);
        self.downstream = None;
    }
}

/// Slotine–Li: u = M ξ̈_r + C ξ̇_r + g − K_D s with s = ξ̃̇ + Λ ξ̃, ξ̇_r = ξ̇_d − Λ ξ̃,
/// ξ̈_r = ξ̈_d − Λ ξ̃̇.
///
/// This is the uniting controller with both windows held open (E_σ ≡ E_ρ ≡ 1: Λ = K1,
/// K_D = H1, no adaptation, no global controller), i.e. its local controller alone; it is
/// built here by composing the model's passivity torque with the local gains, without the
/// window machinery. Its storage U = ½ sᵀ M s obeys U̇ = −sᵀ K_D s on the nominal model,
/// monitored like the uniting controller's.
pub struct SlotineLi<R: RobotModel> {
    name: String,
    model: R,
    ws: R::Workspace,
    lambda: Vec<f64>,
    damping: Vec<f64>,
    out: ControlOutput,
    mass: DMatrix<f64>,
    ones: Vec<f64>,
}

impl<R: RobotModel> SlotineLi<R> {
    /// Slotine–Li with gains Λ = `lambda` (1/s) and K_D = `damping` (N·m·s/rad), one positive
    /// value per joint.
    ///
    /// # Errors
    /// [`ControlError::DofMismatch`] for lists of another length than the model's joints.
    pub fn new(
        name: impl Into<String>,
        model: R,
        lambda: Vec<f64>,
        damping: Vec<f64>,
    ) -> Result<Self, ControlError> {
        let n = model.dof();
        for (what, l) in [("lambda", &lambda), ("damping", &damping)] {
            if l.len() != n {
                return Err(ControlError::DofMismatch {
                    what,
                    expected: n,
                    found: l.len(),
                });
            }
        }
        // The windows held open: E_σ = E_ρ = 1.
        let out = ControlOutput {
            e_sigma: vec![1.0; n],
            e_rho: vec![1.0; n],
            ..ControlOutput::zeros(n)
        };
        Ok(Self {
            name: name.into(),
            ws: model.workspace(),
            mass: DMatrix::zeros(n, n),
            model,
            lambda,
            damping,
            out,
            ones: vec![1.0; n],
        })
    }

    /// The output of the last evaluation (E_σ = E_ρ = 1, no global terms, no adaptation).
    pub fn output(&self) -> &ControlOutput {
        &self.out
    }

    fn compute(&mut self, q: &[f64], v: &[f64], d: &Desired<'_>) -> Result<(), ControlError> {
        let n = self.model.dof();
        for input in [q, v, d.position, d.velocity, d.acceleration] {
            if input.len() != n {
                return Err(ControlError::DofMismatch {
                    what: "state or desired trajectory",
                    expected: n,
                    found: input.len(),
                });
            }
        }
        let o = &mut self.out;
        for j in 0..n {
            let e = q[j] - d.position[j];
            let de = v[j] - d.velocity[j];
            o.xi_tilde[j] = e;
            o.s[j] = de + self.lambda[j] * e;
            o.v_r[j] = d.velocity[j] - self.lambda[j] * e;
            o.a_r[j] = d.acceleration[j] - self.lambda[j] * de;
            o.feedback[j] = -self.damping[j] * o.s[j];
        }
        self.model
            .passivity_torque(&mut self.ws, q, v, &o.v_r, &o.a_r, &mut o.model_torque)
            .map_err(ControlError::State)?;
        for j in 0..n {
            o.torque[j] = o.model_torque[j] + o.feedback[j];
        }
        Ok(())
    }
}

impl<R: RobotModel> Controller for SlotineLi<R> {
    fn name(&self) -> &str {
        &self.name
    }
    fn dof(&self) -> usize {
        self.model.dof()
    }
    fn evaluate(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        torque: &mut [f64],
        _state_rate: &mut [f64],
    ) -> Result<(), ControlError> {
        self.compute(q, v, &desired)?;
        torque.copy_from_slice(&self.out.torque);
        Ok(())
    }
    fn step(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        _dt: f64,
        torque: &mut [f64],
    ) -> Result<(), ControlError> {
        self.compute(q, v, &desired)?;
        torque.copy_from_slice(&self.out.torque);
        Ok(())
    }
    fn telemetry(&self) -> Telemetry<'_> {
        Telemetry {
            sigma: None,
            rho: None,
            e_sigma: Some(&self.ones),
            e_rho: Some(&self.ones),
            s: Some(&self.out.s),
        }
    }
    fn lyapunov(&mut self, q: &[f64], _dt: f64) -> Option<LyapunovSample> {
        self.model
            .mass_matrix(&mut self.ws, q, &mut self.mass)
            .ok()?;
        let up = upstream_report(&self.mass, &self.out, &self.damping, MONITOR_REL_TOL).ok()?;
        Some(LyapunovSample {
            upstream: up,
            downstream_margin: f64::INFINITY,
            downstream_holds: true,
        })
    }
}

/// PD with gravity compensation, u = g(q) + sat(−K_P ξ̃) − K_D ξ̃̇, with the stiffness torque
/// optionally saturated per joint, sat_i(x) = clamp(x, ±τ_s,i): the baseline of the paper's
/// second experiment (kinesthetic teaching on TORO). Without saturation it is the classical
/// PD + gravity law. g is the controller's model's (an unmodeled payload is not compensated).
pub struct PdGravity<R: RobotModel> {
    name: String,
    model: R,
    ws: R::Workspace,
    kp: Vec<f64>,
    kd: Vec<f64>,
    stiffness_limit: Option<Vec<f64>>,
    gravity: Vec<f64>,
}

impl<R: RobotModel> PdGravity<R> {
    /// PD + gravity with stiffness `kp` (N·m/rad), damping `kd` (N·m·s/rad) and, if given, the
    /// stiffness torque bound τ_s (N·m), one value per joint.
    ///
    /// # Errors
    /// [`ControlError::DofMismatch`] for lists of another length than the model's joints.
    pub fn new(
        name: impl Into<String>,
        model: R,
        kp: Vec<f64>,
        kd: Vec<f64>,
        stiffness_limit: Option<Vec<f64>>,
    ) -> Result<Self, ControlError> {
        let n = model.dof();
        let lists = [
            ("kp", Some(&kp)),
            ("kd", Some(&kd)),
            ("stiffness_limit", stiffness_limit.as_ref()),
        ];
        for (what, l) in lists {
            if let Some(l) = l
                && l.len() != n
            {
                return Err(ControlError::DofMismatch {
                    what,
                    expected: n,
                    found: l.len(),
                });
            }
        }
        Ok(Self {
            name: name.into(),
            ws: model.workspace(),
            gravity: vec![0.0; n],
            model,
            kp,
            kd,
            stiffness_limit,
        })
    }

    fn compute(
        &mut self,
        q: &[f64],
        v: &[f64],
        d: &Desired<'_>,
        torque: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = self.gravity.len();
        check_vector(Input::Velocity, v, n)?;
        check_vector(Input::DesiredPosition, d.position, n)?;
        check_vector(Input::DesiredVelocity, d.velocity, n)?;
        check_length(Input::Torque, torque.len(), n)?;
        self.model
            .gravity(&mut self.ws, q, &mut self.gravity)
            .map_err(ControlError::State)?;
        for j in 0..n {
            let mut stiffness = -self.kp[j] * (q[j] - d.position[j]);
            if let Some(l) = &self.stiffness_limit {
                // max/min, not clamp: no panic for a limit a caller got wrong.
                stiffness = stiffness.max(-l[j]).min(l[j]);
            }
            torque[j] = self.gravity[j] + stiffness - self.kd[j] * (v[j] - d.velocity[j]);
        }
        if let Some(joint) = torque.iter().position(|x| !x.is_finite()) {
            return Err(ControlError::NonFiniteOutput {
                quantity: Input::Torque,
                joint,
            });
        }
        Ok(())
    }
}

impl<R: RobotModel> Controller for PdGravity<R> {
    fn name(&self) -> &str {
        &self.name
    }
    fn dof(&self) -> usize {
        self.model.dof()
    }
    fn evaluate(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        torque: &mut [f64],
        _state_rate: &mut [f64],
    ) -> Result<(), ControlError> {
        self.compute(q, v, &desired, torque)
    }
    fn step(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        _dt: f64,
        torque: &mut [f64],
    ) -> Result<(), ControlError> {
        self.compute(q, v, &desired, torque)
    }
}

/// `first` before time `at`, `second` from `at` on (the paper's second experiment switches the
/// saturated PD to AVA). The internal state is the concatenation of both; the inactive one's
/// rate is zero. The second controller starts from its own initial state.
pub struct Switched {
    name: String,
    first: Box<dyn Controller>,
    second: Box<dyn Controller>,
    at: f64,
    active_second: bool,
}

impl Switched {
    /// Switches from `first` to `second` at time `at` (s).
    pub fn new(first: Box<dyn Controller>, second: Box<dyn Controller>, at: f64) -> Self {
        Self {
            name: format!("{} -> {}", first.name(), second.name()),
            first,
            second,
            at,
            active_second: false,
        }
    }

    /// The switching time.
    pub fn switch_time(&self) -> f64 {
        self.at
    }

    fn select(&mut self, t: f64) {
        let second = t >= self.at;
        if second && !self.active_second {
            self.second.restart_monitors();
        }
        self.active_second = second;
    }

    fn active(&mut self) -> &mut dyn Controller {
        if self.active_second {
            self.second.as_mut()
        } else {
            self.first.as_mut()
        }
    }
}

impl Controller for Switched {
    fn name(&self) -> &str {
        &self.name
    }
    fn dof(&self) -> usize {
        self.first.dof()
    }
    fn state_len(&self) -> usize {
        self.first.state_len() + self.second.state_len()
    }
    fn state(&self, x: &mut [f64]) {
        let k = self.first.state_len();
        self.first.state(&mut x[..k]);
        self.second.state(&mut x[k..]);
    }
    fn set_state(&mut self, x: &[f64]) -> Result<(), ControlError> {
        let k = self.first.state_len();
        self.first.set_state(&x[..k])?;
        self.second.set_state(&x[k..])
    }
    fn evaluate(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        torque: &mut [f64],
        state_rate: &mut [f64],
    ) -> Result<(), ControlError> {
        self.select(t);
        state_rate.fill(0.0);
        let k = self.first.state_len();
        if self.active_second {
            self.second
                .evaluate(t, q, v, desired, torque, &mut state_rate[k..])
        } else {
            self.first
                .evaluate(t, q, v, desired, torque, &mut state_rate[..k])
        }
    }
    fn step(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        desired: Desired<'_>,
        dt: f64,
        torque: &mut [f64],
    ) -> Result<(), ControlError> {
        self.select(t);
        self.active().step(t, q, v, desired, dt, torque)
    }
    fn telemetry(&self) -> Telemetry<'_> {
        if self.active_second {
            self.second.telemetry()
        } else {
            self.first.telemetry()
        }
    }
    fn lyapunov(&mut self, q: &[f64], dt: f64) -> Option<LyapunovSample> {
        self.active().lyapunov(q, dt)
    }
    fn restart_monitors(&mut self) {
        self.first.restart_monitors();
        self.second.restart_monitors();
    }
}
