//! `ava obligations` on a small synthetic test log: the built binary reads the register it
//! embeds and gives each obligation the status of its evidence (passed, failed, incomplete).
//!
//! The three obligations used have one test each in the register: `M.skew`
//! (tests/dynamics_properties.rs), `C.law` (tests/controller_reference.rs) and `C.no-alloc`
//! (tests/controller_alloc.rs).

use std::path::PathBuf;
use std::process::{Command, Output};

const LOG: &str = "\
    Finished `release` profile [optimized + debuginfo] target(s) in 0.20s
     Running tests/dynamics_properties.rs (target/release/deps/dynamics_properties-0123456789abcdef)

running 1 test
test mass_derivative_minus_twice_c_is_skew ... ok

test result: ok. 1 passed; 0 failed; 0 ignored; 0 measured; 0 filtered out; finished in 0.50s

     Running tests/controller_reference.rs (target/release/deps/controller_reference-0123456789abcdef)

running 1 test
test every_reference_file_matches ... FAILED

failures:

---- every_reference_file_matches stdout ----
test every_reference_file_matches ... this line is test output, not a result
";

fn write_log(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join(name);
    std::fs::write(&path, LOG).unwrap();
    path
}

fn ava(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ava"))
        .args(args)
        // From a directory that is not the crate: the register is embedded.
        .current_dir(std::env::temp_dir())
        .output()
        .expect("the ava binary runs")
}

fn status_of(json: &serde_json::Value, id: &str) -> String {
    json["obligations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["id"] == id)
        .unwrap_or_else(|| panic!("{id} is not in the output"))["status"]
        .as_str()
        .unwrap()
        .to_string()
}

#[test]
fn statuses_from_a_synthetic_log() {
    let log = write_log("ava-obligations-cli.log");
    let log = log.to_str().unwrap();
    let out = ava(&["obligations", "--test-log", log, "--json"]);
    assert!(out.status.success(), "{out:?}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(status_of(&json, "M.skew"), "passed");
    assert_eq!(status_of(&json, "C.law"), "failed");
    assert_eq!(status_of(&json, "C.no-alloc"), "incomplete");
    // The full statement and test list are in the JSON.
    let law = json["obligations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["id"] == "C.law")
        .unwrap();
    assert_eq!(
        law["failed"][0],
        "tests/controller_reference.rs::every_reference_file_matches"
    );
    assert!(law["statement"].as_str().unwrap().len() > 20);

    // The table, filtered by prefix: one row per obligation, the failing test named.
    let out = ava(&["obligations", "--test-log", log, "--id", "C."]);
    assert!(out.status.success(), "{out:?}");
    let table = String::from_utf8(out.stdout).unwrap();
    let row = |id: &str| {
        table
            .lines()
            .find(|l| l.split_whitespace().next() == Some(id))
            .unwrap_or_else(|| panic!("no row {id} in\n{table}"))
            .to_string()
    };
    assert!(row("C.law").contains(" failed "), "{table}");
    assert!(row("C.no-alloc").contains(" incomplete "), "{table}");
    assert!(
        table.contains("failed: tests/controller_reference.rs::every_reference_file_matches"),
        "{table}"
    );
    assert!(!table.contains("M.skew"), "--id C. shows only C.*\n{table}");
    // The columns are aligned: every row's tier starts under the header's "tier".
    let column = |line: &str, word: &str| line.find(word).map(|at| line[..at].chars().count());
    let header = table.lines().find(|l| l.starts_with("ID ")).unwrap();
    let tier_column = column(header, "  tier  ").unwrap();
    for id in ["C.law", "C.no-alloc", "C.reference-acceleration"] {
        let line = row(id);
        let tier = ["  tested-only ", "  derived-here ", "  machine-checked "]
            .iter()
            .find_map(|t| column(&line, t));
        assert_eq!(tier, Some(tier_column), "{id} is not aligned:\n{table}");
    }

    let out = ava(&["obligations", "--test-log", log, "--id", "M.skew"]);
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(row_has(&table, "M.skew", " passed "), "{table}");
}

fn row_has(table: &str, id: &str, what: &str) -> bool {
    table
        .lines()
        .any(|l| l.split_whitespace().next() == Some(id) && l.contains(what))
}

#[test]
fn require_pass_sets_the_exit_code() {
    let log = write_log("ava-obligations-cli-require.log");
    let log = log.to_str().unwrap();
    let out = ava(&[
        "obligations",
        "--test-log",
        log,
        "--id",
        "M.skew",
        "--require-pass",
    ]);
    assert!(out.status.success(), "{out:?}");
    let out = ava(&[
        "obligations",
        "--test-log",
        log,
        "--id",
        "C.",
        "--require-pass",
    ]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("did not pass"));
    // A missing log file named on the command line is an input error.
    let out = ava(&["obligations", "--test-log", "/nonexistent/ava-test.log"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let out = ava(&["obligations", "--test-log", log, "--id", "Z9"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
}
