//! Property tests of the tree algorithms on random kinematic trees (1..=12 joints, random
//! parents, revolute and prismatic joints with arbitrary or coordinate axes, random placements,
//! masses and physically consistent inertias: positive definite, principal moments satisfying
//! the triangle inequality), drawn by the public strategy
//! `ava_control::verification::strategies::kinematic_tree`. Seeded: the runs are deterministic.
//!
//! Tolerances are written next to each check, relative to the size of the numbers compared
//! (`scale` below is max(1, the largest magnitude among the quantities involved)).

mod common;

use ava_control::dynamics::spatial::{Motion, Scalar, rotation_axis_angle};
use ava_control::dynamics::{JointKind, TreeModel, algorithms, spatial::Transform};
use ava_control::model::eigen_bounds;
use ava_control::model::{ForwardDynamics, RobotModel};
use ava_control::verification::strategies::kinematic_tree;
use nalgebra::{DMatrix, Vector3};
use num_dual::Dual64;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestRunner};
use std::ops::RangeInclusive;

/// A random state (q, v, and two more vectors) for `n` joints: q and the last vector in
/// [−2, 2], the middle two in [−1.5, 1.5].
fn state(n: usize) -> impl Strategy<Value = [Vec<f64>; 4]> {
    (
        prop::collection::vec(-2.0f64..2.0, n),
        prop::collection::vec(-1.5f64..1.5, n),
        prop::collection::vec(-1.5f64..1.5, n),
        prop::collection::vec(-2.0f64..2.0, n),
    )
        .prop_map(|(a, b, c, d)| [a, b, c, d])
}

/// A random tree (the public `kinematic_tree` strategy) with `dof` joints and a random state.
fn tree_and_state(dof: RangeInclusive<usize>) -> impl Strategy<Value = (TreeModel, [Vec<f64>; 4])> {
    kinematic_tree(dof).prop_flat_map(|model| {
        let n = model.dof();
        (Just(model), state(n))
    })
}

/// The tree and state that a runner seeded with `seed` draws first, with exactly `n` joints.
fn fixed_case(seed: u64, n: usize) -> (TreeModel, [Vec<f64>; 4]) {
    let mut runner = TestRunner::new(Config {
        rng_seed: RngSeed::Fixed(seed),
        ..config(1)
    });
    tree_and_state(n..=n)
        .new_tree(&mut runner)
        .expect("a tree strategy never rejects")
        .current()
}

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x00A7_A0D7),
        failure_persistence: None,
        ..Config::default()
    }
}

/// M(q), into a matrix first filled with NaN, so that an entry the CRBA fails to write shows.
fn mass(model: &TreeModel, q: &[f64]) -> DMatrix<f64> {
    let n = model.dof();
    let mut ws = model.workspace();
    let mut m = DMatrix::from_element(n, n, f64::NAN);
    model.mass_matrix(&mut ws, q, &mut m).unwrap();
    m
}

/// C(q, v), into a matrix first filled with NaN (every entry must be written).
fn coriolis(model: &TreeModel, q: &[f64], v: &[f64]) -> DMatrix<f64> {
    let n = model.dof();
    let mut ws = model.workspace();
    let mut c = DMatrix::from_element(n, n, f64::NAN);
    model.coriolis_matrix(&mut ws, q, v, &mut c).unwrap();
    c
}

/// Ṁ(q, v) = d/dt M(q + t v) at t = 0, exactly, by running the CRBA over dual numbers.
fn mass_dot(model: &TreeModel, q: &[f64], v: &[f64]) -> DMatrix<f64> {
    let n = model.dof();
    let dual = model.cast::<Dual64>();
    let mut ws = dual.new_workspace();
    let qd: Vec<Dual64> = q
        .iter()
        .zip(v)
        .map(|(&x, &dx)| Dual64::new(x, dx))
        .collect();
    let mut m = DMatrix::from_element(n, n, Dual64::from(0.0));
    algorithms::crba(&dual, &mut ws, &qd, &mut m);
    m.map(|x| x.eps)
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.amax()
}

