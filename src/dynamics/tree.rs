//! The kinematic tree: an immutable, validated model ([`TreeModel`], made by a
//! [`TreeBuilder`](super::TreeBuilder)) and its preallocated workspace ([`TreeWorkspace`]).
//!
//! Body `i` is the rigid body moved by joint `i`, which has one degree of freedom, coordinate
//! `q[i]`. Its parent is a body of smaller index, or the fixed base (`None`), so that a forward
//! sweep `0..n` visits parents before children and a backward sweep visits children first.

use super::body_chunks::{InertiaColumns, SpatialColumns};
use super::joint::Joint;
use super::spatial::{ArticulatedInertia, Force, Inertia, Motion, Scalar, Transform};
use nalgebra::{Matrix3, Vector3};

/// A fixed-base kinematic tree of revolute and prismatic joints: immutable and validated
/// (made by [`TreeBuilder`](super::TreeBuilder) or [`TreeModel::from_urdf_str`]).
///
/// The scalar `T` is `f64` for control; [`TreeModel::cast`] gives the same model over dual
/// numbers, for exact derivatives of the algorithms in [`algorithms`](super::algorithms).
#[derive(Clone, Debug, PartialEq)]
pub struct TreeModel<T = f64> {
    pub(crate) name: String,
    pub(crate) joints: Vec<Joint<T>>,
    pub(crate) gravity: Vector3<T>,
    /// The pairs (i, k), k < i, of bodies neither of which is an ancestor of the other: the
    /// structural zeros of M, which the CRBA writes instead of clearing the whole matrix.
    pub(crate) unrelated: Vec<(usize, usize)>,
    /// The joints' body inertias as columns, for the body forces of the fused pass and the RNEA
    /// in chunks (`body_chunks`).
    pub(crate) inertias: InertiaColumns<T>,
}

impl<T: Scalar> TreeModel<T> {
    /// Degrees of freedom n (= number of joints = number of moving bodies).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The joints, in the order of the coordinates.
    pub fn joints(&self) -> &[Joint<T>] {
        &self.joints
    }
    /// The joint names, in the order of the coordinates.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|j| j.name.as_str())
    }
    /// The gravity acceleration in the base frame (default `(0, 0, −9.81)` m/s²).
    pub fn gravity_vector(&self) -> Vector3<T> {
        self.gravity
    }

    /// A workspace for this model: every buffer the algorithms need, sized once. Allocates;
    /// call it once, outside the control loop.
    pub fn new_workspace(&self) -> TreeWorkspace<T> {
        TreeWorkspace::new(self.dof())
    }
}

impl TreeModel<f64> {
    /// The same model over another scalar (e.g. `num_dual::Dual64`). Allocates.
    pub fn cast<U: Scalar>(&self) -> TreeModel<U> {
        let joints: Vec<Joint<U>> = self.joints.iter().map(Joint::cast).collect();
        TreeModel {
            name: self.name.clone(),
            inertias: InertiaColumns::of(&joints),
            joints,
            gravity: self.gravity.cast(),
            unrelated: self.unrelated.clone(),
        }
    }
}

/// The preallocated scratch memory of the tree algorithms (Pinocchio's `Data`): per-body
/// transforms, motions, forces and inertias. Made by [`TreeModel::new_workspace`]; no algorithm
/// allocates.
#[derive(Clone, Debug)]
pub struct TreeWorkspace<T = f64> {
    /// X_i(q): body frame in parent frame.
    pub(crate) x: Vec<Transform<T>>,
    /// Body velocities from v.
    pub(crate) v: Vec<Motion<T>>,
    /// Body velocities from v_r.
    pub(crate) w: Vec<Motion<T>>,
    /// Body accelerations.
    pub(crate) a: Vec<Motion<T>>,
    /// Body forces.
    pub(crate) f: Vec<Force<T>>,
    /// v_i, w_i, a_i and f_i as columns over the bodies: the fused passivity pass, the RNEA and
    /// the gravity torque.
    pub(crate) columns: [SpatialColumns<T>; 4],
    /// Composite rigid-body inertias (CRBA).
    pub(crate) ic: Vec<Inertia<T>>,
    /// Articulated inertias (ABA).
    pub(crate) ia: Vec<ArticulatedInertia<T>>,
    /// U_i = IA_i S_i (ABA).
    pub(crate) u: Vec<Force<T>>,
    /// 1 / D_i and u_i (ABA).
    pub(crate) inv_d: Vec<T>,
    pub(crate) uu: Vec<T>,
    /// Membership in the subtree of the current column (Coriolis matrix).
    pub(crate) in_subtree: Vec<bool>,
    /// sin q_i and cos q_i, computed for every joint before a recursion.
    pub(crate) sin: Vec<T>,
    pub(crate) cos: Vec<T>,
}

impl<T: Scalar> TreeWorkspace<T> {
    /// Buffers for `dof` bodies.
    pub fn new(dof: usize) -> Self {
        Self {
            x: vec![Transform::identity(); dof],
            v: vec![Motion::zero(); dof],
            w: vec![Motion::zero(); dof],
            a: vec![Motion::zero(); dof],
            f: vec![Force::zero(); dof],
            columns: std::array::from_fn(|_| SpatialColumns::new(dof)),
            ic: vec![Inertia::zero(); dof],
            ia: vec![
                ArticulatedInertia {
                    ll: Matrix3::zeros(),
                    la: Matrix3::zeros(),
                    aa: Matrix3::zeros(),
                };
                dof
            ],
            u: vec![Force::zero(); dof],
            inv_d: vec![T::zero(); dof],
            uu: vec![T::zero(); dof],
            in_subtree: vec![false; dof],
            sin: vec![T::zero(); dof],
            cos: vec![T::zero(); dof],
        }
    }

    /// The number of bodies the workspace is sized for.
    pub fn dof(&self) -> usize {
        self.x.len()
    }
}
