//! The robots shipped with the crate, by name: their URDFs are embedded, so that a scenario or
//! a campaign can name one without a file.

use crate::dynamics::{TreeModel, UrdfError};
use std::fmt;
use std::sync::OnceLock;

/// The URDFs shipped with the binary, by name.
pub const SHIPPED_ROBOTS: [(&str, &str); 3] = [
    (
        "ur5",
        include_str!("../../tests/data/reference/ur5_robot.urdf"),
    ),
    (
        "panda",
        include_str!("../../tests/data/reference/panda.urdf"),
    ),
    (
        "double_pendulum",
        include_str!("../../tests/data/reference/double_pendulum.urdf"),
    ),
];

/// Why a shipped robot could not be had.
#[derive(Clone, Debug, PartialEq)]
pub enum RobotError {
    /// No shipped robot has this name.
    Unknown {
        /// The name asked for.
        name: String,
    },
    /// The embedded URDF failed to load (a broken build).
    Urdf(UrdfError),
}

impl fmt::Display for RobotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RobotError::Unknown { name } => write!(
                f,
                "unknown robot `{name}` (shipped: {})",
                SHIPPED_ROBOTS.map(|(n, _)| n).join(", ")
            ),
            RobotError::Urdf(e) => write!(f, "the shipped URDF does not load: {e}"),
        }
    }
}

impl std::error::Error for RobotError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            RobotError::Urdf(e) => Some(e),
            RobotError::Unknown { .. } => None,
        }
    }
}

/// A shipped robot by name (`ur5`, `panda`, `double_pendulum`).
///
/// # Errors
/// [`RobotError::Unknown`] for an unknown name, [`RobotError::Urdf`] if its URDF fails to
/// load.
pub fn shipped_robot(name: &str) -> Result<TreeModel, RobotError> {
    // Each embedded URDF is parsed once per process, then cloned.
    static LOADED: [OnceLock<Result<TreeModel, RobotError>>; 3] =
        [OnceLock::new(), OnceLock::new(), OnceLock::new()];
    let k = SHIPPED_ROBOTS
        .iter()
        .position(|(n, _)| *n == name)
        .ok_or_else(|| RobotError::Unknown {
            name: name.to_owned(),
        })?;
    LOADED[k]
        .get_or_init(|| TreeModel::from_urdf_str(SHIPPED_ROBOTS[k].1).map_err(RobotError::Urdf))
        .clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_robot_loads_and_unknown_names_are_refused() {
        for (name, _) in SHIPPED_ROBOTS {
            assert!(shipped_robot(name).is_ok(), "{name}");
        }
        let err = shipped_robot("r2d2").unwrap_err();
        assert_eq!(
            err,
            RobotError::Unknown {
                name: "r2d2".into()
            }
        );
        assert!(
            err.to_string().contains("ur5, panda, double_pendulum"),
            "{err}"
        );
    }
}