fn scale_of(xs: &[&[f64]]) -> f64 {
    xs.iter()
        .flat_map(|x| x.iter())
        .fold(1.0_f64, |acc, x| acc.max(x.abs()))
}

/// Body placements in the base frame, computed here from the public joint data (independent of
/// the algorithms' recursions): ⁰X_i = ⁰X_λ(i) ∘ X_placement,i ∘ X_J(q_i).
fn world_placements<T: Scalar>(model: &TreeModel<T>, q: &[T]) -> Vec<Transform<T>> {
    let mut out: Vec<Transform<T>> = Vec::with_capacity(q.len());
    for (j, &qi) in model.joints().iter().zip(q) {
        let joint = match j.kind() {
            JointKind::Revolute => {
                Transform::new(rotation_axis_angle(&j.axis(), qi), Vector3::zeros())
            }
            JointKind::Prismatic => Transform::from_translation(j.axis() * qi),
        };
        let local = j.placement().compose(&joint);
        out.push(match j.parent() {
            Some(p) => out[p].compose(&local),
            None => local,
        });
    }
    out
}

/// Potential energy U(q) = −Σ m_i g·c_i (c_i the centre of mass in the base frame).
fn potential_energy<T: Scalar>(model: &TreeModel<T>, q: &[T]) -> T {
    let g = model.gravity_vector();
    world_placements(model, q)
        .iter()
        .zip(model.joints())
        .map(|(x, j)| {
            let i = j.inertia();
            // m c = h, in the base frame: R h + m p.
            -g.dot(&(x.rotation * i.first_moment + x.translation * i.mass))
        })
        .fold(T::zero(), |a, b| a + b)
}

/// Kinetic energy ½ Σ v_iᵀ I_i v_i with the body velocities computed here in the base frame:
/// the twist of body i is the sum over its ancestors k (and itself) of ⁰X_k S_k q̇_k.
fn kinetic_energy(model: &TreeModel, q: &[f64], v: &[f64]) -> f64 {
    let x = world_placements(model, q);
    let joints = model.joints();
    let mut twist: Vec<Motion<f64>> = Vec::with_capacity(q.len());
    let mut energy = 0.0;
    for (i, j) in joints.iter().enumerate() {
        let s = match j.kind() {
            JointKind::Revolute => Motion::new(Vector3::zeros(), j.axis() * v[i]),
            JointKind::Prismatic => Motion::new(j.axis() * v[i], Vector3::zeros()),
        };
        let own = x[i].act_motion(&s);
        let t = match j.parent() {
            Some(p) => twist[p] + own,
            None => own,
        };
        twist.push(t);
        let body = x[i].inv_act_motion(&t);
        energy += 0.5 * body.dot(&j.inertia().mul_motion(&body));
    }
    energy
}

fn tree_strategy() -> impl Strategy<Value = (TreeModel, [Vec<f64>; 4])> {
    tree_and_state(1..=12)
}

