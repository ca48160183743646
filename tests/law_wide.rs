//! The control step's AVX2 form (the law and the window update compiled with AVX2, chosen at
//! run time where the CPU has it) gives the bits of its baseline form: every output of `step`
//! and `evaluate`, and ln σ, ln ρ after each step, on random trees of 1 to 12 joints and on the
//! shipped robots (obligations `C.law`, `W.update`, `F.exp`, `F.tanh`). On a CPU without AVX2
//! both sides are the baseline form, and the test says so.
//!
//! One test in its own binary: [`wide::set_baseline_only`] is process-wide.

mod common;

use ava_control::dynamics::{TreeModel, wide};
use ava_control::global::GlobalSpec;
use ava_control::rng::SplitMix;
use ava_control::verification::strategies::kinematic_tree;
use ava_control::{ControlOutput, Desired};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestRunner};

/// The bits of every vector of an output.
fn output_bits(out: &ControlOutput, bits: &mut Vec<u64>) {
    for x in [
        &out.xi_tilde,
        &out.e_sigma,
        &out.e_rho,
        &out.v_g1,
        &out.v_g2,
        &out.s,
        &out.v_r,
        &out.a_r,
        &out.model_torque,
        &out.feedback,
        &out.torque,
        &out.sigma_dot,
        &out.rho_dot,
    ] {
        bits.extend(x.iter().map(|v| v.to_bits()));
    }
}

/// 60 steps of the controller on `model` along a seeded sequence of states, near the desired
/// trajectory and far from it (saturations on both sides of tanh's branch point, windows
/// that grow and contract), by the AVX2 form (`avx2`) or the baseline form; with `nudge`, one
/// position off by 1e-12 relative. The bits of each step's and evaluation's output, and of
/// ln σ, ln ρ after each step.
fn trajectory_bits(model: &TreeModel, seed: u64, avx2: bool, nudge: bool) -> Vec<u64> {
    wide::set_baseline_only(!avx2);
    assert_eq!(wide::runs_avx2(), avx2 && wide::has_avx2());
    let n = model.dof();
    let tanh = GlobalSpec::Tanh {
        bound: 1.0.into(),
        gain: 2.0.into(),
    };
    let gains = common::example_spec().validate(n).unwrap();
    let mut ctrl = common::controller(model.clone(), &gains, &tanh, &tanh);
    let mut rng = SplitMix(seed);
    let mut bits = Vec::new();
    for k in 0..60 {
        let scale = [1e-3, 0.05, 1.0, 30.0][k % 4];
        let (qd, vd, ad) = (rng.vector(n, 1.0), rng.vector(n, 1.0), rng.vector(n, 2.0));
        let mut q: Vec<f64> = qd.iter().map(|x| x + scale * rng.symmetric()).collect();
        let v: Vec<f64> = vd.iter().map(|x| x + scale * rng.symmetric()).collect();
        if nudge && k == 30 {
            q[n - 1] *= 1.0 + 1e-12;
        }
        let desired = Desired::new(&qd, &vd, &ad);
        output_bits(ctrl.evaluate(&q, &v, desired).unwrap(), &mut bits);
        output_bits(ctrl.step(&q, &v, desired, 1e-3).unwrap(), &mut bits);
        bits.extend(
            ctrl.sigma_ln()
                .iter()
                .chain(ctrl.rho_ln())
                .map(|v| v.to_bits()),
        );
    }
    wide::set_baseline_only(false);
    bits
}

/// `C.law`, `W.update`, `F.exp`, `F.tanh`: the law's AVX2 form is its baseline form bit for
/// bit. 60 random trees of 1 to 12 joints (fewer joints than a chunk of four, in one chunk of
/// n or in chunks of two; one chunk; chunks with and without an overlap) and the shipped
/// robots, 60 steps each. The comparison is sharp: one position moved by 1e-12 relative
/// changes the bits.
#[test]
fn the_laws_avx2_form_is_the_baseline_bit_for_bit() {
    eprintln!("AVX2 forms in use: {}", wide::has_avx2());
    let mut runner = TestRunner::new(Config {
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x1A3_A7D2),
        failure_persistence: None,
        ..Config::default()
    });
    let mut compared = 0;
    let mut dofs = std::collections::BTreeSet::new();
    for seed in 0..60 {
        let model = kinematic_tree(1..=12)
            .new_tree(&mut runner)
            .expect("a tree strategy never rejects")
            .current();
        dofs.insert(model.dof());
        assert_eq!(
            trajectory_bits(&model, seed, true, false),
            trajectory_bits(&model, seed, false, false),
            "a tree of {} joints",
            model.dof()
        );
        compared += 1;
    }
    assert!(
        [1, 2, 3, 4, 5, 8].iter().all(|n| dofs.contains(n)),
        "{dofs:?}"
    );
    for robot in ["ur5_robot", "panda", "double_pendulum"] {
        let path = format!(
            "{}/tests/data/reference/{robot}.urdf",
            env!("CARGO_MANIFEST_DIR")
        );
        let model = TreeModel::from_urdf_file(path).unwrap();
        let wide_bits = trajectory_bits(&model, 7, true, false);
        assert_eq!(
            wide_bits,
            trajectory_bits(&model, 7, false, false),
            "{robot}"
        );
        assert_ne!(
            wide_bits,
            trajectory_bits(&model, 7, false, true),
            "{robot}"
        );
        compared += 1;
    }
    assert_eq!(compared, 63);
}
