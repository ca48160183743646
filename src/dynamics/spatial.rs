//! Spatial algebra on fixed-size nalgebra types, generic over the scalar.
//!
//! # Conventions (those of Pinocchio)
//!
//! - A spatial **motion** (twist, spatial acceleration) is the pair `[linear; angular]` of two
//!   [`Vector3`]s, both expressed in one frame, the linear part being the velocity of the point
//!   at that frame's origin.
//! - A spatial **force** (wrench) is `[linear; angular]`: the force, and the moment about the
//!   frame's origin.
//! - A [`Transform`] `X = (R, p)` is the placement of a frame `b` in a frame `a` (Pinocchio's
//!   `aMb`): the columns of `R` are the axes of `b` in `a`'s coordinates and `p` is the origin of
//!   `b` in `a`'s coordinates, so that a point with coordinates `x_b` in `b` has coordinates
//!   `R x_b + p` in `a`. [`Transform::act_motion`] and [`Transform::act_force`] map quantities
//!   expressed in `b` to `a`; the `inv_act_*` methods map them from `a` to `b`.
//! - A [`Inertia`] is stored in the compact, linear parametrization (m, h = m c, I_o): mass,
//!   first mass moment (mass times the centre of mass) and rotational inertia about the frame's
//!   origin. Sums of inertias (composite bodies) and changes of frame are exact and branch-free
//!   in it, and a massless body is no special case. No 6×6 matrix is formed anywhere.
//!
//! The scalar is any `T: RealField + Copy` ([`Scalar`]), so that dual numbers
//! (`num_dual::Dual64`) flow through every algorithm and give exact derivatives.

use nalgebra::{Matrix3, RealField, Vector3};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// The scalars of the dynamics: `f64`, and dual numbers for exact derivatives.
pub trait Scalar: RealField + Copy {}
impl<T: RealField + Copy> Scalar for T {}

/// `x` as an `f64` when `T` is `f64` (a `TypeId` test, decided at compile time).
#[inline(always)]
fn as_f64<T: Scalar>(x: &T) -> Option<f64> {
    (x as &dyn std::any::Any).downcast_ref::<f64>().copied()
}

/// (sin q, cos q) of a joint angle: on `f64`, the crate's certified kernel
/// [`crate::kernels::sin_cos`] (the same bits on every build of a target, whatever the libm); on
/// any other scalar (dual numbers), its own `sin_cos`.
#[inline(always)]
pub(crate) fn sin_cos<T: Scalar>(q: T) -> (T, T) {
    match as_f64(&q) {
        // T is f64 here: from_subset is the identity.
        Some(x) => {
            let (s, c) = crate::kernels::sin_cos(x);
            (T::from_subset(&s), T::from_subset(&c))
        }
        None => q.sin_cos(),
    }
}

/// `(sin[i], cos[i]) = sin_cos(q[i])` for the first `sin.len()` joints, the bits of
/// [`sin_cos`]: on `f64` the kernel's branch-free form over every joint (it vectorizes, off the
/// recursions' dependency chains), then libm's for any angle beyond its range.
// Always inlined: called apart, it ran in the baseline form (SSE2) from the recursions' AVX2
// form. (In whole chunks of four, as the law's passes, the compiler left it scalar.)
#[inline(always)]
// obligation: F.sincos
pub(crate) fn joint_sin_cos<T: Scalar>(q: &[T], sin: &mut [T], cos: &mut [T]) {
    let n = sin.len();
    let (q, cos) = (&q[..n], &mut cos[..n]);
    let mut all_reduced = true;
    for i in 0..n {
        match as_f64(&q[i]) {
            Some(x) => {
                let (s, c) = crate::kernels::sin_cos_reduced(x);
                (sin[i], cos[i]) = (T::from_subset(&s), T::from_subset(&c));
                all_reduced &= crate::kernels::sin_cos_in_range(x);
            }
            None => (sin[i], cos[i]) = q[i].sin_cos(),
        }
    }
    if !all_reduced {
        for i in 0..n {
            (sin[i], cos[i]) = sin_cos(q[i]);
        }
    }
}

/// Converts an `f64` constant into the scalar type.
#[inline(always)]
pub(crate) fn c<T: Scalar>(x: f64) -> T {
    nalgebra::convert(x)
}

