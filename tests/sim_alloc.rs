//! The sampled mode's plant step allocates nothing: RK4 on the UR5 with a payload and
//! friction, and the saturation, with a global allocator counting this thread's allocations
//! only (the test harness's threads may allocate meanwhile).

use ava_control::app::shipped_robot;
use ava_control::sim::{Payload, Plant, Rk4, with_payload};
#[path = "common/counting_alloc.rs"]
mod counting_alloc;

use counting_alloc::{allocations_in, assert_counter_works};

#[test]
fn rk4_step_and_saturation_allocate_nothing() {
    let model = shipped_robot("ur5").unwrap();
    let payload = Payload {
        joint: "wrist_3_joint".into(),
        mass: 1.0,
        offset: [0.0, 0.0, 0.1],
    };
    let plant = Plant::new(with_payload(&model, &payload).unwrap())
        .with_friction(vec![0.3; 6])
        .unwrap()
        .with_torque_limit(Some(vec![150.0, 150.0, 150.0, 28.0, 28.0, 28.0]))
        .unwrap();
    let mut rk4 = Rk4::new(&plant);
    let mut q = vec![0.0, -1.0, 1.0, -1.5, -1.5, 0.0];
    let mut v = vec![0.1; 6];
    let cmd = vec![10.0, -200.0, 5.0, 1.0, 40.0, 0.0];
    let mut applied = vec![0.0; 6];
    let mut clipped = [false; 6];
    let mut ever = [false; 6];
    let (calls, _) = allocations_in(|| {
        for _ in 0..100 {
            plant.saturate(&cmd, &mut applied, &mut clipped);
            for (e, c) in ever.iter_mut().zip(&clipped) {
                *e |= *c;
            }
            rk4.step(&plant, &mut q, &mut v, &applied, 1e-3);
        }
    });
    assert_eq!(calls, 0, "allocations in 100 steps");
    assert_eq!(
        ever,
        [false, true, false, false, true, false],
        "joints 1 and 4 saturate"
    );
    assert!(q.iter().all(|x| x.is_finite()));
    assert_counter_works();
}
