//! Every value the public strategies of `ava_control::verification::strategies` generate satisfies what
//! their documentation promises. Seeded: the runs are deterministic.
//!
//! Tolerances are written next to each check.

mod common;

use ava_control::desired::Trajectory;
use ava_control::dynamics::TreeModel;
use ava_control::global::{GlobalRole, GlobalSpec, check_sector_condition};
use ava_control::model::RobotModel;
use ava_control::verification::strategies::{
    InitialCondition, constant_inertia, desired_trajectory, gain_spec, global_spec,
    initial_condition, kinematic_tree, log_uniform, spd_matrix,
};
use ava_control::{Desired, GlobalController, PerJoint, UnitingController};
use common::config;
use nalgebra::DMatrix;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::TestRunner;
use proptest::test_runner::{Config, RngSeed};
use std::f64::consts::PI;

/// Draws `count` values of `strategy` from a fixed-seed runner.
fn draw<S: Strategy>(strategy: &S, count: usize, seed: u64) -> Vec<S::Value> {
    let mut runner = TestRunner::new(config(1, seed));
    (0..count)
        .map(|_| strategy.new_tree(&mut runner).unwrap().current())
        .collect()
}

/// The eigenvalues of a symmetric matrix, ascending.
fn eigenvalues(m: &DMatrix<f64>) -> Vec<f64> {
    let mut l: Vec<f64> = m
        .clone()
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .copied()
        .collect();
    l.sort_by(f64::total_cmp);
    l
}

/// Checks that `m` is symmetric and positive definite (Cholesky succeeds, the smallest
/// eigenvalue is positive) with condition number ≤ `bound` up to a relative 1e-9 (the
/// eigenvalues of the product Q diag(λ) Qᵀ carry a relative rounding error of about n·ε·κ,
/// at most 1e-10 at κ = 1e4).
fn check_spd(m: &DMatrix<f64>, bound: f64) -> Result<(), TestCaseError> {
    prop_assert!(m.iter().all(|x| x.is_finite()));
    prop_assert_eq!(m, &m.transpose(), "not symmetric");
    prop_assert!(m.clone().cholesky().is_some(), "Cholesky fails on {}", m);
    let l = eigenvalues(m);
    let (lo, hi) = (l[0], l[l.len() - 1]);
    prop_assert!(lo > 0.0, "smallest eigenvalue {lo:e}");
    prop_assert!(
        hi / lo <= bound * (1.0 + 1e-9),
        "condition {:e} > bound {bound:e}",
        hi / lo
    );
    Ok(())
}

fn values(p: &PerJoint, n: usize) -> Vec<f64> {
    match p {
        PerJoint::All(v) => vec![*v; n],
        PerJoint::Each(v) => v.clone(),
    }
}

fn in_range(xs: &[f64], lo: f64, hi: f64) -> bool {
    xs.iter().all(|x| (lo..=hi).contains(x))
}

fn tree_and_q() -> impl Strategy<Value = (TreeModel, Vec<f64>)> {
    kinematic_tree(1..=12).prop_flat_map(|tree| {
        let n = tree.dof();
        (Just(tree), prop::collection::vec(-PI..PI, n))
    })
}

