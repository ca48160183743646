//! Why a workspace search or a gain design was refused: typed, naming the joint, the option or
//! the inequality, never a panic or a NaN.

use crate::error::ParamError;
use std::fmt;

/// Why the bounds or the gains could not be computed.
#[derive(Clone, Debug, PartialEq)]
pub enum DesignError {
    /// A prismatic joint without position limits on which M or g depends: they are polynomial
    /// in its coordinate, so they grow without bound and λ_M = ∞ (Theorem 2's
    /// `T2.inertia-bounds` fails). Give the joint `<limit lower upper>` in the URDF.
    Unbounded {
        /// The joint (URDF `<joint name>`).
        joint: String,
        /// `"M"` or `"g"`.
        quantity: &'static str,
    },
    /// M(q) is not positive definite at a configuration of the workspace (a body without mass
    /// or inertia where one is needed).
    NotPositiveDefinite {
        /// The smallest eigenvalue there.
        min_eigenvalue: f64,
        /// The configuration.
        at: Vec<f64>,
    },
    /// faer's eigendecomposition failed at a configuration (a non-finite M).
    Eigen {
        /// The configuration.
        at: Vec<f64>,
    },
    /// An option is out of its range.
    Option {
        /// The option (`bandwidth`, `samples`, `control_rate`, ...).
        option: &'static str,
        /// Its value.
        value: f64,
        /// What it must satisfy.
        condition: &'static str,
    },
    /// The torque limits given are not one per joint.
    TorqueLimitLength {
        /// The robot's joints.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// A torque limit is not finite and > 0.
    TorqueLimit {
        /// The joint.
        joint: String,
        /// The value.
        value: f64,
    },
    /// The gravity torque alone reaches the joint's torque limit somewhere in the workspace:
    /// no torque is left for feedback, so no gain design can stay within the limit.
    GravityExceedsLimit {
        /// The joint.
        joint: String,
        /// max |gᵢ(q)| over the workspace (N·m or N).
        gravity: f64,
        /// The torque limit.
        limit: f64,
        /// Where the gravity torque is largest.
        at: Vec<f64>,
    },
    /// The designed gains violate a hypothesis of Theorem 2 (only with degenerate bounds, e.g.
    /// a joint whose inertia is 0 everywhere).
    Param(ParamError),
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unbounded { joint, quantity } => write!(
                f,
                "joint `{joint}` is prismatic without position limits and {quantity} depends on \
                 it, so {quantity} is unbounded over the workspace (no finite lambda_M): give it \
                 <limit lower=\"..\" upper=\"..\"> in the URDF"
            ),
            Self::NotPositiveDefinite { min_eigenvalue, at } => write!(
                f,
                "M(q) is not positive definite at q = {at:?} (smallest eigenvalue \
                 {min_eigenvalue:e})"
            ),
            Self::Eigen { at } => write!(f, "the eigenvalues of M(q) failed at q = {at:?}"),
            Self::Option {
                option,
                value,
                condition,
            } => write!(f, "`{option}` = {value} must be {condition}"),
            Self::TorqueLimitLength { expected, found } => write!(
                f,
                "torque limits: {found} values given, the robot has {expected} joints"
            ),
            Self::TorqueLimit { joint, value } => write!(
                f,
                "torque limit of joint `{joint}` = {value} must be finite and > 0"
            ),
            Self::GravityExceedsLimit {
                joint,
                gravity,
                limit,
                at,
            } => write!(
                f,
                "joint `{joint}`: the gravity torque reaches {gravity:.4} at q = {at:?}, not \
                 below its torque limit {limit}: no torque is left for feedback"
            ),
            Self::Param(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for DesignError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Param(e) => Some(e),
            _ => None,
        }
    }
}

impl From<ParamError> for DesignError {
    fn from(e: ParamError) -> Self {
        Self::Param(e)
    }
}
