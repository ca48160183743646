//! Building a [`TreeModel`] joint by joint ([`TreeBuilder`], [`JointSpec`]), each joint
//! validated at the door and named in its errors ([`ModelError`]).

use super::algorithms;
use super::body_chunks::InertiaColumns;
use super::joint::{Axis, Joint, JointKind, JointLimits};
use super::spatial::{Inertia, Transform};
use super::tree::TreeModel;
use nalgebra::{DMatrix, Matrix3, SymmetricEigen, Vector3};
use std::fmt;

/// Why a [`TreeBuilder`] refused a joint or a model. Each variant names the joint.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// Two joints have the same name.
    DuplicateJoint {
        /// The repeated name.
        joint: String,
    },
    /// The parent is not a body added before this joint.
    InvalidParent {
        /// The joint's name.
        joint: String,
        /// The parent index given.
        parent: usize,
    },
    /// The axis is zero (cannot be normalized).
    ZeroAxis {
        /// The joint's name.
        joint: String,
    },
    /// A number is NaN or infinite.
    NonFinite {
        /// The joint's name.
        joint: String,
        /// Which quantity (`"axis"`, `"placement"`, `"mass"`, `"inertia"`, `"gravity"`, ...).
        what: &'static str,
    },
    /// The placement's rotation is not orthonormal with determinant 1 (to 1e-9).
    NotARotation {
        /// The joint's name.
        joint: String,
    },
    /// The body's mass is negative.
    NegativeMass {
        /// The joint moving the body.
        joint: String,
        /// The mass.
        mass: f64,
    },
    /// The body's rotational inertia about its centre of mass is not symmetric positive
    /// semidefinite.
    InertiaNotPositiveSemidefinite {
        /// The joint moving the body.
        joint: String,
        /// The smallest principal moment.
        min_moment: f64,
    },
    /// The joint moves no inertia: M(0) has a zero (or negative) diagonal entry there, so M is
    /// singular and the hypothesis `M.spd` fails (a moving joint whose subtree is massless, or a
    /// revolute joint whose subtree's inertia about its axis vanishes).
    NoInertia {
        /// The joint's name.
        joint: String,
    },
    /// M(0) is not positive definite although every joint moves some inertia: the joints'
    /// motions are dependent (for example two coaxial joints at one origin moving one body).
    SingularInertia,
    /// The model has no joint.
    Empty,
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::DuplicateJoint { joint } => write!(f, "joint `{joint}` is defined twice"),
            Self::InvalidParent { joint, parent } => write!(
                f,
                "joint `{joint}`: parent body {parent} does not exist (parents come first)"
            ),
            Self::SingularInertia => write!(
                f,
                "the mass matrix at q = 0 is singular: the joints' motions are dependent"
            ),
            Self::NoInertia { joint } => write!(
                f,
                "joint `{joint}` moves no inertia: the mass matrix would be singular"
            ),
            Self::ZeroAxis { joint } => write!(f, "joint `{joint}` has a zero axis"),
            Self::NonFinite { joint, what } => {
                write!(f, "joint `{joint}`: {what} has a non-finite entry")
            }
            Self::NotARotation { joint } => {
                write!(f, "joint `{joint}`: placement rotation is not a rotation")
            }
            Self::NegativeMass { joint, mass } => {
                write!(f, "body of joint `{joint}` has negative mass {mass}")
            }
            Self::InertiaNotPositiveSemidefinite { joint, min_moment } => write!(
                f,
                "body of joint `{joint}`: rotational inertia is not positive semidefinite \
                 (smallest principal moment {min_moment})"
            ),
            Self::Empty => write!(f, "the model has no joint"),
        }
    }
}

impl std::error::Error for ModelError {}

/// A joint to add to a [`TreeBuilder`].
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// Unique name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Axis in the joint frame; any nonzero vector, normalized by the builder.
    pub axis: Vector3<f64>,
    /// Parent body (an index returned by an earlier [`TreeBuilder::add_joint`]), or `None` for
    /// the fixed base.
    pub parent: Option<usize>,
    /// Placement of the joint frame in the parent body's frame (at q = 0).
    pub placement: Transform<f64>,
    /// Mass of the body moved by the joint (kg), non-negative.
    pub mass: f64,
    /// Its centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Its rotational inertia about the centre of mass (kg·m²), symmetric positive
    /// semidefinite.
    pub inertia_com: Matrix3<f64>,
    /// Limits.
    pub limits: JointLimits,
}

impl JointSpec {
    /// A joint with unit mass at the joint origin, unit inertia, identity placement and no
    /// limits; set the fields you need.
    pub fn new(name: impl Into<String>, kind: JointKind, parent: Option<usize>) -> Self {
        Self {
            name: name.into(),
            kind,
            axis: Vector3::z(),
            parent,
            placement: Transform::identity(),
            mass: 1.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::identity(),
            limits: JointLimits::default(),
        }
    }
}

