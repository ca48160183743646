//! The rigid-body algorithms on a [`TreeModel`], generic over the scalar, in place.
//!
//! These are the trusted kernels: they assume slices of length [`TreeModel::dof`], matrices of
//! size `dof × dof` and a workspace made for the model (they panic otherwise; the checked entry
//! points are the [`RobotModel`](crate::model::RobotModel) methods and
//! [`TreeModel::inverse_dynamics`], [`TreeModel::forward_dynamics`]). None allocates.
//!
//! All recursions run in body frames, with the conventions of [`super::spatial`]: for body `i`
//! with parent `λ(i)`, `X_i = X_i(q_i)` its placement in the parent frame and `S_i` its motion
//! subspace,
//!
//! ```text
//! v_i = X_i⁻¹ v_λ(i) + S_i q̇_i,                     v_base = 0
//! a_i = X_i⁻¹ a_λ(i) + S_i q̈_i + v_i × S_i q̇_i,       a_base = −g (gravity as a fictitious
//!                                                    upward base acceleration)
//! f_i = I_i a_i + v_i ×* I_i v_i
//! τ_i = S_iᵀ f_i,   f_λ(i) += X_i f_i               (backward)
//! ```
//!
//! # The fused Christoffel pass
//!
//! Write h(q, v) = RNEA(q, v, 0) − g(q) for the velocity-product torque. Every velocity product
//! in the recursion above is a bilinear form b(v, v) of the joint velocities (the body velocity
//! v_i is linear in v), and the accelerations, forces and torques depend linearly on them, so h
//! is a quadratic form in v: h(v) = B(v, v) for the unique symmetric bilinear map B obtained by
//! replacing each product b(v, v) by ½(b(v, w) + b(w, v)) (polarization:
//! B(v, w) = ½(h(v + w) − h(v) − h(w))).
//!
//! The Christoffel-consistent Coriolis matrix, C_ij(q, v) = Σ_k Γ_ijk v_k with
//! Γ_ijk = ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i), is the one whose bilinear map
//! (x, y) ↦ C(q, x) y is symmetric (Γ_ijk = Γ_ikj) and satisfies C(q, v) v = h(q, v). A symmetric
//! bilinear map is determined by its quadratic form, so C(q, v) w = B(v, w): the torque
//! M a_r + C(q, v) v_r + g is the recursion with
//!
//! ```text
//! w_i = X_i⁻¹ w_λ(i) + S_i q̇r_i                                     (velocities from v_r)
//! a_i = X_i⁻¹ a_λ(i) + S_i q̈r_i + ½(v_i × S_i q̇r_i + w_i × S_i q̇_i)
//! f_i = I_i a_i + ½(v_i ×* I_i w_i + w_i ×* I_i v_i)
//! ```
//!
//! ([`passivity_torque`]); with v_r = v, a_r = a it is the RNEA. Ṁ = C + Cᵀ holds for this C
//! (`M.passivity`), the property the controller's Lyapunov argument uses.

// The recursions address bodies by index (a parent is a smaller index), so index loops are
// the natural form here.
#![allow(clippy::needless_range_loop)]

use super::body_chunks::{Columns, passivity_forces, rnea_forces};
use super::spatial::{ArticulatedInertia, Force, Motion, Scalar, Transform, half, joint_sin_cos};
use super::tree::{TreeModel, TreeWorkspace};
use crate::kernels::chunks::WIDE;
use nalgebra::DMatrix;

#[inline(always)]
fn base_acceleration<T: Scalar>(model: &TreeModel<T>) -> Motion<T> {
    Motion::new(-model.gravity, nalgebra::Vector3::zeros())
}

/// The backward sweep over the n = `model.dof()` joints, on forces held as columns:
/// τ_i = S_iᵀ f_i and f_λ(i) += X_i f_i.
#[inline(always)]
fn backward<T: Scalar>(
    model: &TreeModel<T>,
    n: usize,
    x: &[Transform<T>],
    f: &mut Columns<'_, T>,
    tau: &mut [T],
) {
    let joints = &model.joints[..n];
    for i in (0..n).rev() {
        let j = &joints[i];
        let fi = f.force(i);
        tau[i] = j.project(&fi);
        if let Some(p) = j.parent {
            let fp = x[i].act_force(&fi);
            f.add_force(p, &fp);
        }
    }
}

