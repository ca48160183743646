//! Issue 13 through the `ava` binary: each hostile input of the issue exits with code 2 and a
//! message naming the limit, quickly; an output folder that is a file is refused before the
//! campaign runs; a flagged case replays with the budget its file records.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ava(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ava"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the ava binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("ava-reliability-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Exit code 2, and stderr mentions every needle.
fn refused(out: &Output, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for n in needles {
        assert!(stderr.contains(n), "stderr lacks {n:?}: {stderr}");
    }
}

#[test]
fn hostile_arguments_exit_with_2_and_name_the_limit() {
    let dir = scratch("args");
    let deep = format!(
        "<robot name=\"r\">{}{}</robot>",
        "<a>".repeat(30_000),
        "</a>".repeat(30_000)
    );
    std::fs::write(dir.join("deep.urdf"), deep).unwrap();
    let cases: [(&[&str], &[&str]); 9] = [
        (&["bench", "--urdf", "deep.urdf"], &["64 levels"]),
        (
            &["campaign", "--urdf", "deep.urdf", "--quiet"],
            &["64 levels"],
        ),
        (
            &["campaign", "--cases", "1000000000", "--quiet"],
            &["cases <= 1000000"],
        ),
        (
            &["campaign", "--dof-max", "1000000", "--quiet"],
            &["max <= 32"],
        ),
        (
            &[
                "campaign",
                "--first-index",
                "18446744073709551615",
                "--quiet",
            ],
            &["largest index"],
        ),
        (
            &["campaign", "--threads", "100000", "--quiet"],
            &["threads <= 256"],
        ),
        (&["campaign", "--budget", "1e300", "--quiet"], &["--budget"]),
        (&["theorem1", "--ode-tol", "1"], &["--ode-tol", "1e-3"]),
        (&["bench", "--urdf", "/dev/zero"], &["not a regular file"]),
    ];
    for (args, needles) in cases {
        refused(&ava(args, &dir), needles);
    }
    // Nothing was written by any of them.
    let entries: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(entries.len(), 1, "{entries:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn hostile_scenarios_exit_with_2() {
    let dir = scratch("scenarios");
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/experiment1.toml"
    ))
    .unwrap();
    let edits: [(&str, &str, &[&str]); 6] = [
        ("name = \"experiment1\"", "name = \"../../x\"", &["`name`"]),
        ("name = \"experiment1\"", "name = \"\"", &["`name`"]),
        (
            "name = \"experiment1\"",
            "name = \"e\"\noutput = \"/tmp/elsewhere\"",
            &["`output`"],
        ),
        (
            "mode = \"sampled\"",
            "mode = \"continuous\"\nrtol = 1e10\natol = 1e10",
            &["simulation.rtol"],
        ),
        (
            "rate = 1000.0",
            "rate = 1000.0\nsubsteps = 100000000000",
            &["simulation.substeps", "1000"],
        ),
        (
            "duration = 8.0",
            "duration = 100000.0",
            &["record_every", "record_every >="],
        ),
    ];
    for (from, to, needles) in edits {
        assert!(base.contains(from), "{from}");
        std::fs::write(dir.join("s.toml"), base.replacen(from, to, 1)).unwrap();
        refused(&ava(&["simulate", "s.toml"], &dir), needles);
    }
    assert!(
        !dir.join("out").exists(),
        "a refused scenario wrote nothing"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_output_folder_is_checked_before_the_work() {
    let dir = scratch("out");
    std::fs::write(dir.join("afile"), "x").unwrap();
    let start = std::time::Instant::now();
    let out = ava(
        &["campaign", "--cases", "100000", "--quiet", "--out", "afile"],
        &dir,
    );
    refused(&out, &["afile", "not a folder"]);
    // Refused before any of the 100,000 cases ran (they take minutes).
    assert!(start.elapsed().as_secs() < 60);
    // An experiment folder holding files no ava run wrote: refused before the runs.
    std::fs::create_dir_all(dir.join("mine/experiment1")).unwrap();
    std::fs::write(dir.join("mine/experiment1/keep.txt"), "keep").unwrap();
    let out = ava(&["reproduce", "--out", "mine"], &dir);
    refused(&out, &["--force"]);
    assert_eq!(
        std::fs::read_to_string(dir.join("mine/experiment1/keep.txt")).unwrap(),
        "keep"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_second_campaign_replaces_the_first_and_its_case_files_replay_as_flagged() {
    let dir = scratch("campaign");
    let run = |seed: &str| {
        ava(
            &[
                "campaign",
                "--cases",
                "3",
                "--dof-max",
                "2",
                "--seed",
                seed,
                "--budget",
                "0.01",
                "--quiet",
                "--out",
                "c",
            ],
            &dir,
        )
    };
    let out = run("1");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let first: Vec<_> = std::fs::read_dir(dir.join("c/cases")).unwrap().collect();
    assert!(!first.is_empty());
    // The second seed's report lists its own flagged cases, and the folder holds only those.
    std::fs::write(dir.join("c/cases/case-999.toml"), "stale").unwrap();
    let out = run("2");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("replacing the earlier run"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!dir.join("c/cases/case-999.toml").exists());
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("c/report.json")).unwrap()).unwrap();
    assert_eq!(report["seed"], 2);
    let listed = report["flagged"].as_array().unwrap().len();
    let files = std::fs::read_dir(dir.join("c/cases")).unwrap().count();
    assert_eq!(listed, files);
    // Inconclusive under --budget 0.01, and inconclusive again on replay without --budget:
    // the file carries the budget.
    let case = std::fs::read_dir(dir.join("c/cases"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let text = std::fs::read_to_string(&case).unwrap();
    assert!(text.contains("budget = 0.01"), "{text}");
    let out = ava(&["campaign", "--replay", case.to_str().unwrap()], &dir);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("budget 0.01 s (from the case file)"),
        "{stdout}"
    );
    assert!(stdout.contains("inconclusive"), "{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}
