//! The simulated robot: a [`ForwardDynamics`] model (a URDF tree through ABA), optional viscous
//! joint friction, and the unmodeled payload of the second experiment, built by copying a tree
//! through the public [`TreeBuilder`]/[`JointSpec`] API with the payload's inertia added to
//! one body.

use crate::dynamics::{JointSpec, TreeBuilder, TreeModel, TreeWorkspace, algorithms};
use crate::model::RobotModel;
use nalgebra::{Matrix3, Vector3};
use std::fmt;

/// A model whose forward dynamics can be simulated: the acceleration `a` with
/// M(q) a + C(q, v) v + g(q) = τ.
pub trait ForwardDynamics: RobotModel {
    /// Kernel: writes the acceleration into `a`; inputs of length [`RobotModel::dof`], finite.
    ///
    /// # Panics
    /// May panic on wrongly sized slices or a workspace made for another model.
    fn do_forward_dynamics(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        a: &mut [f64],
    );
}

impl ForwardDynamics for TreeModel<f64> {
    /// The articulated-body algorithm ([`algorithms::aba`]), O(n), allocation-free.
    fn do_forward_dynamics(
        &self,
        ws: &mut TreeWorkspace<f64>,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        a: &mut [f64],
    ) {
        algorithms::aba(self, ws, q, v, tau, a);
    }
}

/// A point mass rigidly attached to the body moved by a named joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Payload {
    /// The joint whose body carries the payload (body `i` is the one moved by joint `i`).
    pub joint: String,
    /// Mass (kg), ≥ 0.
    pub mass: f64,
    /// Position of the mass in that body's frame (m).
    pub offset: [f64; 3],
}

/// Why a plant could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum PlantError {
    /// No joint of the tree has the payload's joint name.
    UnknownJoint {
        /// The name asked for.
        joint: String,
        /// The joints the tree has.
        known: Vec<String>,
    },
    /// The payload's mass is negative or a number is not finite.
    InvalidPayload(String),
    /// Rebuilding the tree failed.
    Model(String),
    /// A per-joint list (friction, torque limits) does not match the degrees of freedom, or
    /// has a negative or non-finite entry.
    InvalidList {
        /// What the list is.
        what: &'static str,
        /// Why.
        reason: String,
    },
}

impl fmt::Display for PlantError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlantError::UnknownJoint { joint, known } => write!(
                f,
                "payload joint `{joint}` is not a joint of the robot (joints: {})",
                known.join(", ")
            ),
            PlantError::InvalidPayload(m) => write!(f, "invalid payload: {m}"),
            PlantError::Model(m) => write!(f, "rebuilding the plant failed: {m}"),
            PlantError::InvalidList { what, reason } => write!(f, "{what}: {reason}"),
        }
    }
}

impl std::error::Error for PlantError {}

/// A copy of `model` with `payload`'s point mass added to the inertia of its body, rebuilt
/// through [`TreeBuilder`]; names, placements, axes, limits and gravity are kept.
///
/// # Errors
/// [`PlantError::UnknownJoint`] if no joint has the payload's name,
/// [`PlantError::InvalidPayload`] for a negative mass or non-finite numbers.
pub fn with_payload(model: &TreeModel, payload: &Payload) -> Result<TreeModel, PlantError> {
    let target = model
        .joints()
        .iter()
        .position(|j| j.name() == payload.joint)
        .ok_or_else(|| PlantError::UnknownJoint {
            joint: payload.joint.clone(),
            known: model.joint_names().map(str::to_owned).collect(),
        })?;
    let valid = payload.mass >= 0.0
        && payload.mass.is_finite()
        && payload.offset.iter().all(|x| x.is_finite());
    if !valid {
        return Err(PlantError::InvalidPayload(format!(
            "mass {} kg at offset {:?} m (need a finite mass ≥ 0 and a finite offset)",
            payload.mass, payload.offset
        )));
    }
    let extra = crate::dynamics::spatial::Inertia::from_com(
        payload.mass,
        Vector3::from(payload.offset),
        Matrix3::zeros(),
    );
    let mut builder = TreeBuilder::new(model.name()).with_gravity(model.gravity_vector());
    for (i, joint) in model.joints().iter().enumerate() {
        let mut inertia = *joint.inertia();
        if i == target {
            inertia += extra;
        }
        let mut spec = JointSpec::new(joint.name(), joint.kind(), joint.parent());
        spec.axis = joint.axis();
        spec.placement = *joint.placement();
        spec.mass = inertia.mass;
        spec.com = inertia.com().unwrap_or_else(Vector3::zeros);
        spec.inertia_com = inertia.rotational_about_com();
        // Symmetrize against rounding in the parallel-axis transfer.
        spec.inertia_com = (spec.inertia_com + spec.inertia_com.transpose()) * 0.5;
        spec.limits = *joint.limits();
        builder
            .add_joint(spec)
            .map_err(|e| PlantError::Model(e.to_string()))?;
    }
    builder
        .build()
        .map_err(|e| PlantError::Model(e.to_string()))
}

