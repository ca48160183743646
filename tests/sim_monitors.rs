//! The Lyapunov monitors along simulated runs: silent on the nominal loop, reporting the
//! violations that an unmodeled friction or a saturated torque cause.

use ava_control::app::Scenario;
use std::path::Path;

fn tracking(extra_plant: &str) -> ava_control::sim::Summary {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/tracking.toml");
    let text = std::fs::read_to_string(path).unwrap().replace(
        "torque_limit = \"urdf\"",
        &format!("torque_limit = \"urdf\"\n{extra_plant}"),
    );
    Scenario::from_toml(&text, ".")
        .unwrap()
        .run(None)
        .unwrap()
        .summary
}

/// Plant = model, no saturation, 1 kHz: every check of the 10 001 samples holds.
#[test]
fn nominal_tracking_has_no_violation() {
    let s = tracking("");
    assert_eq!(s.lyapunov.checked, 10_001);
    assert_eq!(s.lyapunov.violations, 0, "{:?}", s.lyapunov);
}

/// Unmodeled viscous friction (2 N m s/rad on every joint) breaks the decrease of U along the
/// plant's trajectory: reported on most samples, while the pointwise (17) on the law's output
/// still holds (it does not see the plant).
#[test]
fn unmodeled_friction_is_reported() {
    let s = tracking("friction = 2.0");
    let l = s.lyapunov;
    assert!(l.decrease_violations > l.checked / 2, "{l:?}");
    assert_eq!(l.pointwise_violations, 0);
    assert!(l.worst_margin.unwrap() < 0.0);
}

/// The local controller alone on experiment 1 saturates: the monitor reports the samples where
/// the applied torque departs from the law.
#[test]
fn saturation_is_reported() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/experiment1.toml");
    let mut scenario = Scenario::load(path).unwrap();
    if let ava_control::app::scenario::ControllerSpec::Ava { gains, .. } = &scenario.controller {
        scenario.controller = ava_control::app::scenario::ControllerSpec::Local {
            gains: gains.clone(),
        };
    }
    let s = scenario.run(None).unwrap().summary;
    assert!(s.saturation_time > 0.0);
    assert!(s.lyapunov.decrease_violations > 0, "{:?}", s.lyapunov);
}
