//! One control step allocates nothing (obligation `C.no-alloc`): a counting global allocator
//! counts the allocations made on this thread while the controller steps.

mod common;

use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::{ConstantInertia, Desired, RobotModel, UnitingController};
use nalgebra::DMatrix;
#[path = "common/counting_alloc.rs"]
mod counting_alloc;

use counting_alloc::allocations_in;

/// The allocations of 1000 steps and evaluations (and one refused step) after a warm-up.
fn run_steps<R: RobotModel>(model: R) -> usize {
    let n = model.dof();
    let g1 = GlobalSpec::Tanh {
        bound: 1.0.into(),
        gain: 2.0.into(),
    }
    .build(GlobalRole::Downstream, n)
    .unwrap();
    let g2 = GlobalSpec::Linear { gain: 5.0.into() }
        .build(GlobalRole::Upstream, n)
        .unwrap();
    let mut ctrl =
        UnitingController::new(model, &common::example_spec().validate(n).unwrap(), g1, g2)
            .unwrap();
    let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64).collect();
    let v: Vec<f64> = (0..n).map(|i| 0.1 - 0.05 * i as f64).collect();
    let (qd, vd, ad) = (vec![1.0; n], vec![0.2; n], vec![-0.1; n]);
    // Warm up once (nothing is lazily allocated, but make the count independent of it).
    ctrl.step(&q, &v, Desired::new(&qd, &vd, &ad), 1e-3)
        .unwrap();
    let (calls, _bytes) = allocations_in(|| {
        for _ in 0..1000 {
            ctrl.step(&q, &v, Desired::new(&qd, &vd, &ad), 1e-3)
                .unwrap();
            ctrl.evaluate(&q, &v, Desired::new(&qd, &vd, &ad)).unwrap();
        }
        // A refused call allocates nothing either.
        assert!(
            ctrl.step(&q, &v, Desired::new(&qd, &vd, &ad), -1.0)
                .is_err()
        );
    });
    calls
}

/// `C.no-alloc` on the constant-inertia model, on the matrix path of the same model, and on a
/// URDF arm (panda, 9 dof, a tree) with the fused O(n) passivity torque.
#[test]
fn control_step_allocates_nothing() {
    let m = DMatrix::from_fn(7, 7, |i, j| if i == j { 2.0 + i as f64 } else { 0.1 });
    let model = ConstantInertia::new(m, vec![0.5; 7]).unwrap();
    assert_eq!(run_steps(model.clone()), 0, "fused path allocated");
    assert_eq!(
        run_steps(ava_control::model::MatrixPath(model)),
        0,
        "matrix path allocated"
    );
    let panda =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference/panda.urdf");
    let panda = ava_control::dynamics::TreeModel::from_urdf_file(panda).unwrap();
    assert_eq!(run_steps(panda), 0, "tree model path allocated");
}

/// The counter works: an allocation is seen, exactly once for one vector.
#[test]
fn counter_sees_allocations() {
    let (n, bytes) = allocations_in(|| {
        std::hint::black_box(vec![1u8; 16]);
    });
    assert_eq!((n, bytes), (1, 16));
}

/// Copying an output into one of the same number of joints with `clone_from` allocates
/// nothing and gives the source's values (what the checks do at every sample), where `clone`
/// allocates one buffer per field.
#[test]
fn an_output_copies_into_its_buffers_without_allocating() {
    let n = 3;
    let m = DMatrix::from_fn(n, n, |i, j| if i == j { 2.0 + i as f64 } else { 0.1 });
    let model = ConstantInertia::new(m, vec![0.5; n]).unwrap();
    let g1 = GlobalSpec::Tanh {
        bound: 1.0.into(),
        gain: 2.0.into(),
    }
    .build(GlobalRole::Downstream, n)
    .unwrap();
    let g2 = GlobalSpec::Linear { gain: 5.0.into() }
        .build(GlobalRole::Upstream, n)
        .unwrap();
    let mut ctrl =
        UnitingController::new(model, &common::example_spec().validate(n).unwrap(), g1, g2)
            .unwrap();
    let (qd, vd, ad) = (vec![1.0; n], vec![0.2; n], vec![-0.1; n]);
    let out = ctrl
        .evaluate(
            &[0.3, -0.2, 0.1],
            &[0.1, 0.0, -0.4],
            Desired::new(&qd, &vd, &ad),
        )
        .unwrap()
        .clone();
    let mut buffer = ava_control::ControlOutput::zeros(n);
    let (calls, _) = allocations_in(|| buffer.clone_from(&out));
    assert_eq!(calls, 0, "clone_from allocated");
    assert_eq!(buffer, out);
    let (calls, _) = allocations_in(|| {
        std::hint::black_box(out.clone());
    });
    assert_eq!(calls, 13, "clone: one buffer per field");
}