/// Builds a [`TreeModel`] joint by joint, validating each one.
#[derive(Clone, Debug)]
pub struct TreeBuilder {
    name: String,
    joints: Vec<Joint<f64>>,
    gravity: Vector3<f64>,
}

impl Default for TreeBuilder {
    fn default() -> Self {
        Self::new("robot")
    }
}

impl TreeBuilder {
    /// An empty tree with gravity `(0, 0, −9.81)` m/s².
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            joints: Vec::new(),
            gravity: Vector3::new(0.0, 0.0, -9.81),
        }
    }

    /// Sets the gravity acceleration in the base frame.
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Self {
        self.gravity = gravity;
        self
    }

    /// The number of joints added so far.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// Whether no joint was added yet.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Adds a joint and the body it moves; returns the body's index (= the coordinate index).
    ///
    /// # Errors
    /// [`ModelError`] naming the joint: duplicate name, parent not yet added, non-finite number,
    /// zero axis, placement rotation not a rotation, negative mass, rotational inertia not
    /// symmetric positive semidefinite (principal moments ≥ −1e-12·(1 + trace)).
    // obligation: M.spd
    pub fn add_joint(&mut self, spec: JointSpec) -> Result<usize, ModelError> {
        let joint = spec.name.clone();
        if self.joints.iter().any(|j| j.name == joint) {
            return Err(ModelError::DuplicateJoint { joint });
        }
        if let Some(p) = spec.parent
            && p >= self.joints.len()
        {
            return Err(ModelError::InvalidParent { joint, parent: p });
        }
        let finite = |what, ok: bool| {
            if ok {
                Ok(())
            } else {
                Err(ModelError::NonFinite {
                    joint: spec.name.clone(),
                    what,
                })
            }
        };
        finite("axis", spec.axis.iter().all(|x| x.is_finite()))?;
        finite(
            "placement",
            spec.placement.rotation.iter().all(|x| x.is_finite())
                && spec.placement.translation.iter().all(|x| x.is_finite()),
        )?;
        finite("mass", spec.mass.is_finite())?;
        finite("center of mass", spec.com.iter().all(|x| x.is_finite()))?;
        finite("inertia", spec.inertia_com.iter().all(|x| x.is_finite()))?;
        let norm = spec.axis.norm();
        if norm == 0.0 {
            return Err(ModelError::ZeroAxis { joint });
        }
        let r = &spec.placement.rotation;
        if (r.transpose() * r - Matrix3::identity()).amax() > 1e-9
            || (r.determinant() - 1.0).abs() > 1e-9
        {
            return Err(ModelError::NotARotation { joint });
        }
        if spec.mass < 0.0 {
            return Err(ModelError::NegativeMass {
                joint,
                mass: spec.mass,
            });
        }
        let min_moment = min_principal_moment(&spec.inertia_com);
        let scale = 1.0 + spec.inertia_com.trace().abs();
        if (spec.inertia_com - spec.inertia_com.transpose()).amax() > 1e-12 * scale
            || min_moment < -1e-12 * scale
        {
            return Err(ModelError::InertiaNotPositiveSemidefinite { joint, min_moment });
        }
        let axis = spec.axis / norm;
        self.joints.push(Joint {
            name: spec.name,
            kind: spec.kind,
            axis,
            axis_kind: Axis::classify(&axis),
            parent: spec.parent,
            placement: spec.placement,
            inertia: Inertia::from_com(spec.mass, spec.com, spec.inertia_com),
            limits: spec.limits,
        });
        Ok(self.joints.len() - 1)
    }

    /// The validated model.
    ///
    /// # Errors
    /// [`ModelError::Empty`] without joints; [`ModelError::NonFinite`] (joint `"gravity"`) for
    /// a non-finite gravity vector.
    pub fn build(self) -> Result<TreeModel, ModelError> {
        if self.joints.is_empty() {
            return Err(ModelError::Empty);
        }
        if !self.gravity.iter().all(|x| x.is_finite()) {
            return Err(ModelError::NonFinite {
                joint: "gravity".into(),
                what: "gravity",
            });
        }
        let n = self.joints.len();
        let mut unrelated = Vec::new();
        for i in 0..n {
            let mut ancestor = vec![false; n];
            let mut k = i;
            while let Some(p) = self.joints[k].parent {
                ancestor[p] = true;
                k = p;
            }
            unrelated.extend((0..i).filter(|&k| !ancestor[k]).map(|k| (i, k)));
        }
        let model = TreeModel {
            name: self.name,
            inertias: InertiaColumns::of(&self.joints),
            joints: self.joints,
            gravity: self.gravity,
            unrelated,
        };
        // obligation: M.spd (a joint that moves nothing makes M singular at every q)
        let mut ws = model.new_workspace();
        let mut mass = DMatrix::zeros(n, n);
        algorithms::crba(&model, &mut ws, &vec![0.0; n], &mut mass);
        if let Some(i) =
            (0..n).find(|&i| mass[(i, i)].partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater))
        {
            return Err(ModelError::NoInertia {
                joint: model.joints[i].name.clone(),
            });
        }
        // Positive diagonals are not enough (two coaxial joints moving one body give a rank-1
        // block): M(0) must factor. SPD at every other q is not checked here.
        if mass.cholesky().is_none() {
            return Err(ModelError::SingularInertia);
        }
        Ok(model)
    }
}

