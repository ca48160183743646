//! Scenario files: the shipped ones parse and build, errors name the key (unknown, missing,
//! invalid), the payload enters the plant and not the controller's model, and the tracking
//! target with the shipped gains.

use ava_control::RobotModel;
use ava_control::app::shipped_robot;
use ava_control::app::{Scenario, ScenarioError};
use ava_control::sim::{Payload, with_payload};
use nalgebra::DMatrix;
use std::path::Path;

const BASE: &str = r#"
name = "t"
[robot]
name = "double_pendulum"
[controller]
kind = "ava"
[trajectory]
kind = "hold"
position = [0.1, 0.2]
[simulation]
duration = 0.1
"#;

fn error_of(text: &str) -> String {
    match Scenario::from_toml(text, ".").and_then(|s| s.build().map(|_| ())) {
        Ok(()) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn base_scenario_builds_and_runs() {
    let s = Scenario::from_toml(BASE, ".").unwrap();
    let r = s.run(None).unwrap();
    assert_eq!(r.summary.samples, 101);
}

#[test]
fn unknown_keys_are_named() {
    for (text, key) in [
        (
            BASE.replace("duration = 0.1", "duration = 0.1\nrat = 5"),
            "rat",
        ),
        (BASE.replace("[robot]", "[robot]\nmass = 3"), "mass"),
        (
            BASE.replace("kind = \"ava\"", "kind = \"ava\"\nk1 = 3"),
            "k1",
        ),
        (format!("colour = 1\n{BASE}"), "colour"),
        (
            BASE.replace("position = [0.1, 0.2]", "position = [0.1, 0.2]\nspeed = 1"),
            "speed",
        ),
    ] {
        let e = error_of(&text);
        assert!(e.contains(&format!("`{key}`")), "{key}: {e}");
    }
}

#[test]
fn missing_keys_are_named() {
    for (text, key) in [
        (BASE.replace("duration = 0.1", ""), "duration"),
        (BASE.replace("position = [0.1, 0.2]", ""), "position"),
        (
            BASE.replace("kind = \"ava\"", "kind = \"pd\"\nkp = 1"),
            "kd",
        ),
    ] {
        let e = error_of(&text);
        assert!(e.contains(key), "{key}: {e}");
    }
}

#[test]
fn invalid_values_name_the_key() {
    let gains = "\n[controller.gains]\nk1 = 1\nk2 = 1\nk3 = 2\nh1 = 1\nh2 = 3\nh3 = 1\nsigma_bar = 0.1\nrho_bar = 0.1\n";
    let with_gains = BASE.replace("kind = \"ava\"", &format!("kind = \"ava\"{gains}"));
    let cases = [
        (with_gains.clone(), "controller.gains.k2"),
        (
            with_gains
                .replace("k1 = 1", "k1 = -1")
                .replace("k2 = 1", "k2 = 3"),
            "controller.gains.k1",
        ),
        (
            BASE.replace("position = [0.1, 0.2]", "position = [0.1]"),
            "trajectory.position",
        ),
        (
            BASE.replace("duration = 0.1", "duration = -1"),
            "simulation.duration",
        ),
        (
            BASE.replace("\"double_pendulum\"", "\"r2d2\""),
            "robot.name",
        ),
        (
            format!("{BASE}\n[plant]\ntorque_limit = [1.0, 0.0]\n"),
            "plant.torque_limit",
        ),
        (
            format!("{BASE}\n[plant.payload]\njoint = \"nope\"\nmass = 1.0\n"),
            "plant.payload",
        ),
        (
            format!(
                "{BASE}\n[switch]\nat = 0.05\n[switch.controller]\nkind = \"slotine_li\"\nlambda = 0\nkd = 1\n"
            ),
            "switch.controller.lambda",
        ),
    ];
    for (text, key) in cases {
        let e = error_of(&text);
        assert!(e.contains(&format!("`{key}`")), "{key}: {e}");
    }
}

#[test]
fn shipped_scenarios_parse_and_build() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            Scenario::load(&path)
                .and_then(|s| s.build().map(|_| ()))
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            count += 1;
        }
    }
    assert!(count >= 3);
}