/// The fused passivity torque `τ = M(q) a_r + C(q, v) v_r + g(q)` of the control law (8), with
/// the Christoffel-consistent C, in one O(n) pass (see the [module docs](self) for the
/// derivation).
///
/// Equals [`rnea`] when `v_r = v` and `a_r = a`; equals [`gravity`] when `v = v_r = a_r = 0`.
///
/// # Panics
/// If a slice is shorter than `model.dof()` or the workspace is too small.
// Always inlined: `super::wide` compiles it a second time, with AVX2.
#[inline(always)]
pub fn passivity_torque<T: Scalar>(
    model: &TreeModel<T>,
    ws: &mut TreeWorkspace<T>,
    q: &[T],
    v: &[T],
    v_r: &[T],
    a_r: &[T],
    tau: &mut [T],
) {
    // obligation: M.christoffel
    passivity_torque_with_count(model, ws, model.joints.len(), q, v, v_r, a_r, tau);
}

/// [`passivity_torque`], with the joint count n = `model.dof()` given (checked in debug
/// builds): a caller that has it as a literal gets the loops over the bodies unrolled
/// (`super::wide`, for one and two joints).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn passivity_torque_with_count<T: Scalar>(
    model: &TreeModel<T>,
    ws: &mut TreeWorkspace<T>,
    n: usize,
    q: &[T],
    v: &[T],
    v_r: &[T],
    a_r: &[T],
    tau: &mut [T],
) {
    // obligation: M.christoffel (C(q,x)y = C(q,y)x and C(q,v)v = h make C v_r the polarization)
    debug_assert_eq!(n, model.joints.len());
    let h = half::<T>();
    let a0 = base_acceleration(model);
    let joints = &model.joints[..n];
    joint_sin_cos(q, &mut ws.sin[..n], &mut ws.cos[..n]);
    // v_i, w_i, a_i and f_i as columns over the bodies, each n long.
    let [cv, cw, ca, cf] = &mut ws.columns;
    let (mut cv, mut cw, mut ca) = (cv.columns_mut(n), cw.columns_mut(n), ca.columns_mut(n));
    for i in 0..n {
        let j = &joints[i];
        let x = j.transform_with(q[i], ws.sin[i], ws.cos[i]);
        let (qd, qrd) = (v[i], v_r[i]);
        let (vp, wp, ap) = match j.parent {
            Some(p) => (
                x.inv_act_motion(&cv.motion(p)),
                x.inv_act_motion(&cw.motion(p)),
                x.inv_act_motion(&ca.motion(p)),
            ),
            None => (Motion::zero(), Motion::zero(), x.inv_act_motion(&a0)),
        };
        let vi = j.add_motion(vp, qd);
        let wi = j.add_motion(wp, qrd);
        // ½(v_i × S q̇r + w_i × S q̇) = (½(q̇r v_i + q̇ w_i)) × S.
        let ai = j.add_motion(ap, a_r[i]) + j.cross_subspace(&((vi * qrd + wi * qd) * h));
        ws.x[i] = x;
        cv.set_motion(i, &vi);
        cw.set_motion(i, &wi);
        ca.set_motion(i, &ai);
    }
    // f_i = I_i a_i + ½(v_i ×* I_i w_i + w_i ×* I_i v_i) depends on body i alone: over the
    // bodies in chunks (one vector operation for four), outside the recursion.
    let mut cf = cf.columns_mut(n);
    passivity_forces::<T, WIDE>(joints, &model.inertias, [&cv, &cw, &ca], h, &mut cf);
    backward(model, n, &ws.x, &mut cf, tau);
}

