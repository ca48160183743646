//! A saved libtest log and the status of each obligation's evidence in it.
//!
//! The log is what `cargo test --release 2>&1 | tee target/ava-test.log` writes (`.ci/run`
//! saves it): cargo's `Running tests/foo.rs (…)`, `Running unittests src/lib.rs (…)` and
//! `Doc-tests ava_control` headers, each followed by libtest's `test NAME ... ok|FAILED|ignored`
//! lines; then, appended by `.ci/run`, the output of the proof checkers
//! (`proofs/coq/check.sh`, `proofs/fp/check.sh`), whose header `Running proofs/coq/check.sh`
//! is followed by one `test proofs/coq/FILE.v::Lemma ... ok` line per proof that checked.

use super::schema::{Evidence, Obligation, ProofItem};
use serde::Serialize;
use std::collections::BTreeMap;

/// The result of one test in the log.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TestResult {
    /// `ok`.
    Ok,
    /// `FAILED`.
    Failed,
    /// `ignored` (with or without a reason): it did not run.
    Ignored,
}

/// Which test binary a group of results came from.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Binary {
    /// `Running tests/foo.rs (…)`: an integration test file.
    Integration(String),
    /// `Running unittests src/lib.rs (…)` (or a binary's main.rs): the unit tests of a target.
    Unit(String),
    /// `Doc-tests CRATE`.
    Doc(String),
    /// `Running proofs/…/check.sh`: a proof checker (its `test` lines name proof items).
    Proofs(String),
}

/// The test results of a libtest log, per binary (a binary that ran twice keeps the last run).
#[derive(Debug, Default, PartialEq)]
pub struct TestLog {
    /// The results of each binary, by test name.
    pub results: BTreeMap<Binary, BTreeMap<String, TestResult>>,
}

impl TestLog {
    /// Parses a log; lines it does not recognize (compiler output, test stdout, summaries) are
    /// skipped, and colour codes (`CARGO_TERM_COLOR=always`, `--color always`) are ignored.
    /// Test lines before any binary header are dropped.
    pub fn parse(text: &str) -> Self {
        let mut log = TestLog::default();
        let mut current: Option<Binary> = None;
        for line in text.lines() {
            let plain = strip_ansi(line);
            let trimmed = plain.trim();
            if let Some(rest) = trimmed.strip_prefix("Running ") {
                let target = rest.split(" (").next().unwrap_or("").replace('\\', "/");
                let binary = match target.strip_prefix("unittests ") {
                    Some(src) => Binary::Unit(src.trim().to_string()),
                    None if target.starts_with("proofs/") => {
                        Binary::Proofs(target.trim().to_string())
                    }
                    None => Binary::Integration(target.trim().to_string()),
                };
                log.results.insert(binary.clone(), BTreeMap::new());
                current = Some(binary);
            } else if let Some(krate) = trimmed.strip_prefix("Doc-tests ") {
                let binary = Binary::Doc(krate.trim().to_string());
                log.results.insert(binary.clone(), BTreeMap::new());
                current = Some(binary);
            } else if let Some(rest) = trimmed.strip_prefix("test ") {
                let Some((name, result)) = rest.rsplit_once(" ... ") else {
                    continue;
                };
                let outcome = match result.trim() {
                    "ok" => TestResult::Ok,
                    "FAILED" => TestResult::Failed,
                    r if r.starts_with("ignored") => TestResult::Ignored,
                    _ => continue,
                };
                if let Some(b) = &current {
                    log.results
                        .entry(b.clone())
                        .or_default()
                        .insert(name.replace('\\', "/"), outcome);
                }
            }
        }
        log
    }

    /// The number of test results in the log.
    pub fn len(&self) -> usize {
        self.results.values().map(BTreeMap::len).sum()
    }

    /// Whether the log has no test result.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The results of the machine-checked proof `item` in the log's proof checkers (empty if
    /// no checker reported it: a checker prints its items only when every one checked).
    pub fn lookup_proof(&self, item: &ProofItem) -> Vec<TestResult> {
        let key = item.to_string();
        self.results
            .iter()
            .filter(|(b, _)| matches!(b, Binary::Proofs(_)))
            .filter_map(|(_, tests)| tests.get(&key).copied())
            .collect()
    }

