//! No dynamics call allocates: a counting global allocator records the allocations made by
//! each algorithm on the Panda model (9 joints, a tree) after one warm-up call.
//! The counter is `tests/common/counting_alloc.rs` (per thread).

use ava_control::dynamics::{TreeModel, algorithms};
use ava_control::model::RobotModel;
use nalgebra::DMatrix;
#[path = "common/counting_alloc.rs"]
mod counting_alloc;

use counting_alloc::counts;

/// Calls `f` once to warm up, then counts the allocations of ten more calls.
fn allocations(mut f: impl FnMut()) -> (usize, usize) {
    f();
    let (c0, b0) = counts();
    for _ in 0..10 {
        f();
    }
    let (c1, b1) = counts();
    (c1 - c0, b1 - b0)
}

#[test]
fn dynamics_calls_allocate_nothing_on_panda() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/reference/panda.urdf"
    );
    let model = TreeModel::from_urdf_file(path).unwrap();
    let n = model.dof();
    let mut ws = model.workspace();
    let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 1.0).collect();
    let v: Vec<f64> = (0..n).map(|i| 0.5 - 0.1 * i as f64).collect();
    let v_r: Vec<f64> = (0..n).map(|i| 0.2 * i as f64).collect();
    let a_r: Vec<f64> = (0..n).map(|i| 1.0 - 0.25 * i as f64).collect();
    let mut out = vec![0.0; n];
    let mut out2 = vec![0.0; n];
    let mut m = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(n, n);

    let mut results = Vec::new();
    results.push((
        "passivity_torque",
        allocations(|| {
            model
                .passivity_torque(&mut ws, &q, &v, &v_r, &a_r, &mut out)
                .unwrap()
        }),
    ));
    results.push((
        "algorithms::passivity_torque",
        allocations(|| algorithms::passivity_torque(&model, &mut ws, &q, &v, &v_r, &a_r, &mut out)),
    ));
    results.push((
        "rnea",
        allocations(|| {
            model
                .inverse_dynamics(&mut ws, &q, &v, &a_r, &mut out)
                .unwrap()
        }),
    ));
    results.push((
        "crba",
        allocations(|| model.mass_matrix(&mut ws, &q, &mut m).unwrap()),
    ));
    results.push((
        "coriolis",
        allocations(|| model.coriolis_matrix(&mut ws, &q, &v, &mut c).unwrap()),
    ));
    results.push((
        "gravity",
        allocations(|| model.gravity(&mut ws, &q, &mut out).unwrap()),
    ));
    results.push((
        "aba",
        allocations(|| {
            model
                .forward_dynamics(&mut ws, &q, &v, &out, &mut out2)
                .unwrap()
        }),
    ));
    // The counter works: a call that does allocate is seen.
    let (calls, bytes) = allocations(|| {
        std::hint::black_box(vec![0u8; 64]);
    });
    assert_eq!((calls, bytes), (10, 640), "the counting allocator counts");
    for (name, (calls, bytes)) in results {
        assert_eq!(
            (calls, bytes),
            (0, 0),
            "{name}: {calls} allocations, {bytes} bytes in 10 calls"
        );
    }
}