/// Inverse dynamics by the recursive Newton–Euler algorithm (RNEA):
/// `τ = M(q) a + C(q, v) v + g(q)`, O(n).
///
/// Equals [`passivity_torque`] with `v_r = v`, `a_r = a`.
///
/// # Panics
/// If a slice is shorter than `model.dof()` or the workspace is too small.
// Always inlined: `super::wide` compiles it a second time, with AVX2.
#[inline(always)]
pub fn rnea<T: Scalar>(
    model: &TreeModel<T>,
    ws: &mut TreeWorkspace<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    tau: &mut [T],
) {
    let a0 = base_acceleration(model);
    let n = model.joints.len();
    joint_sin_cos(q, &mut ws.sin[..n], &mut ws.cos[..n]);
    // v_i, a_i and f_i as columns over the bodies, each n long (as in `passivity_torque`).
    let [cv, _, ca, cf] = &mut ws.columns;
    let (mut cv, mut ca) = (cv.columns_mut(n), ca.columns_mut(n));
    for i in 0..n {
        let j = &model.joints[i];
        let x = j.transform_with(q[i], ws.sin[i], ws.cos[i]);
        let qd = v[i];
        let (vp, ap) = match j.parent {
            Some(p) => (
                x.inv_act_motion(&cv.motion(p)),
                x.inv_act_motion(&ca.motion(p)),
            ),
            None => (Motion::zero(), x.inv_act_motion(&a0)),
        };
        let vi = j.add_motion(vp, qd);
        // v_i × S q̇ = (q̇ v_i) × S.
        let ai = j.add_motion(ap, a[i]) + j.cross_subspace(&(vi * qd));
        ws.x[i] = x;
        cv.set_motion(i, &vi);
        ca.set_motion(i, &ai);
    }
    // f_i = I_i a_i + v_i ×* I_i v_i, over the bodies in chunks.
    let mut cf = cf.columns_mut(n);
    rnea_forces::<T, WIDE>(&model.joints, &model.inertias, [&cv, &ca], &mut cf);
    backward(model, n, &ws.x, &mut cf, tau);
}

/// The gravity torque `g(q)` (the RNEA with v = a = 0), O(n).
///
/// # Panics
/// If a slice is shorter than `model.dof()` or the workspace is too small.
pub fn gravity<T: Scalar>(model: &TreeModel<T>, ws: &mut TreeWorkspace<T>, q: &[T], g: &mut [T]) {
    let a0 = base_acceleration(model);
    let n = model.joints.len();
    joint_sin_cos(q, &mut ws.sin[..n], &mut ws.cos[..n]);
    let [_, _, ca, cf] = &mut ws.columns;
    let (mut ca, mut cf) = (ca.columns_mut(n), cf.columns_mut(n));
    for i in 0..n {
        let j = &model.joints[i];
        let x = j.transform_with(q[i], ws.sin[i], ws.cos[i]);
        let ai = match j.parent {
            Some(p) => x.inv_act_motion(&ca.motion(p)),
            None => x.inv_act_motion(&a0),
        };
        ws.x[i] = x;
        ca.set_motion(i, &ai);
        cf.set_force(i, &j.inertia.mul_motion(&ai));
    }
    backward(model, n, &ws.x, &mut cf, g);
}

/// The mass matrix `M(q)` by the composite-rigid-body algorithm (CRBA), O(n·depth); both
/// triangles are written.
///
/// In body frames: the composite inertia `I^c_i` of the subtree of `i` (accumulated children
/// first, `I^c_λ(i) += X_i I^c_i`) gives the force `F = I^c_i S_i`, carried up to each ancestor
/// `j` (`F ← X F`), where `M_ji = S_jᵀ F`; the other pairs are 0. (A base-frame variant, as in
/// Pinocchio, measured no faster here.)
///
/// # Panics
/// If `q` is shorter than `model.dof()`, `mass` is not `dof × dof`, or the workspace is too
/// small.
// obligation: M.spd
// Always inlined: `super::wide` compiles it a second time, with AVX2.
#[inline(always)]
pub fn crba<T: Scalar>(
    model: &TreeModel<T>,
    ws: &mut TreeWorkspace<T>,
    q: &[T],
    mass: &mut DMatrix<T>,
) {
    let n = model.joints.len();
    joint_sin_cos(q, &mut ws.sin[..n], &mut ws.cos[..n]);
    let angles = q.iter().zip(&ws.sin).zip(&ws.cos);
    for (((x, ic), j), ((&qi, &s), &co)) in
        ws.x.iter_mut()
            .zip(ws.ic.iter_mut())
            .zip(&model.joints)
            .zip(angles)
    {
        *ic = j.inertia;
        *x = j.transform_with(qi, s, co);
    }
    // Every entry is written: the structural zeros here, the rest below.
    for &(i, k) in &model.unrelated {
        mass[(i, k)] = T::zero();
        mass[(k, i)] = T::zero();
    }
    let n = model.joints.len();
    for i in (0..n).rev() {
        let j = &model.joints[i];
        let mut f = j.inertia_subspace(&ws.ic[i]);
        mass[(i, i)] = j.project(&f);
        let mut k = i;
        while let Some(p) = model.joints[k].parent {
            f = ws.x[k].act_force(&f);
            k = p;
            let mki = model.joints[k].project(&f);
            mass[(k, i)] = mki;
            mass[(i, k)] = mki;
        }
        if let Some(p) = j.parent {
            let moved = ws.x[i].act_inertia(&ws.ic[i]);
            ws.ic[p] += moved;
        }
    }
}

