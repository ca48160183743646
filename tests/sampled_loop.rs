//! `C.sampled-loop`: the zero-order-hold loop a robot runs (torque held over the period, σ and
//! ρ advanced at the samples), judged by the sampled decrease check of
//! `lyapunov::SampledDecrease` with its derived allowance (the trapezoid of the bounds of
//! (17), the hold's energy, twice the remainder estimate, and the rule that a period which does
//! not resolve the loop is a violation; `proofs/verification.md`, "The sampled loop").
//!
//! The figures asserted here are measured (tier `tested-only`): printed by each test with
//! `--nocapture`, and recorded in `docs/verification.md`.

use ava_control::app::Scenario;
use ava_control::app::gains::controller_toml;
use ava_control::app::shipped_robot;
use ava_control::design::{DesignTargets, design_gains};
use ava_control::sim::{Summary, simulate};
use ava_control::verification::LateTorque;

/// A sinusoid of amplitude 0.3 rad at 0.3 Hz on every joint of a shipped robot, sampled at
/// `rate`, with the gains designed for a loop at `design_rate` (`design_gains`, as
/// `ava gains --rate` prints them; a scenario without gains aims the design at its own rate);
/// no payload, no friction, the URDF's torque limits where it has them.
fn tracking_with(robot: &str, rate: f64, design_rate: f64, late: bool) -> Summary {
    let (n, center, amplitude, limit) = match robot {
        "ur5" => (6, vec![0.0, -1.0, 1.0, -1.5, -1.5, 0.0], vec![0.3; 6], true),
        "panda" => {
            let mut a = vec![0.3; 7];
            a.extend([0.005, 0.005]);
            (
                9,
                vec![0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.5, 0.01, 0.01],
                a,
                true,
            )
        }
        _ => (2, vec![0.3; 2], vec![0.3; 2], false),
    };
    let targets = DesignTargets {
        control_rate: design_rate,
        ..DesignTargets::default()
    };
    let design = design_gains(&shipped_robot(robot).unwrap(), &targets).unwrap();
    let text = format!(
        "name = \"sampled-{robot}\"\n[robot]\nname = \"{robot}\"\n[plant]\n{}\n{}\n\
         [trajectory]\nkind = \"sinusoid\"\ncenter = {center:?}\namplitude = {amplitude:?}\nfrequency = {:?}\n\
         [simulation]\nduration = 10.0\nmode = \"sampled\"\nrate = {rate:?}\n",
        if limit { "torque_limit = \"urdf\"" } else { "" },
        controller_toml(&design),
        vec![0.3; n],
    );
    let scenario = Scenario::from_toml(&text, ".").unwrap();
    let mut built = scenario.build().unwrap();
    let summary = if late {
        let mut late = LateTorque::new(built.controller);
        simulate(&built.plant, &mut late, &built.trajectory, &built.options)
    } else {
        simulate(
            &built.plant,
            built.controller.as_mut(),
            &built.trajectory,
            &built.options,
        )
    }
    .unwrap()
    .summary;
    let l = &summary.lyapunov;
    println!(
        "{robot:16} {rate:6} Hz late {late}: final error {:.2e}, saturated {:.2} s, decrease violations {} of {}, worst margin {:?}",
        summary.final_error_max,
        summary.saturation_time,
        l.decrease_violations,
        l.checked,
        l.worst_margin
    );
    summary
}

/// [`tracking_with`] with the default gains, designed for 1 kHz, at every rate: only the
/// sampling changes.
fn tracking(robot: &str, rate: f64, late: bool) -> Summary {
    tracking_with(robot, rate, 1000.0, late)
}

/// `C.sampled-loop` with the default (1 kHz) gains at 1 kHz, 250 Hz and 100 Hz on the shipped
/// UR5, at 1 kHz and 250 Hz on the Panda and the double pendulum (the Panda at 100 Hz:
/// `the_panda_at_100hz_needs_gains_for_its_rate`): each loop tracks to within 1e-2 rad (1e-3 at 1 kHz),
/// never saturates, and the pointwise (17) and the downstream bounds hold at every sample. The
/// sampled decrease check is silent at 1 kHz on the arms, not at every rate: elsewhere a few
/// periods (measured: at most 14 of 1001, UR5 at 100 Hz, and 34 of 2501, the double pendulum
/// at 250 Hz) exceed the second-order allowance, by at most 4e-7 J, which
/// the derived allowance does not cover (its neglected third-order terms and the plant
/// integrator's error, `proofs/verification.md`); the test bounds their share by 2 %, the
/// margin of the discrimination against the loops that do not converge (at least 90 %,
/// `a_loop_too_slow_to_converge_reports_violations`).
#[test]
fn shipped_robots_meet_the_sampled_decrease_at_1khz_250hz_and_100hz() {
    for (robot, rates) in [
        ("ur5", &[1000.0, 250.0, 100.0][..]),
        ("panda", &[1000.0, 250.0][..]),
        ("double_pendulum", &[1000.0, 250.0][..]),
    ] {
        for &rate in rates {
            let s = tracking(robot, rate, false);
            let l = &s.lyapunov;
            let error = if rate >= 1000.0 { 1e-3 } else { 1e-2 };
            assert!(s.final_error_max < error, "{robot} {rate}: {s:?}");
            assert_eq!(s.saturation_time, 0.0, "{robot} {rate}");
            assert_eq!(
                l.pointwise_violations + l.downstream_violations,
                0,
                "{robot} {rate}: {l:?}"
            );
            assert!(
                50 * l.decrease_violations <= l.checked,
                "{robot} {rate}: {l:?}"
            );
            assert!(l.worst_margin.unwrap() > -1e-6, "{robot} {rate}: {l:?}");
            // At 1 kHz on the two arms: no violation at all.
            if rate >= 1000.0 && robot != "double_pendulum" {
                assert_eq!(l.decrease_violations, 0, "{robot}: {l:?}");
            }
        }
    }
}

