//! The body forces of the fused passivity pass and the RNEA, for W bodies at once, and the
//! columns the recursions keep their motions and forces in.
//!
//! The forward recursion carries v_i, w_i and a_i from parent to child; the force
//! `f_i = I_i a_i + ½(v_i ×* I_i w_i + w_i ×* I_i v_i)` (the RNEA's `I_i a_i + v_i ×* I_i v_i`)
//! then depends on body i alone. Inside
//! the recursion it is three 3-vector products at a time, which the compiler splits into pairs
//! and singles with shuffles between them; over the bodies, in chunks of W consecutive bodies
//! with each component held as W lanes ([`crate::kernels::chunks`]), it is straight-line code
//! of whole-vector operations, one AVX2 instruction per operation for four bodies.
//!
//! Each lane is computed by the operations of [`Inertia::mul_motion`] and
//! [`Motion::cross_force`], in their order (nalgebra's: a row of a 3×3 product is
//! `(a₀b₀ + a₁b₁) + a₂b₂`, a component of a cross product `a_y b_z − a_z b_y`), so each force
//! has the bits of the per-body expression (`tests` below). The inertias are kept as columns
//! ([`InertiaColumns`]), one array per parameter, so that a chunk of them is W loads.

use super::joint::Joint;
use super::spatial::{Force, Inertia, Motion, Scalar};
use crate::kernels::chunks::{Chunk, chunks};
use nalgebra::Vector3;

/// The body inertias of a tree as columns: one array over the bodies per parameter (mass,
/// first moment x, y, z, then the rotational inertia's entries row by row), end to end in one
/// buffer.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct InertiaColumns<T> {
    data: Vec<T>,
}

/// The parameters of a body inertia: m, h (3), I_O (9).
const INERTIA_PARAMETERS: usize = 13;

impl<T: Scalar> InertiaColumns<T> {
    /// The columns of the joints' body inertias.
    pub(crate) fn of(joints: &[Joint<T>]) -> Self {
        let parameter = |i: &Inertia<T>, e: usize| match e {
            0 => i.mass,
            1..=3 => i.first_moment[e - 1],
            _ => i.rotational[((e - 4) / 3, (e - 4) % 3)],
        };
        let data = (0..INERTIA_PARAMETERS)
            .flat_map(|e| joints.iter().map(move |j| parameter(&j.inertia, e)))
            .collect();
        Self { data }
    }

    /// Parameter e's column, one entry per body.
    #[inline(always)]
    fn column(&self, e: usize) -> &[T] {
        let n = self.data.len() / INERTIA_PARAMETERS;
        &self.data[e * n..][..n]
    }
}

/// Spatial motions or forces of the bodies as columns: component k (linear x, y, z, then
/// angular x, y, z) of body i at `k·dof + i`, so that a chunk of bodies is six loads or stores.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SpatialColumns<T> {
    data: Vec<T>,
}

impl<T: Scalar> SpatialColumns<T> {
    /// Zeros for `dof` bodies.
    pub(crate) fn new(dof: usize) -> Self {
        Self {
            data: vec![T::zero(); 6 * dof],
        }
    }

    /// The six columns of the first `n` bodies, each exactly `n` long (so that one bounds check
    /// covers an index in all six).
    ///
    /// # Panics
    /// If made for fewer than `n` bodies.
    #[inline(always)]
    pub(crate) fn columns_mut(&mut self, n: usize) -> Columns<'_, T> {
        let dof = self.data.len() / 6;
        assert!(n <= dof, "columns for {dof} bodies, not {n}");
        let (c0, rest) = self.data.split_at_mut(dof);
        let (c1, rest) = rest.split_at_mut(dof);
        let (c2, rest) = rest.split_at_mut(dof);
        let (c3, rest) = rest.split_at_mut(dof);
        let (c4, c5) = rest.split_at_mut(dof);
        Columns([
            &mut c0[..n],
            &mut c1[..n],
            &mut c2[..n],
            &mut c3[..n],
            &mut c4[..n],
            &mut c5[..n],
        ])
    }
}

/// The six columns of [`SpatialColumns`] for n bodies, borrowed.
pub(crate) struct Columns<'a, T>([&'a mut [T]; 6]);