/// The Christoffel-consistent Coriolis matrix `C(q, v)`, O(n²): column `k` is the polarized
/// pass of [`passivity_torque`] with `v_r = e_k`, `a_r = 0` and no gravity, so that
/// `C(q, v) v_r` equals the velocity part of [`passivity_torque`], `C(q, v) v = h(q, v)`, and
/// `Ṁ = C + Cᵀ`.
///
/// # Panics
/// If a slice is shorter than `model.dof()`, `coriolis` is not `dof × dof`, or the workspace is
/// too small.
// obligation: M.passivity
// obligation: M.skew
pub fn coriolis_matrix<T: Scalar>(
    model: &TreeModel<T>,
    ws: &mut TreeWorkspace<T>,
    q: &[T],
    v: &[T],
    coriolis: &mut DMatrix<T>,
) {
    // obligation: M.christoffel (column k is C(q, v) e_k = B(v, e_k))
    let h = half::<T>();
    let n = model.joints.len();
    // Kinematics from v, once.
    joint_sin_cos(q, &mut ws.sin[..n], &mut ws.cos[..n]);
    for i in 0..n {
        let j = &model.joints[i];
        let x = j.transform_with(q[i], ws.sin[i], ws.cos[i]);
        let vp = match j.parent {
            Some(p) => x.inv_act_motion(&ws.v[p]),
            None => Motion::zero(),
        };
        ws.v[i] = j.add_motion(vp, v[i]);
        ws.x[i] = x;
    }
    for k in 0..n {
        // Column k: w = velocities of v_r = e_k. Only the subtree of k (indices ≥ k) moves,
        // accelerates or carries its own force; the rest of the column comes from the forces
        // the subtree transmits up to the ancestors of k.
        for i in k..n {
            let j = &model.joints[i];
            let parent_in = matches!(j.parent, Some(p) if p >= k && ws.in_subtree[p]);
            let inside = i == k || parent_in;
            ws.in_subtree[i] = inside;
            if !inside {
                ws.f[i] = Force::zero();
                coriolis[(i, k)] = T::zero();
                continue;
            }
            let x = &ws.x[i];
            let vi = ws.v[i];
            let (wi, ai) = match j.parent {
                // Below k in its subtree: q̇r_i = 0.
                Some(p) if parent_in => {
                    let wi = x.inv_act_motion(&ws.w[p]);
                    let ai = x.inv_act_motion(&ws.a[p]) + j.cross_subspace(&(wi * (v[i] * h)));
                    (wi, ai)
                }
                // k itself (its parent is outside the subtree: w_p = a_p = 0) with q̇r_k = 1:
                // w_k = S_k and a_k = ½(v_k × S_k + q̇_k S_k × S_k) = ½ v_k × S_k.
                _ => (j.subspace(), j.cross_subspace(&(vi * h))),
            };
            let inertia = &j.inertia;
            ws.f[i] = inertia.mul_motion(&ai)
                + (vi.cross_force(&inertia.mul_motion(&wi))
                    + wi.cross_force(&inertia.mul_motion(&vi)))
                    * h;
            ws.w[i] = wi;
            ws.a[i] = ai;
        }
        // Backward over the subtree (children before parents) ...
        for i in (k + 1..n).rev() {
            if !ws.in_subtree[i] {
                continue;
            }
            let j = &model.joints[i];
            let fi = ws.f[i];
            coriolis[(i, k)] = j.project(&fi);
            if let Some(p) = j.parent {
                let fp = ws.x[i].act_force(&fi);
                ws.f[p] += fp;
            }
        }
        // ... then up the ancestors of k; the other bodies before k get zero.
        for i in 0..k {
            coriolis[(i, k)] = T::zero();
        }
        let mut f = ws.f[k];
        coriolis[(k, k)] = model.joints[k].project(&f);
        let mut i = k;
        while let Some(p) = model.joints[i].parent {
            f = ws.x[i].act_force(&f);
            i = p;
            coriolis[(i, k)] = model.joints[i].project(&f);
        }
    }
}