proptest! {
    #![proptest_config(config(256))]

    /// `M.spd`: M(q) is symmetric (both triangles written from one value) and
    /// positive definite (Cholesky succeeds; smallest eigenvalue > 0).
    #[test]
    fn mass_matrix_is_symmetric_positive_definite((model, [q, ..]) in tree_strategy()) {
        let m = mass(&model, &q);
        prop_assert!(m.iter().all(|x| x.is_finite()), "an entry of M was not written: {m}");
        prop_assert_eq!(&m, &m.transpose());
        prop_assert!(m.clone().cholesky().is_some(), "Cholesky failed: {m}");
        prop_assert!(eigen_bounds(&m).min > 0.0);
    }

    /// M is the kinetic-energy matrix: ½ q̇ᵀ M q̇ = ½ Σ v_iᵀ I_i v_i, with the body velocities
    /// computed independently in the test. Tolerance 1e-12 · max(1, T).
    #[test]
    fn mass_matrix_gives_kinetic_energy((model, [q, v, ..]) in tree_strategy()) {
        let m = mass(&model, &q);
        let vv = nalgebra::DVector::from_column_slice(&v);
        let quad = 0.5 * (vv.transpose() * &m * &vv)[(0, 0)];
        let energy = kinetic_energy(&model, &q, &v);
        prop_assert!((quad - energy).abs() <= 1e-12 * energy.abs().max(1.0),
            "½ q̇ᵀMq̇ = {quad}, Σ ½ vᵀIv = {energy}");
    }

    /// g(q) = ∂U/∂q, the potential energy U computed independently in the test and
    /// differentiated exactly by dual numbers. Tolerance 1e-12 · max(1, |g|).
    #[test]
    fn gravity_is_gradient_of_potential_energy((model, [q, ..]) in tree_strategy()) {
        let n = model.dof();
        let mut ws = model.workspace();
        let mut g = vec![0.0; n];
        model.gravity(&mut ws, &q, &mut g).unwrap();
        let dual = model.cast::<Dual64>();
        let scale = scale_of(&[&g]);
        for (k, &gk) in g.iter().enumerate() {
            let qd: Vec<Dual64> = q
                .iter()
                .enumerate()
                .map(|(i, &x)| Dual64::new(x, if i == k { 1.0 } else { 0.0 }))
                .collect();
            let du = potential_energy(&dual, &qd).eps;
            prop_assert!((gk - du).abs() <= 1e-12 * scale, "joint {k}: g = {gk}, ∂U = {du}");
        }
    }

    /// `M.eigen-bounds`: λ_m |x|² ≤ xᵀ M x ≤ λ_M |x|² for random x, with
    /// 0 < λ_m ≤ λ_M (tolerance 1e-12 · λ_M |x|² for the rounding of the quadratic form).
    #[test]
    fn eigen_bounds_bound_the_quadratic_form((model, [q, x, y, _]) in tree_strategy()) {
        let mut ws = model.workspace();
        let bounds = model.mass_eigen_bounds(&mut ws, &q).unwrap();
        prop_assert!(0.0 < bounds.min && bounds.min <= bounds.max);
        let m = mass(&model, &q);
        for z in [&x, &y] {
            let z = nalgebra::DVector::from_column_slice(z);
            let quad = (z.transpose() * &m * &z)[(0, 0)];
            let zz = z.norm_squared();
            let tol = 1e-12 * bounds.max * zz;
            prop_assert!(bounds.min * zz <= quad + tol, "{} > {}", bounds.min * zz, quad);
            prop_assert!(quad <= bounds.max * zz + tol, "{} > {}", quad, bounds.max * zz);
        }
    }

    /// `M.passivity`: Ṁ = C + Cᵀ, with Ṁ taken exactly by dual numbers (CRBA at
    /// q + ε v). Tolerance 1e-12 · max(1, max|Ṁ|, max|C|) entrywise.
    #[test]
    fn mass_derivative_is_c_plus_c_transpose((model, [q, v, ..]) in tree_strategy()) {
        let md = mass_dot(&model, &q, &v);
        let c = coriolis(&model, &q, &v);
        prop_assert!(c.iter().all(|x| x.is_finite()), "an entry of C was not written: {c}");
        let residual = &md - (&c + c.transpose());
        let scale = 1f64.max(max_abs(&md)).max(max_abs(&c));
        prop_assert!(max_abs(&residual) <= 1e-12 * scale,
            "max |Ṁ − C − Cᵀ| = {:e}, scale {scale}", max_abs(&residual));
    }

    /// `M.skew`: sᵀ(Ṁ − 2C)s = 0 for random s (Ṁ exact by dual numbers).
    /// Tolerance 1e-12 · max(1, max|Ṁ|, max|C|) · |s|².
    #[test]
    fn mass_derivative_minus_twice_c_is_skew((model, [q, v, s, _]) in tree_strategy()) {
        let md = mass_dot(&model, &q, &v);
        let c = coriolis(&model, &q, &v);
        let s = nalgebra::DVector::from_column_slice(&s);
        let form = (s.transpose() * (&md - &c * 2.0) * &s)[(0, 0)];
        let scale = 1f64.max(max_abs(&md)).max(max_abs(&c));
        prop_assert!(form.abs() <= 1e-12 * scale * s.norm_squared(), "sᵀ(Ṁ−2C)s = {form:e}");
    }

    /// `M.christoffel`: C(q, x) y = C(q, y) x and C(q, v) v = RNEA(q, v, 0) − g(q).
    /// Tolerance 1e-12 · max(1, the largest |entry| of the vectors compared) per entry.
    #[test]
    fn coriolis_is_christoffel((model, [q, x, y, _]) in tree_strategy()) {
        let n = model.dof();
        let cx = coriolis(&model, &q, &x);
        let cy = coriolis(&model, &q, &y);
        let cxy = &cx * nalgebra::DVector::from_column_slice(&y);
        let cyx = &cy * nalgebra::DVector::from_column_slice(&x);
        let scale = scale_of(&[cxy.as_slice(), cyx.as_slice()]);
        prop_assert!((&cxy - &cyx).amax() <= 1e-12 * scale, "C(x)y − C(y)x = {:e}", (&cxy - &cyx).amax());

        let mut ws = model.workspace();
        let zero = vec![0.0; n];
        let mut h = vec![0.0; n];
        let mut g = vec![0.0; n];
        model.inverse_dynamics(&mut ws, &q, &x, &zero, &mut h).unwrap();
        model.gravity(&mut ws, &q, &mut g).unwrap();
        let cxx = &cx * nalgebra::DVector::from_column_slice(&x);
        let scale = scale_of(&[&h, &g, cxx.as_slice()]);
        for k in 0..n {
            prop_assert!((cxx[k] - (h[k] - g[k])).abs() <= 1e-12 * scale,
                "C(q,v)v − h at {k}: {:e}", cxx[k] - (h[k] - g[k]));
        }
    }

    /// `M.christoffel`: C is built from the Christoffel symbols of M:
    /// C_ij = Σ_k Γ_ijk v_k, Γ_ijk = ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i), with each ∂M/∂q_k
    /// exact by dual numbers (CRBA at q + ε e_k). Tolerance 1e-12 · max(1, max|C|, max|∂M|·|v|).
    #[test]
    fn coriolis_equals_christoffel_symbols_of_mass_matrix((model, [q, v, ..]) in tree_strategy()) {
        let n = model.dof();
        let dm: Vec<DMatrix<f64>> = (0..n)
            .map(|k| {
                let mut e = vec![0.0; n];
                e[k] = 1.0;
                mass_dot(&model, &q, &e)
            })
            .collect();
        let expected = DMatrix::from_fn(n, n, |i, j| {
            (0..n)
                .map(|k| 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * v[k])
                .sum::<f64>()
        });
        let c = coriolis(&model, &q, &v);
        let dm_max = dm.iter().map(max_abs).fold(0.0, f64::max);
        let v_max = v.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        let scale = 1f64.max(max_abs(&c)).max(dm_max * v_max * n as f64);
        prop_assert!((&c - &expected).amax() <= 1e-12 * scale,
            "max |C − Σ Γ v| = {:e}, scale {scale}", (&c - &expected).amax());
    }

    /// `M.christoffel` (its consequence C(q, v) v_r = B(v, v_r), the polarization
    /// the fused pass computes) — the fused pass equals M a_r + C v_r + g from the matrices (tolerance
    /// 1e-13 · max(1, |terms|)), and equals the RNEA exactly when v_r = v, a_r = a (the
    /// symmetrized products ½(x + x) are exact in floating point). The trait's default
    /// matrix path, run in the tree's workspace, agrees to the same tolerance.
    #[test]
    fn fused_passivity_torque_equals_matrix_path((model, [q, v, v_r, a_r]) in tree_strategy()) {
        let n = model.dof();
        let mut ws = model.workspace();
        let mut fused = vec![0.0; n];
        model.passivity_torque(&mut ws, &q, &v, &v_r, &a_r, &mut fused).unwrap();
        let m = mass(&model, &q);
        let c = coriolis(&model, &q, &v);
        let mut g = vec![0.0; n];
        model.gravity(&mut ws, &q, &mut g).unwrap();
        let mar = &m * nalgebra::DVector::from_column_slice(&a_r);
        let cvr = &c * nalgebra::DVector::from_column_slice(&v_r);
        let scale = scale_of(&[mar.as_slice(), cvr.as_slice(), &g, &fused]);
        for k in 0..n {
            let expected = mar[k] + cvr[k] + g[k];
            prop_assert!((fused[k] - expected).abs() <= 1e-13 * scale,
                "joint {k}: fused {} vs matrices {expected}", fused[k]);
        }
        // The library's matrix path (the reference for models without a fused recursion).
        let plain = ava_control::model::MatrixPath(model.clone());
        let mut by_matrices = vec![0.0; n];
        plain
            .passivity_torque(&mut plain.workspace(), &q, &v, &v_r, &a_r, &mut by_matrices)
            .unwrap();
        for k in 0..n {
            prop_assert!((fused[k] - by_matrices[k]).abs() <= 1e-13 * scale,
                "joint {k}: fused {} vs the matrix path {}", fused[k], by_matrices[k]);
        }
        let mut tau = vec![0.0; n];
        model.inverse_dynamics(&mut ws, &q, &v, &a_r, &mut tau).unwrap();
        model.passivity_torque(&mut ws, &q, &v, &v, &a_r, &mut fused).unwrap();
        prop_assert_eq!(&fused, &tau);
    }

    /// `MatrixPath` (the reference for models without a fused recursion) gives its inner
    /// model's M, C, g and forward dynamics, bit for bit, into buffers that start as NaN (so a
    /// method that wrote nothing would show).
    #[test]
    fn the_matrix_path_delegates_the_dynamics((model, [q, v, tau, _]) in tree_strategy()) {
        let n = model.dof();
        let path = ava_control::model::MatrixPath(model.clone());
        let (mut ws, mut pws) = (model.workspace(), path.workspace());
        let nan = || DMatrix::from_element(n, n, f64::NAN);
        let (mut m, mut pm, mut c, mut pc) = (nan(), nan(), nan(), nan());
        model.mass_matrix(&mut ws, &q, &mut m).unwrap();
        path.mass_matrix(&mut pws, &q, &mut pm).unwrap();
        prop_assert_eq!(&pm, &m);
        model.coriolis_matrix(&mut ws, &q, &v, &mut c).unwrap();
        path.coriolis_matrix(&mut pws, &q, &v, &mut pc).unwrap();
        prop_assert_eq!(&pc, &c);
        let (mut g, mut pg) = (vec![f64::NAN; n], vec![f64::NAN; n]);
        RobotModel::gravity(&model, &mut ws, &q, &mut g).unwrap();
        RobotModel::gravity(&path, &mut pws, &q, &mut pg).unwrap();
        prop_assert_eq!(&pg, &g);
        let (mut a, mut pa) = (vec![f64::NAN; n], vec![f64::NAN; n]);
        ForwardDynamics::do_forward_dynamics(&model, &mut ws, &q, &v, &tau, &mut a);
        ForwardDynamics::do_forward_dynamics(&path, &mut pws, &q, &v, &tau, &mut pa);
        prop_assert_eq!(&pa, &a);
    }

    /// ABA inverts the RNEA: a = ABA(q, v, RNEA(q, v, a)), through the checked entry and
    /// through `ForwardDynamics`, the kernel the simulator's plants call. Tolerance
    /// 1e-9 · max(1, |a|) · (λ_M / λ_m): the error of solving with M grows with its condition
    /// number.
    #[test]
    fn aba_inverts_rnea((model, [q, v, a, _]) in tree_strategy()) {
        let n = model.dof();
        let mut ws = model.workspace();
        let mut tau = vec![0.0; n];
        model.inverse_dynamics(&mut ws, &q, &v, &a, &mut tau).unwrap();
        let mut a2 = vec![0.0; n];
        model.forward_dynamics(&mut ws, &q, &v, &tau, &mut a2).unwrap();
        // The plants call the trait's kernel: the same ABA, bit for bit.
        let mut a3 = vec![f64::NAN; n];
        ForwardDynamics::do_forward_dynamics(&model, &mut ws, &q, &v, &tau, &mut a3);
        prop_assert_eq!(&a3, &a2);
        let bounds = eigen_bounds(&mass(&model, &q));
        let kappa = bounds.max / bounds.min;
        let scale = scale_of(&[&a]);
        for k in 0..n {
            prop_assert!((a2[k] - a[k]).abs() <= 1e-13 * kappa * scale,
                "joint {k}: {} vs {} (κ = {kappa:e})", a2[k], a[k]);
        }
    }
}

