//! The tree algorithms against the closed-form pendulum and planar two-link arm (M, C with
//! Christoffel symbols, g written out), on equivalent trees built in code.
//!
//! Tolerance: |tree − closed form| ≤ 1e-12 · max(1, |closed form|), entry by entry.

use ava_control::dynamics::{
    JointKind, JointSpec, Pendulum, TreeBuilder, TreeModel, TwoLinkArm, spatial::Transform,
};
use ava_control::model::RobotModel;
use nalgebra::{DMatrix, Matrix3, Vector3};

const TOL: f64 = 1e-12;

fn close(what: &str, got: &[f64], expected: &[f64]) {
    for (k, (g, e)) in got.iter().zip(expected).enumerate() {
        let err = (g - e).abs();
        assert!(
            err <= TOL * e.abs().max(1.0),
            "{what}[{k}]: tree {g:e}, closed form {e:e}, error {err:e}"
        );
    }
}

/// Compares M, C, g and the passivity torque of two models at `states` (q, v, v_r, a_r).
fn agree<A: RobotModel, B: RobotModel>(tree: &A, closed: &B, states: &[[Vec<f64>; 4]]) {
    let n = tree.dof();
    assert_eq!(n, closed.dof());
    let (mut wt, mut wc) = (tree.workspace(), closed.workspace());
    let (mut mt, mut mc) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    let (mut ct, mut cc) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    let (mut gt, mut gc) = (vec![0.0; n], vec![0.0; n]);
    let (mut tt, mut tc) = (vec![0.0; n], vec![0.0; n]);
    for [q, v, v_r, a_r] in states {
        tree.mass_matrix(&mut wt, q, &mut mt).unwrap();
        closed.mass_matrix(&mut wc, q, &mut mc).unwrap();
        close("M", mt.as_slice(), mc.as_slice());
        tree.coriolis_matrix(&mut wt, q, v, &mut ct).unwrap();
        closed.coriolis_matrix(&mut wc, q, v, &mut cc).unwrap();
        close("C", ct.as_slice(), cc.as_slice());
        tree.gravity(&mut wt, q, &mut gt).unwrap();
        closed.gravity(&mut wc, q, &mut gc).unwrap();
        close("g", &gt, &gc);
        tree.passivity_torque(&mut wt, q, v, v_r, a_r, &mut tt)
            .unwrap();
        closed
            .passivity_torque(&mut wc, q, v, v_r, a_r, &mut tc)
            .unwrap();
        close("M a_r + C v_r + g", &tt, &tc);
    }
}

/// Deterministic states spread over the circle and over both signs of the velocities.
fn states(n: usize) -> Vec<[Vec<f64>; 4]> {
    (0..25)
        .map(|k| {
            let t = k as f64;
            let f = |phase: f64, amp: f64| -> Vec<f64> {
                (0..n)
                    .map(|i| amp * (0.7 * t + phase + 1.3 * i as f64).sin())
                    .collect()
            };
            [f(0.0, 3.1), f(1.0, 2.0), f(2.0, 1.5), f(3.0, 4.0)]
        })
        .collect()
}

fn pendulum_tree(p: &Pendulum) -> TreeModel {
    let mut b = TreeBuilder::new("pendulum").with_gravity(Vector3::new(0.0, 0.0, -p.gravity));
    let mut j = JointSpec::new("pivot", JointKind::Revolute, None);
    j.axis = Vector3::x();
    j.mass = p.mass;
    j.com = Vector3::new(0.0, 0.0, -p.length);
    // Only the moment about the pivot axis enters planar motion; the others are arbitrary.
    j.inertia_com = Matrix3::from_diagonal(&Vector3::new(p.inertia_com, 0.03, 0.02));
    b.add_joint(j).unwrap();
    b.build().unwrap()
}

fn arm_tree(arm: &TwoLinkArm) -> TreeModel {
    let mut b = TreeBuilder::new("two-link").with_gravity(Vector3::new(0.0, 0.0, -arm.gravity));
    let mut j1 = JointSpec::new("shoulder", JointKind::Revolute, None);
    j1.axis = Vector3::x();
    j1.mass = arm.masses[0];
    j1.com = Vector3::new(0.0, arm.com[0], 0.0);
    j1.inertia_com = Matrix3::from_diagonal(&Vector3::new(arm.inertia_com[0], 0.01, 0.02));
    let first = b.add_joint(j1).unwrap();
    let mut j2 = JointSpec::new("elbow", JointKind::Revolute, Some(first));
    j2.axis = Vector3::x();
    j2.placement = Transform::from_translation(Vector3::new(0.0, arm.length1, 0.0));
    j2.mass = arm.masses[1];
    j2.com = Vector3::new(0.0, arm.com[1], 0.0);
    j2.inertia_com = Matrix3::from_diagonal(&Vector3::new(arm.inertia_com[1], 0.015, 0.005));
    b.add_joint(j2).unwrap();
    b.build().unwrap()
}

/// The pendulum: M = I_c + m l², C = 0, g = m g₀ l sin q.
#[test]
fn tree_matches_closed_form_pendulum() {
    let p = Pendulum {
        mass: 1.7,
        length: 0.45,
        inertia_com: 0.021,
        gravity: 9.81,
    };
    agree(&pendulum_tree(&p), &p, &states(1));
}

/// The planar two-link arm, with its Christoffel C (`M.christoffel`, closed form).
#[test]
fn tree_matches_closed_form_two_link_arm() {
    let arm = TwoLinkArm {
        masses: [2.3, 1.1],
        length1: 0.8,
        com: [0.35, 0.42],
        inertia_com: [0.12, 0.05],
        gravity: 9.81,
    };
    agree(&arm_tree(&arm), &arm, &states(2));
}
