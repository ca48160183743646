//! No dynamics call allocates: a counting global allocator records the allocations made by
//! each algorithm on the Panda model (9 joints, a tree) after one warm-up call.
//!
//! The counters are per thread: the test harness's own threads allocate while we count (a
//! global counter made this test flaky), and only this thread's allocations are the calls'.

use ava_control::dynamics::{TreeModel, algorithms};
use ava_control::model::RobotModel;
use nalgebra::DMatrix;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static CALLS: Cell<usize> = const { Cell::new(0) };
    static BYTES: Cell<usize> = const { Cell::new(0) };
}

fn record(bytes: usize) {
    CALLS.with(|c| c.set(c.get() + 1));
    BYTES.with(|b| b.set(b.get() + bytes));
}

fn counts() -> (usize, usize) {
    (CALLS.with(Cell::get), BYTES.with(Cell::get))
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        record(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        record(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        record(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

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