/// Half in the scalar type (used by the polarized recursions).
#[inline(always)]
pub(crate) fn half<T: Scalar>() -> T {
    c(0.5)
}

/// The skew-symmetric matrix `[x]×` with `[x]× y = x × y`.
#[inline(always)]
pub fn skew<T: Scalar>(x: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -x.z, x.y, x.z, z, -x.x, -x.y, x.x, z)
}

/// `A [p]×`: row i is `aᵢ × p` (aᵢ the i-th row of A, as a vector), since
/// `aᵢᵀ (p × y) = (aᵢ × p) · y`. Each entry is the two nonzero terms of the 3×3 product with
/// [`skew`]`(p)`, in the order that product sums them, so for finite entries the values are
/// the same (but for the sign of a zero entry; an infinite entry no longer meets a 0 and
/// gives no NaN).
#[inline(always)]
pub(crate) fn mul_skew<T: Scalar>(a: &Matrix3<T>, p: &Vector3<T>) -> Matrix3<T> {
    let row = |i: usize| Vector3::new(a[(i, 0)], a[(i, 1)], a[(i, 2)]).cross(p);
    let (r0, r1, r2) = (row(0), row(1), row(2));
    Matrix3::new(r0.x, r0.y, r0.z, r1.x, r1.y, r1.z, r2.x, r2.y, r2.z)
}

/// `[p]× B`: column j is `p × bⱼ`; as [`mul_skew`], the values of the 3×3 product with
/// [`skew`]`(p)` without its zero terms.
#[inline(always)]
pub(crate) fn skew_mul<T: Scalar>(p: &Vector3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    Matrix3::from_columns(&[
        p.cross(&b.column(0)),
        p.cross(&b.column(1)),
        p.cross(&b.column(2)),
    ])
}

/// A spatial motion vector `[linear; angular]` (a twist or a spatial acceleration).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<T> {
    /// Linear part: velocity (or acceleration) of the point at the frame's origin.
    pub linear: Vector3<T>,
    /// Angular part: angular velocity (or acceleration).
    pub angular: Vector3<T>,
}

/// A spatial force vector `[linear; angular]` (a wrench, or a momentum).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force<T> {
    /// Linear part: the force.
    pub linear: Vector3<T>,
    /// Angular part: the moment about the frame's origin.
    pub angular: Vector3<T>,
}

impl<T: Scalar> Motion<T> {
    /// `[linear; angular]`.
    #[inline(always)]
    pub fn new(linear: Vector3<T>, angular: Vector3<T>) -> Self {
        Self { linear, angular }
    }

    /// The zero motion.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    /// The spatial cross product for motions, `self × m` (Featherstone's `crm(self) m`):
    /// `[ω × m_lin + v × m_ang; ω × m_ang]` with `self = [v; ω]`.
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion::new(
            self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
            self.angular.cross(&m.angular),
        )
    }

    /// The spatial cross product for forces, `self ×* f` (Featherstone's `crf(self) f`):
    /// `[ω × f_lin; ω × f_ang + v × f_lin]` with `self = [v; ω]`. It is minus the adjoint of
    /// [`Motion::cross_motion`]: `(v ×* f)·m = −f·(v × m)`.
    #[inline(always)]
    pub fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force::new(
            self.angular.cross(&f.linear),
            self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
        )
    }

    /// The power pairing `m · f = v·f_lin + ω·f_ang`.
    #[inline(always)]
    pub fn dot(&self, f: &Force<T>) -> T {
        self.linear.dot(&f.linear) + self.angular.dot(&f.angular)
    }
}

impl<T: Scalar> Force<T> {
    /// `[linear; angular]`.
    #[inline(always)]
    pub fn new(linear: Vector3<T>, angular: Vector3<T>) -> Self {
        Self { linear, angular }
    }

    /// The zero force.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }
}

