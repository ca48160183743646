//! Scenario files (TOML): robot, plant (payload, friction, torque limits), controller and an
//! optional switch to a second one, desired trajectory, simulation mode and rate, output folder.
//! Every table denies unknown keys; errors name the key. The format is documented key by key
//! in `docs/simulation.md`.

use super::controllers::{Ava, Controller, PdGravity, SlotineLi, Switched};
use super::output;
use super::plant::{Payload, Plant, with_payload};
use super::run::{Mode, SimOptions, SimResult, simulate};
use super::trajectory::Trajectory;
use crate::controller::UnitingController;
use crate::cost::default_gains;
use crate::dynamics::TreeModel;
use crate::global::{GlobalRole, GlobalSpec};
use crate::params::{GainSpec, Parameter, PerJoint};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};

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

/// A shipped robot by name (`ur5`, `panda`, `double_pendulum`).
///
/// # Errors
/// [`ScenarioError::Invalid`] naming `robot.name` for an unknown name or a URDF that fails to
/// load.
pub fn shipped_robot(name: &str) -> Result<TreeModel, ScenarioError> {
    let urdf = SHIPPED_ROBOTS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, u)| *u)
        .ok_or_else(|| {
            invalid(
                "robot.name",
                format!(
                    "unknown robot `{name}` (shipped: {})",
                    SHIPPED_ROBOTS.map(|(n, _)| n).join(", ")
                ),
            )
        })?;
    TreeModel::from_urdf_str(urdf).map_err(|e| invalid("robot.name", e.to_string()))
}

/// Why a scenario could not be read, built or run.
#[derive(Clone, Debug, PartialEq)]
pub enum ScenarioError {
    /// The file could not be read or written.
    Io {
        /// The path.
        path: PathBuf,
        /// The error.
        message: String,
    },
    /// Not valid TOML or not the scenario schema: unknown key, missing key, wrong type (the
    /// message of the TOML parser, which names the key and its line).
    Parse(String),
    /// A value is invalid.
    Invalid {
        /// The key, dotted (`controller.gains.k2`).
        key: String,
        /// Why.
        message: String,
    },
    /// The simulation failed.
    Run(String),
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScenarioError::Io { path, message } => write!(f, "{}: {message}", path.display()),
            ScenarioError::Parse(m) => write!(f, "scenario: {m}"),
            ScenarioError::Invalid { key, message } => write!(f, "scenario key `{key}`: {message}"),
            ScenarioError::Run(m) => write!(f, "simulation: {m}"),
        }
    }
}

impl std::error::Error for ScenarioError {}

