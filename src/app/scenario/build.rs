//! A scenario turned into the objects a simulation needs, each value checked and its key named
//! in the error.

use super::error::{InvalidValue, ScenarioError, invalid};
use super::schema::{ControllerSpec, ModeName, Scenario, TorqueLimitSpec};
use crate::app::robots::shipped_robot;
use crate::controller::UnitingController;
use crate::design::{DesignTargets, design_gains};
use crate::desired::Trajectory;
use crate::dynamics::TreeModel;
use crate::error::Input;
use crate::error::Parameter;
use crate::global::{GlobalRole, GlobalSpec};
use crate::params::{GainSpec, PerJoint};
use crate::sim::{
    Controller, GainsUsed, Mode, Payload, PdGravity, Plant, SetupError, SimOptions, SlotineLi,
    Switched, UnitingWithMonitors, with_payload,
};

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
    /// The gains of each uniting or local controller and where they came from.
    pub gains: Vec<GainsUsed>,
}

/// The per-joint values of `key`, each finite and ≥ 0 (> 0 if `positive`).
fn expand(key: &str, p: &PerJoint, n: usize, positive: bool) -> Result<Vec<f64>, ScenarioError> {
    let values = p
        .values(n)
        .map_err(|found| invalid(key, InvalidValue::WrongLength { expected: n, found }))?;
    for (j, v) in values.iter().enumerate() {
        if !v.is_finite() || *v < 0.0 || (positive && *v == 0.0) {
            let condition = if positive {
                "finite and > 0"
            } else {
                "finite and ≥ 0"
            };
            return Err(invalid(
                key,
                InvalidValue::OutOfRange {
                    joint: Some(j),
                    value: *v,
                    condition,
                },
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
    /// The robot model of `[robot]`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `robot.name`/`robot.urdf`.
    pub fn robot_model(&self) -> Result<TreeModel, ScenarioError> {
        match (&self.robot.name, &self.robot.urdf) {
            (Some(name), None) => {
                shipped_robot(name).map_err(|e| invalid("robot.name", InvalidValue::Robot(e)))
            }
            (None, Some(urdf)) => {
                let path = self.base_dir.join(urdf);
                TreeModel::from_urdf_file(&path)
                    .map_err(|error| invalid("robot.urdf", InvalidValue::Urdf { path, error }))
            }
            (Some(_), Some(_)) => Err(invalid(
                "robot",
                InvalidValue::Conflict("give either `name` or `urdf`, not both"),
            )),
            (None, None) => Err(invalid(
                "robot",
                InvalidValue::Conflict("missing `name` (a shipped robot) or `urdf`"),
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
                .map_err(|e| invalid("plant.payload", InvalidValue::Plant(e)))?;
        }
        let mut plant = Plant::new(plant_model);
        if let Some(f) = &self.plant.friction {
            plant = plant
                .with_friction(expand("plant.friction", f, n, false)?)
                .map_err(|e| invalid("plant.friction", InvalidValue::Plant(e)))?;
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
                                InvalidValue::MissingEffortLimit {
                                    joint: j.name().to_owned(),
                                },
                            )
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()?,
            ),
            Some(TorqueLimitSpec::Keyword(k)) => {
                return Err(invalid(
                    "plant.torque_limit",
                    InvalidValue::UnknownKeyword {
                        value: k.clone(),
                        expected: "\"urdf\", a number or a list",
                    },
                ));
            }
            Some(TorqueLimitSpec::Values(v)) => Some(expand("plant.torque_limit", v, n, true)?),
        };
        let plant = plant
            .with_torque_limit(limit)
            .map_err(|e| invalid("plant.torque_limit", InvalidValue::Plant(e)))?;
        // Where a controller gives no gains, the design aims at this plant's torque limits (the
        // URDF effort limits if the plant has none) and at the scenario's control rate.
        let targets = DesignTargets {
            torque_limit: plant.torque_limit().map(<[f64]>::to_vec),
            control_rate: self.simulation.rate,
            ..DesignTargets::default()
        };
        let mut gains = Vec::new();
        let (first, used) =
            controller_with_gains(&self.controller, &model, "controller", &targets)?;
        gains.extend(used);
        let controller = match &self.switch {
            None => first,
            Some(sw) => {
                if !(sw.at.is_finite() && sw.at >= 0.0 && sw.at <= self.simulation.duration) {
                    return Err(invalid(
                        "switch.at",
                        InvalidValue::OutOfRange {
                            joint: None,
                            value: sw.at,
                            condition: "in [0, simulation.duration]",
                        },
                    ));
                }
                let (second, used) =
                    controller_with_gains(&sw.controller, &model, "switch.controller", &targets)?;
                gains.extend(used);
                Box::new(Switched::new(first, second, sw.at))
            }
        };
        self.trajectory.validate(n).map_err(|e| {
            invalid(
                format!("trajectory.{}", e.key()),
                InvalidValue::Trajectory(e),
            )
        })?;
        let sim = &self.simulation;
        let mode = match sim.mode {
            ModeName::Sampled => Mode::Sampled {
                substeps: sim.substeps,
            },
            ModeName::Continuous => Mode::Continuous {
                rtol: sim.rtol,
                atol: sim.atol,
            },
        };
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
        options.check(n).map_err(|e| {
            let key = match &e {
                SetupError::Option { option, .. } => format!("simulation.{option}"),
                SetupError::InitialState(s) if matches!(s.input(), Input::Velocity) => {
                    "robot.initial_velocity".into()
                }
                SetupError::InitialState(_) => "robot.initial_position".into(),
                _ => "simulation.duration".into(),
            };
            invalid(key, InvalidValue::Setup(e))
        })?;
        Ok(Built {
            model,
            plant,
            controller,
            trajectory: self.trajectory.clone(),
            options,
            gains,
        })
    }
}

/// The gains and global controllers of a controller: those the scenario gives, the rest from
/// the gain design (run only if something is missing), and where each came from in words;
/// errors name the key under `prefix`.
fn gains_of(
    prefix: &str,
    gains: &Option<GainSpec>,
    g1: &Option<GlobalSpec>,
    g2: &Option<GlobalSpec>,
    model: &TreeModel,
    targets: &DesignTargets,
) -> Result<(GainSpec, GlobalSpec, GlobalSpec, String), ScenarioError> {
    if let (Some(g), Some(d), Some(u)) = (gains, g1, g2) {
        return Ok((g.clone(), d.clone(), u.clone(), "the scenario file".into()));
    }
    let design =
        design_gains(model, targets).map_err(|e| invalid(prefix, InvalidValue::Design(e)))?;
    if gains.is_none() && g1.is_none() && g2.is_none() {
        let source = format!("all from the {}", design.provenance());
        return Ok((
            design.gains,
            design.downstream_global,
            design.upstream_global,
            source,
        ));
    }
    let from = |given: bool, what: &str| {
        if given {
            format!("{what} from the scenario file")
        } else {
            format!("{what} from the {}", design.provenance())
        }
    };
    let source = [
        from(gains.is_some(), "K1..rho_bar"),
        from(g1.is_some(), "v_g1"),
        from(g2.is_some(), "v_g2"),
    ]
    .join("; ");
    Ok((
        gains.clone().unwrap_or(design.gains),
        g1.clone().unwrap_or(design.downstream_global),
        g2.clone().unwrap_or(design.upstream_global),
        source,
    ))
}

/// Builds one controller of a scenario; errors name keys under `prefix`. Missing gains come
/// from the gain design with [`DesignTargets::default`] ([`Scenario::build`] aims it at the
/// scenario's plant and rate instead).
///
/// # Errors
/// [`ScenarioError::Invalid`] naming the key.
pub fn build_controller(
    spec: &ControllerSpec,
    model: &TreeModel,
    prefix: &str,
) -> Result<Box<dyn Controller>, ScenarioError> {
    controller_with_gains(spec, model, prefix, &DesignTargets::default()).map(|(c, _)| c)
}

/// As [`build_controller`], with the design's targets, and the gains used with where they came
/// from (for a uniting or local controller).
fn controller_with_gains(
    spec: &ControllerSpec,
    model: &TreeModel,
    prefix: &str,
    targets: &DesignTargets,
) -> Result<(Box<dyn Controller>, Option<GainsUsed>), ScenarioError> {
    let n = model.dof();
    let pkey = |p: Parameter| param_key(prefix, p);
    let mut used = None;
    let controller: Box<dyn Controller> = match spec {
        ControllerSpec::Ava {
            gains,
            downstream_global,
            upstream_global,
            sigma0,
            rho0,
        } => {
            let (spec, g1_spec, g2_spec, source) = gains_of(
                prefix,
                gains,
                downstream_global,
                upstream_global,
                model,
                targets,
            )?;
            let validated = spec
                .validate(n)
                .map_err(|e| invalid(pkey(e.parameter()), InvalidValue::Param(e)))?;
            let g1 = g1_spec
                .build(GlobalRole::Downstream, n)
                .map_err(|e| invalid(pkey(e.parameter()), InvalidValue::Param(e)))?;
            let g2 = g2_spec
                .build(GlobalRole::Upstream, n)
                .map_err(|e| invalid(pkey(e.parameter()), InvalidValue::Param(e)))?;
            used = Some(GainsUsed {
                controller: prefix.to_owned(),
                source,
                gains: spec,
                downstream_global: Some(g1_spec),
                upstream_global: Some(g2_spec),
            });
            let mut c = UnitingController::new(model.clone(), &validated, g1, g2)
                .map_err(|e| invalid(prefix, InvalidValue::Control(e)))?;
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
                    .map_err(|e| invalid(format!("{prefix}.sigma0"), InvalidValue::Control(e)))?;
            }
            Box::new(UnitingWithMonitors::new("ava", c))
        }
        ControllerSpec::Local { gains } => {
            // Only K1 and H1 act: no global controller to take from the design.
            let none = Some(GlobalSpec::None);
            let (spec, _, _, source) = gains_of(prefix, gains, &none, &none, model, targets)?;
            let source = source.split("; ").next().unwrap_or_default().to_owned();
            let validated = spec
                .validate(n)
                .map_err(|e| invalid(pkey(e.parameter()), InvalidValue::Param(e)))?;
            used = Some(GainsUsed {
                controller: prefix.to_owned(),
                source,
                gains: spec,
                downstream_global: None,
                upstream_global: None,
            });
            Box::new(
                SlotineLi::new(
                    "local",
                    model.clone(),
                    validated.local_gain().to_vec(),
                    validated.damping().to_vec(),
                )
                .map_err(|e| invalid(prefix, InvalidValue::Control(e)))?,
            )
        }
        ControllerSpec::SlotineLi { lambda, kd } => Box::new(
            SlotineLi::new(
                "slotine_li",
                model.clone(),
                expand(&format!("{prefix}.lambda"), lambda, n, true)?,
                expand(&format!("{prefix}.kd"), kd, n, true)?,
            )
            .map_err(|e| invalid(prefix, InvalidValue::Control(e)))?,
        ),
        ControllerSpec::Pd { kp, kd } => Box::new(
            PdGravity::new(
                "pd",
                model.clone(),
                expand(&format!("{prefix}.kp"), kp, n, false)?,
                expand(&format!("{prefix}.kd"), kd, n, false)?,
                None,
            )
            .map_err(|e| invalid(prefix, InvalidValue::Control(e)))?,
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
            .map_err(|e| invalid(prefix, InvalidValue::Control(e)))?,
        ),
    };
    Ok((controller, used))
}
