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
        }
    }
}

impl std::error::Error for SetupError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SetupError::Dof(e) => Some(e),
            SetupError::Trajectory(e) => Some(e),
            SetupError::InitialState(e) => Some(e),
            SetupError::Option { .. } | SetupError::Periods { .. } => None,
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
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Setup(e) => write!(f, "simulation setup: {e}"),
            SimError::Control { t, error } => write!(f, "controller at t = {t} s: {error}"),
            SimError::Diverged { t } => write!(f, "the plant state diverged at t = {t} s"),
            SimError::Solver(m) => write!(f, "ODE solver: {m}"),
        }
    }
}

impl std::error::Error for SimError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SimError::Setup(e) => Some(e),
            SimError::Control { error, .. } => Some(error),
            SimError::Diverged { .. } | SimError::Solver(_) => None,
        }
    }
}

impl From<SetupError> for SimError {
    fn from(e: SetupError) -> Self {
        SimError::Setup(e)
    }
}