    /// The results that `evidence` refers to; empty if the log has none. `tests/FILE.rs::fn`
    /// is the test fn of the binary of tests/FILE.rs; `src/PATH.rs::fn` a unit test of the
    /// library (or of the ava binary, for src/bin/ava/) whose path is PATH's module and ends
    /// with `::fn`; `doctest:FILE` every doctest of FILE.
    pub fn lookup(&self, evidence: &Evidence) -> Vec<TestResult> {
        let (file, name) = match evidence {
            Evidence::Doctest { file } => {
                let prefix = format!("{file} - ");
                return self
                    .results
                    .iter()
                    .filter(|(b, _)| matches!(b, Binary::Doc(_)))
                    .flat_map(|(_, tests)| tests.iter())
                    .filter(|(name, _)| name.starts_with(&prefix))
                    .map(|(_, o)| *o)
                    .collect();
            }
            Evidence::Test { file, name } => (file, name),
        };
        let suffix = format!("::{name}");
        if file.starts_with("tests/") {
            let Some(tests) = self.results.get(&Binary::Integration(file.clone())) else {
                return Vec::new();
            };
            return tests
                .iter()
                .filter(|(t, _)| *t == name || t.ends_with(&suffix))
                .map(|(_, o)| *o)
                .collect();
        }
        let Some((target, module)) = unit_target(file) else {
            return Vec::new();
        };
        let Some(tests) = self.results.get(&Binary::Unit(target)) else {
            return Vec::new();
        };
        tests
            .iter()
            .filter(|(t, _)| {
                let in_module = module.is_empty() || t.starts_with(&format!("{module}::"));
                in_module && t.ends_with(&suffix)
            })
            .map(|(_, o)| *o)
            .collect()
    }
}

