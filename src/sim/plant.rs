//! The simulated robot: a [`ForwardDynamics`] model (a URDF tree through ABA), optional viscous
//! joint friction and output torque saturation, and the unmodeled payload of the second
//! experiment, built by copying a tree through the public [`TreeBuilder`]/[`JointSpec`] API
//! with the payload's inertia added to one body.

use crate::dynamics::spatial::Inertia;
use crate::dynamics::{JointSpec, ModelError, TreeBuilder, TreeModel};
use crate::model::ForwardDynamics;
use nalgebra::{Matrix3, Vector3};
use std::fmt;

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
    /// The payload's mass is negative or not finite, or its offset is not finite.
    InvalidPayload {
        /// The mass given (kg).
        mass: f64,
        /// The offset given (m).
        offset: [f64; 3],
    },
    /// Rebuilding the tree with the payload failed.
    Model(ModelError),
    /// A per-joint list (friction, torque limits) does not have one value per joint.
    WrongLength {
        /// What the list is (`"friction"`, `"torque limits"`).
        what: &'static str,
        /// The plant's joints.
        expected: usize,
        /// The list's length.
        found: usize,
    },
    /// An entry of a per-joint list is not finite or out of its range (friction ≥ 0, torque
    /// limits > 0).
    OutOfRange {
        /// What the list is.
        what: &'static str,
        /// The joint: its index in the coordinates q.
        joint: usize,
        /// The value given.
        value: f64,
        /// What it must satisfy.
        condition: &'static str,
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
            PlantError::InvalidPayload { mass, offset } => write!(
                f,
                "invalid payload: mass {mass} kg at offset {offset:?} m (need a finite mass ≥ 0 \
                 and a finite offset)"
            ),
            PlantError::Model(e) => write!(f, "rebuilding the plant failed: {e}"),
            PlantError::WrongLength {
                what,
                expected,
                found,
            } => write!(f, "{what}: {found} values for {expected} joints"),
            PlantError::OutOfRange {
                what,
                joint,
                value,
                condition,
            } => write!(
                f,
                "{what}: joint {joint} has {value}, need a finite value {condition}"
            ),
        }
    }
}

impl std::error::Error for PlantError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            PlantError::Model(e) => Some(e),
            _ => None,
        }
    }
}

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
        return Err(PlantError::InvalidPayload {
            mass: payload.mass,
            offset: payload.offset,
        });
    }
    let extra = Inertia::from_com(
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
        builder.add_joint(spec).map_err(PlantError::Model)?;
    }
    builder.build().map_err(PlantError::Model)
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
        return Err(PlantError::WrongLength {
            what,
            expected: n,
            found: values.len(),
        });
    }
    if let Some((joint, x)) = values
        .iter()
        .enumerate()
        .find(|(_, x)| !x.is_finite() || **x < 0.0 || (positive && **x == 0.0))
    {
        return Err(PlantError::OutOfRange {
            what,
            joint,
            value: *x,
            condition: if positive { "> 0" } else { "≥ 0" },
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
    /// [`PlantError::WrongLength`] or [`PlantError::OutOfRange`] unless one finite b ≥ 0 per
    /// joint.
    pub fn with_friction(mut self, friction: Vec<f64>) -> Result<Self, PlantError> {
        check_list("friction", &friction, self.model.dof(), false)?;
        self.friction = friction;
        Ok(self)
    }

    /// Sets the torque limits τ_max (N·m), one positive value per joint, or none.
    ///
    /// # Errors
    /// [`PlantError::WrongLength`] or [`PlantError::OutOfRange`] unless one finite τ_max > 0
    /// per joint.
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

    /// Writes the applied torque clamp(commanded, ±τ_max) and, per joint, whether it was
    /// clipped; returns whether any joint was.
    ///
    /// # Panics
    /// If a slice is shorter than `commanded`.
    pub fn saturate(&self, commanded: &[f64], applied: &mut [f64], clipped: &mut [bool]) -> bool {
        let mut any = false;
        for j in 0..commanded.len() {
            applied[j] = commanded[j];
            clipped[j] = false;
            if let Some(l) = &self.torque_limit
                && commanded[j].abs() > l[j]
            {
                applied[j] = commanded[j].clamp(-l[j], l[j]);
                clipped[j] = true;
                any = true;
            }
        }
        any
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
