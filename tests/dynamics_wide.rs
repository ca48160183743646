//! The recursions' AVX2 forms (`dynamics::wide`, chosen at run time where the CPU has AVX2)
//! give the bits of the baseline forms (`dynamics::algorithms`): the fused passivity torque,
//! RNEA, ABA and CRBA on random trees and on the shipped URDF robots, entry for entry. On a
//! CPU without AVX2 both sides are the baseline form, and the test says so.

use ava_control::dynamics::{TreeModel, algorithms, wide};
use ava_control::model::RobotModel;
use ava_control::rng::SplitMix;
use ava_control::verification::strategies::kinematic_tree;
use nalgebra::DMatrix;
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestRunner};

/// The bits of every output of the four recursions at one state, by one form or the other.
fn outputs(model: &TreeModel, state: &[Vec<f64>; 4], wide_forms: bool) -> Vec<u64> {
    let n = model.dof();
    let [q, v, x, y] = state;
    let mut ws = model.workspace();
    let (mut tau, mut rnea, mut acc) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut mass = DMatrix::from_element(n, n, f64::NAN);
    if wide_forms {
        wide::passivity_torque(model, &mut ws, q, v, x, y, &mut tau);
        wide::rnea(model, &mut ws, q, v, y, &mut rnea);
        wide::aba(model, &mut ws, q, v, x, &mut acc);
        wide::crba(model, &mut ws, q, &mut mass);
    } else {
        algorithms::passivity_torque(model, &mut ws, q, v, x, y, &mut tau);
        algorithms::rnea(model, &mut ws, q, v, y, &mut rnea);
        algorithms::aba(model, &mut ws, q, v, x, &mut acc);
        algorithms::crba(model, &mut ws, q, &mut mass);
    }
    tau.iter()
        .chain(&rnea)
        .chain(&acc)
        .chain(mass.iter())
        .map(|x| x.to_bits())
        .collect()
}

fn random_state(rng: &mut SplitMix, n: usize) -> [Vec<f64>; 4] {
    [
        rng.vector(n, 3.0),
        rng.vector(n, 2.0),
        rng.vector(n, 2.0),
        rng.vector(n, 1.5),
    ]
}

/// `M.christoffel`, `M.spd`: what the baseline forms are tested for holds for the forms the
/// entry points run. 200 random trees of 1 to 12 joints, three states each, and the shipped robots at 50
/// states: the same bits from both forms. The comparison is sharp: a state with one velocity
/// moved by 1e-12 relative changes the outputs' bits.
#[test]
fn the_wide_forms_are_the_baseline_bit_for_bit() {
    eprintln!("AVX2 forms in use: {}", wide::has_avx2());
    let mut runner = TestRunner::new(Config {
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x00A7_D1DE),
        failure_persistence: None,
        ..Config::default()
    });
    let mut rng = SplitMix(0x51DE);
    let mut compared = 0;
    for _ in 0..200 {
        let model = kinematic_tree(1..=12)
            .new_tree(&mut runner)
            .expect("a tree strategy never rejects")
            .current();
        for _ in 0..3 {
            let state = random_state(&mut rng, model.dof());
            assert_eq!(
                outputs(&model, &state, true),
                outputs(&model, &state, false)
            );
            compared += 1;
        }
    }
    for robot in ["ur5_robot", "panda", "double_pendulum"] {
        let path = format!(
            "{}/tests/data/reference/{robot}.urdf",
            env!("CARGO_MANIFEST_DIR")
        );
        let model = TreeModel::from_urdf_file(path).unwrap();
        for _ in 0..50 {
            let state = random_state(&mut rng, model.dof());
            let wide_bits = outputs(&model, &state, true);
            assert_eq!(wide_bits, outputs(&model, &state, false), "{robot}");
            // A velocity off by 1e-12 relative shows in the bits: a form that rounded
            // differently would not pass.
            let mut nudged = state.clone();
            nudged[1][1] *= 1.0 + 1e-12;
            assert_ne!(wide_bits, outputs(&model, &nudged, false), "{robot}");
            compared += 1;
        }
    }
    assert_eq!(compared, 750);
}