fn invalid(key: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid {
        key: key.into(),
        message: message.into(),
    }
}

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
        /// K1..ρ̄; default: [`default_gains`].
        gains: Option<GainSpec>,
        /// v_g1; default: [`default_gains`]'s.
        downstream_global: Option<GlobalSpec>,
        /// v_g2; default: [`default_gains`]'s.
        upstream_global: Option<GlobalSpec>,
        /// σ(0); default σ̄.
        sigma0: Option<PerJoint>,
        /// ρ(0); default ρ̄.
        rho0: Option<PerJoint>,
    },
    /// The uniting controller's local action alone (K1, H1, E ≡ 1, no global controller).
    Local {
        /// The uniting controller's gains (only k1 and h1 act); default [`default_gains`].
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

/// Finds a controller key whose value does not have its type (a number or list for gains and
/// per-joint values, a global-controller table for the globals), for the error message.
fn locate_controller_type_error(text: &str) -> Option<ScenarioError> {
    let table: toml::Table = toml::from_str(text).ok()?;
    let controllers = [
        ("controller", table.get("controller")),
        (
            "switch.controller",
            table.get("switch").and_then(|s| s.get("controller")),
        ),
    ];
    for (prefix, controller) in controllers {
        let Some(toml::Value::Table(c)) = controller else {
            continue;
        };
        let mut entries: Vec<(String, &toml::Value)> = Vec::new();
        for (key, value) in c {
            match (key.as_str(), value) {
                ("gains", toml::Value::Table(g)) => {
                    entries.extend(g.iter().map(|(k, v)| (format!("{prefix}.gains.{k}"), v)));
                }
                ("kind", _) => {}
                (k, v) => entries.push((format!("{prefix}.{k}"), v)),
            }
        }
        for (key, value) in entries {
            let global = key.ends_with("_global");
            let result = if global {
                value.clone().try_into::<GlobalSpec>().map(|_| ())
            } else {
                value.clone().try_into::<PerJoint>().map(|_| ())
            };
            if let Err(e) = result {
                return Some(invalid(key, e.to_string().trim().to_owned()));
            }
        }
    }
    None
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
    /// A name for reports.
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
    /// Output folder, relative to the working directory (default `out/<name>`).
    pub output: Option<String>,
    /// The folder of the scenario file (for relative URDF paths); not a key.
    #[serde(skip)]
    pub base_dir: PathBuf,
}

/// A scenario turned into the objects a simulation needs.
pub struct Built {
    /// The controller's model (no payload, no friction).
    pub model: TreeModel,
    /// The simulated robot.
    pub plant: Plant<TreeModel>,
    /// The controller (possibly switched).
    pub controller: Box<dyn Controller>,
    /// The desired trajectory.
    pub trajectory: Trajectory,
    /// The options.
    pub options: SimOptions,
}

fn expand(key: &str, p: &PerJoint, n: usize, positive: bool) -> Result<Vec<f64>, ScenarioError> {
    let values = match p {
        PerJoint::All(v) => vec![*v; n],
        PerJoint::Each(v) => v.clone(),
    };
    if values.len() != n {
        return Err(invalid(
            key,
            format!("{} values for a robot with {n} joints", values.len()),
        ));
    }
    for (j, v) in values.iter().enumerate() {
        if !v.is_finite() || *v < 0.0 || (positive && *v == 0.0) {
            let need = if positive { "> 0" } else { "≥ 0" };
            return Err(invalid(
                key,
                format!("joint {j} is {v}, must be finite and {need}"),
            ));
        }
    }
    Ok(values)
}

fn param_key(prefix: &str, p: Parameter) -> String {
    let symbol = p.symbol();
    match symbol.split_once('.') {
        // downstream_global.bound and upstream_global.bound live beside `gains`.
        Some(_) => format!("{prefix}.{symbol}"),
        None if matches!(p, Parameter::InitialSigma | Parameter::InitialRho) => {
            format!("{prefix}.{symbol}")
        }
        None => format!("{prefix}.gains.{symbol}"),
    }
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
        Ok(s)
    }

    /// Reads a scenario file.
    ///
    /// # Errors
    /// [`ScenarioError::Io`] or as [`Scenario::from_toml`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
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

    /// The robot model of `[robot]`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `robot.name`/`robot.urdf`.
    pub fn robot_model(&self) -> Result<TreeModel, ScenarioError> {
        match (&self.robot.name, &self.robot.urdf) {
            (Some(name), None) => shipped_robot(name),
            (None, Some(urdf)) => {
                let path = self.base_dir.join(urdf);
                TreeModel::from_urdf_file(&path)
                    .map_err(|e| invalid("robot.urdf", format!("{}: {e}", path.display())))
            }
            (Some(_), Some(_)) => Err(invalid("robot", "give either `name` or `urdf`, not both")),
            (None, None) => Err(invalid(
                "robot",
                "missing `name` (a shipped robot) or `urdf`",
            )),
        }
    }

    /// Builds the plant, the controller, the trajectory and the options.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the key of the first invalid value.
    pub fn build(&self) -> Result<Built, ScenarioError> {
        let model = self.robot_model()?;
        let n = model.dof();
        let mut plant_model = model.clone();
        if let Some(p) = &self.plant.payload {
            let payload = Payload {
                joint: p.joint.clone(),
                mass: p.mass,
                offset: p.offset,
            };
            plant_model = with_payload(&model, &payload)
                .map_err(|e| invalid("plant.payload", e.to_string()))?;
        }
        let mut plant = Plant::new(plant_model);
        if let Some(f) = &self.plant.friction {
            plant = plant
                .with_friction(expand("plant.friction", f, n, false)?)
                .map_err(|e| invalid("plant.friction", e.to_string()))?;
        }
        let limit = match &self.plant.torque_limit {
            None => None,
            Some(TorqueLimitSpec::Keyword(k)) if k == "urdf" => Some(
                model
                    .joints()
                    .iter()
                    .map(|j| {
                        j.limits().effort.ok_or_else(|| {
                            invalid(
                                "plant.torque_limit",
                                format!("joint `{}` has no effort limit in the URDF", j.name()),
                            )
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()?,
            ),
            Some(TorqueLimitSpec::Keyword(k)) => {
                return Err(invalid(
                    "plant.torque_limit",
                    format!("`{k}`: expected \"urdf\", a number or a list"),
                ));
            }
            Some(TorqueLimitSpec::Values(v)) => Some(expand("plant.torque_limit", v, n, true)?),
        };
        let plant = plant
            .with_torque_limit(limit)
            .map_err(|e| invalid("plant.torque_limit", e.to_string()))?;
        let first = build_controller(&self.controller, &model, "controller")?;
        let controller = match &self.switch {
            None => first,
            Some(sw) => {
                if !(sw.at.is_finite() && sw.at >= 0.0 && sw.at <= self.simulation.duration) {
                    return Err(invalid(
                        "switch.at",
                        format!(
                            "{} must lie in [0, simulation.duration = {}]",
                            sw.at, self.simulation.duration
                        ),
                    ));
                }
                let second = build_controller(&sw.controller, &model, "switch.controller")?;
                Box::new(Switched::new(first, second, sw.at))
            }
        };
        self.trajectory.validate(n).map_err(|m| {
            let (key, msg) = m.split_once(": ").unwrap_or(("trajectory", m.as_str()));
            invalid(key, msg)
        })?;
        let sim = &self.simulation;
        let positive = |key: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(invalid(
                    format!("simulation.{key}"),
                    format!("{x} must be > 0"),
                ))
            }
        };
        positive("duration", sim.duration)?;
        positive("rate", sim.rate)?;
        if let Err(message) = crate::sim::run::check_periods(sim.duration, sim.rate) {
            return Err(invalid("simulation.duration", message));
        }
        positive("convergence_tolerance", sim.convergence_tolerance)?;
        positive("lyapunov_tolerance", sim.lyapunov_tolerance)?;
        if sim.substeps == 0 {
            return Err(invalid("simulation.substeps", "must be ≥ 1"));
        }
        if sim.record_every == 0 {
            return Err(invalid("simulation.record_every", "must be ≥ 1"));
        }
        let mode = match sim.mode {
            ModeName::Sampled => Mode::Sampled {
                substeps: sim.substeps,
            },
            ModeName::Continuous => {
                positive("rtol", sim.rtol)?;
                positive("atol", sim.atol)?;
                Mode::Continuous {
                    rtol: sim.rtol,
                    atol: sim.atol,
                }
            }
        };
        for (key, v) in [
            ("robot.initial_position", &self.robot.initial_position),
            ("robot.initial_velocity", &self.robot.initial_velocity),
        ] {
            if let Some(v) = v {
                expand_signed(key, v, n)?;
            }
        }
        let options = SimOptions {
            mode,
            rate: sim.rate,
            duration: sim.duration,
            initial_position: self.robot.initial_position.clone(),
            initial_velocity: self.robot.initial_velocity.clone(),
            record_every: sim.record_every,
            convergence_tolerance: sim.convergence_tolerance,
            lyapunov_rel_tol: sim.lyapunov_tolerance,
        };
        Ok(Built {
            model,
            plant,
            controller,
            trajectory: self.trajectory.clone(),
            options,
        })
    }

    /// The output folder: `out_override`, else `output`, else `out/<name>`.
    pub fn output_dir(&self, out_override: Option<&Path>) -> PathBuf {
        match (out_override, &self.output) {
            (Some(p), _) => p.to_owned(),
            (None, Some(o)) => PathBuf::from(o),
            (None, None) => Path::new("out").join(self.name()),
        }
    }

    /// Builds and simulates the scenario; writes its outputs into `out` if given.
    ///
    /// # Errors
    /// As [`Scenario::build`], [`ScenarioError::Run`] if the simulation fails,
    /// [`ScenarioError::Io`] if an output cannot be written.
    pub fn run(&self, out: Option<&Path>) -> Result<SimResult, ScenarioError> {
        let mut built = self.build()?;
        let result = simulate(
            &built.plant,
            built.controller.as_mut(),
            &built.trajectory,
            &built.options,
        )
        .map_err(|e| ScenarioError::Run(e.to_string()))?;
        if let Some(dir) = out {
            output::write_all(dir, self.name(), &result, &built.model)?;
        }
        Ok(result)
    }
}

fn expand_signed(key: &str, v: &[f64], n: usize) -> Result<(), ScenarioError> {
    if v.len() != n {
        return Err(invalid(
            key,
            format!("{} values for a robot with {n} joints", v.len()),
        ));
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(j) => Err(invalid(key, format!("joint {j} is not finite"))),
        None => Ok(()),
    }
}

/// The default gains of [`default_gains`], or the given ones, validated; the error names the
/// key under `prefix`.
fn gains_of(
    prefix: &str,
    gains: &Option<GainSpec>,
    model: &TreeModel,
) -> Result<(GainSpec, GlobalSpec, GlobalSpec), ScenarioError> {
    let (d, g1, g2) = default_gains(model).map_err(|e| invalid(prefix, e.to_string()))?;
    Ok((gains.clone().unwrap_or(d), g1, g2))
}

/// Builds one controller of a scenario; errors name keys under `prefix`.
///
/// # Errors
/// [`ScenarioError::Invalid`] naming the key.
pub fn build_controller(
    spec: &ControllerSpec,
    model: &TreeModel,
    prefix: &str,
) -> Result<Box<dyn Controller>, ScenarioError> {
    let n = model.dof();
    let pkey = |p: Parameter| param_key(prefix, p);
    Ok(match spec {
        ControllerSpec::Ava {
            gains,
            downstream_global,
            upstream_global,
            sigma0,
            rho0,
        } => {
            let (spec, dg1, dg2) = gains_of(prefix, gains, model)?;
            let validated = spec
                .validate(n)
                .map_err(|e| invalid(pkey(e.parameter()), e.to_string()))?;
            let g1 = downstream_global
                .clone()
                .unwrap_or(dg1)
                .build(GlobalRole::Downstream, n)
                .map_err(|e| invalid(pkey(e.parameter()), e.to_string()))?;
            let g2 = upstream_global
                .clone()
                .unwrap_or(dg2)
                .build(GlobalRole::Upstream, n)
                .map_err(|e| invalid(pkey(e.parameter()), e.to_string()))?;
            let mut c = UnitingController::new(model.clone(), &validated, g1, g2)
                .map_err(|e| invalid(prefix, e.to_string()))?;
            if sigma0.is_some() || rho0.is_some() {
                let s0 = match sigma0 {
                    Some(s) => expand(&format!("{prefix}.sigma0"), s, n, false)?,
                    None => c.sigma().to_vec(),
                };
                let r0 = match rho0 {
                    Some(r) => expand(&format!("{prefix}.rho0"), r, n, false)?,
                    None => c.rho().to_vec(),
                };
                c.set_state(&s0, &r0)
                    .map_err(|e| invalid(format!("{prefix}.sigma0"), e.to_string()))?;
            }
            Box::new(Ava::new("ava", c))
        }
        ControllerSpec::Local { gains } => {
            let (spec, _, _) = gains_of(prefix, gains, model)?;
            let validated = spec
                .validate(n)
                .map_err(|e| invalid(pkey(e.parameter()), e.to_string()))?;
            Box::new(
                SlotineLi::new(
                    "local",
                    model.clone(),
                    validated.local_gain().to_vec(),
                    validated.damping().to_vec(),
                )
                .map_err(|e| invalid(prefix, e.to_string()))?,
            )
        }
        ControllerSpec::SlotineLi { lambda, kd } => Box::new(
            SlotineLi::new(
                "slotine_li",
                model.clone(),
                expand(&format!("{prefix}.lambda"), lambda, n, true)?,
                expand(&format!("{prefix}.kd"), kd, n, true)?,
            )
            .map_err(|e| invalid(prefix, e.to_string()))?,
        ),
        ControllerSpec::Pd { kp, kd } => Box::new(
            PdGravity::new(
                "pd",
                model.clone(),
                expand(&format!("{prefix}.kp"), kp, n, false)?,
                expand(&format!("{prefix}.kd"), kd, n, false)?,
                None,
            )
            .map_err(|e| invalid(prefix, e.to_string()))?,
        ),
        ControllerSpec::SaturatedPd {
            kp,
            kd,
            stiffness_limit,
        } => Box::new(
            PdGravity::new(
                "saturated_pd",
                model.clone(),
                expand(&format!("{prefix}.kp"), kp, n, false)?,
                expand(&format!("{prefix}.kd"), kd, n, false)?,
                Some(expand(
                    &format!("{prefix}.stiffness_limit"),
                    stiffness_limit,
                    n,
                    true,
                )?),
            )
            .map_err(|e| invalid(prefix, e.to_string()))?,
        ),
    })
}
