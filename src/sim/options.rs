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

/// The most control periods one run may have.
pub const MAX_PERIODS: f64 = 1e8;

/// The most RK4 steps per control period in sampled mode (`substeps`).
pub const MAX_SUBSTEPS: usize = 1000;

/// The most RK4 steps of a sampled run, periods × substeps (about an hour of a 6-joint arm on
/// one core).
pub const MAX_RK4_STEPS: f64 = 1e9;

/// The loosest dopri5 tolerance of the continuous mode (rtol and atol): a looser one lets the
/// solver step over the dynamics and is no longer a simulation of the loop.
pub const MAX_ODE_TOLERANCE: f64 = 1e-2;

/// The tightest dopri5 relative tolerance: below about 100 ulp the solver cannot meet it and
/// shrinks its steps without end.
pub const MIN_ODE_RTOL: f64 = 1e-13;

/// The step budget of the continuous mode: dopri5 may take at most this many steps per second
/// of simulated time, plus [`ODE_STEPS_BASE`]. The shipped scenarios need 40 to 1,800 steps per
/// simulated second (tracking at rtol = atol = 1e-13 the most); a run that needs more than the
/// budget (a stiff loop: a huge H1 or K1, an unstable plant) stops with
/// [`SimError::StepBudget`](super::SimError::StepBudget), after well under a second of work per
/// simulated second on a 6-joint arm.
pub const ODE_STEPS_PER_SECOND: f64 = 4_000.0;

/// See [`ODE_STEPS_PER_SECOND`].
pub const ODE_STEPS_BASE: f64 = 10_000.0;

/// The most values (rows × columns) a run may record for `trajectory.csv`: about 400 MB of
/// text. A longer run records every `record_every`-th sample.
pub const MAX_RECORDED_VALUES: f64 = 2e7;

/// The columns of a recorded sample for `dof` joints: t, nine per joint, U.
pub fn record_columns(dof: usize) -> usize {
    dof.saturating_mul(9).saturating_add(2)
}

impl SimOptions {
    /// Checks every option for a plant of `dof` joints: rate, duration, the tolerances and, in
    /// continuous mode, rtol in [[`MIN_ODE_RTOL`], [`MAX_ODE_TOLERANCE`]] and atol in
    /// (0, [`MAX_ODE_TOLERANCE`]]; the duration a whole number of periods ([`MAX_PERIODS`] at
    /// most); `substeps` from 1 to [`MAX_SUBSTEPS`] and periods × substeps at most
    /// [`MAX_RK4_STEPS`]; `record_every` ≥ 1, and the recorded values (rows × columns) at most
    /// [`MAX_RECORDED_VALUES`]; the initial position and velocity, if given, one finite value
    /// per joint.
    ///
    /// # Errors
    /// [`SetupError::Option`] naming the option by its scenario key (`rate`, `duration`,
    /// `substeps`, `record_every`, `rtol`, `atol`, `convergence_tolerance`,
    /// `lyapunov_tolerance`), [`SetupError::Periods`], [`SetupError::Record`], or
    /// [`SetupError::InitialState`] (`Input::Position` or `Input::Velocity`).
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
        let periods = self.periods() as f64;
        match self.mode {
            Mode::Sampled { substeps } => {
                at_least_one("substeps", substeps)?;
                if substeps > MAX_SUBSTEPS {
                    return Err(SetupError::Option {
                        option: "substeps",
                        value: substeps as f64,
                        condition: "<= 1000 (MAX_SUBSTEPS)",
                    });
                }
                if periods * substeps as f64 > MAX_RK4_STEPS {
                    return Err(SetupError::Option {
                        option: "substeps",
                        value: substeps as f64,
                        condition: "periods x substeps <= 1e9 (MAX_RK4_STEPS)",
                    });
                }
            }
            Mode::Continuous { rtol, atol } => {
                positive("rtol", rtol)?;
                positive("atol", atol)?;
                let within = |option: &'static str, value: f64, lo: f64, condition| {
                    if (lo..=MAX_ODE_TOLERANCE).contains(&value) {
                        Ok(())
                    } else {
                        Err(SetupError::Option {
                            option,
                            value,
                            condition,
                        })
                    }
                };
                within("rtol", rtol, MIN_ODE_RTOL, "in [1e-13, 1e-2]")?;
                within("atol", atol, 0.0, "in (0, 1e-2]")?;
            }
        }
        let rows = (periods / self.record_every as f64).floor() + 2.0;
        let values = rows * record_columns(dof) as f64;
        if values > MAX_RECORDED_VALUES {
            return Err(SetupError::Record {
                rows,
                columns: record_columns(dof),
                max_values: MAX_RECORDED_VALUES,
                record_every: self.record_every,
                least_record_every: (periods * record_columns(dof) as f64
                    / (MAX_RECORDED_VALUES - 2.0 * record_columns(dof) as f64))
                    .ceil() as usize,
            });
        }
        if let Some(q) = &self.initial_position {
            check_vector(Input::Position, q, dof).map_err(SetupError::InitialState)?;
        }
        if let Some(v) = &self.initial_velocity {
            check_vector(Input::Velocity, v, dof).map_err(SetupError::InitialState)?;
        }
        Ok(())
    }

    /// The number of control periods of the run (at most [`MAX_PERIODS`] once checked).
    pub(super) fn periods(&self) -> usize {
        (self.duration * self.rate).round() as usize
    }

    /// The continuous mode's step budget: [`ODE_STEPS_PER_SECOND`] × duration +
    /// [`ODE_STEPS_BASE`].
    pub fn ode_step_budget(&self) -> usize {
        (ODE_STEPS_PER_SECOND * self.duration + ODE_STEPS_BASE).min(1e12) as usize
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
