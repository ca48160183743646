//! The schema of a scenario file: one type per table, every table denying unknown keys, and
//! reading a file into a [`Scenario`].

use super::diagnose::locate_controller_type_error;
use super::error::{InvalidValue, ScenarioError, invalid};
use crate::desired::Trajectory;
use crate::dynamics::read_bounded;
use crate::global::GlobalSpec;
use crate::params::{GainSpec, PerJoint};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `[robot]`: a shipped robot or a URDF file, and the initial state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// A shipped robot: `ur5`, `panda`, `double_pendulum`.
    pub name: Option<String>,
    /// A URDF path, relative to the scenario file.
    pub urdf: Option<String>,
    /// q(0) (rad); default: the desired position at t = 0.
    pub initial_position: Option<Vec<f64>>,
    /// v(0) (rad/s); default: zero.
    pub initial_velocity: Option<Vec<f64>>,
}

/// `[plant.payload]`: a point mass the plant has and the controller's model has not.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// The joint whose body carries it.
    pub joint: String,
    /// Mass (kg).
    pub mass: f64,
    /// Position in the body frame (m).
    #[serde(default)]
    pub offset: [f64; 3],
}

/// Torque limits: `"urdf"` (the URDF effort limits) or numbers (one or per joint).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TorqueLimitSpec {
    /// `"urdf"`.
    Keyword(String),
    /// N·m, a number for all joints or a list.
    Values(PerJoint),
}

/// `[plant]`: what the simulated robot has beyond the controller's model.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Unmodeled payload.
    pub payload: Option<PayloadSpec>,
    /// Viscous joint friction b (N·m·s/rad), unmodeled.
    pub friction: Option<PerJoint>,
    /// Output torque saturation; absent: none.
    pub torque_limit: Option<TorqueLimitSpec>,
}

/// A controller, `kind = "ava" | "local" | "slotine_li" | "pd" | "saturated_pd"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// The uniting controller of Theorem 2.
    Ava {
        /// K1..ρ̄; default: the gain design ([`design_gains`](crate::design::design_gains)) for
        /// the scenario's robot, torque limits and rate.
        gains: Option<GainSpec>,
        /// v_g1; default: the gain design's.
        downstream_global: Option<GlobalSpec>,
        /// v_g2; default: the gain design's.
        upstream_global: Option<GlobalSpec>,
        /// σ(0); default σ̄.
        sigma0: Option<PerJoint>,
        /// ρ(0); default ρ̄.
        rho0: Option<PerJoint>,
    },
    /// The uniting controller's local action alone (K1, H1, E ≡ 1, no global controller).
    Local {
        /// The uniting controller's gains (only k1 and h1 act); default: the gain design's
        /// ([`design_gains`](crate::design::design_gains)).
        gains: Option<GainSpec>,
    },
    /// Slotine–Li with Λ and K_D.
    SlotineLi {
        /// Λ (1/s).
        lambda: PerJoint,
        /// K_D (N·m·s/rad).
        kd: PerJoint,
    },
    /// PD + gravity compensation.
    Pd {
        /// K_P (N·m/rad).
        kp: PerJoint,
        /// K_D (N·m·s/rad).
        kd: PerJoint,
    },
    /// PD + gravity with the stiffness torque saturated per joint.
    SaturatedPd {
        /// K_P (N·m/rad).
        kp: PerJoint,
        /// K_D (N·m·s/rad).
        kd: PerJoint,
        /// Bound of the stiffness torque (N·m).
        stiffness_limit: PerJoint,
    },
}

/// `[switch]`: hand over to another controller at a time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwitchSpec {
    /// Switching time (s).
    pub at: f64,
    /// The controller from then on.
    pub controller: ControllerSpec,
}

/// Integration mode names.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeName {
    /// Fixed-rate controller, zero-order hold, RK4.
    #[default]
    Sampled,
    /// dopri5 on plant and controller states.
    Continuous,
}

fn default_rate() -> f64 {
    1000.0
}
fn one() -> usize {
    1
}
fn default_tol() -> f64 {
    1e-8
}
fn default_convergence() -> f64 {
    1e-3
}
fn default_lyapunov_tol() -> f64 {
    0.05
}

/// `[simulation]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Final time (s).
    pub duration: f64,
    /// `sampled` (default) or `continuous`.
    #[serde(default)]
    pub mode: ModeName,
    /// Control / sampling rate (Hz), default 1000.
    #[serde(default = "default_rate")]
    pub rate: f64,
    /// RK4 steps per period (sampled), default 1.
    #[serde(default = "one")]
    pub substeps: usize,
    /// dopri5 relative tolerance (continuous), default 1e-8.
    #[serde(default = "default_tol")]
    pub rtol: f64,
    /// dopri5 absolute tolerance (continuous), default 1e-8.
    #[serde(default = "default_tol")]
    pub atol: f64,
    /// Keep every n-th sample in trajectory.csv, default 1.
    #[serde(default = "one")]
    pub record_every: usize,
    /// `converged` if the final max |ξ̃| is below this (rad), default 1e-3.
    #[serde(default = "default_convergence")]
    pub convergence_tolerance: f64,
    /// Relative tolerance of the sampled decrease check of U, default 0.05.
    #[serde(default = "default_lyapunov_tol")]
    pub lyapunov_tolerance: f64,
}

