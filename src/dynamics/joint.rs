//! One joint of a kinematic tree and the body it moves: its kind, axis, placement, inertia and
//! limits, and the joint-space kernels the recursions call (the joint transform X_J(q), the
//! motion subspace S and its products).
//!
//! The frame of body `i` is the joint frame after the joint motion: its placement in the parent
//! body's frame is `X_i(q_i) = X_placement,i ∘ X_J(q_i)`, with `X_J` the rotation by `q_i` about
//! the joint axis `u_i` (revolute) or the translation `q_i u_i` (prismatic). The axis is
//! expressed in the joint frame, which equals the body frame along it, so the motion subspace is
//! constant in the body frame: `S_i = [0; u_i]` (revolute) or `[u_i; 0]` (prismatic).

use super::spatial::{Force, Inertia, Motion, Scalar, Transform, skew};
use nalgebra::{Matrix3, Vector3};

/// The kind of a one-degree-of-freedom joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis; the coordinate is the angle (rad). URDF `revolute` and
    /// `continuous` joints.
    Revolute,
    /// Translation along the axis; the coordinate is the displacement (m).
    Prismatic,
}

/// The joint axis, specialized when it is a coordinate axis (most robots), so that the joint
/// transform costs a few multiplications.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Axis<T> {
    X,
    Y,
    Z,
    General(Vector3<T>),
}

impl<T: Scalar> Axis<T> {
    pub(crate) fn classify(u: &Vector3<T>) -> Self {
        let (o, z) = (T::one(), T::zero());
        if *u == Vector3::new(o, z, z) {
            Axis::X
        } else if *u == Vector3::new(z, o, z) {
            Axis::Y
        } else if *u == Vector3::new(z, z, o) {
            Axis::Z
        } else {
            Axis::General(*u)
        }
    }
}

/// Position, velocity and effort limits of a joint, `None` where absent.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointLimits {
    /// `(lower, upper)` position limits (rad or m).
    pub position: Option<(f64, f64)>,
    /// Velocity limit (rad/s or m/s), positive.
    pub velocity: Option<f64>,
    /// Effort limit (N·m or N), positive.
    pub effort: Option<f64>,
}

/// One joint of the tree and the body it moves.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint<T = f64> {
    pub(crate) name: String,
    pub(crate) kind: JointKind,
    pub(crate) axis: Vector3<T>,
    pub(crate) axis_kind: Axis<T>,
    pub(crate) parent: Option<usize>,
    pub(crate) placement: Transform<T>,
    pub(crate) inertia: Inertia<T>,
    pub(crate) limits: JointLimits,
}

impl<T: Scalar> Joint<T> {
    /// The joint's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Revolute or prismatic.
    pub fn kind(&self) -> JointKind {
        self.kind
    }
    /// The unit axis, in the joint (= body) frame.
    pub fn axis(&self) -> Vector3<T> {
        self.axis
    }
    /// The parent body, `None` for the fixed base.
    pub fn parent(&self) -> Option<usize> {
        self.parent
    }
    /// The joint frame's placement in the parent body's frame (at q = 0).
    pub fn placement(&self) -> &Transform<T> {
        &self.placement
    }
    /// The inertia of the body moved by the joint, in the body frame.
    pub fn inertia(&self) -> &Inertia<T> {
        &self.inertia
    }
    /// The limits.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// The placement `X_i(q) = X_placement ∘ X_J(q)` of the body frame in the parent's frame,
    /// given s = sin q and co = cos q (used by revolute joints only): the recursions compute
    /// them for every joint at once, before their passes (`spatial::joint_sin_cos`).
    #[inline(always)]
    pub(crate) fn transform_with(&self, q: T, s: T, co: T) -> Transform<T> {
        let p = &self.placement;
        match self.kind {
            JointKind::Revolute => {
                let r = &p.rotation;
                let rotation = match self.axis_kind {
                    // R_p Rx(q): columns (r0, c r1 + s r2, −s r1 + c r2).
                    Axis::X => {
                        let (c1, c2) = (r.column(1), r.column(2));
                        Matrix3::from_columns(&[
                            r.column(0).into_owned(),
                            c1 * co + c2 * s,
                            c2 * co - c1 * s,
                        ])
                    }
                    // R_p Ry(q): columns (c r0 − s r2, r1, s r0 + c r2).
                    Axis::Y => {
                        let (c0, c2) = (r.column(0), r.column(2));
                        Matrix3::from_columns(&[
                            c0 * co - c2 * s,
                            r.column(1).into_owned(),
                            c0 * s + c2 * co,
                        ])
                    }
                    // R_p Rz(q): columns (c r0 + s r1, −s r0 + c r1, r2).
                    Axis::Z => {
                        let (c0, c1) = (r.column(0), r.column(1));
                        Matrix3::from_columns(&[
                            c0 * co + c1 * s,
                            c1 * co - c0 * s,
                            r.column(2).into_owned(),
                        ])
                    }
                    Axis::General(u) => {
                        let ux = skew(&u);
                        let rj =
                            Matrix3::identity() * co + ux * s + u * u.transpose() * (T::one() - co);
                        r * rj
                    }
                };
                Transform::new(rotation, p.translation)
            }
            JointKind::Prismatic => {
                Transform::new(p.rotation, p.translation + p.rotation * (self.axis * q))
            }
        }
    }