/// `line` without ANSI escape sequences (ESC `[` parameters, then one final letter).
fn strip_ansi(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            if chars.next() == Some('[') {
                for d in chars.by_ref() {
                    if d.is_ascii_alphabetic() {
                        break;
                    }
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// The unit-test target and module path of a source file: `src/window.rs` → (`src/lib.rs`,
/// `window`), `src/model/mod.rs` → (`src/lib.rs`, `model`), `src/bin/ava/error.rs` →
/// (`src/bin/ava/main.rs`, `error`), `src/lib.rs` → (`src/lib.rs`, ``).
pub fn unit_target(file: &str) -> Option<(String, String)> {
    let path = file.strip_suffix(".rs")?;
    let (target, rest) = if let Some(rest) = path.strip_prefix("src/bin/ava/") {
        ("src/bin/ava/main.rs", rest)
    } else {
        ("src/lib.rs", path.strip_prefix("src/")?)
    };
    let rest = rest.strip_suffix("/mod").unwrap_or(rest);
    let module = match rest {
        "lib" | "main" => String::new(),
        _ => rest.replace('/', "::"),
    };
    Some((target.to_string(), module))
}

/// The status of one obligation's evidence.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Status {
    /// Every evidence test ran and passed.
    Passed,
    /// These evidence tests failed.
    Failed {
        /// The failing evidence entries.
        failed: Vec<String>,
    },
    /// These evidence tests are not in the log, or were ignored.
    Incomplete {
        /// The entries that did not run.
        missing: Vec<String>,
    },
    /// No log was read.
    NoLog,
}

impl Status {
    /// The status as the table shows it.
    pub fn label(&self) -> &'static str {
        match self {
            Status::Passed => "passed",
            Status::Failed { .. } => "failed",
            Status::Incomplete { .. } => "incomplete",
            Status::NoLog => "no log",
        }
    }
}

/// The status of `obligation` in `log` (`None`: no log): failed if one of its tests (or
/// proofs) failed, else incomplete if one did not run (a machine-checked proof the log's
/// checkers did not report as checked counts as not run), else passed.
pub fn status(obligation: &Obligation, log: Option<&TestLog>) -> Status {
    let Some(log) = log else {
        return Status::NoLog;
    };
    let (mut failed, mut missing) = (Vec::new(), Vec::new());
    let results = obligation
        .tests
        .iter()
        .map(|e| (e.to_string(), log.lookup(e)))
        .chain(
            obligation
                .machine
                .iter()
                .map(|p| (p.to_string(), log.lookup_proof(p))),
        );
    for (name, outcomes) in results {
        if outcomes.contains(&TestResult::Failed) {
            failed.push(name);
        } else if outcomes.is_empty() || outcomes.contains(&TestResult::Ignored) {
            missing.push(name);
        }
    }
    if !failed.is_empty() {
        Status::Failed { failed }
    } else if !missing.is_empty() {
        Status::Incomplete { missing }
    } else {
        Status::Passed
    }
}

#[cfg(test)]
mod tests {
    use super::super::schema::Register;
    use super::*;

    const LOG: &str = "\
   Compiling ava-control v0.1.0 (/work/ava)
    Finished `release` profile [optimized + debuginfo] target(s) in 1m 02s
     Running unittests src/lib.rs (target/release/deps/ava_control-0f1e2d3c4b5a6978)

running 3 tests
test window::tests::energy_and_value ... ok
test model::constant_inertia::tests::rejects_bad_matrices ... FAILED
test global::tests::slow ... ignored, takes an hour

test result: FAILED. 1 passed; 1 failed; 1 ignored; 0 measured; 0 filtered out

     Running unittests src/bin/ava/main.rs (target/release/deps/ava-0123456789abcdef)

running 1 test
test error::tests::invalid_input_exits_with_2_and_failures_with_1 ... ok

     Running tests/lyapunov.rs (target/release/deps/lyapunov-89abcdef01234567)

running 2 tests
some output printed by a test
test monitors_hold_from_a_large_step ... ok
test nested::monitors_hold_along_a_moving_target ... ok

   Doc-tests ava_control

running 2 tests
test src/cascade/mod.rs - cascade (line 24) - compile fail ... ok
test src/cascade/mod.rs - cascade (line 37) - compile fail ... ok
test result: ok. 2 passed; 0 failed; 0 ignored; 0 measured; 0 filtered out; finished in 0.10s
";

    fn evidence(s: &str) -> Evidence {
        s.parse().unwrap()
    }

    fn obligation(tests: &[&str]) -> Obligation {
        let tests: Vec<String> = tests.iter().map(|t| format!("{t:?}")).collect();
        let text = format!(
            "[[obligation]]\nid = \"X.y\"\nstatement = \"a claim\"\npaper = \"nowhere\"\n\
             tier = \"tested-only\"\nproof = \"controller.md\"\ncode = [\"src/lib.rs::x\"]\n\
             tests = [{}]\n",
            tests.join(", ")
        );
        Register::parse(&text).unwrap().obligations.remove(0)
    }

    #[test]
    fn parses_headers_and_results() {
        let log = TestLog::parse(LOG);
        assert_eq!(log.results.len(), 4);
        assert_eq!(log.len(), 8);
        let lib = &log.results[&Binary::Unit("src/lib.rs".into())];
        assert_eq!(lib["window::tests::energy_and_value"], TestResult::Ok);
        assert_eq!(lib["global::tests::slow"], TestResult::Ignored);
        let lyap = &log.results[&Binary::Integration("tests/lyapunov.rs".into())];
        assert_eq!(lyap["monitors_hold_from_a_large_step"], TestResult::Ok);
        assert!(log.results.contains_key(&Binary::Doc("ava_control".into())));
    }

    #[test]
    fn colour_codes_are_ignored() {
        let log = TestLog::parse(
            "\u{1b}[1m\u{1b}[92m     Running\u{1b}[0m tests/lemmas.rs (target/release/deps/lemmas-0)\n\
             test rho_converges_when_the_input_does ... \u{1b}[32mok\u{1b}[0m\n",
        );
        assert_eq!(
            log.lookup(&evidence(
                "tests/lemmas.rs::rho_converges_when_the_input_does"
            )),
            [TestResult::Ok]
        );
    }

    #[test]
    fn maps_evidence_to_results() {
        let log = TestLog::parse(LOG);
        let lookup = |s: &str| log.lookup(&evidence(s));
        assert_eq!(lookup("src/window.rs::energy_and_value"), [TestResult::Ok]);
        assert_eq!(
            lookup("src/model/constant_inertia.rs::rejects_bad_matrices"),
            [TestResult::Failed]
        );
        // The module must match: energy_and_value is not a test of src/model/.
        assert!(lookup("src/model/mod.rs::energy_and_value").is_empty());
        assert_eq!(
            lookup("src/bin/ava/error.rs::invalid_input_exits_with_2_and_failures_with_1"),
            [TestResult::Ok]
        );
        assert_eq!(
            lookup("tests/lyapunov.rs::monitors_hold_along_a_moving_target"),
            [TestResult::Ok]
        );
        assert!(lookup("tests/lemmas.rs::monitors_hold_from_a_large_step").is_empty());
        assert_eq!(
            lookup("doctest:src/cascade/mod.rs"),
            [TestResult::Ok, TestResult::Ok]
        );
        assert!(lookup("doctest:src/window.rs").is_empty());
    }

    #[test]
    fn status_is_failed_before_incomplete_before_passed() {
        let log = TestLog::parse(LOG);
        let passed = obligation(&[
            "src/window.rs::energy_and_value",
            "tests/lyapunov.rs::monitors_hold_from_a_large_step",
            "doctest:src/cascade/mod.rs",
        ]);
        assert_eq!(status(&passed, Some(&log)), Status::Passed);
        let failed = obligation(&[
            "tests/lemmas.rs::missing",
            "src/model/constant_inertia.rs::rejects_bad_matrices",
        ]);
        assert_eq!(
            status(&failed, Some(&log)),
            Status::Failed {
                failed: vec!["src/model/constant_inertia.rs::rejects_bad_matrices".into()]
            }
        );
        let incomplete = obligation(&["src/window.rs::energy_and_value", "src/global.rs::slow"]);
        assert_eq!(
            status(&incomplete, Some(&log)),
            Status::Incomplete {
                missing: vec!["src/global.rs::slow".into()]
            }
        );
        assert_eq!(status(&passed, None), Status::NoLog);
    }

    #[test]
    fn unit_targets_of_source_files() {
        assert_eq!(
            unit_target("src/window.rs"),
            Some(("src/lib.rs".into(), "window".into()))
        );
        assert_eq!(
            unit_target("src/lib.rs"),
            Some(("src/lib.rs".into(), String::new()))
        );
        assert_eq!(
            unit_target("src/bin/ava/error.rs"),
            Some(("src/bin/ava/main.rs".into(), "error".into()))
        );
    }

    /// A machine-checked obligation passes only when the log's proof checker reported each of
    /// its proofs as checked; a proof the checker did not report leaves it incomplete.
    #[test]
    fn machine_checked_proofs_count_only_when_checked_in_the_log() {
        let text = "[[obligation]]\nid = \"X.y\"\nstatement = \"a claim\"\npaper = \"p\"\n\
             tier = \"machine-checked\"\nproof = \"controller.md\"\ncode = [\"src/lib.rs::x\"]\n\
             tests = [\"tests/lyapunov.rs::monitors_hold_from_a_large_step\"]\n\
             machine = [\"proofs/coq/A.v::X_y\"]\n";
        let o = Register::parse(text).unwrap().obligations.remove(0);
        let without = TestLog::parse(LOG);
        assert_eq!(
            status(&o, Some(&without)),
            Status::Incomplete {
                missing: vec!["proofs/coq/A.v::X_y".into()]
            }
        );
        let checked =
            format!("{LOG}     Running proofs/coq/check.sh\ntest proofs/coq/A.v::X_y ... ok\n");
        assert_eq!(status(&o, Some(&TestLog::parse(&checked))), Status::Passed);
        // A test line of the proof checker does not count as a test of a test binary.
        let elsewhere = format!("{LOG}     Running proofs/coq/check.sh\ntest X_y ... ok\n");
        assert!(matches!(
            status(&o, Some(&TestLog::parse(&elsewhere))),
            Status::Incomplete { .. }
        ));
    }
}
