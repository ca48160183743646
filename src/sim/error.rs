//! Why a simulation could not start ([`SetupError`]) or did not finish ([`SimError`]).

use crate::controller::ControlError;
use crate::desired::TrajectoryError;
use crate::error::{DofMismatch, StateError};
use std::fmt;

/// The plant, the controller, the trajectory and the options do not fit together.
#[derive(Clone, Debug, PartialEq)]
pub enum SetupError {
    /// The controller was made for another number of joints than the plant's.
    Dof(DofMismatch),
    /// The desired trajectory does not fit the plant.
    Trajectory(TrajectoryError),
    /// An option is out of its domain (`rate`, `duration`, `substeps`, `record_every`, `rtol`,
    /// `atol`).
    Option {
        /// The option's name (the key of a scenario's `[simulation]` table).
        option: &'static str,
        /// The value given.
        value: f64,
        /// What it must satisfy.
        condition: &'static str,
    },
    /// The duration is not a whole number of control periods from 1 to `max_periods` (a
    /// fraction would silently change the simulated time).
    Periods {
        /// Duration (s).
        duration: f64,
        /// Rate (Hz).
        rate: f64,
        /// duration × rate.
        periods: f64,
        /// The most periods a run may have ([`MAX_PERIODS`](super::MAX_PERIODS)).
        max_periods: f64,
    },
    /// The initial position or velocity is unusable (`Input::Position` or `Input::Velocity`).
    InitialState(StateError),
    /// The run would record more than `max_values` values (rows × columns,
    /// [`MAX_RECORDED_VALUES`](super::MAX_RECORDED_VALUES)): record fewer samples.
    Record {
        /// Rows the run would record.
        rows: f64,
        /// Columns per row.
        columns: usize,
        /// The limit on rows × columns.
        max_values: f64,
        /// The `record_every` given.
        record_every: usize,
        /// The smallest `record_every` within the limit.
        least_record_every: usize,
    },
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetupError::Dof(e) => write!(f, "{e}"),
            SetupError::Trajectory(e) => write!(f, "{e}"),
            SetupError::Option {
                option,
                value,
                condition,
            } => write!(f, "{option} = {value} violates {condition}"),
            SetupError::Periods {
                duration,
                rate,
                periods,
                max_periods,
            } => write!(
                f,
                "{duration} s at {rate} Hz is {periods} control periods: it must be a whole \
                 number from 1 to {max_periods:e}"
            ),
            SetupError::InitialState(e) => write!(f, "initial state: {e}"),
            SetupError::Record {
                rows,
                columns,
                max_values,
                record_every,
                least_record_every,
            } => write!(
                f,
                "record_every = {record_every} records {rows} rows of {columns} values, more \
                 than the {max_values:e} values a run may record: set record_every >= \
                 {least_record_every}"
            ),
        }
    }
}

impl std::error::Error for SetupError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SetupError::Dof(e) => Some(e),
            SetupError::Trajectory(e) => Some(e),
            SetupError::InitialState(e) => Some(e),
            SetupError::Option { .. } | SetupError::Periods { .. } | SetupError::Record { .. } => {
                None
            }
        }
    }
}

/// Why a run failed.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// Sizes or options are inconsistent.
    Setup(SetupError),
    /// The controller refused a call (time of the sample).
    Control {
        /// The time of the sample (s).
        t: f64,
        /// The controller's error.
        error: ControlError,
    },
    /// The plant's state became non-finite (time).
    Diverged {
        /// The time of the sample (s).
        t: f64,
    },
    /// The ODE solver of the continuous mode gave up (its message).
    Solver(String),
    /// The continuous mode used up its step budget
    /// ([`SimOptions::ode_step_budget`](super::SimOptions::ode_step_budget)) at time `t`: the
    /// loop is too stiff for an explicit solver at these gains, or the tolerances too tight.
    StepBudget {
        /// The time reached (s).
        t: f64,
        /// The budget (steps).
        steps: usize,
    },
    /// The recorded samples could not be written (`trajectory.csv`): the run stopped at `t`.
    Sink {
        /// The time of the sample (s).
        t: f64,
        /// The kind of I/O failure.
        kind: std::io::ErrorKind,
        /// The system's message.
        message: String,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Setup(e) => write!(f, "simulation setup: {e}"),
            SimError::Control { t, error } => write!(f, "controller at t = {t} s: {error}"),
            SimError::Diverged { t } => write!(
                f,
                "the plant state diverged (became non-finite) at t = {t} s: a sampled loop at a \
                 low control rate, or with gains too high for its rate, is unstable; raise \
                 `rate` (docs/reliability.md gives the rates the shipped scenarios need)"
            ),
            SimError::Solver(m) => write!(f, "ODE solver: {m}"),
            SimError::StepBudget { t, steps } => write!(
                f,
                "the ODE solver used its budget of {steps} steps by t = {t} s: the loop is too \
                 stiff for dopri5 at these gains (or the tolerances too tight); use mode = \
                 \"sampled\" or smaller gains"
            ),
            SimError::Sink { t, message, .. } => {
                write!(f, "writing the samples at t = {t} s: {message}")
            }
        }
    }
}

impl std::error::Error for SimError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SimError::Setup(e) => Some(e),
            SimError::Control { error, .. } => Some(error),
            SimError::Diverged { .. }
            | SimError::Solver(_)
            | SimError::StepBudget { .. }
            | SimError::Sink { .. } => None,
        }
    }
}

impl From<SetupError> for SimError {
    fn from(e: SetupError) -> Self {
        SimError::Setup(e)
    }
}