macro_rules! vector_ops {
    ($ty:ident) => {
        impl<T: Scalar> Add for $ty<T> {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: Self) -> Self {
                Self::new(self.linear + o.linear, self.angular + o.angular)
            }
        }
        impl<T: Scalar> Sub for $ty<T> {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: Self) -> Self {
                Self::new(self.linear - o.linear, self.angular - o.angular)
            }
        }
        impl<T: Scalar> Neg for $ty<T> {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                Self::new(-self.linear, -self.angular)
            }
        }
        impl<T: Scalar> AddAssign for $ty<T> {
            #[inline(always)]
            fn add_assign(&mut self, o: Self) {
                self.linear += o.linear;
                self.angular += o.angular;
            }
        }
        impl<T: Scalar> SubAssign for $ty<T> {
            #[inline(always)]
            fn sub_assign(&mut self, o: Self) {
                self.linear -= o.linear;
                self.angular -= o.angular;
            }
        }
        impl<T: Scalar> Mul<T> for $ty<T> {
            type Output = Self;
            #[inline(always)]
            fn mul(self, s: T) -> Self {
                Self::new(self.linear * s, self.angular * s)
            }
        }
    };
}
vector_ops!(Motion);
vector_ops!(Force);

/// A rigid transform `X = (R, p)`: the placement of a frame `b` in a frame `a` (`aMb`); see the
/// [module conventions](self).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform<T> {
    /// Rotation `R`: the axes of `b` as columns, in `a`'s coordinates.
    pub rotation: Matrix3<T>,
    /// Translation `p`: the origin of `b` in `a`'s coordinates.
    pub translation: Vector3<T>,
}

impl<T: Scalar> Transform<T> {
    /// The transform `(rotation, translation)`. The rotation is not checked here; the model
    /// builder checks the placements it is given.
    #[inline(always)]
    pub fn new(rotation: Matrix3<T>, translation: Vector3<T>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// The identity.
    pub fn identity() -> Self {
        Self::new(Matrix3::identity(), Vector3::zeros())
    }

    /// A pure translation.
    pub fn from_translation(translation: Vector3<T>) -> Self {
        Self::new(Matrix3::identity(), translation)
    }

    /// The URDF `<origin xyz rpy>`: translation `xyz` and rotation
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)` (fixed axes x, y, z in that order).
    pub fn from_xyz_rpy(xyz: [T; 3], rpy: [T; 3]) -> Self {
        Self::new(rotation_rpy(rpy[0], rpy[1], rpy[2]), Vector3::from(xyz))
    }

    /// The composition `self ∘ other`: if `self = aMb` and `other = bMc`, the result is `aMc`
    /// `= (R₁R₂, p₁ + R₁p₂)`.
    #[inline(always)]
    pub fn compose(&self, other: &Transform<T>) -> Transform<T> {
        Transform::new(
            self.rotation * other.rotation,
            self.translation + self.rotation * other.translation,
        )
    }

    /// The inverse `bMa = (Rᵀ, −Rᵀp)`.
    pub fn inverse(&self) -> Transform<T> {
        let rt = self.rotation.transpose();
        Transform::new(rt, -(rt * self.translation))
    }

    /// A point given in `b` expressed in `a`: `R x + p`.
    #[inline(always)]
    pub fn act_point(&self, x: &Vector3<T>) -> Vector3<T> {
        self.rotation * x + self.translation
    }

    /// A motion expressed in `b`, expressed in `a`: `ω' = Rω`, `v' = Rv + p × ω'`.
    #[inline(always)]
    pub fn act_motion(&self, m: &Motion<T>) -> Motion<T> {
        let angular = self.rotation * m.angular;
        Motion::new(
            self.rotation * m.linear + self.translation.cross(&angular),
            angular,
        )
    }