proptest! {
    #![proptest_config(config(128, 0x5757_0001))]

    /// Trees build with 1..=12 joints, unit axes, masses in range, rotational inertias positive
    /// definite with principal moments meeting the triangle inequality (tolerance 1e-12 · trace),
    /// and M(q) symmetric positive definite (Cholesky) at a random q.
    #[test]
    fn kinematic_trees_are_physically_consistent((tree, q) in tree_and_q()) {
        let n = tree.dof();
        prop_assert!((1..=12).contains(&n));
        for (i, joint) in tree.joints().iter().enumerate() {
            prop_assert!(joint.parent().is_none_or(|p| p < i), "joint {i}: parent after it");
            prop_assert!((joint.axis().norm() - 1.0).abs() <= 1e-12, "joint {i}: axis not unit");
            let inertia = joint.inertia();
            prop_assert!((0.3..=3.0).contains(&inertia.mass), "joint {i}: mass {}", inertia.mass);
            let i_com = inertia.rotational_about_com();
            let d = DMatrix::from_column_slice(3, 3, i_com.as_slice());
            let l = eigenvalues(&d);
            let tol = 1e-12 * i_com.trace();
            prop_assert!(l[0] > 0.0, "joint {i}: principal moments {l:?}");
            prop_assert!(l[0] + l[1] >= l[2] - tol, "joint {i}: triangle inequality fails, {l:?}");
        }
        let mut ws = tree.workspace();
        let mut m = DMatrix::from_element(n, n, f64::NAN);
        tree.mass_matrix(&mut ws, &q, &mut m).unwrap();
        prop_assert!(m.iter().all(|x| x.is_finite()));
        prop_assert_eq!(&m, &m.transpose());
        prop_assert!(m.clone().cholesky().is_some(), "M(q) not positive definite: {}", m);
    }

    /// SPD matrices and constant-inertia plants: symmetric, positive definite, condition number
    /// within the bound (1 to 1e4, including both ends); gravity torques in [−10, 10].
    #[test]
    fn spd_matrices_respect_the_condition_bound(
        (n, bound, m, plant) in (1usize..=8, prop_oneof![Just(1.0), Just(1e4), 1.0f64..1e4])
            .prop_flat_map(|(n, bound)| {
                (Just(n), Just(bound), spd_matrix(n, bound), constant_inertia(n, bound))
            })
    ) {
        prop_assert_eq!((m.nrows(), m.ncols()), (n, n));
        check_spd(&m, bound)?;
        prop_assert_eq!(plant.dof(), n);
        check_spd(plant.mass(), bound)?;
        prop_assert!(in_range(plant.gravity_torque(), -10.0, 10.0));
    }

    /// Gain specs validate (Theorem 2's inequalities hold) and lie in the documented ranges.
    #[test]
    fn gain_specs_validate((n, spec) in (1usize..=8).prop_flat_map(|n| (Just(n), gain_spec(n)))) {
        let gains = spec.validate(n);
        prop_assert!(gains.is_ok(), "{:?}", gains.unwrap_err());
        prop_assert!(in_range(&values(&spec.k1, n), 0.5, 50.0));
        prop_assert!(in_range(&values(&spec.h1, n), 0.5, 50.0));
        prop_assert!(in_range(&values(&spec.k3, n), 0.5, 20.0));
        prop_assert!(in_range(&values(&spec.h3, n), 0.5, 20.0));
        prop_assert!(in_range(&values(&spec.sigma_bar, n), 0.01, 1.0));
        prop_assert!(in_range(&values(&spec.rho_bar, n), 0.05, 5.0));
        for (k2, k3) in values(&spec.k2, n).iter().zip(values(&spec.k3, n)) {
            prop_assert!(*k2 >= 1.05 * k3 * (1.0 - 1e-15) && *k2 <= 20.0 * k3);
        }
        for (h2, h3) in values(&spec.h2, n).iter().zip(values(&spec.h3, n)) {
            prop_assert!(*h2 >= 1.05 * h3 * (1.0 - 1e-15) && *h2 <= 20.0 * h3);
        }
    }

    /// Global specs are tanh or linear with parameters in range, or none, build for both
    /// roles, and satisfy the sector condition x·v(x) ≤ 0 on x = 0 and ±10^k, k = −6..=6, with
    /// x·v(x) < 0 at x = ±1 (v ≡ 0 for none).
    #[test]
    fn global_specs_satisfy_the_sector_condition(
        (n, spec) in (1usize..=8).prop_flat_map(|n| (Just(n), global_spec(n)))
    ) {
        match &spec {
            GlobalSpec::Tanh { bound, gain } => {
                prop_assert!(in_range(&values(bound, n), 0.1, 100.0));
                prop_assert!(in_range(&values(gain, n), 0.1, 100.0));
            }
            GlobalSpec::Linear { gain } => prop_assert!(in_range(&values(gain, n), 0.1, 10.0)),
            GlobalSpec::None => {}
        }
        let points: Vec<f64> = std::iter::once(0.0)
            .chain((-6..=6).flat_map(|k| [10f64.powi(k), -(10f64.powi(k))]))
            .collect();
        for role in [GlobalRole::Downstream, GlobalRole::Upstream] {
            let g = spec.build(role, n).unwrap();
            for joint in 0..n {
                if let Err(e) = check_sector_condition(&g, joint, points.iter().copied()) {
                    return Err(TestCaseError::fail(e.to_string()));
                }
                for x in [1.0, -1.0] {
                    let v: f64 = g.value(joint, x);
                    if spec == GlobalSpec::None {
                        prop_assert_eq!(v, 0.0);
                    } else {
                        prop_assert!(x * v < 0.0, "joint {joint}: v({x}) = {v}");
                    }
                }
            }
        }
    }

    /// Initial conditions: n values each; 1e-6 ≤ |ξ̃(0)| ≤ 10; |ξ̇(0)| ≤ 5; σ(0) = 0 or in
    /// [1e-3, 2]; ρ(0) = 0 or in [1e-3, 5].
    #[test]
    fn initial_conditions_are_in_range(
        (n, ic) in (1usize..=8).prop_flat_map(|n| (Just(n), initial_condition(n)))
    ) {
        let InitialCondition { error, velocity, sigma, rho } = &ic;
        prop_assert!([error, velocity, sigma, rho].iter().all(|v| v.len() == n));
        prop_assert!(error.iter().all(|e| (1e-6..=10.0).contains(&e.abs())), "{error:?}");
        prop_assert!(in_range(velocity, -5.0, 5.0));
        prop_assert!(sigma.iter().all(|s| *s == 0.0 || (1e-3..=2.0).contains(s)), "{sigma:?}");
        prop_assert!(rho.iter().all(|r| *r == 0.0 || (1e-3..=5.0).contains(r)), "{rho:?}");
    }

    /// Trajectories: ξ̇_d and ξ̈_d are the derivatives of ξ_d and ξ̇_d, checked against central
    /// differences with step h = 1e-5: truncation error ≤ h²/6·max|ξ⁽⁴⁾| ≤ 1e-10/6·625 ≈ 1e-8
    /// for ξ̈_d (≤ 2e-9 for ξ̇_d), rounding ≈ ε·5/h ≈ 1e-10; tolerance 1e-6. A held trajectory has
    /// ξ̇_d = ξ̈_d = 0; every trajectory has |ξ_d| ≤ 3, |ξ̇_d| ≤ 5, |ξ̈_d| ≤ 25.
    #[test]
    fn trajectory_derivatives_are_consistent(
        (n, traj, t) in (1usize..=8)
            .prop_flat_map(|n| (Just(n), desired_trajectory(n), 0.0f64..20.0))
    ) {
        prop_assert!(traj.validate(n).is_ok());
        let h = 1e-5;
        let sample = |t: f64| {
            let (mut q, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            traj.sample(t, &mut q, &mut v, &mut a);
            (q, v, a)
        };
        let (q, v, a) = sample(t);
        let (qp, vp, _) = sample(t + h);
        let (qm, vm, _) = sample(t - h);
        for j in 0..n {
            let dq = (qp[j] - qm[j]) / (2.0 * h);
            let dv = (vp[j] - vm[j]) / (2.0 * h);
            prop_assert!((dq - v[j]).abs() <= 1e-6, "joint {j}: dq/dt {dq} vs v {}", v[j]);
            prop_assert!((dv - a[j]).abs() <= 1e-6, "joint {j}: dv/dt {dv} vs a {}", a[j]);
            prop_assert!(q[j].abs() <= 3.0 && v[j].abs() <= 5.0 && a[j].abs() <= 25.0);
        }
        if matches!(traj, Trajectory::Hold { .. }) {
            prop_assert!(v.iter().chain(&a).all(|x| *x == 0.0));
        }
    }

    /// `log_uniform` stays in [lo, hi] even at the ends of the logarithm's range.
    #[test]
    fn log_uniform_stays_in_range(xs in log_uniform(16, 1e-6, 10.0)) {
        prop_assert!(in_range(&xs, 1e-6, 10.0));
    }
}

/// The strategies cover what their documentation names: trees with branches, several roots,
/// revolute and prismatic joints and coordinate axes; errors near 0 and beyond ±π of both
/// signs; σ(0) = 0 and ρ(0) = 0 exactly as well as positive; both kinds of global controller
/// and of trajectory; condition numbers near the bound.
#[test]
fn strategies_cover_their_documented_cases() {
    let trees = draw(&kinematic_tree(2..=12), 200, 0x5757_0002);
    let joints = || trees.iter().flat_map(|t| t.joints().iter().enumerate());
    assert!(
        joints().any(|(i, j)| j.parent().is_some_and(|p| p + 1 < i)),
        "no branch"
    );
    assert!(
        joints().any(|(i, j)| i > 0 && j.parent().is_none()),
        "no second root"
    );
    assert!(joints().any(|(_, j)| j.kind() == ava_control::dynamics::JointKind::Prismatic));
    assert!(joints().any(|(_, j)| j.kind() == ava_control::dynamics::JointKind::Revolute));
    assert!(joints().any(|(_, j)| j.axis().iter().filter(|x| **x == 0.0).count() == 2));
    assert!(joints().any(|(_, j)| j.axis().iter().all(|x| *x != 0.0)));
    assert!(trees.iter().any(|t| t.dof() == 12) && trees.iter().any(|t| t.dof() == 2));

    let ics = draw(&initial_condition(4), 200, 0x5757_0003);
    let errors = || ics.iter().flat_map(|c| c.error.iter().copied());
    assert!(errors().any(|e| e.abs() < 1e-5), "no error near 0");
    assert!(
        errors().any(|e| e > PI) && errors().any(|e| e < -PI),
        "no error beyond ±π"
    );
    assert!(ics.iter().any(|c| c.sigma.contains(&0.0)) && ics.iter().any(|c| c.rho.contains(&0.0)));
    assert!(ics.iter().any(|c| c.sigma.iter().any(|s| *s > 0.0)));
    assert!(ics.iter().any(|c| c.rho.iter().any(|r| *r > 0.0)));
    assert!(ics.iter().any(|c| c.velocity.iter().any(|v| v.abs() > 4.0)));

    let globals = draw(&global_spec(3), 100, 0x5757_0004);
    assert!(globals.iter().any(|g| matches!(g, GlobalSpec::Tanh { .. })));
    assert!(
        globals
            .iter()
            .any(|g| matches!(g, GlobalSpec::Linear { .. }))
    );
    assert!(globals.iter().any(|g| matches!(g, GlobalSpec::None)));

    let trajectories = draw(&desired_trajectory(3), 100, 0x5757_0005);
    assert!(
        trajectories
            .iter()
            .any(|t| matches!(t, Trajectory::Hold { .. }))
    );
    assert!(
        trajectories
            .iter()
            .any(|t| matches!(t, Trajectory::Sinusoid { .. }))
    );

    let bound = 1e4;
    let conditions: Vec<f64> = draw(&spd_matrix(6, bound), 50, 0x5757_0006)
        .iter()
        .map(|m| {
            let l = eigenvalues(m);
            l[5] / l[0]
        })
        .collect();
    assert!(
        conditions.iter().any(|c| *c > 0.5 * bound),
        "{conditions:?}"
    );
    assert!(conditions.iter().any(|c| *c < 10.0), "{conditions:?}");
}

proptest! {
    #![proptest_config(Config {
        cases: 64,
        rng_seed: RngSeed::Fixed(1),
        failure_persistence: None,
        ..Config::default()
    })]

    /// The example of `docs/guide.md` ("Property tests of your own"), verbatim.
    #[test]
    fn a_step_from_anywhere_is_finite(
        (robot, spec, g, x0) in kinematic_tree(1..=7).prop_flat_map(|robot: TreeModel| {
            let n = robot.dof();
            (Just(robot), gain_spec(n), global_spec(n), initial_condition(n))
        })
    ) {
        let n = robot.dof();
        let g1 = g.build(GlobalRole::Downstream, n).unwrap();
        let g2 = g.build(GlobalRole::Upstream, n).unwrap();
        for joint in 0..n {
            prop_assert!(check_sector_condition(&g2, joint, [-10.0, -0.1, 0.0, 0.1, 10.0]).is_ok());
        }
        let gains = spec.validate(n).unwrap();
        let mut controller = UnitingController::new(robot, &gains, g1, g2).unwrap();
        controller.set_state(&x0.sigma, &x0.rho).unwrap();
        let zeros = vec![0.0; n];
        // desired ξ_d = 0, so ξ = ξ̃(0)
        let out = controller
            .evaluate(&x0.error, &x0.velocity, Desired::new(&zeros, &zeros, &zeros))
            .unwrap();
        prop_assert!(out.torque.iter().all(|u| u.is_finite()));
    }
}