/// `evaluate_at(σ, ρ, …)` is `set_state(σ, ρ)` then `evaluate(…)` bit for bit, leaves the
/// controller's state (values and logarithms) as it was, also when it refuses its input
/// (`C.checked-door`), and allocates nothing (`C.no-alloc`).
#[test]
fn evaluate_at_is_set_state_then_evaluate_and_keeps_the_state() {
    let n = 3;
    let m = DMatrix::from_fn(n, n, |i, j| if i == j { 2.0 + i as f64 } else { 0.1 });
    let model = ConstantInertia::new(m, vec![0.5; n]).unwrap();
    let g1 = GlobalSpec::Tanh {
        bound: 1.0.into(),
        gain: 2.0.into(),
    }
    .build(GlobalRole::Downstream, n)
    .unwrap();
    let g2 = GlobalSpec::Linear { gain: 5.0.into() }
        .build(GlobalRole::Upstream, n)
        .unwrap();
    let gains = common::example_spec().validate(n).unwrap();
    let build = || UnitingController::new(model.clone(), &gains, g1.clone(), g2.clone()).unwrap();
    let mut ctrl = build();
    let (qd, vd, ad) = (vec![1.0; n], vec![0.2; n], vec![-0.1; n]);
    let (q, v) = ([0.3, -0.2, 0.1], [0.1, 0.0, -0.4]);
    let (sigma, rho) = ([0.03, 1e-300, 0.0], [0.7, 0.2, 5e-7]);
    let state = |c: &UnitingController<ConstantInertia>| {
        [c.sigma(), c.rho(), c.sigma_ln(), c.rho_ln()].map(|x| x.to_vec())
    };
    let before = state(&ctrl);
    let mut at = ava_control::ControlOutput::zeros(n);
    let (calls, _) = allocations_in(|| {
        let out = ctrl
            .evaluate_at(&sigma, &rho, &q, &v, Desired::new(&qd, &vd, &ad))
            .unwrap();
        at.clone_from(out);
    });
    assert_eq!(calls, 0, "evaluate_at allocated");
    assert_eq!(state(&ctrl), before, "evaluate_at changed the state");
    let mut reference = build();
    reference.set_state(&sigma, &rho).unwrap();
    let expected = reference
        .evaluate(&q, &v, Desired::new(&qd, &vd, &ad))
        .unwrap()
        .clone();
    let bits = |o: &ava_control::ControlOutput| {
        [
            &o.torque,
            &o.s,
            &o.e_sigma,
            &o.e_rho,
            &o.sigma_dot,
            &o.rho_dot,
        ]
        .map(|x| x.iter().map(|y| y.to_bits()).collect::<Vec<_>>())
    };
    assert_eq!(bits(&at), bits(&expected));
    // A refused window state and a refused measurement leave the state as it was.
    assert!(
        ctrl.evaluate_at(&[0.1, -1.0, 0.1], &rho, &q, &v, Desired::new(&qd, &vd, &ad))
            .is_err()
    );
    assert!(
        ctrl.evaluate_at(
            &sigma,
            &rho,
            &[f64::NAN, 0.0, 0.0],
            &v,
            Desired::new(&qd, &vd, &ad)
        )
        .is_err()
    );
    assert_eq!(state(&ctrl), before);
}