    /// A motion expressed in `a`, expressed in `b`: `ω = Rᵀω'`, `v = Rᵀ(v' − p × ω')`.
    #[inline(always)]
    pub fn inv_act_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion::new(
            self.rotation
                .tr_mul(&(m.linear - self.translation.cross(&m.angular))),
            self.rotation.tr_mul(&m.angular),
        )
    }

    /// A force expressed in `b`, expressed in `a`: `f' = Rf`, `n' = Rn + p × f'`.
    #[inline(always)]
    pub fn act_force(&self, f: &Force<T>) -> Force<T> {
        let linear = self.rotation * f.linear;
        Force::new(
            linear,
            self.rotation * f.angular + self.translation.cross(&linear),
        )
    }

    /// A force expressed in `a`, expressed in `b`: `f = Rᵀf'`, `n = Rᵀ(n' − p × f')`.
    #[inline(always)]
    pub fn inv_act_force(&self, f: &Force<T>) -> Force<T> {
        Force::new(
            self.rotation.tr_mul(&f.linear),
            self.rotation
                .tr_mul(&(f.angular - self.translation.cross(&f.linear))),
        )
    }

    /// A body inertia expressed in `b`, expressed in `a` (same body, other frame):
    /// `m' = m`, `h' = R h + m p` and, with `[x]×[y]× = y xᵀ − (x·y) 1`,
    /// `I_O' = R I_O Rᵀ − [h̃]×[p]× − [p]×[h̃]× − m [p]×²
    ///       = R I_O Rᵀ + (2 h̃·p + m |p|²) 1 − (p h̃ᵀ + h̃ pᵀ) − m p pᵀ`, `h̃ = R h`.
    #[inline(always)]
    pub fn act_inertia(&self, i: &Inertia<T>) -> Inertia<T> {
        let r = &self.rotation;
        let p = &self.translation;
        let h = r * i.first_moment;
        let m = i.mass;
        // R I Rᵀ, symmetric: the upper triangle of (R I) Rᵀ.
        let ri = r * i.rotational;
        let mut rot = Matrix3::zeros();
        for a in 0..3 {
            for b in a..3 {
                let x = ri[(a, 0)] * r[(b, 0)] + ri[(a, 1)] * r[(b, 1)] + ri[(a, 2)] * r[(b, 2)];
                rot[(a, b)] = x;
                rot[(b, a)] = x;
            }
        }
        let mp = p * m;
        let diag = (h.dot(p) + h.dot(p)) + mp.dot(p);
        // − (p hᵀ + h pᵀ) − m p pᵀ = − p (h + m p)ᵀ − h pᵀ
        let hp = h + mp;
        for a in 0..3 {
            for b in a..3 {
                let x = rot[(a, b)] - p[a] * hp[b] - h[a] * p[b];
                let x = if a == b { x + diag } else { x };
                rot[(a, b)] = x;
                rot[(b, a)] = x;
            }
        }
        Inertia {
            mass: m,
            first_moment: hp,
            rotational: rot,
        }
    }
}

/// The URDF rotation `Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rotation_rpy<T: Scalar>(roll: T, pitch: T, yaw: T) -> Matrix3<T> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// The rotation by `angle` about the unit vector `axis` (Rodrigues):
/// `R = cos θ 1 + sin θ [u]× + (1 − cos θ) u uᵀ`.
pub fn rotation_axis_angle<T: Scalar>(axis: &Vector3<T>, angle: T) -> Matrix3<T> {
    let (s, co) = angle.sin_cos();
    Matrix3::identity() * co + skew(axis) * s + axis * axis.transpose() * (T::one() - co)
}

/// The spatial inertia of a rigid body, in the linear parametrization `(m, h, I_O)` about the
/// origin `O` of the frame it is expressed in: mass `m`, first mass moment `h = m c` (`c` the
/// centre of mass) and rotational inertia `I_O = I_c − m [c]×²` about `O`.
///
/// Acting on a motion `[v; ω]` it gives the momentum `[m v − h × ω; I_O ω + h × v]`
/// ([`Inertia::mul_motion`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia<T> {
    /// Mass m.
    pub mass: T,
    /// First mass moment h = m c.
    pub first_moment: Vector3<T>,
    /// Rotational inertia about the frame's origin (not about the centre of mass).
    pub rotational: Matrix3<T>,
}

impl<T: Scalar> Inertia<T> {
    /// The body of mass `mass`, centre of mass `com` and rotational inertia `inertia_com`
    /// about the centre of mass (axes of the frame), all expressed in the body frame.
    pub fn from_com(mass: T, com: Vector3<T>, inertia_com: Matrix3<T>) -> Self {
        let sc = skew(&com);
        Self {
            mass,
            first_moment: com * mass,
            rotational: inertia_com - sc * sc * mass,
        }
    }