    /// `S`: the joint's motion subspace (unit rate).
    #[inline(always)]
    pub(crate) fn subspace(&self) -> Motion<T> {
        match self.kind {
            JointKind::Revolute => Motion::new(Vector3::zeros(), self.axis),
            JointKind::Prismatic => Motion::new(self.axis, Vector3::zeros()),
        }
    }

    /// `m + S q̇`, touching only the part the joint moves.
    #[inline(always)]
    pub(crate) fn add_motion(&self, mut m: Motion<T>, qd: T) -> Motion<T> {
        match self.kind {
            JointKind::Revolute => m.angular += self.axis * qd,
            JointKind::Prismatic => m.linear += self.axis * qd,
        }
        m
    }

    /// `z × S`, the spatial cross product with the (unit-rate) motion subspace:
    /// `[z_lin × u; z_ang × u]` (revolute) or `[z_ang × u; 0]` (prismatic). Bilinear, so that
    /// `v × S q̇r + w × S q̇ = (q̇r v + q̇ w) × S`: two cross products instead of eight.
    #[inline(always)]
    pub(crate) fn cross_subspace(&self, z: &Motion<T>) -> Motion<T> {
        match self.kind {
            JointKind::Revolute => {
                Motion::new(z.linear.cross(&self.axis), z.angular.cross(&self.axis))
            }
            JointKind::Prismatic => Motion::new(z.angular.cross(&self.axis), Vector3::zeros()),
        }
    }

    /// `I S`: a rigid inertia times the unit-rate motion subspace, `[u × h; I_O u]` (revolute)
    /// or `[m u; h × u]` (prismatic).
    #[inline(always)]
    pub(crate) fn inertia_subspace(&self, i: &Inertia<T>) -> Force<T> {
        match self.kind {
            JointKind::Revolute => {
                Force::new(self.axis.cross(&i.first_moment), i.rotational * self.axis)
            }
            JointKind::Prismatic => {
                Force::new(self.axis * i.mass, i.first_moment.cross(&self.axis))
            }
        }
    }

    /// `Sᵀ f`: the generalized force of a spatial force.
    #[inline(always)]
    pub(crate) fn project(&self, f: &Force<T>) -> T {
        match self.kind {
            JointKind::Revolute => self.axis.dot(&f.angular),
            JointKind::Prismatic => self.axis.dot(&f.linear),
        }
    }
}

impl Joint<f64> {
    /// The same joint over another scalar.
    pub(crate) fn cast<U: Scalar>(&self) -> Joint<U> {
        let axis: Vector3<U> = self.axis.cast();
        Joint {
            name: self.name.clone(),
            kind: self.kind,
            axis,
            axis_kind: Axis::classify(&axis),
            parent: self.parent,
            placement: self.placement.cast(),
            inertia: self.inertia.cast(),
            limits: self.limits,
        }
    }
}