/// The payload is in the plant's inertia and gravity, not in the model's: the gravity torques
/// differ by the payload's weight times its lever arm, M differs, and a zero payload copies the
/// tree exactly.
#[test]
fn payload_enters_the_plant_only() {
    let model = shipped_robot("ur5").unwrap();
    let q = [0.0, -1.0, 1.0, -1.5, -1.5, 0.0];
    let gravity = |m: &ava_control::dynamics::TreeModel| {
        let mut ws = m.workspace();
        let mut g = vec![0.0; 6];
        m.gravity(&mut ws, &q, &mut g).unwrap();
        let mut mass = DMatrix::zeros(6, 6);
        m.mass_matrix(&mut ws, &q, &mut mass).unwrap();
        (g, mass)
    };
    let zero = with_payload(
        &model,
        &Payload {
            joint: "wrist_3_joint".into(),
            mass: 0.0,
            offset: [0.0; 3],
        },
    )
    .unwrap();
    let (g0, m0) = gravity(&model);
    let (gz, mz) = gravity(&zero);
    for j in 0..6 {
        assert!((g0[j] - gz[j]).abs() < 1e-12);
    }
    assert!((&m0 - &mz).amax() < 1e-12);
    let heavy = with_payload(
        &model,
        &Payload {
            joint: "wrist_3_joint".into(),
            mass: 2.5,
            offset: [0.0, 0.0, 0.05],
        },
    )
    .unwrap();
    let (gh, mh) = gravity(&heavy);
    // The shoulder lift carries the payload at roughly the arm's reach (> 0.3 m).
    assert!((gh[1] - g0[1]).abs() > 2.5 * 9.81 * 0.3, "{gh:?} vs {g0:?}");
    assert!((&mh - &m0).amax() > 0.1);
}

/// With the shipped (default) gains, a sinusoid on every UR5 joint is tracked to within
/// 1e-3 rad after the transient (t ≥ 2 s), within the effort limits.
#[test]
fn tracking_target_with_the_shipped_gains() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/tracking.toml");
    let r = Scenario::load(path).unwrap().run(None).unwrap();
    let worst = r
        .samples
        .iter()
        .filter(|s| s.t >= 2.0)
        .flat_map(|s| s.q.iter().zip(&s.q_d).map(|(q, d)| (q - d).abs()))
        .fold(0.0f64, f64::max);
    eprintln!("tracking: max |xi~| over t >= 2 s {worst:.3e} rad");
    assert!(worst < 1e-3, "tracking error after the transient {worst:e}");
    assert_eq!(r.summary.saturation_time, 0.0);
}