    /// No mass, no inertia.
    pub fn zero() -> Self {
        Self {
            mass: T::zero(),
            first_moment: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }

    /// The centre of mass `h / m`, or `None` for a massless body.
    pub fn com(&self) -> Option<Vector3<T>> {
        if self.mass > T::zero() {
            Some(self.first_moment / self.mass)
        } else {
            None
        }
    }

    /// The rotational inertia about the centre of mass, `I_O + m [c]×²` (`I_O` for a massless
    /// body).
    pub fn rotational_about_com(&self) -> Matrix3<T> {
        match self.com() {
            Some(com) => {
                let sc = skew(&com);
                self.rotational + sc * sc * self.mass
            }
            None => self.rotational,
        }
    }

    /// The momentum `I m = [m v − h × ω; I_O ω + h × v]` of the motion `m = [v; ω]`.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion<T>) -> Force<T> {
        Force::new(
            m.linear * self.mass - self.first_moment.cross(&m.angular),
            self.rotational * m.angular + self.first_moment.cross(&m.linear),
        )
    }
}

impl<T: Scalar> Add for Inertia<T> {
    type Output = Self;
    /// The inertia of the two bodies rigidly joined (both expressed in one frame).
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rotational: self.rotational + o.rotational,
        }
    }
}

impl<T: Scalar> AddAssign for Inertia<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

/// A symmetric 6×6 articulated-body inertia, stored as three 3×3 blocks
/// `[[A, B], [Bᵀ, C]]` acting on `[v; ω]`: force `A v + B ω`, moment `Bᵀ v + C ω`.
///
/// A rigid [`Inertia`] is the case `A = m 1`, `B = −[h]×`, `C = I_O`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia<T> {
    /// Linear–linear block A (symmetric).
    pub ll: Matrix3<T>,
    /// Linear–angular block B.
    pub la: Matrix3<T>,
    /// Angular–angular block C (symmetric).
    pub aa: Matrix3<T>,
}

impl<T: Scalar> ArticulatedInertia<T> {
    /// The rigid inertia as an articulated inertia.
    #[inline(always)]
    pub fn from_rigid(i: &Inertia<T>) -> Self {
        Self {
            ll: Matrix3::identity() * i.mass,
            la: -skew(&i.first_moment),
            aa: i.rotational,
        }
    }

    /// `IA m`.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion<T>) -> Force<T> {
        Force::new(
            self.ll * m.linear + self.la * m.angular,
            self.la.tr_mul(&m.linear) + self.aa * m.angular,
        )
    }

    /// Subtracts the rank-one term `u uᵀ / d` (`u` a force, as a 6-vector).
    #[inline(always)]
    pub fn sub_rank_one(&mut self, u: &Force<T>, inv_d: T) {
        let ul = u.linear * inv_d;
        let ua = u.angular * inv_d;
        self.ll -= ul * u.linear.transpose();
        self.la -= ul * u.angular.transpose();
        self.aa -= ua * u.angular.transpose();
    }

    /// The articulated inertia expressed in `b`, expressed in `a` with `x = aMb`:
    /// `X* IA X⁻¹`. With `P = [p]×` and the blocks first rotated (`R · Rᵀ`):
    /// `A' = A`, `B' = B − A P`, `C' = C + P B − Bᵀ P − P A P`.
    ///
    /// The products with P are cross products (`mul_skew`, `skew_mul`): the same value as
    /// the 3×3 products with the skew matrix, entry for entry, without the terms that are 0.
    #[inline(always)]
    pub fn act(&self, x: &Transform<T>) -> Self {
        let r = &x.rotation;
        let rt = r.transpose();
        let a = r * self.ll * rt;
        let b = r * self.la * rt;
        let cc = r * self.aa * rt;
        let p = &x.translation;
        let ap = mul_skew(&a, p);
        let pb = skew_mul(p, &b);
        Self {
            ll: a,
            la: b - ap,
            aa: cc + pb + pb.transpose() - skew_mul(p, &ap),
        }
    }
}

impl<T: Scalar> AddAssign for ArticulatedInertia<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.ll += o.ll;
        self.la += o.la;
        self.aa += o.aa;
    }
}

impl Motion<f64> {
    /// Converts the entries to another scalar type (e.g. dual numbers).
    pub fn cast<U: Scalar>(&self) -> Motion<U> {
        Motion::new(self.linear.cast(), self.angular.cast())
    }
}

impl Transform<f64> {
    /// Converts the entries to another scalar type (e.g. dual numbers).
    pub fn cast<U: Scalar>(&self) -> Transform<U> {
        Transform::new(self.rotation.cast(), self.translation.cast())
    }
}