impl<T: Scalar> Columns<'_, T> {
    #[inline(always)]
    fn parts(&self, i: usize) -> (Vector3<T>, Vector3<T>) {
        let c = |k: usize| self.0[k][i];
        (
            Vector3::new(c(0), c(1), c(2)),
            Vector3::new(c(3), c(4), c(5)),
        )
    }

    /// Body i's entry, as a motion.
    #[inline(always)]
    pub(crate) fn motion(&self, i: usize) -> Motion<T> {
        let (linear, angular) = self.parts(i);
        Motion::new(linear, angular)
    }

    /// Body i's entry, as a force.
    #[inline(always)]
    pub(crate) fn force(&self, i: usize) -> Force<T> {
        let (linear, angular) = self.parts(i);
        Force::new(linear, angular)
    }

    #[inline(always)]
    fn set_parts(&mut self, i: usize, linear: &Vector3<T>, angular: &Vector3<T>) {
        for k in 0..3 {
            self.0[k][i] = linear[k];
            self.0[3 + k][i] = angular[k];
        }
    }

    /// Sets body i's entry to a motion.
    #[inline(always)]
    pub(crate) fn set_motion(&mut self, i: usize, m: &Motion<T>) {
        self.set_parts(i, &m.linear, &m.angular);
    }

    /// Sets body i's entry to a force.
    #[inline(always)]
    pub(crate) fn set_force(&mut self, i: usize, f: &Force<T>) {
        self.set_parts(i, &f.linear, &f.angular);
    }

    /// Adds a force to body i's entry (as `Force`'s `+=`).
    #[inline(always)]
    pub(crate) fn add_force(&mut self, i: usize, f: &Force<T>) {
        let mut sum = self.force(i);
        sum += *f;
        self.set_parts(i, &sum.linear, &sum.angular);
    }
}

/// `[f(0), f(1), f(2)]`, inlined (`std::array::from_fn` may be compiled apart, without the
/// caller's target features).
#[inline(always)]
fn each3<X>(f: impl Fn(usize) -> X) -> [X; 3] {
    [f(0), f(1), f(2)]
}

/// Component k of a 3-vector in W lanes: `[k][l]` for lane l.
type Lanes3<T, const W: usize> = [[T; W]; 3];

#[inline(always)]
fn zip<T: Scalar, const W: usize>(a: &[T; W], b: &[T; W], f: impl Fn(T, T) -> T) -> [T; W] {
    let mut out = *a;
    for l in 0..W {
        out[l] = f(a[l], b[l]);
    }
    out
}

#[inline(always)]
fn add<T: Scalar, const W: usize>(a: &[T; W], b: &[T; W]) -> [T; W] {
    zip(a, b, |x, y| x + y)
}

#[inline(always)]
fn sub<T: Scalar, const W: usize>(a: &[T; W], b: &[T; W]) -> [T; W] {
    zip(a, b, |x, y| x - y)
}

#[inline(always)]
fn mul<T: Scalar, const W: usize>(a: &[T; W], b: &[T; W]) -> [T; W] {
    zip(a, b, |x, y| x * y)
}

/// `a × b` lane by lane (nalgebra's `cross`).
#[inline(always)]
fn cross<T: Scalar, const W: usize>(a: &Lanes3<T, W>, b: &Lanes3<T, W>) -> Lanes3<T, W> {
    [
        sub(&mul(&a[1], &b[2]), &mul(&a[2], &b[1])),
        sub(&mul(&a[2], &b[0]), &mul(&a[0], &b[2])),
        sub(&mul(&a[0], &b[1]), &mul(&a[1], &b[0])),
    ]
}

/// A chunk of W bodies' inertias, as lanes.
struct InertiaLanes<T, const W: usize> {
    mass: [T; W],
    first_moment: Lanes3<T, W>,
    /// `rotational[r][c]`: entry (r, c).
    rotational: [Lanes3<T, W>; 3],
}

/// A chunk of W motions (or forces), as lanes.
#[derive(Clone, Copy)]
struct SpatialLanes<T, const W: usize> {
    linear: Lanes3<T, W>,
    angular: Lanes3<T, W>,
}

impl<T: Scalar, const W: usize> SpatialLanes<T, W> {
    #[inline(always)]
    fn of_columns(m: &Columns<'_, T>, c: Chunk<W>) -> Self {
        Self {
            linear: each3(|k| *c.items(m.0[k])),
            angular: each3(|k| *c.items(m.0[3 + k])),
        }
    }