/// `C.sampled-loop`: a loop sampled too slowly to converge cannot report zero violations. The
/// UR5 at 20 Hz (final error 2 rad, saturated most of the run) and the double pendulum at
/// 100 Hz (final error 0.4 rad) report the sampled decrease violated on at least 90 % of the
/// periods (measured: 199 of 201, 999 of 1001); and experiment 1 at 20 Hz, which does not
/// converge, reports violations too (before the derived allowance it reported 0).
#[test]
fn a_loop_too_slow_to_converge_reports_violations() {
    for (robot, rate) in [("ur5", 20.0), ("double_pendulum", 100.0)] {
        let s = tracking(robot, rate, false);
        let l = &s.lyapunov;
        assert!(!s.converged, "{robot} {rate}: {s:?}");
        assert!(
            10 * l.decrease_violations >= 9 * l.checked,
            "{robot} {rate}: {l:?}"
        );
    }
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/experiment1.toml");
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("rate = 1000.0", "rate = 20.0");
    let s = Scenario::from_toml(&text, ".")
        .unwrap()
        .run(None)
        .unwrap()
        .summary;
    println!(
        "experiment1 at 20 Hz: converged {}, {:?}",
        s.converged, s.lyapunov
    );
    assert!(!s.converged);
    assert!(s.lyapunov.decrease_violations > 0, "{:?}", s.lyapunov);
}

/// `C.sampled-loop`, the catalogue's late torque: the UR5 at 1 kHz with every torque applied
/// one period late reports the sampled decrease violated, where the same loop on time reports
/// none (`shipped_robots_meet_the_sampled_decrease_at_1khz_250hz_and_100hz`).
#[test]
fn a_torque_applied_one_sample_late_is_reported() {
    for rate in [1000.0, 250.0] {
        let s = tracking("ur5", rate, true);
        assert!(
            s.lyapunov.decrease_violations > 0,
            "{rate}: {:?}",
            s.lyapunov
        );
    }
}

/// `C.sampled-loop`, the Panda at 100 Hz. With the gains designed for 1 kHz its fastest
/// upstream mode (max_q λ_max(M⁻¹H1) = 500/s where the arm is lightest) is 5 per period at
/// 100 Hz: the period does not resolve the loop, and the sampled decrease check flags far
/// more than the 2 % of periods of a resolved loop (measured 128 of 1001), although the
/// sinusoid is still tracked (1.1e-3 rad). With the gains designed for 100 Hz
/// (`ava gains --rate 100`: the design caps that mode at 0.5 per period) the check is silent
/// (measured 0 of 1001) and the loop, with its lower bandwidth, tracks to 3.2e-2 rad.
#[test]
fn the_panda_at_100hz_needs_gains_for_its_rate() {
    let fast = tracking("panda", 100.0, false);
    let l = &fast.lyapunov;
    assert!(fast.final_error_max < 1e-2, "{fast:?}");
    assert!(10 * l.decrease_violations >= l.checked, "{l:?}");
    let targets = DesignTargets {
        control_rate: 100.0,
        ..DesignTargets::default()
    };
    let design = design_gains(&shipped_robot("panda").unwrap(), &targets).unwrap();
    assert!(design.figures.fastest_rate_per_period <= 0.5 + 1e-12);
    let slow = tracking_with("panda", 100.0, 100.0, false);
    let l = &slow.lyapunov;
    assert_eq!(l.pointwise_violations + l.downstream_violations, 0, "{l:?}");
    assert!(50 * l.decrease_violations <= l.checked, "{l:?}");
    assert_eq!(slow.saturation_time, 0.0);
    assert!(slow.final_error_max < 0.1, "{slow:?}");
}