/// The smallest eigenvalue of the symmetric part of a 3×3 matrix.
pub(crate) fn min_principal_moment(i: &Matrix3<f64>) -> f64 {
    let sym = (i + i.transpose()) * 0.5;
    SymmetricEigen::new(sym).eigenvalues.min()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RobotModel;

    fn spec(name: &str) -> JointSpec {
        JointSpec::new(name, JointKind::Revolute, None)
    }

    fn refusal(spec: JointSpec) -> ModelError {
        TreeBuilder::new("one").add_joint(spec).unwrap_err()
    }

    fn accepts(spec: JointSpec) -> bool {
        TreeBuilder::new("one").add_joint(spec).is_ok()
    }

    /// The builder counts its joints, and the model keeps the names and the gravity given.
    #[test]
    fn builder_keeps_names_count_and_gravity() {
        let mut b = TreeBuilder::new("arm").with_gravity(Vector3::new(0.0, 0.0, -3.0));
        assert!(b.is_empty());
        assert_eq!(b.len(), 0);
        let mut shoulder = spec("shoulder");
        shoulder.com = Vector3::new(0.5, 0.0, 0.0);
        shoulder.axis = Vector3::y();
        b.add_joint(shoulder).unwrap();
        assert!(!b.is_empty());
        assert_eq!(b.len(), 1);
        let mut elbow = spec("elbow");
        elbow.parent = Some(0);
        elbow.placement = Transform::from_translation(Vector3::new(1.0, 0.0, 0.0));
        elbow.axis = Vector3::y();
        b.add_joint(elbow).unwrap();
        assert_eq!(b.len(), 2);
        let model = b.build().unwrap();
        assert_eq!(model.name(), "arm");
        assert_eq!(model.joints()[1].name(), "elbow");
        assert_eq!(
            model.joint_names().collect::<Vec<_>>(),
            ["shoulder", "elbow"]
        );
        assert_eq!(model.gravity_vector(), Vector3::new(0.0, 0.0, -3.0));
        // g = ∂V/∂q with V = 3·Σ m z: about y, a point at x has z = −x sin q, so
        // g₀(0) = −3·(1·0.5 + 1·1.0) = −4.5; the elbow's body sits on its axis, g₁(0) = 0.
        let mut ws = model.workspace();
        let mut g = [0.0; 2];
        model.gravity(&mut ws, &[0.0, 0.0], &mut g).unwrap();
        assert!((g[0] - (-4.5)).abs() < 1e-12 && g[1].abs() < 1e-12, "{g:?}");
    }

    /// The axis is normalized: a longer axis gives the same model.
    #[test]
    fn axis_is_normalized() {
        let build = |axis: Vector3<f64>| {
            let mut b = TreeBuilder::new("one");
            let mut j = spec("j");
            j.axis = axis;
            j.com = Vector3::new(0.3, 0.2, 0.0);
            b.add_joint(j).unwrap();
            let model = b.build().unwrap();
            let mut m = DMatrix::zeros(1, 1);
            model
                .mass_matrix(&mut model.workspace(), &[0.4], &mut m)
                .unwrap();
            (model.joints()[0].axis(), m[(0, 0)])
        };
        let (unit, m_unit) = build(Vector3::new(0.0, 0.6, 0.8));
        let (long, m_long) = build(Vector3::new(0.0, 3.0, 4.0));
        assert!((unit - long).norm() < 1e-15 && (unit.norm() - 1.0).abs() < 1e-15);
        assert!((m_unit - m_long).abs() < 1e-14, "{m_unit} vs {m_long}");
    }

    /// `M.spd` at the joint: a placement with a non-finite translation only, a reflection
    /// (orthonormal, determinant −1) and a non-orthonormal matrix of determinant 1 are each
    /// refused; an off-diagonal deviation of exactly the tolerance 1e-9 is accepted.
    #[test]
    fn placement_must_be_finite_and_a_rotation() {
        let with_placement = |rotation: Matrix3<f64>, translation: Vector3<f64>| {
            let mut j = spec("j");
            j.placement = Transform::new(rotation, translation);
            j
        };
        let nan = Vector3::new(0.0, f64::NAN, 0.0);
        assert_eq!(
            refusal(with_placement(Matrix3::identity(), nan)),
            ModelError::NonFinite {
                joint: "j".into(),
                what: "placement"
            }
        );
        let not_a_rotation = ModelError::NotARotation { joint: "j".into() };
        let reflection = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
        assert_eq!(
            refusal(with_placement(reflection, Vector3::zeros())),
            not_a_rotation
        );
        let stretched = Matrix3::from_diagonal(&Vector3::new(2.0, 0.5, 1.0));
        assert_eq!(
            refusal(with_placement(stretched, Vector3::zeros())),
            not_a_rotation
        );
        // Columns (1, 0, 0) and (1e-9, 1, 0): RᵀR − I has 1e-9 off the diagonal, exactly, and
        // 1e-18 (rounded away) on it; det R = 1.
        let sheared = Matrix3::new(1.0, 1e-9, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert_eq!(
            (sheared.transpose() * sheared - Matrix3::identity()).amax(),
            1e-9
        );
        assert!(accepts(with_placement(sheared, Vector3::zeros())));
    }

    /// `M.spd` at the body: the rotational inertia must be symmetric and positive
    /// semidefinite, both to 1e-12·(1 + |trace|); the error reports the smallest principal
    /// moment of the symmetric part.
    #[test]
    fn inertia_must_be_symmetric_positive_semidefinite() {
        let with_inertia = |inertia: Matrix3<f64>| {
            let mut j = spec("j");
            j.inertia_com = inertia;
            j
        };
        // Negative: refused, with its smallest moment.
        let negative = Matrix3::from_diagonal(&Vector3::new(-0.5, 1.0, 1.0));
        assert_eq!(min_principal_moment(&negative), -0.5);
        match refusal(with_inertia(negative)) {
            ModelError::InertiaNotPositiveSemidefinite { joint, min_moment } => {
                assert_eq!(joint, "j");
                assert!((min_moment + 0.5).abs() < 1e-15, "{min_moment}");
            }
            other => panic!("{other:?}"),
        }
        // The symmetric part decides the moments: [[1, 2], [0, 1]] has part [[1, 1], [1, 1]].
        let mut lopsided = Matrix3::identity();
        lopsided[(0, 1)] = 2.0;
        assert!((min_principal_moment(&lopsided) - 0.0).abs() < 1e-15);
        // Asymmetric with positive moments: refused.
        let mut asymmetric = Matrix3::identity();
        asymmetric[(0, 1)] = 0.5;
        assert!(matches!(
            refusal(with_inertia(asymmetric)),
            ModelError::InertiaNotPositiveSemidefinite { .. }
        ));
        // Asymmetry and negative moments within the relative tolerance pass, on large and on
        // small inertias (1 + |trace| = 2001 and 1.003).
        let mut large = Matrix3::from_diagonal(&Vector3::new(1e3, 1e3, 1e-6));
        large[(0, 1)] = 1e-10;
        assert!(accepts(with_inertia(large)));
        let slightly_negative = Matrix3::from_diagonal(&Vector3::new(1e3, 1e3, -1e-10));
        assert!(accepts(with_inertia(slightly_negative)));
        let mut small = Matrix3::from_diagonal(&Vector3::new(1e-3, 1e-3, 1e-3));
        small[(0, 1)] = 1e-13;
        assert!(accepts(with_inertia(small)));
        // An asymmetry of exactly the tolerance passes.
        let mut at_tolerance = Matrix3::identity();
        at_tolerance[(0, 1)] = 1e-12 * (1.0 + 3.0);
        assert!(accepts(with_inertia(at_tolerance)));
        let mut beyond = Matrix3::identity();
        beyond[(0, 1)] = 1e-11;
        assert!(!accepts(with_inertia(beyond)));
        // A principal moment of exactly −tolerance passes: t = 1e-12·(1 + |trace|) for
        // diag(−t, 1, 1), a fixed point reached in a few iterations (the eigenvalues of a
        // diagonal matrix are its entries, exactly).
        let diagonal = |t: f64| Matrix3::from_diagonal(&Vector3::new(-t, 1.0, 1.0));
        let mut t = 2e-12;
        for _ in 0..10 {
            t = 1e-12 * (1.0 + diagonal(t).trace().abs());
        }
        assert_eq!(t, 1e-12 * (1.0 + diagonal(t).trace().abs()));
        assert_eq!(min_principal_moment(&diagonal(t)), -t);
        assert!(accepts(with_inertia(diagonal(t))));
        assert!(!accepts(with_inertia(diagonal(2.0 * t))));
    }
}
