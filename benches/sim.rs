//! A 10 s sampled closed-loop run of the UR5 at 1 kHz (uniting controller with the designed
//! gains of `app::default_design`, RK4 one substep per period, sinusoid on every joint): the cost of one simulation.

use ava_control::UnitingController;
use ava_control::app::default_design;
use ava_control::app::shipped_robot;
use ava_control::desired::Trajectory;
use ava_control::global::GlobalRole;
use ava_control::sim::{Mode, Plant, SimOptions, UnitingWithMonitors, simulate};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn sim(c: &mut Criterion) {
    let model = shipped_robot("ur5").unwrap();
    let n = model.dof();
    let design = default_design(&model).unwrap();
    let (spec, g1, g2) = (
        design.gains,
        design.downstream_global,
        design.upstream_global,
    );
    let gains = spec.validate(n).unwrap();
    let plant = Plant::new(model.clone());
    let trajectory = Trajectory::Sinusoid {
        center: vec![0.0, -1.0, 1.0, -1.5, -1.5, 0.0],
        amplitude: vec![0.3; 6],
        frequency: vec![0.25; 6],
        phase: None,
    };
    let options = SimOptions {
        mode: Mode::Sampled { substeps: 1 },
        rate: 1000.0,
        duration: 10.0,
        record_every: 10,
        ..SimOptions::default()
    };
    let mut group = c.benchmark_group("sim");
    group.sample_size(10);
    group.bench_function("ur5_ava_10s_1kHz", |b| {
        b.iter(|| {
            let ctrl = UnitingController::new(
                model.clone(),
                &gains,
                g1.build(GlobalRole::Downstream, n).unwrap(),
                g2.build(GlobalRole::Upstream, n).unwrap(),
            )
            .unwrap();
            let mut ava = UnitingWithMonitors::new("ava", ctrl);
            let r = simulate(&plant, &mut ava, &trajectory, &options).unwrap();
            black_box(r.summary.final_error_max)
        })
    });
    group.finish();
}

criterion_group!(benches, sim);
criterion_main!(benches);
