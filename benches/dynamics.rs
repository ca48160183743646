//! Benchmarks of the tree algorithms: the fused passivity torque M a_r + C v_r + g, RNEA,
//! CRBA, the Coriolis matrix and ABA, on the reference robots (panda, ur5, double pendulum)
//! and on random chains of 2..=64 joints. Inputs are seeded and cycled over 64 states (as the
//! Pinocchio side-by-side `pin_bench` does); workspaces and outputs are preallocated. Each
//! recursion is timed in the form the model's entry points run (`dynamics::wide`: AVX2 where
//! the CPU has it).
//!
//! Run: `cargo bench --bench dynamics`. See `docs/performance.md`.

use ava_control::dynamics::{JointKind, JointSpec, TreeBuilder, TreeModel, spatial::Transform};
use ava_control::model::RobotModel;
use ava_control::rng::SplitMix;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, Matrix3, Vector3};
use std::hint::black_box;
use std::time::Duration;

/// A random serial chain of `n` revolute joints with arbitrary axes and placements.
fn random_chain(n: usize, seed: u64) -> TreeModel {
    let mut rng = SplitMix(seed);
    let mut b = TreeBuilder::new(format!("chain{n}"));
    for i in 0..n {
        let mut j = JointSpec::new(format!("j{i}"), JointKind::Revolute, i.checked_sub(1));
        j.axis = Vector3::new(rng.symmetric(), rng.symmetric(), rng.symmetric() + 2.0);
        j.placement = Transform::from_xyz_rpy(
            [0.1 * rng.symmetric(), 0.1 * rng.symmetric(), 0.3],
            [rng.symmetric(), rng.symmetric(), rng.symmetric()],
        );
        j.mass = 1.0 + 0.5 * rng.symmetric();
        j.com = Vector3::new(0.05 * rng.symmetric(), 0.05 * rng.symmetric(), 0.15);
        j.inertia_com = Matrix3::from_diagonal(&Vector3::new(0.02, 0.02, 0.01));
        b.add_joint(j).expect("valid chain joint");
    }
    b.build().expect("valid chain")
}

const STATES: usize = 64;

fn bench_model(c: &mut Criterion, label: &str, model: &TreeModel) {
    let n = model.dof();
    let mut rng = SplitMix(0x5EED ^ n as u64);
    let states: Vec<[Vec<f64>; 4]> = (0..STATES)
        .map(|_| {
            [
                rng.vector(n, 1.0),
                rng.vector(n, 1.0),
                rng.vector(n, 1.0),
                rng.vector(n, 1.0),
            ]
        })
        .collect();
    let mut ws = model.workspace();
    let mut out = vec![0.0; n];
    let mut m = DMatrix::zeros(n, n);
    let mut group = c.benchmark_group(label);
    group
        .measurement_time(Duration::from_secs(1))
        .warm_up_time(Duration::from_millis(300))
        .sample_size(30);
    let mut k = 0usize;
    let mut next = || {
        k = (k + 1) % STATES;
        &states[k]
    };
    group.bench_function(BenchmarkId::new("passivity_torque", n), |b| {
        b.iter(|| {
            let [q, v, v_r, a_r] = next();
            model.do_passivity_torque(
                &mut ws,
                black_box(q),
                black_box(v),
                black_box(v_r),
                black_box(a_r),
                &mut out,
            );
            black_box(&out);
        })
    });
    group.bench_function(BenchmarkId::new("rnea", n), |b| {
        b.iter(|| {
            let [q, v, a, _] = next();
            ava_control::dynamics::wide::rnea(
                model,
                &mut ws,
                black_box(q),
                black_box(v),
                black_box(a),
                &mut out,
            );
            black_box(&out);
        })
    });
    group.bench_function(BenchmarkId::new("crba", n), |b| {
        b.iter(|| {
            let [q, ..] = next();
            model.do_mass_matrix(&mut ws, black_box(q), &mut m);
            black_box(&m);
        })
    });
    group.bench_function(BenchmarkId::new("coriolis", n), |b| {
        b.iter(|| {
            let [q, v, ..] = next();
            model.do_coriolis_matrix(&mut ws, black_box(q), black_box(v), &mut m);
            black_box(&m);
        })
    });
    group.bench_function(BenchmarkId::new("aba", n), |b| {
        b.iter(|| {
            let [q, v, tau, _] = next();
            ava_control::dynamics::wide::aba(
                model,
                &mut ws,
                black_box(q),
                black_box(v),
                black_box(tau),
                &mut out,
            );
            black_box(&out);
        })
    });
    group.finish();
}

fn reference_robots(c: &mut Criterion) {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/reference/");
    for (label, file) in [
        ("panda", "panda.urdf"),
        ("ur5", "ur5_robot.urdf"),
        ("double_pendulum", "double_pendulum.urdf"),
    ] {
        let model = TreeModel::from_urdf_file(format!("{dir}{file}")).expect("reference URDF");
        bench_model(c, label, &model);
    }
}

fn random_chains(c: &mut Criterion) {
    for n in [2, 4, 8, 16, 32, 64] {
        bench_model(c, &format!("chain{n}"), &random_chain(n, 7 + n as u64));
    }
}

criterion_group!(benches, reference_robots, random_chains);
criterion_main!(benches);
