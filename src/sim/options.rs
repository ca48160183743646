//! How a run is integrated and what it records: [`Mode`] and [`SimOptions`], and the one check
//! of every option ([`SimOptions::check`]) that the simulator and a scenario file both use.

use super::error::SetupError;
use crate::error::{Input, check_vector};

/// How the loop is integrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// Controller at a fixed rate, zero-order hold, RK4 with `substeps` steps per period.
    Sampled {
        /// RK4 steps per control period (≥ 1).
        substeps: usize,
    },
    /// Controller and plant integrated together by dopri5.
    Continuous {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

/// What to simulate besides the plant and the controller.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Integration mode.
    pub mode: Mode,
    /// Control (sampled) or sampling (continuous) rate (Hz).
    pub rate: f64,
    /// Final time (s).
    pub duration: f64,
    /// q(0); `None`: the desired position at t = 0.
    pub initial_position: Option<Vec<f64>>,
    /// v(0); `None`: zero.
    pub initial_velocity: Option<Vec<f64>>,
    /// Keep every `record_every`-th sample in the record (≥ 1; the summary uses every sample).
    pub record_every: usize,
    /// Converged if max |ξ̃_i| at the end is below this (rad).
    pub convergence_tolerance: f64,
    /// Relative tolerance of the sampled decrease check of U (see
    /// [`LyapunovSummary`](super::LyapunovSummary)).
    pub lyapunov_rel_tol: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            mode: Mode::Sampled { substeps: 1 },
            rate: 1000.0,
            duration: 1.0,
            initial_position: None,
            initial_velocity: None,
            record_every: 1,
            convergence_tolerance: 1e-3,
            lyapunov_rel_tol: 0.05,
        }
    }
}

/// The most control periods one run may have (the record grows with them).
pub const MAX_PERIODS: f64 = 1e8;

impl SimOptions {
    /// Checks every option for a plant of `dof` joints: rate, duration, the tolerances and, in
    /// continuous mode, rtol and atol finite and > 0; the duration a whole number of periods
    /// ([`MAX_PERIODS`] at most); `substeps` and `record_every` ≥ 1; the initial position and
    /// velocity, if given, one finite value per joint.
    ///
    /// # Errors
    /// [`SetupError::Option`] naming the option by its scenario key (`rate`, `duration`,
    /// `substeps`, `record_every`, `rtol`, `atol`, `convergence_tolerance`,
    /// `lyapunov_tolerance`), [`SetupError::Periods`], or [`SetupError::InitialState`]
    /// (`Input::Position` or `Input::Velocity`).
    pub fn check(&self, dof: usize) -> Result<(), SetupError> {
        let positive = |option: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(SetupError::Option {
                    option,
                    value,
                    condition: "finite and > 0",
                })
            }
        };
        let at_least_one = |option: &'static str, value: usize| {
            if value >= 1 {
                Ok(())
            } else {
                Err(SetupError::Option {
                    option,
                    value: value as f64,
                    condition: ">= 1",
                })
            }
        };
        positive("duration", self.duration)?;
        positive("rate", self.rate)?;
        check_periods(self.duration, self.rate)?;
        positive("convergence_tolerance", self.convergence_tolerance)?;
        positive("lyapunov_tolerance", self.lyapunov_rel_tol)?;
        at_least_one("record_every", self.record_every)?;
        match self.mode {
            Mode::Sampled { substeps } => at_least_one("substeps", substeps)?,
            Mode::Continuous { rtol, atol } => {
                positive("rtol", rtol)?;
                positive("atol", atol)?;
            }
        }
        if let Some(q) = &self.initial_position {
            check_vector(Input::Position, q, dof).map_err(SetupError::InitialState)?;
        }
        if let Some(v) = &self.initial_velocity {
            check_vector(Input::Velocity, v, dof).map_err(SetupError::InitialState)?;
        }
        Ok(())
    }

    /// The number of control periods of the run.
    pub(super) fn periods(&self) -> usize {
        (self.duration * self.rate).round() as usize
    }
}

/// Checks that `duration` is a whole number of control periods at `rate`, between 1 and
/// [`MAX_PERIODS`] (a fraction would silently change the simulated time).
///
/// # Errors
/// [`SetupError::Periods`].
pub fn check_periods(duration: f64, rate: f64) -> Result<(), SetupError> {
    let periods = duration * rate;
    let whole = (periods - periods.round()).abs() <= 1e-9 * periods.max(1.0);
    if (1.0 - 1e-9..=MAX_PERIODS).contains(&periods) && whole {
        Ok(())
    } else {
        Err(SetupError::Periods {
            duration,
            rate,
            periods,
            max_periods: MAX_PERIODS,
        })
    }
}