/// Forward dynamics by the articulated-body algorithm (ABA), O(n): the acceleration `a` with
/// `M(q) a + C(q, v) v + g(q) = τ`, i.e. the inverse of [`rnea`] in its last argument.
///
/// # Panics
/// If a slice is shorter than `model.dof()` or the workspace is too small. A body whose
/// articulated inertia about its joint vanishes (a joint moving no mass) gives non-finite
/// accelerations; M is then singular.
// Always inlined: `super::wide` compiles it a second time, with AVX2.
#[inline(always)]
pub fn aba<T: Scalar>(
    model: &TreeModel<T>,
    ws: &mut TreeWorkspace<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    a: &mut [T],
) {
    let n = model.joints.len();
    // Pass 1: velocities, bias accelerations c_i (in ws.a), articulated inertias and bias
    // forces p_i (in ws.f).
    joint_sin_cos(q, &mut ws.sin[..n], &mut ws.cos[..n]);
    for i in 0..n {
        let j = &model.joints[i];
        let x = j.transform_with(q[i], ws.sin[i], ws.cos[i]);
        let vp = match j.parent {
            Some(p) => x.inv_act_motion(&ws.v[p]),
            None => Motion::zero(),
        };
        let vi = j.add_motion(vp, v[i]);
        ws.x[i] = x;
        ws.v[i] = vi;
        ws.a[i] = j.cross_subspace(&(vi * v[i]));
        ws.ia[i] = ArticulatedInertia::from_rigid(&j.inertia);
        ws.f[i] = vi.cross_force(&j.inertia.mul_motion(&vi));
    }
    // Pass 2: articulated inertias, children first.
    for i in (0..n).rev() {
        let j = &model.joints[i];
        let u = ws.ia[i].mul_motion(&j.subspace());
        // obligation: M.spd (D_i = S_iᵀ IA_i S_i > 0 when M is positive definite)
        let inv_d = T::one() / j.project(&u);
        let ui = tau[i] - j.project(&ws.f[i]);
        ws.u[i] = u;
        ws.inv_d[i] = inv_d;
        ws.uu[i] = ui;
        if let Some(p) = j.parent {
            let mut ia = ws.ia[i];
            ia.sub_rank_one(&u, inv_d);
            let pa = ws.f[i] + ia.mul_motion(&ws.a[i]) + u * (ui * inv_d);
            let x = &ws.x[i];
            let ia_p = ia.act(x);
            let pa_p = x.act_force(&pa);
            ws.ia[p] += ia_p;
            ws.f[p] += pa_p;
        }
    }
    // Pass 3: accelerations, parents first.
    let a0 = base_acceleration(model);
    for i in 0..n {
        let j = &model.joints[i];
        let x = &ws.x[i];
        let ap = match j.parent {
            Some(p) => x.inv_act_motion(&ws.a[p]),
            None => x.inv_act_motion(&a0),
        } + ws.a[i];
        let qdd = (ws.uu[i] - ap.dot(&ws.u[i])) * ws.inv_d[i];
        a[i] = qdd;
        ws.a[i] = j.add_motion(ap, qdd);
    }
}
