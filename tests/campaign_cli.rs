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

/// `ava campaign` on cases first..first+cases of seed 5 (1-2 joints), one thread, into `out`.
fn campaign(first: u64, cases: u64, out: &std::path::Path) -> Output {
    ava(&[
        "campaign",
        "--cases",
        &cases.to_string(),
        "--first-index",
        &first.to_string(),
        "--dof-max",
        "2",
        "--seed",
        "5",
        "--threads",
        "1",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn a_small_campaign_writes_its_report() {
    let dir = scratch("small");
    let out = campaign(0, 6, &dir);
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

fn report_without_wall_time(dir: &std::path::Path) -> serde_json::Value {
    let mut report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    report.as_object_mut().unwrap().remove("elapsed");
    report
}

#[test]
fn merged_shards_are_the_campaign_run_at_once() {
    let root = scratch("merge");
    let (whole, a, b, merged) = (
        root.join("whole"),
        root.join("a"),
        root.join("b"),
        root.join("merged"),
    );
    for (first, cases, dir) in [(0, 5, &whole), (0, 2, &a), (2, 3, &b)] {
        let out = campaign(first, cases, dir);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // Given in either order: the merge sorts the shards by their first index.
    let out = ava(&[
        "campaign",
        "--merge",
        b.to_str().unwrap(),
        a.to_str().unwrap(),
        "--dof-max",
        "2",
        "--out",
        merged.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("cases 0..5"), "{stdout}");
    assert_eq!(
        report_without_wall_time(&merged),
        report_without_wall_time(&whole)
    );
    assert_eq!(
        std::fs::read_to_string(merged.join("convergence.svg")).unwrap(),
        std::fs::read_to_string(whole.join("convergence.svg")).unwrap()
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_merge_of_other_campaigns_is_refused_with_2() {
    let root = scratch("merge-refused");
    let (a, c) = (root.join("a"), root.join("c"));
    for (first, dir) in [(0, &a), (3, &c)] {
        let out = campaign(first, 2, dir);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let dirs = |x: &PathBuf, y: &PathBuf| {
        [
            x.to_str().unwrap().to_owned(),
            y.to_str().unwrap().to_owned(),
        ]
    };
    let [pa, pc] = dirs(&a, &c);
    let out_dir = root.join("out");
    let out_dir = out_dir.to_str().unwrap();
    let missing = root.join("missing");
    let missing = missing.to_str().unwrap();
    for (args, names) in [
        // Case 2 is in neither: not one campaign.
        (vec![&pa[..], &pc[..], "--dof-max", "2"], "gap"),
        // The flags' family is not the shards'.
        (
            vec![&pa[..], "--dof-max", "3"],
            "the flags give constant SPD inertias, 1-3",
        ),
        (vec![missing, "--dof-max", "2"], "missing/report.json"),
        // The seed is the shards' own, not a flag of the merge.
        (
            vec![&pa[..], "--dof-max", "2", "--seed", "5"],
            "cannot be used with '--seed",
        ),
    ] {
        let mut full = vec!["campaign", "--merge"];
        full.extend(args.iter().copied());
        full.extend(["--out", out_dir]);
        let out = ava(&full);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{full:?}: {stderr}");
        assert!(
            stderr.starts_with("error: ") && stderr.contains(names),
            "{full:?}: {stderr}"
        );
        assert!(
            !root.join("out").exists(),
            "a refused merge wrote {out_dir}"
        );
    }
    let _ = std::fs::remove_dir_all(&root);
}