    /// Writes the chunk's lanes into the columns.
    #[inline(always)]
    fn put(&self, m: &mut Columns<'_, T>, c: Chunk<W>) {
        for k in 0..3 {
            *c.items_mut(m.0[k]) = self.linear[k];
            *c.items_mut(m.0[3 + k]) = self.angular[k];
        }
    }

    #[inline(always)]
    fn add(&self, o: &Self) -> Self {
        Self {
            linear: each3(|k| add(&self.linear[k], &o.linear[k])),
            angular: each3(|k| add(&self.angular[k], &o.angular[k])),
        }
    }

    #[inline(always)]
    fn scale(&self, s: T) -> Self {
        let s = [s; W];
        Self {
            linear: each3(|k| mul(&self.linear[k], &s)),
            angular: each3(|k| mul(&self.angular[k], &s)),
        }
    }

    /// Lane by lane, the momentum `I m`: [`Inertia::mul_motion`].
    #[inline(always)]
    fn momentum(&self, i: &InertiaLanes<T, W>) -> Self {
        let h = &i.first_moment;
        let (hw, hv) = (cross(h, &self.angular), cross(h, &self.linear));
        let r = &i.rotational;
        let w = &self.angular;
        let row = |k: usize| {
            add(
                &add(&mul(&r[k][0], &w[0]), &mul(&r[k][1], &w[1])),
                &mul(&r[k][2], &w[2]),
            )
        };
        Self {
            linear: each3(|k| sub(&mul(&self.linear[k], &i.mass), &hw[k])),
            angular: each3(|k| add(&row(k), &hv[k])),
        }
    }

    /// Lane by lane, `self ×* f`: [`Motion::cross_force`].
    #[inline(always)]
    fn cross_force(&self, f: &Self) -> Self {
        let (a, b) = (
            cross(&self.angular, &f.angular),
            cross(&self.linear, &f.linear),
        );
        Self {
            linear: cross(&self.angular, &f.linear),
            angular: each3(|k| add(&a[k], &b[k])),
        }
    }
}

/// The force of the fused pass on one body, `f = I a + ½(v ×* I w + w ×* I v)`: the
/// expression whose bits every lane of [`passivity_forces`] gives.
#[inline(always)]
pub(crate) fn passivity_force<T: Scalar>(
    inertia: &Inertia<T>,
    [v, w, a]: [&Motion<T>; 3],
    half: T,
) -> Force<T> {
    inertia.mul_motion(a)
        + (v.cross_force(&inertia.mul_motion(w)) + w.cross_force(&inertia.mul_motion(v))) * half
}

/// The force of the RNEA on one body, `f = I a + v ×* I v`: the expression whose bits every
/// lane of [`rnea_forces`] gives.
#[inline(always)]
pub(crate) fn rnea_force<T: Scalar>(inertia: &Inertia<T>, [v, a]: [&Motion<T>; 2]) -> Force<T> {
    inertia.mul_motion(a) + v.cross_force(&inertia.mul_motion(v))
}