/// A scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A name for reports and the default output folder `out/<name>`: one plain path
    /// component (`check_name`).
    pub name: Option<String>,
    /// `[robot]`.
    pub robot: RobotSpec,
    /// `[plant]`.
    #[serde(default)]
    pub plant: PlantSpec,
    /// `[controller]`.
    pub controller: ControllerSpec,
    /// `[switch]`.
    pub switch: Option<SwitchSpec>,
    /// `[trajectory]`.
    pub trajectory: Trajectory,
    /// `[simulation]`.
    pub simulation: SimulationSpec,
    /// Output folder, relative to the working directory and below it (default `out/<name>`;
    /// `check_output`).
    pub output: Option<String>,
    /// The folder of the scenario file (for relative URDF paths); not a key.
    #[serde(skip)]
    pub base_dir: PathBuf,
}

impl Scenario {
    /// Parses a scenario from TOML text; relative URDF paths resolve against `base_dir`.
    ///
    /// # Errors
    /// [`ScenarioError::Parse`] with the parser's message (which names an unknown, missing or
    /// mistyped key and its line).
    pub fn from_toml(text: &str, base_dir: impl Into<PathBuf>) -> Result<Self, ScenarioError> {
        let mut s: Scenario = toml::from_str(text).map_err(|e| {
            // Inside an internally tagged table (`[controller]`) the parser reports the table,
            // not the key: find the key whose value has the wrong type.
            locate_controller_type_error(text)
                .unwrap_or_else(|| ScenarioError::Parse(e.to_string()))
        })?;
        s.base_dir = base_dir.into();
        if let Some(name) = &s.name {
            check_name(name)?;
        }
        if let Some(output) = &s.output {
            check_output(output)?;
        }
        Ok(s)
    }

    /// Reads a scenario file.
    ///
    /// # Errors
    /// [`ScenarioError::Io`] or as [`Scenario::from_toml`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = read_bounded(path, MAX_SCENARIO_BYTES).map_err(|e| ScenarioError::Io {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        let base = path.parent().map(Path::to_owned).unwrap_or_default();
        Self::from_toml(&text, base).map_err(|e| match e {
            ScenarioError::Parse(m) => ScenarioError::Parse(format!("{}: {m}", path.display())),
            other => other,
        })
    }

    /// The scenario's name (`name`, else `scenario`).
    pub fn name(&self) -> &str {
        self.name.as_deref().unwrap_or("scenario")
    }

    /// The output folder: `out_override` (the user's own, taken as given), else `output`, else
    /// `out/<name>`. A folder the scenario file names is checked again here (`check_output`:
    /// relative, no `..`, no symbolic link on the way), so that a shared scenario file cannot
    /// direct the writes anywhere else than below the working directory.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `output` or `name`.
    pub fn output_dir(&self, out_override: Option<&Path>) -> Result<PathBuf, ScenarioError> {
        let (key, dir) = match (out_override, &self.output) {
            (Some(p), _) => return Ok(p.to_owned()),
            (None, Some(o)) => ("output", PathBuf::from(o)),
            (None, None) => {
                check_name(self.name())?;
                ("name", Path::new("out").join(self.name()))
            }
        };
        if let Some(o) = &self.output {
            check_output(o)?;
        }
        // No symbolic link on the way: each existing prefix must be a real folder.
        let mut prefix = PathBuf::new();
        for part in dir.components() {
            prefix.push(part);
            if std::fs::symlink_metadata(&prefix).is_ok_and(|m| m.file_type().is_symlink()) {
                return Err(invalid(
                    key,
                    InvalidValue::Path {
                        value: dir.display().to_string(),
                        condition: "no symbolic link on the way (give --out to write through one)",
                    },
                ));
            }
        }
        Ok(dir)
    }
}

/// The largest scenario file read (1 MiB).
pub const MAX_SCENARIO_BYTES: usize = 1 << 20;

/// The longest `name` (bytes): a file name on every common file system.
pub const MAX_NAME_BYTES: usize = 128;

/// Checks that `name` is one plain path component: not empty, at most [`MAX_NAME_BYTES`]
/// bytes, not `.` or `..`, no `/`, `\`, NUL or control character.
///
/// # Errors
/// [`ScenarioError::Invalid`] with key `name`.
pub fn check_name(name: &str) -> Result<(), ScenarioError> {
    let bad = |condition| {
        Err(invalid(
            "name",
            InvalidValue::Path {
                value: name.to_owned(),
                condition,
            },
        ))
    };
    if name.is_empty() || name == "." || name == ".." {
        return bad("one plain path component (not empty, `.` or `..`)");
    }
    if name.len() > MAX_NAME_BYTES {
        return bad("at most 128 bytes");
    }
    if name
        .chars()
        .any(|c| c == '/' || c == '\\' || c.is_control())
    {
        return bad("one plain path component (no `/`, `\\` or control character)");
    }
    Ok(())
}

/// Checks that the scenario's `output` is a relative path below the working directory: not
/// empty, not absolute, no `..` component, no control character.
///
/// # Errors
/// [`ScenarioError::Invalid`] with key `output`.
pub fn check_output(output: &str) -> Result<(), ScenarioError> {
    let bad = |condition| {
        Err(invalid(
            "output",
            InvalidValue::Path {
                value: output.to_owned(),
                condition,
            },
        ))
    };
    let path = Path::new(output);
    if output.is_empty() || output.chars().any(char::is_control) {
        return bad("a relative path to a folder (not empty, no control character)");
    }
    if path.has_root() || path.is_absolute() || output.contains('\\') {
        return bad("a relative path below the working directory (use --out for another place)");
    }
    let mut normal = 0;
    for c in path.components() {
        match c {
            std::path::Component::Normal(_) => normal += 1,
            std::path::Component::CurDir => {}
            _ => return bad("a relative path without `..` (use --out for another place)"),
        }
    }
    if normal == 0 {
        return bad("a folder below the working directory, not the working directory itself");
    }
    Ok(())
}
