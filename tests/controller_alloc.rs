//! One control step allocates nothing (obligation `C.no-alloc`): a counting global allocator
//! counts the allocations made on this thread while the controller steps.

mod common;

use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::{ConstantInertia, Desired, RobotModel, UnitingController};
use nalgebra::DMatrix;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(|c| c.get());
    f();
    ALLOCATIONS.with(|c| c.get()) - before
}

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
    allocations_in(|| {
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
    })
}

/// `C.no-alloc` on the constant-inertia model, on the trait's default matrix path, and on a
/// URDF arm (panda, 9 dof, a tree) with the fused O(n) passivity torque.
#[test]
fn control_step_allocates_nothing() {
    let m = DMatrix::from_fn(7, 7, |i, j| if i == j { 2.0 + i as f64 } else { 0.1 });
    let model = ConstantInertia::new(m, vec![0.5; 7]).unwrap();
    assert_eq!(run_steps(model.clone()), 0, "fused path allocated");
    assert_eq!(
        run_steps(ava_control::model::MatrixPath(model)),
        0,
        "default matrix path allocated"
    );
    let panda =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference/panda.urdf");
    let panda = ava_control::dynamics::TreeModel::from_urdf_file(panda).unwrap();
    assert_eq!(run_steps(panda), 0, "tree model path allocated");
}

/// The counter works: an allocation is seen.
#[test]
fn counter_sees_allocations() {
    let n = allocations_in(|| {
        std::hint::black_box(vec![1u8; 16]);
    });
    assert_eq!(n, 1);
}
