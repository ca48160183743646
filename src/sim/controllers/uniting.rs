//! The uniting controller of Theorem 2 in a simulation, with its Lyapunov monitors.

use super::interface::{Controller, LyapunovSample, Telemetry};
use crate::controller::{ControlError, ControlOutput, UnitingController};
use crate::desired::Desired;
use crate::error::{Input, check_length};
use crate::global::Global;
use crate::lyapunov::{
    DOWNSTREAM_TOL, DownstreamJointReport, DownstreamMonitor, POINTWISE_REL_TOL, UpstreamMonitor,
};
use crate::model::RobotModel;

/// The uniting controller of Theorem 2 with its Lyapunov monitors ([`UpstreamMonitor`] for
/// (17), [`DownstreamMonitor`] for Lemma 1's bounds).
pub struct UnitingWithMonitors<R: RobotModel> {
    name: String,
    controller: UnitingController<R, Global, Global>,
    upstream: UpstreamMonitor<R>,
    downstream: Option<DownstreamMonitor>,
    reports: Vec<DownstreamJointReport>,
    sigma: Vec<f64>,
    rho: Vec<f64>,
    /// E_σ at the previous monitored sample (for the frozen window's part of the hold), and
    /// whether there is one.
    previous_e_sigma: Vec<f64>,
    has_previous: bool,
    /// Scratch: (∂w/∂σ)·K2·ΔE_σ·σ per joint.
    window_rate: Vec<f64>,
}

impl<R: RobotModel> UnitingWithMonitors<R> {
    /// Wraps `controller`.
    pub fn new(name: impl Into<String>, controller: UnitingController<R, Global, Global>) -> Self {
        let n = controller.dof();
        Self {
            name: name.into(),
            upstream: UpstreamMonitor::new(controller.model(), POINTWISE_REL_TOL),
            downstream: None,
            reports: vec![DownstreamJointReport::default(); n],
            previous_e_sigma: vec![0.0; n],
            has_previous: false,
            window_rate: vec![0.0; n],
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

impl<R: RobotModel> Controller for UnitingWithMonitors<R> {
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
        let up = self.upstream.check(&self.controller, q).ok()?;
        let out = self.controller.output();
        let (mut margin, mut holds) = (f64::INFINITY, true);
        match &mut self.downstream {
            None => {
                let windows = self.controller.downstream().windows();
                self.downstream = DownstreamMonitor::new(
                    windows,
                    &out.xi_tilde,
                    &self.sigma,
                    &out.s,
                    DOWNSTREAM_TOL,
                )
                .ok();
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
        // The frozen window's part of the hold: over the period that ends here σ followed the
        // previous sample's E_σ, the law's σ̇ at this sample the present one.
        let mut window_hold = 0.0;
        let down = self.controller.downstream();
        if self.has_previous {
            for j in 0..out.s.len() {
                let k2 = down.windows()[j].contraction_rate();
                self.window_rate[j] = down.drift_sigma_slope(j, out.xi_tilde[j], self.sigma[j])
                    * k2
                    * (self.previous_e_sigma[j] - out.e_sigma[j])
                    * self.sigma[j];
            }
            let mass = self.upstream.mass();
            for i in 0..out.s.len() {
                let row: f64 = (0..out.s.len())
                    .map(|j| mass[(i, j)] * self.window_rate[j])
                    .sum();
                window_hold += out.s[i] * row;
            }
        }
        self.previous_e_sigma.copy_from_slice(&out.e_sigma);
        self.has_previous = true;
        Some(LyapunovSample {
            upstream: up,
            downstream_margin: margin,
            downstream_holds: holds,
            window_hold,
        })
    }

    fn restart_monitors(&mut self) {
        self.upstream = UpstreamMonitor::new(self.controller.model(), POINTWISE_REL_TOL);
        self.downstream = None;
        self.has_previous = false;
    }
}