/// The dual-number machinery itself: Ṁ from dual numbers agrees with a central difference
/// of M (step 1e-6, truncation error O(h²) ≈ 1e-12; tolerance 1e-7 · scale for the rounding
/// error of the difference quotient), so that the exact checks above test the right Ṁ.
#[test]
fn dual_mass_derivative_agrees_with_central_difference() {
    for (seed, n) in [(1u64, 3usize), (7, 7), (42, 12)] {
        let (model, [q, v, ..]) = fixed_case(seed, n);
        let h = 1e-6;
        let plus: Vec<f64> = q.iter().zip(&v).map(|(x, d)| x + h * d).collect();
        let minus: Vec<f64> = q.iter().zip(&v).map(|(x, d)| x - h * d).collect();
        let fd = (mass(&model, &plus) - mass(&model, &minus)) / (2.0 * h);
        let md = mass_dot(&model, &q, &v);
        let scale = 1f64.max(max_abs(&md));
        assert!(
            (&fd - &md).amax() <= 1e-7 * scale,
            "seed {seed}: |fd − dual| = {:e}",
            (&fd - &md).amax()
        );
    }
}

/// Every algorithm runs over dual numbers (the scalar is generic) and its real part equals the
/// `f64` result (tolerance 1e-14 · max(1, |x|): only the rounding of sin/cos may differ).
#[test]
fn algorithms_run_over_dual_numbers() {
    for (seed, n) in [(3u64, 5usize), (11, 12)] {
        let (model, [q, v, x, y]) = fixed_case(seed, n);
        let dual = model.cast::<Dual64>();
        let d = |z: &[f64]| -> Vec<Dual64> { z.iter().map(|&a| Dual64::new(a, 1.0)).collect() };
        let (qd, vd, xd, yd) = (d(&q), d(&v), d(&x), d(&y));
        let mut ws = model.new_workspace();
        let mut dws = dual.new_workspace();
        let close = |what: &str, a: &[f64], b: &[Dual64]| {
            for (k, (p, r)) in a.iter().zip(b).enumerate() {
                assert!(
                    (p - r.re).abs() <= 1e-14 * p.abs().max(1.0),
                    "{what}[{k}]: {p} vs {}",
                    r.re
                );
            }
        };
        let (mut out, mut dout) = (vec![0.0; n], vec![Dual64::from(0.0); n]);
        algorithms::passivity_torque(&model, &mut ws, &q, &v, &x, &y, &mut out);
        algorithms::passivity_torque(&dual, &mut dws, &qd, &vd, &xd, &yd, &mut dout);
        close("passivity_torque", &out, &dout);
        algorithms::rnea(&model, &mut ws, &q, &v, &y, &mut out);
        algorithms::rnea(&dual, &mut dws, &qd, &vd, &yd, &mut dout);
        close("rnea", &out, &dout);
        algorithms::gravity(&model, &mut ws, &q, &mut out);
        algorithms::gravity(&dual, &mut dws, &qd, &mut dout);
        close("gravity", &out, &dout);
        algorithms::aba(&model, &mut ws, &q, &v, &y, &mut out);
        algorithms::aba(&dual, &mut dws, &qd, &vd, &yd, &mut dout);
        close("aba", &out, &dout);
        let mut m = DMatrix::zeros(n, n);
        let mut dm = DMatrix::from_element(n, n, Dual64::from(0.0));
        algorithms::crba(&model, &mut ws, &q, &mut m);
        algorithms::crba(&dual, &mut dws, &qd, &mut dm);
        close("crba", m.as_slice(), dm.as_slice());
        algorithms::coriolis_matrix(&model, &mut ws, &q, &v, &mut m);
        algorithms::coriolis_matrix(&dual, &mut dws, &qd, &vd, &mut dm);
        close("coriolis", m.as_slice(), dm.as_slice());
    }
}