/// The inertia columns of the first n bodies, each cut to n (one bounds check per chunk).
struct InertiaChunks<'a, T> {
    mass: &'a [T],
    first_moment: [&'a [T]; 3],
    rotational: [[&'a [T]; 3]; 3],
}

impl<'a, T: Scalar> InertiaChunks<'a, T> {
    #[inline(always)]
    fn of(inertias: &'a InertiaColumns<T>, n: usize) -> Self {
        // The closures run out of line (about 120 instructions a torque call). Cut in inlined
        // loops instead, the step took 140 fewer instructions but 5-10 % more CPU time on the
        // ur5 and the panda (nine alternated rounds): kept as it is.
        let column = |e: usize| &inertias.column(e)[..n];
        Self {
            mass: column(0),
            first_moment: each3(|k| column(1 + k)),
            rotational: each3(|r| each3(|c| column(4 + 3 * r + c))),
        }
    }

    #[inline(always)]
    fn chunk<const W: usize>(&self, c: Chunk<W>) -> InertiaLanes<T, W> {
        InertiaLanes {
            mass: *c.items(self.mass),
            first_moment: each3(|k| *c.items(self.first_moment[k])),
            rotational: each3(|r| each3(|k| *c.items(self.rotational[r][k]))),
        }
    }
}

/// [`passivity_force`] for every body: in chunks of W bodies, of two for fewer than W, or body
/// by body for one.
///
/// # Panics
/// If the columns are for other bodies than the joints.
#[inline(always)]
// obligation: M.christoffel
pub(crate) fn passivity_forces<T: Scalar, const W: usize>(
    joints: &[Joint<T>],
    inertias: &InertiaColumns<T>,
    [v, w, a]: [&Columns<'_, T>; 3],
    half: T,
    f: &mut Columns<'_, T>,
) {
    let n = joints.len();
    if n >= W {
        passivity_chunks::<T, W>(inertias, [v, w, a], half, f, n);
    } else if n >= PAIR {
        passivity_chunks::<T, PAIR>(inertias, [v, w, a], half, f, n);
    } else {
        for (i, joint) in joints.iter().enumerate() {
            let motions = [&v.motion(i), &w.motion(i), &a.motion(i)];
            let fi = passivity_force(&joint.inertia, motions, half);
            f.set_force(i, &fi);
        }
    }
}

/// Fewer bodies than a chunk but at least two: chunks of two (SSE2's width), which cost less
/// than body by body.
const PAIR: usize = 2;

/// The chunk loop of [`passivity_forces`], for n ≥ W bodies.
#[inline(always)]
fn passivity_chunks<T: Scalar, const W: usize>(
    inertias: &InertiaColumns<T>,
    [v, w, a]: [&Columns<'_, T>; 3],
    half: T,
    f: &mut Columns<'_, T>,
    n: usize,
) {
    let inertias = InertiaChunks::of(inertias, n);
    for c in chunks::<W>(n) {
        let inertia = inertias.chunk(c);
        let (v, w, a) = (
            SpatialLanes::of_columns(v, c),
            SpatialLanes::of_columns(w, c),
            SpatialLanes::of_columns(a, c),
        );
        let products = v
            .cross_force(&w.momentum(&inertia))
            .add(&w.cross_force(&v.momentum(&inertia)));
        a.momentum(&inertia).add(&products.scale(half)).put(f, c);
    }
}

/// [`rnea_force`] for every body, as [`passivity_forces`].
///
/// # Panics
/// If the columns are for other bodies than the joints.
#[inline(always)]
pub(crate) fn rnea_forces<T: Scalar, const W: usize>(
    joints: &[Joint<T>],
    inertias: &InertiaColumns<T>,
    [v, a]: [&Columns<'_, T>; 2],
    f: &mut Columns<'_, T>,
) {
    let n = joints.len();
    if n >= W {
        rnea_chunks::<T, W>(inertias, [v, a], f, n);
    } else if n >= PAIR {
        rnea_chunks::<T, PAIR>(inertias, [v, a], f, n);
    } else {
        for (i, joint) in joints.iter().enumerate() {
            let fi = rnea_force(&joint.inertia, [&v.motion(i), &a.motion(i)]);
            f.set_force(i, &fi);
        }
    }
}

/// The chunk loop of [`rnea_forces`], for n ≥ W bodies.
#[inline(always)]
fn rnea_chunks<T: Scalar, const W: usize>(
    inertias: &InertiaColumns<T>,
    [v, a]: [&Columns<'_, T>; 2],
    f: &mut Columns<'_, T>,
    n: usize,
) {
    let inertias = InertiaChunks::of(inertias, n);
    for c in chunks::<W>(n) {
        let inertia = inertias.chunk(c);
        let (v, a) = (
            SpatialLanes::of_columns(v, c),
            SpatialLanes::of_columns(a, c),
        );
        let product = v.cross_force(&v.momentum(&inertia));
        a.momentum(&inertia).add(&product).put(f, c);
    }
}

#[cfg(test)]
mod tests {
    use super::super::joint::{Axis, JointKind, JointLimits};
    use super::super::spatial::Transform;
    use super::*;
    use crate::kernels::chunks::{BASELINE, WIDE};
    use crate::rng::SplitMix;
    use nalgebra::Matrix3;

    /// A chain of n bodies with random masses, centres of mass and inertias.
    fn random_chain(n: usize, rng: &mut SplitMix) -> Vec<Joint<f64>> {
        (0..n)
            .map(|i| {
                let (kind, axis) = if i % 3 == 2 {
                    (JointKind::Prismatic, Vector3::x())
                } else {
                    (JointKind::Revolute, Vector3::z())
                };
                let mass = 0.5 + 2.0 * rng.unit();
                let com = Vector3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * 0.3;
                let off = Matrix3::new(
                    0.0,
                    rng.symmetric(),
                    rng.symmetric(),
                    0.0,
                    0.0,
                    rng.symmetric(),
                    0.0,
                    0.0,
                    0.0,
                ) * 0.01;
                let inertia_com =
                    Matrix3::identity() * (0.05 + 0.1 * rng.unit()) + off + off.transpose();
                Joint {
                    name: format!("j{i}"),
                    kind,
                    axis,
                    axis_kind: Axis::classify(&axis),
                    parent: i.checked_sub(1),
                    placement: Transform::identity(),
                    inertia: Inertia::from_com(mass, com, inertia_com),
                    limits: JointLimits::default(),
                }
            })
            .collect()
    }

    fn random_motion(rng: &mut SplitMix) -> Motion<f64> {
        let mut v = || Vector3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * 3.0;
        Motion::new(v(), v())
    }

    fn random_motions(n: usize, rng: &mut SplitMix) -> Vec<[Motion<f64>; 3]> {
        (0..n)
            .map(|_| [random_motion(rng), random_motion(rng), random_motion(rng)])
            .collect()
    }

    /// The forces of `passivity_forces::<W>` for the given motions, one per body.
    fn chunked<T: Scalar, const W: usize>(
        joints: &[Joint<T>],
        motions: &[[Motion<T>; 3]],
        half: T,
    ) -> Vec<Force<T>> {
        let n = joints.len();
        let mut columns: [SpatialColumns<T>; 4] = std::array::from_fn(|_| SpatialColumns::new(n));
        let [cv, cw, ca, cf] = &mut columns;
        let (mut cv, mut cw, mut ca, mut cf) = (
            cv.columns_mut(n),
            cw.columns_mut(n),
            ca.columns_mut(n),
            cf.columns_mut(n),
        );
        for (i, [v, w, a]) in motions.iter().enumerate() {
            cv.set_motion(i, v);
            cw.set_motion(i, w);
            ca.set_motion(i, a);
        }
        let inertias = InertiaColumns::of(joints);
        passivity_forces::<T, W>(joints, &inertias, [&cv, &cw, &ca], half, &mut cf);
        (0..n).map(|i| cf.force(i)).collect()
    }

    /// The per-body expression, body by body.
    fn per_body<T: Scalar>(
        joints: &[Joint<T>],
        motions: &[[Motion<T>; 3]],
        half: T,
    ) -> Vec<Force<T>> {
        joints
            .iter()
            .zip(motions)
            .map(|(j, [v, w, a])| passivity_force(&j.inertia, [v, w, a], half))
            .collect()
    }

    fn bits(f: &Force<f64>) -> [u64; 6] {
        let (l, a) = (f.linear, f.angular);
        [l.x, l.y, l.z, a.x, a.y, a.z].map(f64::to_bits)
    }

    /// `M.christoffel`: the forces of the fused pass, in chunks of both widths (overlapping
    /// where n is not a multiple of the width, body by body below it), are the per-body
    /// expression's bits, for 1 to 13 bodies.
    ///
    /// The comparison is sharp: the same expression with its two velocity products halved
    /// apart (`I a + (v ×* I w)·½ + (w ×* I v)·½`, equal in exact arithmetic) differs in some
    /// bit, and a mass moved by one ulp changes that body's force and no other's (a chunk that
    /// read a neighbour's lane would change two).
    #[test]
    fn the_chunked_forces_are_the_per_body_bits() {
        let mut rng = SplitMix(7);
        let mut regrouped_differs = false;
        for n in 1..=13 {
            let joints = random_chain(n, &mut rng);
            let motions = random_motions(n, &mut rng);
            let expected = per_body(&joints, &motions, 0.5);
            for (width, got) in [
                (WIDE, chunked::<f64, WIDE>(&joints, &motions, 0.5)),
                (BASELINE, chunked::<f64, BASELINE>(&joints, &motions, 0.5)),
            ] {
                for i in 0..n {
                    assert_eq!(
                        bits(&got[i]),
                        bits(&expected[i]),
                        "n = {n}, W = {width}, body {i}"
                    );
                }
            }
            for (j, ([v, w, a], want)) in joints.iter().zip(motions.iter().zip(&expected)) {
                let i = &j.inertia;
                let regrouped = i.mul_motion(a)
                    + v.cross_force(&i.mul_motion(w)) * 0.5
                    + w.cross_force(&i.mul_motion(v)) * 0.5;
                regrouped_differs |= bits(&regrouped) != bits(want);
            }
            // One ulp more mass on the middle body: its force changes, and only its.
            let k = n / 2;
            let mut heavier = joints.clone();
            let mass = &mut heavier[k].inertia.mass;
            *mass = f64::from_bits(mass.to_bits() + 1);
            let moved = chunked::<f64, WIDE>(&heavier, &motions, 0.5);
            for i in 0..n {
                assert_eq!(
                    bits(&moved[i]) != bits(&expected[i]),
                    i == k,
                    "n = {n}, body {i}"
                );
            }
        }
        assert!(
            regrouped_differs,
            "the halved-apart grouping was not flagged"
        );
    }

    /// The RNEA's forces in chunks of both widths are the per-body expression's bits, and the
    /// fused pass's forces with w = v (½(x + x) = x exactly).
    #[test]
    fn the_chunked_rnea_forces_are_the_per_body_bits() {
        let mut rng = SplitMix(9);
        for n in 1..=13 {
            let joints = random_chain(n, &mut rng);
            let motions = random_motions(n, &mut rng);
            let mut columns: [SpatialColumns<f64>; 4] =
                std::array::from_fn(|_| SpatialColumns::new(n));
            let [cv, ca, cf, cg] = &mut columns;
            let (mut cv, mut ca) = (cv.columns_mut(n), ca.columns_mut(n));
            let (mut cf, mut cg) = (cf.columns_mut(n), cg.columns_mut(n));
            for (i, [v, _, a]) in motions.iter().enumerate() {
                cv.set_motion(i, v);
                ca.set_motion(i, a);
            }
            let inertias = InertiaColumns::of(&joints);
            rnea_forces::<f64, WIDE>(&joints, &inertias, [&cv, &ca], &mut cf);
            rnea_forces::<f64, BASELINE>(&joints, &inertias, [&cv, &ca], &mut cg);
            let fused: Vec<[Motion<f64>; 3]> =
                motions.iter().map(|[v, _, a]| [*v, *v, *a]).collect();
            let fused = chunked::<f64, WIDE>(&joints, &fused, 0.5);
            for (i, j) in joints.iter().enumerate() {
                let [v, _, a] = &motions[i];
                let want = bits(&rnea_force(&j.inertia, [v, a]));
                assert_eq!(bits(&cf.force(i)), want, "n = {n}, W = {WIDE}, body {i}");
                assert_eq!(
                    bits(&cg.force(i)),
                    want,
                    "n = {n}, W = {BASELINE}, body {i}"
                );
                assert_eq!(bits(&fused[i]), want, "n = {n}, the fused pass, body {i}");
            }
        }
    }

    /// On dual numbers the chunks give the per-body expression's values and derivatives.
    #[test]
    fn the_chunked_forces_carry_dual_numbers() {
        use num_dual::Dual64;
        let mut rng = SplitMix(11);
        let joints: Vec<Joint<Dual64>> =
            random_chain(6, &mut rng).iter().map(Joint::cast).collect();
        let mut dual = |x: f64| Dual64::new(x, rng.symmetric());
        let motions: Vec<[Motion<Dual64>; 3]> = random_motions(6, &mut SplitMix(12))
            .into_iter()
            .map(|m| m.map(|m| Motion::new(m.linear.map(&mut dual), m.angular.map(&mut dual))))
            .collect();
        let half = Dual64::from(0.5);
        let got = chunked::<Dual64, WIDE>(&joints, &motions, half);
        for (i, (g, e)) in got
            .iter()
            .zip(per_body(&joints, &motions, half))
            .enumerate()
        {
            let parts = |f: &Force<Dual64>| {
                [f.linear, f.angular].map(|v| v.map(|d| (d.re.to_bits(), d.eps.to_bits())))
            };
            assert_eq!(parts(g), parts(&e), "body {i}");
        }
    }
}