impl Inertia<f64> {
    /// Converts the entries to another scalar type (e.g. dual numbers).
    pub fn cast<U: Scalar>(&self) -> Inertia<U> {
        Inertia {
            mass: nalgebra::convert(self.mass),
            first_moment: self.first_moment.cast(),
            rotational: self.rotational.cast(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    /// `F.sincos`.
    /// The recursions' angles are the certified kernel's on f64, not libm's (the two differ in
    /// the last bit on a few percent of angles; the first such angles of a sweep are used), for
    /// lanes in range and beyond it in one call; on dual numbers they are num-dual's own.
    #[test]
    fn joint_angles_are_the_kernels_on_f64_and_the_scalars_own_on_duals() {
        let differs = |q: f64| crate::kernels::sin_cos(q) != q.sin_cos();
        let mut q: Vec<f64> = (0..20_000)
            .map(|i| -3.2 + 6.4 * f64::from(i) / 20_000.0)
            .filter(|&q| differs(q))
            .take(7)
            .collect();
        assert_eq!(q.len(), 7, "no angle where the kernel and libm differ");
        q.push(2e4); // beyond the kernel's range: libm's, in the same call
        let (mut s, mut c) = (vec![0.0; q.len()], vec![0.0; q.len()]);
        joint_sin_cos(&q, &mut s, &mut c);
        for (i, &qi) in q.iter().enumerate() {
            let (ks, kc) = crate::kernels::sin_cos(qi);
            assert_eq!(
                (s[i].to_bits(), c[i].to_bits()),
                (ks.to_bits(), kc.to_bits()),
                "{qi}"
            );
            assert_eq!(sin_cos(qi), (ks, kc));
        }
        let qd: Vec<Dual64> = q.iter().map(|&x| Dual64::new(x, 1.0)).collect();
        let (mut sd, mut cd) = (
            vec![Dual64::from(0.0); q.len()],
            vec![Dual64::from(0.0); q.len()],
        );
        joint_sin_cos(&qd, &mut sd, &mut cd);
        for (i, x) in qd.iter().enumerate() {
            let (es, ec) = nalgebra::ComplexField::sin_cos(*x);
            assert_eq!(
                (sd[i].re, sd[i].eps, cd[i].re, cd[i].eps),
                (es.re, es.eps, ec.re, ec.eps)
            );
        }
    }

    fn xf() -> Transform<f64> {
        Transform::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -1.1, 2.0])
    }

    /// The cross-product forms of the products with [p]× give the values of the 3×3 products
    /// with `skew(p)`, entry for entry (`==`, so up to the sign of a zero), on seeded random
    /// matrices over several magnitudes: `act` is the same articulated inertia as before it
    /// used them. A sign or an index wrong in either fails here.
    #[test]
    fn skew_products_are_the_matrix_products() {
        let mut rng = crate::rng::SplitMix(11);
        for scale in [1e-3, 1.0, 7.5, 1e4] {
            for _ in 0..200 {
                let a = Matrix3::from_fn(|_, _| scale * (2.0 * rng.unit() - 1.0));
                let p = Vector3::from_fn(|_, _| 2.0 * rng.unit() - 1.0);
                assert_eq!(mul_skew(&a, &p), a * skew(&p), "{a} {p}");
                assert_eq!(skew_mul(&p, &a), skew(&p) * a, "{a} {p}");
            }
        }
    }

    #[test]
    fn rpy_is_rz_ry_rx() {
        let r = rotation_rpy(0.4, -1.1, 2.0);
        let expected = rotation_axis_angle(&Vector3::z(), 2.0)
            * rotation_axis_angle(&Vector3::y(), -1.1)
            * rotation_axis_angle(&Vector3::x(), 0.4);
        assert!((r - expected).norm() < 1e-15);
    }

    #[test]
    fn act_and_inverse_act_are_inverse_and_preserve_power() {
        let x = xf();
        let m = Motion::new(Vector3::new(1.0, 2.0, -3.0), Vector3::new(0.5, -0.1, 0.7));
        let f = Force::new(Vector3::new(-1.0, 0.3, 2.0), Vector3::new(0.2, 0.9, -0.4));
        let back = x.inv_act_motion(&x.act_motion(&m));
        assert!((back.linear - m.linear).norm() + (back.angular - m.angular).norm() < 1e-14);
        let back = x.inv_act_force(&x.act_force(&f));
        assert!((back.linear - f.linear).norm() + (back.angular - f.angular).norm() < 1e-14);
        // Power is frame independent.
        assert!((x.act_motion(&m).dot(&x.act_force(&f)) - m.dot(&f)).abs() < 1e-14);
        // act through the inverse transform equals inv_act.
        let a = x.inverse().act_motion(&m);
        let b = x.inv_act_motion(&m);
        assert!((a.linear - b.linear).norm() + (a.angular - b.angular).norm() < 1e-14);
    }

    /// A point maps by R x + p: as the translation of the composed transform, and back by the
    /// inverse.
    #[test]
    fn act_point_is_rotation_then_translation() {
        let x = xf();
        let p = Vector3::new(0.7, -1.2, 0.4);
        let mapped = x.act_point(&p);
        let composed = x.compose(&Transform::from_translation(p)).translation;
        assert!((mapped - composed).norm() < 1e-15);
        assert!((mapped - (x.rotation * p + x.translation)).norm() < 1e-15);
        assert!((x.inverse().act_point(&mapped) - p).norm() < 1e-14);
    }

    /// Two bodies joined: masses, first moments and rotational inertias (about one origin) add,
    /// as `+=` does; the centre of mass is the mass-weighted mean, and a massless body has none.
    #[test]
    fn joined_bodies_add_and_massless_bodies_have_no_centre() {
        let a = Inertia::from_com(2.0, Vector3::new(1.0, 0.0, 0.0), Matrix3::identity() * 0.1);
        let b = Inertia::from_com(1.0, Vector3::new(0.0, 3.0, 0.0), Matrix3::identity() * 0.2);
        let sum = a + b;
        assert_eq!(sum.mass, 3.0);
        assert!((sum.first_moment - Vector3::new(2.0, 3.0, 0.0)).norm() < 1e-15);
        assert!((sum.rotational - (a.rotational + b.rotational)).norm() < 1e-15);
        let mut joined = a;
        joined += b;
        assert_eq!(joined, sum);
        assert!((sum.com().unwrap() - Vector3::new(2.0 / 3.0, 1.0, 0.0)).norm() < 1e-15);
        assert_eq!(Inertia::<f64>::zero().com(), None);
        let massless = Inertia::from_com(0.0, Vector3::zeros(), Matrix3::identity());
        assert_eq!(massless.com(), None);
        assert_eq!(massless.rotational_about_com(), Matrix3::identity());
    }

    #[test]
    fn inertia_transform_commutes_with_action() {
        let x = xf();
        let i = Inertia::from_com(
            2.0,
            Vector3::new(0.1, 0.2, -0.3),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.5),
        );
        let m = Motion::new(Vector3::new(1.0, 2.0, -3.0), Vector3::new(0.5, -0.1, 0.7));
        // (X* I X⁻¹)(X m) = X*(I m).
        let lhs = x.act_inertia(&i).mul_motion(&x.act_motion(&m));
        let rhs = x.act_force(&i.mul_motion(&m));
        assert!((lhs.linear - rhs.linear).norm() + (lhs.angular - rhs.angular).norm() < 1e-13);
        let art = ArticulatedInertia::from_rigid(&i).act(&x);
        let lhs2 = art.mul_motion(&x.act_motion(&m));
        assert!((lhs2.linear - rhs.linear).norm() + (lhs2.angular - rhs.angular).norm() < 1e-13);
        // Round trip of the centre-of-mass form.
        assert!((i.com().unwrap() - Vector3::new(0.1, 0.2, -0.3)).norm() < 1e-15);
    }

    #[test]
    fn cross_products_are_adjoint() {
        let v = Motion::new(Vector3::new(0.1, -0.4, 0.9), Vector3::new(-0.5, 0.2, 0.3));
        let m = Motion::new(Vector3::new(1.0, 2.0, -3.0), Vector3::new(0.5, -0.1, 0.7));
        let f = Force::new(Vector3::new(-1.0, 0.3, 2.0), Vector3::new(0.2, 0.9, -0.4));
        assert!(
            (v.cross_force(&f).dot_motion(&m) + f.dot_motion(&v.cross_motion(&m))).abs() < 1e-14
        );
    }

    impl Force<f64> {
        fn dot_motion(&self, m: &Motion<f64>) -> f64 {
            m.dot(self)
        }
    }
}
