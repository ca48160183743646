//! A switch from one controller to another at a given time.

use super::interface::{Controller, LyapunovSample, Telemetry};
use crate::controller::ControlError;
use crate::desired::Desired;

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