/// The simulated robot: its dynamics, viscous friction τ_f = −b v per joint (b ≥ 0), and the
/// output torque saturation |τ_i| ≤ τ_max,i (None: unsaturated).
#[derive(Clone, Debug)]
pub struct Plant<P: ForwardDynamics> {
    model: P,
    friction: Vec<f64>,
    torque_limit: Option<Vec<f64>>,
}

fn check_list(
    what: &'static str,
    values: &[f64],
    n: usize,
    positive: bool,
) -> Result<(), PlantError> {
    if values.len() != n {
        return Err(PlantError::InvalidList {
            what,
            reason: format!("{} values for {n} joints", values.len()),
        });
    }
    if let Some((j, x)) = values
        .iter()
        .enumerate()
        .find(|(_, x)| !x.is_finite() || **x < 0.0 || (positive && **x == 0.0))
    {
        let need = if positive { "> 0" } else { "≥ 0" };
        return Err(PlantError::InvalidList {
            what,
            reason: format!("joint {j} has {x}, need a finite value {need}"),
        });
    }
    Ok(())
}

impl<P: ForwardDynamics> Plant<P> {
    /// A frictionless, unsaturated plant.
    pub fn new(model: P) -> Self {
        let n = model.dof();
        Self {
            model,
            friction: vec![0.0; n],
            torque_limit: None,
        }
    }

    /// Sets the viscous friction coefficients b (N·m·s/rad), one per joint.
    ///
    /// # Errors
    /// [`PlantError::InvalidList`] unless one finite b ≥ 0 per joint.
    pub fn with_friction(mut self, friction: Vec<f64>) -> Result<Self, PlantError> {
        check_list("friction", &friction, self.model.dof(), false)?;
        self.friction = friction;
        Ok(self)
    }

    /// Sets the torque limits τ_max (N·m), one positive value per joint, or none.
    ///
    /// # Errors
    /// [`PlantError::InvalidList`] unless one finite τ_max > 0 per joint.
    pub fn with_torque_limit(mut self, limit: Option<Vec<f64>>) -> Result<Self, PlantError> {
        if let Some(l) = &limit {
            check_list("torque limits", l, self.model.dof(), true)?;
        }
        self.torque_limit = limit;
        Ok(self)
    }

    /// The dynamics.
    pub fn model(&self) -> &P {
        &self.model
    }

    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        self.model.dof()
    }

    /// The viscous friction coefficients.
    pub fn friction(&self) -> &[f64] {
        &self.friction
    }

    /// The torque limits, if saturated.
    pub fn torque_limit(&self) -> Option<&[f64]> {
        self.torque_limit.as_deref()
    }

    /// Writes the applied torque clamp(commanded, ±τ_max) and returns, per joint, whether it
    /// was clipped (a bit per joint, joints ≥ 64 not reported).
    pub fn saturate(&self, commanded: &[f64], applied: &mut [f64]) -> u64 {
        let mut clipped = 0u64;
        for j in 0..commanded.len() {
            applied[j] = commanded[j];
            if let Some(l) = &self.torque_limit
                && commanded[j].abs() > l[j]
            {
                applied[j] = commanded[j].clamp(-l[j], l[j]);
                if j < 64 {
                    clipped |= 1 << j;
                }
            }
        }
        clipped
    }

    /// The acceleration under the applied motor torque `tau` and the friction −b v, into `a`;
    /// `scratch` (length dof) receives τ − b v.
    ///
    /// # Panics
    /// On wrongly sized slices.
    pub fn acceleration(
        &self,
        ws: &mut P::Workspace,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        scratch: &mut [f64],
        a: &mut [f64],
    ) {
        for j in 0..q.len() {
            scratch[j] = tau[j] - self.friction[j] * v[j];
        }
        self.model.do_forward_dynamics(ws, q, v, scratch, a);
    }
}