#[test]
fn io_errors_name_the_path() {
    let e = Scenario::load("/nonexistent/scenario.toml").unwrap_err();
    assert!(matches!(e, ScenarioError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/scenario.toml"));
}

/// Saturation time counts the periods over which a clipped torque was held: never more than
/// the simulated time (the last sample's torque acts over no period).
#[test]
fn saturation_time_counts_held_periods() {
    // Gains given: the gain design refuses a limit below the gravity torque.
    let text = BASE
        .replace(
            "name = \"double_pendulum\"",
            "name = \"double_pendulum\"\n[plant]\ntorque_limit = 1e-6",
        )
        .replace(
            "kind = \"ava\"",
            "kind = \"ava\"\ndownstream_global = { kind = \"none\" }\nupstream_global = { kind = \"none\" }\n\
             [controller.gains]\nk1 = 1\nk2 = 2\nk3 = 1\nh1 = 1\nh2 = 2\nh3 = 1\nsigma_bar = 0.1\nrho_bar = 0.1",
        )
        .replace("duration = 0.1", "duration = 0.01");
    let s = Scenario::from_toml(&text, ".")
        .unwrap()
        .run(None)
        .unwrap()
        .summary;
    assert!(
        (s.saturation_time - 0.01).abs() < 1e-12,
        "{}",
        s.saturation_time
    );
}

/// A duration that is not a whole number of control periods, or shorter than one, is refused
/// and names the key; so is a switch time outside the run.
#[test]
fn durations_and_switch_times_are_checked() {
    let bad = BASE.replace("duration = 0.1", "duration = 0.0004");
    assert!(
        error_of(&bad).contains("simulation.duration"),
        "{}",
        error_of(&bad)
    );
    let bad = BASE.replace("duration = 0.1", "duration = 0.1005");
    assert!(
        error_of(&bad).contains("simulation.duration"),
        "{}",
        error_of(&bad)
    );
    let switch = format!("{BASE}\n[switch]\nat = -1.0\n[switch.controller]\nkind = \"ava\"\n");
    assert!(
        error_of(&switch).contains("switch.at"),
        "{}",
        error_of(&switch)
    );
}

/// A value of the wrong type inside `[controller]` (an internally tagged table, where the TOML
/// parser reports only the table) names its key.
#[test]
fn mistyped_controller_values_name_the_key() {
    let typed = |extra: &str| {
        let text = BASE.replace("kind = \"ava\"", &format!("kind = \"ava\"\n{extra}"));
        error_of(&text)
    };
    let e = typed("sigma0 = \"a\"");
    assert!(
        e.contains("controller.sigma0") && e.contains("a number"),
        "{e}"
    );
    let e = typed(
        "[controller.gains]\nk1 = [1.0, true]\nk2 = 2.0\nk3 = 1.0\nh1 = 1.0\nh2 = 2.0\nh3 = 1.0\nsigma_bar = 0.1\nrho_bar = 0.1",
    );
    assert!(e.contains("controller.gains.k1"), "{e}");
}

/// A run into a folder writes `summary.json` (the run's summary) and the five figures, each an
/// SVG with the scenario's name in its caption and its solid quantity's lines in the legend
/// (the dashed one's are not there), besides `trajectory.csv`.
#[test]
fn a_run_writes_its_summary_and_five_figures() {
    let dir = std::env::temp_dir().join(format!("ava-sim-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let s = Scenario::from_toml(BASE, ".").unwrap();
    let (r, _) = s.run_with(Some(&dir), false).unwrap();
    let read = |file: &str| std::fs::read_to_string(dir.join(file)).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&read("summary.json")).unwrap();
    assert_eq!(summary, serde_json::to_value(&r.summary).unwrap());
    assert_eq!(
        read("trajectory.csv").lines().count(),
        1 + r.summary.samples
    );
    for (file, caption, solid, dashed) in [
        (
            "positions.svg",
            "t: joint positions q",
            "q joint1",
            Some("q_d joint1"),
        ),
        (
            "windows_state.svg",
            "t: window states",
            "sigma joint2",
            Some("rho joint2"),
        ),
        (
            "windows.svg",
            "t: windows E_sigma",
            "E_sigma joint1",
            Some("E_rho joint1"),
        ),
        (
            "torques.svg",
            "t: applied torque",
            "tau joint2",
            Some("tau_cmd joint2"),
        ),
        ("storage.svg", "t: U = 1/2 s^T M s", "U", None),
    ] {
        let svg = read(file);
        assert!(svg.starts_with("<svg"), "{file}");
        assert!(
            svg.contains(caption) && !svg.contains("no data"),
            "{file}: {caption}"
        );
        // A legend entry is a text element's whole content, on a line of its own.
        assert!(svg.contains(&format!("\n{solid}\n")), "{file}: {solid}");
        if let Some(dashed) = dashed {
            assert!(!svg.contains(&format!("\n{dashed}\n")), "{file}: {dashed}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
