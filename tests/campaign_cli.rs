//! `ava campaign` end to end: a small campaign writes its report, histogram and summary; a
//! case file replays the case it names; bad arguments are refused with exit code 2.

use ava_control::verification::campaign::{CaseFile, Family, Sampler};
use std::path::PathBuf;
use std::process::{Command, Output};

fn ava(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ava"))
        .args(args)
        .output()
        .expect("the ava binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ava-campaign-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn a_small_campaign_writes_its_report() {
    let dir = scratch("small");
    let out = ava(&[
        "campaign",
        "--cases",
        "6",
        "--dof-max",
        "2",
        "--seed",
        "5",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("cases 0..6"), "{stdout}");
    assert!(stdout.contains("failed 0"), "{stdout}");
    for id in ["T2.ugas", "T2.ugb", "L4.decrease", "T3.cascade"] {
        assert!(stdout.contains(id), "summary lacks {id}");
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["cases"], 6);
    assert_eq!(report["seed"], 5);
    assert!(
        std::fs::read_to_string(dir.join("report.md"))
            .unwrap()
            .contains("| `T2.ugb` |")
    );
    assert!(
        std::fs::read_to_string(dir.join("convergence.svg"))
            .unwrap()
            .contains("<svg")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_case_file_replays_its_case() {
    let dir = scratch("replay");
    std::fs::create_dir_all(&dir).unwrap();
    let family = Family::Constant {
        dof_min: 1,
        dof_max: 2,
        max_condition: 100.0,
    };
    let sampler = Sampler::new(family, None).unwrap();
    let file = dir.join("case.toml");
    let case = CaseFile::new(&sampler, 9, 3);
    std::fs::write(&file, toml::to_string(&case).unwrap()).unwrap();
    let out = ava(&["campaign", "--replay", file.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("case 3 of seed 9"), "{stdout}");
    assert!(
        stdout.contains("T2.ugas") && stdout.contains("held"),
        "{stdout}"
    );
    // An edited file no longer matches what its seed and index give: refused, not replayed.
    let mut edited = case.clone();
    edited.drawn.initial.velocity[0] += 1.0;
    std::fs::write(&file, toml::to_string(&edited).unwrap()).unwrap();
    let out = ava(&["campaign", "--replay", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("differ"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_arguments_exit_with_2() {
    for args in [
        &["campaign", "--cases", "0"][..],
        &["campaign", "--budget", "-1"],
        &["campaign", "--robot", "r2d2"],
        &["campaign", "--dof-min", "3", "--dof-max", "2"],
        &["campaign", "--urdf", "/nonexistent.urdf"],
    ] {
        let out = ava(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: "));
    }
}
