//! Why a scenario could not be read, built or run: [`ScenarioError`], and for an invalid value
//! the key and the typed reason ([`InvalidValue`]), wrapping the library's own errors.

use crate::app::output::OutputError;
use crate::app::robots::RobotError;
use crate::controller::ControlError;
use crate::design::DesignError;
use crate::desired::TrajectoryError;
use crate::dynamics::UrdfError;
use crate::error::ParamError;
use crate::sim::{PlantError, SetupError, SimError};
use std::fmt;
use std::path::PathBuf;

/// Why a scenario could not be read, built or run.
#[derive(Clone, Debug, PartialEq)]
pub enum ScenarioError {
    /// The scenario file could not be read.
    Io {
        /// The file.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
    /// Not valid TOML or not the scenario schema: unknown key, missing key, wrong type (the
    /// message of the TOML parser, which names the key and its line).
    Parse(String),
    /// A value is invalid.
    Invalid {
        /// The key, dotted (`controller.gains.k2`).
        key: String,
        /// What is wrong with its value.
        reason: InvalidValue,
    },
    /// The simulation failed.
    Run(SimError),
    /// An output could not be written.
    Output(OutputError),
}

/// Why the value of a scenario key is invalid.
#[derive(Clone, Debug, PartialEq)]
pub enum InvalidValue {
    /// A gain or global-controller parameter violates a hypothesis.
    Param(ParamError),
    /// The controller refused its model, gains or initial state.
    Control(ControlError),
    /// The gain design, used where the scenario gives no gains, refused the robot or its
    /// torque limits (an unlimited prismatic joint, gravity beyond a limit, ...).
    Design(DesignError),
    /// The plant refused a payload, friction or torque limits.
    Plant(PlantError),
    /// The desired trajectory does not fit the robot.
    Trajectory(TrajectoryError),
    /// The simulation options do not fit.
    Setup(SetupError),
    /// An unknown shipped robot.
    Robot(RobotError),
    /// The URDF file does not load.
    Urdf {
        /// The file, resolved against the scenario's folder.
        path: PathBuf,
        /// The URDF reader's error, naming the element.
        error: UrdfError,
    },
    /// A per-joint list does not have one value per joint.
    WrongLength {
        /// The robot's joints.
        expected: usize,
        /// The list's length.
        found: usize,
    },
    /// A value is outside its range.
    OutOfRange {
        /// The joint, for a per-joint value.
        joint: Option<usize>,
        /// The value given.
        value: f64,
        /// What it must satisfy (`"finite and > 0"`).
        condition: &'static str,
    },
    /// `torque_limit = "urdf"` on a robot whose URDF gives this joint no effort limit.
    MissingEffortLimit {
        /// The joint's name.
        joint: String,
    },
    /// A keyword that is not one of the accepted ones.
    UnknownKeyword {
        /// What was written.
        value: String,
        /// What is accepted.
        expected: &'static str,
    },
    /// Keys that exclude or require each other (`robot.name` and `robot.urdf`).
    Conflict(&'static str),
    /// A value of the wrong type inside a controller table (the TOML parser's message).
    Type(String),
    /// A name or folder that would write outside the place it may (`name`, `output`).
    Path {
        /// What was written.
        value: String,
        /// What it must be.
        condition: &'static str,
    },
}

impl fmt::Display for InvalidValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InvalidValue::Param(e) => e.fmt(f),
            InvalidValue::Control(e) => e.fmt(f),
            InvalidValue::Design(e) => write!(f, "no gains given, and the gain design failed: {e}"),
            InvalidValue::Plant(e) => e.fmt(f),
            InvalidValue::Trajectory(e) => e.fmt(f),
            InvalidValue::Setup(e) => e.fmt(f),
            InvalidValue::Robot(e) => e.fmt(f),
            InvalidValue::Urdf { path, error } => write!(f, "{}: {error}", path.display()),
            InvalidValue::WrongLength { expected, found } => {
                write!(f, "{found} values for a robot with {expected} joints")
            }
            InvalidValue::OutOfRange {
                joint: Some(j),
                value,
                condition,
            } => write!(f, "joint {j} is {value}, must be {condition}"),
            InvalidValue::OutOfRange {
                joint: None,
                value,
                condition,
            } => write!(f, "{value} must be {condition}"),
            InvalidValue::MissingEffortLimit { joint } => {
                write!(f, "joint `{joint}` has no effort limit in the URDF")
            }
            InvalidValue::UnknownKeyword { value, expected } => {
                write!(f, "`{value}`: expected {expected}")
            }
            InvalidValue::Conflict(m) => f.write_str(m),
            InvalidValue::Type(m) => f.write_str(m),
            InvalidValue::Path { value, condition } => {
                write!(f, "{value:?} must be {condition}")
            }
        }
    }
}

impl std::error::Error for InvalidValue {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            InvalidValue::Param(e) => Some(e),
            InvalidValue::Control(e) => Some(e),
            InvalidValue::Design(e) => Some(e),
            InvalidValue::Plant(e) => Some(e),
            InvalidValue::Trajectory(e) => Some(e),
            InvalidValue::Setup(e) => Some(e),
            InvalidValue::Robot(e) => Some(e),
            InvalidValue::Urdf { error, .. } => Some(error),
            _ => None,
        }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScenarioError::Io { path, message } => write!(f, "{}: {message}", path.display()),
            ScenarioError::Parse(m) => write!(f, "scenario: {m}"),
            ScenarioError::Invalid { key, reason } => write!(f, "scenario key `{key}`: {reason}"),
            ScenarioError::Run(e) => write!(f, "simulation: {e}"),
            ScenarioError::Output(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for ScenarioError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ScenarioError::Invalid { reason, .. } => Some(reason),
            ScenarioError::Run(e) => Some(e),
            ScenarioError::Output(e) => Some(e),
            ScenarioError::Io { .. } | ScenarioError::Parse(_) => None,
        }
    }
}

impl From<OutputError> for ScenarioError {
    fn from(e: OutputError) -> Self {
        ScenarioError::Output(e)
    }
}

/// The error of an invalid value at `key`.
pub(super) fn invalid(key: impl Into<String>, reason: InvalidValue) -> ScenarioError {
    ScenarioError::Invalid {
        key: key.into(),
        reason,
    }
}
