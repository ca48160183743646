//! A fixed workload for instruction counts of one [`UnitingController::step`] on a URDF arm,
//! and of the law alone (the step minus its fused passivity torque), under
//! `valgrind --tool=callgrind` (counts do not depend on the machine's load):
//!
//! ```text
//! cargo build --release --example step_callgrind
//! for robot in ur5_robot panda; do for mode in base torque step base-near torque-near step-near; do
//!   valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/step_callgrind tests/data/reference/$robot.urdf $mode 2>&1 \
//!     | grep Collected
//! done; done
//! ```
//!
//! The controller has `ava bench`'s fixed gains (tanh v_g1 and v_g2); 64 seeded states are
//! cycled, `ROUNDS` calls in all. `step` runs the step; `torque` runs only the fused passivity
//! torque M ξ̈_r + C ξ̇_r + g (in the form the step runs, `dynamics::wide`: AVX2 where the CPU,
//! or valgrind's CPU, has it) on the very (q, v, ξ̇_r, ξ̈_r) the step computes for each state
//! (recorded before the timed loop); `base` runs the loop and its bookkeeping alone. Then
//!
//! - instructions per step = (Collected(step) − Collected(base)) / ROUNDS,
//! - instructions of the law per joint = (Collected(step) − Collected(torque)) / (ROUNDS·n).
//!
//! The states are `ava bench`'s: q uniform in ±π, v in ±2, the desired trajectory in ±1, so
//! that most tracking errors are far outside the windows (E ≈ 0, saturations beyond tanh's
//! branch point). The `-near` modes put q within ±0.01 and v within ±0.01 of the desired
//! trajectory (E ≈ 1, every saturation argument below the branch point), as in tracking.
//! With `--hash` after the mode, `step` prints a hash of every output bit instead of running
//! silently (to compare builds or commits: outputs must be bit-for-bit the same for the same
//! build). With `AVA_BASELINE` set, the step and the torque run their baseline forms even
//! where the CPU has AVX2 (`dynamics::wide::set_baseline_only`): the same bits, the baseline's
//! cost.

use ava_control::dynamics::{TreeModel, wide};
use ava_control::global::{Global, GlobalRole, GlobalSpec};
use ava_control::rng::SplitMix;
use ava_control::{Desired, GainSpec, RobotModel, UnitingController};
use std::hint::black_box;

const ROUNDS: usize = 20_000;
const STATES: usize = 64;
const DT: f64 = 1e-3;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let urdf = args
        .get(1)
        .expect("usage: step_callgrind URDF MODE [--hash]");
    let mode = args.get(2).map_or("step", String::as_str);
    let hash_outputs = args.get(3).map(String::as_str) == Some("--hash");
    let rounds: usize = std::env::var("AVA_ROUNDS").map_or(ROUNDS, |r| r.parse().unwrap());
    // AVA_BASELINE=1: the baseline forms even where the CPU has AVX2 (the same bits).
    ava_control::dynamics::wide::set_baseline_only(std::env::var_os("AVA_BASELINE").is_some());
    let model = TreeModel::from_urdf_file(urdf).expect("a valid URDF");
    let n = model.dof();
    let spec = GainSpec {
        k1: 10.0.into(),
        k2: 20.0.into(),
        k3: 5.0.into(),
        h1: 10.0.into(),
        h2: 10.0.into(),
        h3: 2.0.into(),
        sigma_bar: 0.1.into(),
        rho_bar: 0.5.into(),
    };
    let g1: Global = GlobalSpec::Tanh {
        bound: 1.0.into(),
        gain: 2.0.into(),
    }
    .build(GlobalRole::Downstream, n)
    .unwrap();
    let g2: Global = GlobalSpec::Tanh {
        bound: 10.0.into(),
        gain: 10.0.into(),
    }
    .build(GlobalRole::Upstream, n)
    .unwrap();
    let gains = spec.validate(n).unwrap();
    let mut controller = UnitingController::new(model.clone(), &gains, g1, g2).unwrap();

    let near = mode.ends_with("-near");
    let mut rng = SplitMix(0x5EED);
    let states: Vec<[Vec<f64>; 5]> = (0..STATES)
        .map(|_| {
            let [qd, vd, ad] = [rng.vector(n, 1.0), rng.vector(n, 1.0), rng.vector(n, 1.0)];
            let (q, v) = if near {
                let dq = rng.vector(n, 0.01);
                let dv = rng.vector(n, 0.01);
                (
                    qd.iter().zip(&dq).map(|(a, b)| a + b).collect(),
                    vd.iter().zip(&dv).map(|(a, b)| a + b).collect(),
                )
            } else {
                (rng.vector(n, std::f64::consts::PI), rng.vector(n, 2.0))
            };
            [q, v, qd, vd, ad]
        })
        .collect();
    // The references the step hands to the model, per state (for `torque`).
    let references: Vec<[Vec<f64>; 2]> = states
        .iter()
        .map(|[q, v, qd, vd, ad]| {
            let o = controller.evaluate(q, v, Desired::new(qd, vd, ad)).unwrap();
            [o.v_r.clone(), o.a_r.clone()]
        })
        .collect();
    let (sigma0, rho0) = (controller.sigma().to_vec(), controller.rho().to_vec());
    let mut ws = model.workspace();
    let mut tau = vec![0.0; n];
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for r in 0..rounds {
        let k = r % STATES;
        let [q, v, qd, vd, ad] = black_box(&states[k]);
        match mode.trim_end_matches("-near") {
            "base" => {
                tau.copy_from_slice(q);
                black_box(&tau);
            }
            "torque" => {
                let [vr, ar] = black_box(&references[k]);
                wide::passivity_torque(&model, &mut ws, q, v, vr, ar, &mut tau);
                black_box(&tau);
            }
            "step" => {
                if k == 0 {
                    // As the criterion bench: the states stay in the range a real loop sees.
                    controller.set_state(&sigma0, &rho0).unwrap();
                }
                let o = controller
                    .step(q, v, Desired::new(qd, vd, ad), black_box(DT))
                    .unwrap();
                if hash_outputs {
                    for x in o
                        .torque
                        .iter()
                        .chain(&o.a_r)
                        .chain(&o.e_sigma)
                        .chain(&o.e_rho)
                    {
                        hash = (hash ^ x.to_bits()).wrapping_mul(0x100_0000_01b3);
                    }
                    for x in controller.sigma_ln().iter().chain(controller.rho_ln()) {
                        hash = (hash ^ x.to_bits()).wrapping_mul(0x100_0000_01b3);
                    }
                } else {
                    black_box(&o.torque);
                }
            }
            other => panic!("unknown mode {other}"),
        }
    }
    if hash_outputs {
        println!("{mode} on {urdf}: outputs hash {hash:016x}");
    }
}
