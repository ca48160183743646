//! `ava obligations`: the proof-obligation register `proofs/register.toml` as a table, with the
//! status of each obligation's evidence in a saved libtest log.
//!
//! The register is embedded at compile time, so the binary works from any directory. The log is
//! what `cargo test --release 2>&1 | tee target/ava-test.log` writes (`.ci/run` saves it): cargo's
//! `Running tests/foo.rs (…)`, `Running unittests src/lib.rs (…)` and `Doc-tests ava_control`
//! headers, each followed by libtest's `test NAME ... ok|FAILED|ignored` lines. The register is
//! parsed here and in `tests/register.rs` separately: the test checks the register against the
//! sources, this command reports it; the library needs neither.

use crate::error::CliError;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The register, as it was when the binary was built.
const REGISTER: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/proofs/register.toml"));

/// The long help of `ava obligations`.
pub const LONG_ABOUT: &str = "\
Print the proof-obligation register (proofs/register.toml, embedded when the binary was built):
for each obligation its ID, statement, tier, evidence (the tests that check it) and the status
of that evidence in the last saved test run.

The test log is the output of `cargo test --release 2>&1 | tee target/ava-test.log`, which
.ci/run writes. By default it is read from target/ava-test.log under the crate root the binary
was built from (if that directory still exists), else under the current directory; --test-log
names another file.

Status of an obligation: passed (every evidence test ran and passed), failed (one failed; the
failing tests are listed), incomplete (some evidence is not in the log, or was ignored: it did
not run), no log (no log was found). Evidence `tests/FILE.rs::fn` is the test fn of the binary of
tests/FILE.rs; `src/PATH.rs::fn` is a unit test of the library (or of the ava binary, for
src/bin/ava/) whose path is PATH's module and ends with ::fn; `doctest:FILE` is every doctest of
FILE (at least one must have run).

Exit code 0, whatever the statuses; with --require-pass, 1 unless every obligation shown passed.";

/// Arguments of `ava obligations`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct Args {
    /// The saved libtest log (default: target/ava-test.log under the crate root, or under the
    /// current directory if the crate root is gone).
    #[arg(long, value_name = "PATH")]
    pub test_log: Option<PathBuf>,
    /// Print one JSON object (the full statements, tests, code items and statuses).
    #[arg(long)]
    pub json: bool,
    /// Only the obligations whose ID starts with PREFIX (`T2`, `E3.`, `L4.decrease`).
    #[arg(long, value_name = "PREFIX")]
    pub id: Option<String>,
    /// Exit with code 1 unless every obligation shown passed.
    #[arg(long)]
    pub require_pass: bool,
}

/// One entry of the register (its format: proofs/README.md).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Obligation {
    pub id: String,
    pub statement: String,
    pub paper: String,
    pub tier: String,
    pub proof: String,
    pub code: Vec<String>,
    pub tests: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Register {
    obligation: Vec<Obligation>,
}

/// The embedded register.
///
/// # Errors
/// [`CliError::Input`] if it does not parse (the build embedded a broken register).
pub fn register() -> Result<Vec<Obligation>, CliError> {
    toml::from_str::<Register>(REGISTER)
        .map(|r| r.obligation)
        .map_err(|e| CliError::Input(format!("proofs/register.toml (embedded): {e}")))
}

/// The result of one test in the log.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Ok,
    Failed,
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
}

/// The test results of a libtest log, per binary (a binary that ran twice keeps the last run).
#[derive(Debug, Default, PartialEq)]
pub struct TestLog {
    pub results: BTreeMap<Binary, BTreeMap<String, Outcome>>,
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
                current = Some(match target.strip_prefix("unittests ") {
                    Some(src) => Binary::Unit(src.trim().to_string()),
                    None => Binary::Integration(target.trim().to_string()),
                });
                if let Some(b) = &current {
                    log.results.insert(b.clone(), BTreeMap::new());
                }
            } else if let Some(krate) = trimmed.strip_prefix("Doc-tests ") {
                let b = Binary::Doc(krate.trim().to_string());
                log.results.insert(b.clone(), BTreeMap::new());
                current = Some(b);
            } else if let Some(rest) = trimmed.strip_prefix("test ") {
                let Some((name, result)) = rest.rsplit_once(" ... ") else {
                    continue;
                };
                let outcome = match result.trim() {
                    "ok" => Outcome::Ok,
                    "FAILED" => Outcome::Failed,
                    r if r.starts_with("ignored") => Outcome::Ignored,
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

    /// The results that evidence entry `evidence` (a register `tests` item) refers to; empty if
    /// the log has none.
    pub fn lookup(&self, evidence: &str) -> Vec<Outcome> {
        if let Some(file) = evidence.strip_prefix("doctest:") {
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
        let Some((file, name)) = evidence.split_once("::") else {
            return Vec::new();
        };
        if file.starts_with("tests/") {
            let Some(tests) = self.results.get(&Binary::Integration(file.to_string())) else {
                return Vec::new();
            };
            let suffix = format!("::{name}");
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
        let suffix = format!("::{name}");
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
fn unit_target(file: &str) -> Option<(String, String)> {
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
    Failed { failed: Vec<String> },
    /// These evidence tests are not in the log, or were ignored.
    Incomplete { missing: Vec<String> },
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

/// The status of `obligation` in `log` (`None`: no log).
pub fn status(obligation: &Obligation, log: Option<&TestLog>) -> Status {
    let Some(log) = log else {
        return Status::NoLog;
    };
    let (mut failed, mut missing) = (Vec::new(), Vec::new());
    for evidence in &obligation.tests {
        let outcomes = log.lookup(evidence);
        if outcomes.contains(&Outcome::Failed) {
            failed.push(evidence.clone());
        } else if outcomes.is_empty() || outcomes.contains(&Outcome::Ignored) {
            missing.push(evidence.clone());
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

/// The default log: target/ava-test.log under the crate root the binary was built from, if that
/// directory exists, else under the current directory.
fn default_log() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let base = if root.is_dir() { root } else { Path::new(".") };
    base.join("target/ava-test.log")
}

/// `s` cut to at most `width` characters, with `…` if cut.
fn truncate(s: &str, width: usize) -> String {
    if s.chars().count() <= width {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(width.saturating_sub(1)).collect();
        t.push('…');
        t
    }
}

/// The evidence in a few characters: the files, with the number of tests from each
/// (`lyapunov×2 properties`).
fn compact_evidence(tests: &[String]) -> String {
    let mut files: Vec<(String, usize)> = Vec::new();
    for t in tests {
        let file = match t.strip_prefix("doctest:") {
            Some(f) => format!("doc:{}", stem(f)),
            None => stem(t.split("::").next().unwrap_or(t)),
        };
        match files.iter_mut().find(|(f, _)| *f == file) {
            Some((_, k)) => *k += 1,
            None => files.push((file, 1)),
        }
    }
    files
        .iter()
        .map(|(f, k)| {
            if *k > 1 {
                format!("{f}×{k}")
            } else {
                f.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// `src/model/mod.rs` → `model`, `tests/lyapunov.rs` → `lyapunov`.
fn stem(file: &str) -> String {
    let path = file.strip_suffix(".rs").unwrap_or(file);
    let path = path.strip_suffix("/mod").unwrap_or(path);
    path.rsplit('/').next().unwrap_or(path).to_string()
}

/// Runs `ava obligations`.
///
/// # Errors
/// [`CliError::Input`] if `--test-log` names a file that cannot be read or no obligation has
/// the `--id` prefix; [`CliError::Computation`] with `--require-pass` if an obligation shown did
/// not pass.
pub fn run(args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let mut obligations = register()?;
    if let Some(prefix) = &args.id {
        obligations.retain(|o| o.id.starts_with(prefix.as_str()));
        if obligations.is_empty() {
            return Err(CliError::Input(format!(
                "no obligation ID starts with {prefix:?}"
            )));
        }
    }
    let (path, log) = match &args.test_log {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
            (Some(path.clone()), Some(TestLog::parse(&text)))
        }
        None => {
            let path = default_log();
            match std::fs::read_to_string(&path) {
                Ok(text) => (Some(path), Some(TestLog::parse(&text))),
                Err(_) => (None, None),
            }
        }
    };
    let statuses: Vec<Status> = obligations
        .iter()
        .map(|o| status(o, log.as_ref()))
        .collect();
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for s in &statuses {
        *counts.entry(s.label()).or_default() += 1;
    }
    if args.json {
        let entries: Vec<_> = obligations
            .iter()
            .zip(&statuses)
            .map(|(o, s)| {
                let mut v = serde_json::to_value(o).expect("an obligation serializes");
                let s = serde_json::to_value(s).expect("a status serializes");
                if let (Some(v), Some(s)) = (v.as_object_mut(), s.as_object()) {
                    v.extend(s.clone());
                }
                v
            })
            .collect();
        let report = json!({
            "test_log": path.as_ref().map(|p| p.display().to_string()),
            "tests_in_log": log.as_ref().map(TestLog::len),
            "summary": counts,
            "obligations": entries,
        });
        writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&report).expect("a report serializes")
        )?;
    } else {
        write_table(
            out,
            &obligations,
            &statuses,
            path.as_deref(),
            log.as_ref(),
            &counts,
        )?;
    }
    let not_passed = statuses.iter().filter(|s| **s != Status::Passed).count();
    if args.require_pass && not_passed > 0 {
        return Err(CliError::Computation(format!(
            "{not_passed} of {} obligations did not pass",
            statuses.len()
        )));
    }
    Ok(())
}

const STATEMENT_WIDTH: usize = 52;

fn write_table(
    out: &mut dyn Write,
    obligations: &[Obligation],
    statuses: &[Status],
    path: Option<&Path>,
    log: Option<&TestLog>,
    counts: &BTreeMap<&str, usize>,
) -> Result<(), CliError> {
    match (path, log) {
        (Some(p), Some(l)) => writeln!(
            out,
            "{} obligations; test log {} ({} test results)",
            obligations.len(),
            p.display(),
            l.len()
        )?,
        _ => writeln!(
            out,
            "{} obligations; no test log at {} (save one with \
             `cargo test --release 2>&1 | tee target/ava-test.log`)",
            obligations.len(),
            default_log().display()
        )?,
    }
    let id_width = obligations
        .iter()
        .map(|o| o.id.chars().count())
        .max()
        .unwrap_or(2)
        .max(2);
    let tier_width = obligations
        .iter()
        .map(|o| o.tier.len())
        .max()
        .unwrap_or(4)
        .max(4);
    writeln!(
        out,
        "{:id_width$}  {:STATEMENT_WIDTH$}  {:tier_width$}  {:10}  evidence",
        "ID", "statement", "tier", "status"
    )?;
    for (o, s) in obligations.iter().zip(statuses) {
        writeln!(
            out,
            "{:id_width$}  {:STATEMENT_WIDTH$}  {:tier_width$}  {:10}  {}",
            o.id,
            truncate(&o.statement, STATEMENT_WIDTH),
            o.tier,
            s.label(),
            compact_evidence(&o.tests)
        )?;
        match s {
            Status::Failed { failed } => {
                for t in failed {
                    writeln!(out, "{:id_width$}    failed: {t}", "")?;
                }
            }
            Status::Incomplete { missing } => {
                for t in missing {
                    writeln!(out, "{:id_width$}    not in the log: {t}", "")?;
                }
            }
            Status::Passed | Status::NoLog => {}
        }
    }
    let summary: Vec<String> = counts.iter().map(|(k, n)| format!("{n} {k}")).collect();
    writeln!(out, "{}", summary.join(", "))?;
    Ok(())
}

#[cfg(test)]
mod tests {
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

    fn obligation(tests: &[&str]) -> Obligation {
        Obligation {
            id: "X.y".into(),
            statement: "a claim".into(),
            paper: "nowhere".into(),
            tier: "tested-only".into(),
            proof: "controller.md".into(),
            code: vec!["src/lib.rs::x".into()],
            tests: tests.iter().map(|t| t.to_string()).collect(),
        }
    }

    #[test]
    fn parses_headers_and_results() {
        let log = TestLog::parse(LOG);
        assert_eq!(log.results.len(), 4);
        assert_eq!(log.len(), 8);
        let lib = &log.results[&Binary::Unit("src/lib.rs".into())];
        assert_eq!(lib["window::tests::energy_and_value"], Outcome::Ok);
        assert_eq!(lib["global::tests::slow"], Outcome::Ignored);
        let lyap = &log.results[&Binary::Integration("tests/lyapunov.rs".into())];
        assert_eq!(lyap["monitors_hold_from_a_large_step"], Outcome::Ok);
        assert!(log.results.contains_key(&Binary::Doc("ava_control".into())));
    }

    #[test]
    fn colour_codes_are_ignored() {
        let log = TestLog::parse(
            "\u{1b}[1m\u{1b}[92m     Running\u{1b}[0m tests/lemmas.rs (target/release/deps/lemmas-0)\n\
             test rho_converges_when_the_input_does ... \u{1b}[32mok\u{1b}[0m\n",
        );
        assert_eq!(
            log.lookup("tests/lemmas.rs::rho_converges_when_the_input_does"),
            [Outcome::Ok]
        );
    }

    #[test]
    fn maps_evidence_to_results() {
        let log = TestLog::parse(LOG);
        assert_eq!(log.lookup("src/window.rs::energy_and_value"), [Outcome::Ok]);
        assert_eq!(
            log.lookup("src/model/constant_inertia.rs::rejects_bad_matrices"),
            [Outcome::Failed]
        );
        // The module must match: energy_and_value is not a test of src/model/.
        assert!(log.lookup("src/model/mod.rs::energy_and_value").is_empty());
        assert_eq!(
            log.lookup("src/bin/ava/error.rs::invalid_input_exits_with_2_and_failures_with_1"),
            [Outcome::Ok]
        );
        assert_eq!(
            log.lookup("tests/lyapunov.rs::monitors_hold_along_a_moving_target"),
            [Outcome::Ok]
        );
        assert!(
            log.lookup("tests/lemmas.rs::monitors_hold_from_a_large_step")
                .is_empty()
        );
        assert_eq!(
            log.lookup("doctest:src/cascade/mod.rs"),
            [Outcome::Ok, Outcome::Ok]
        );
        assert!(log.lookup("doctest:src/window.rs").is_empty());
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
    fn the_embedded_register_parses_and_every_entry_has_tests() {
        let reg = register().unwrap();
        assert!(!reg.is_empty());
        assert!(reg.iter().all(|o| !o.tests.is_empty()));
    }

    #[test]
    fn compact_forms() {
        assert_eq!(truncate("abcdef", 4), "abc…");
        assert_eq!(truncate("abc", 4), "abc");
        let tests = [
            "tests/lyapunov.rs::a".to_string(),
            "tests/lyapunov.rs::b".to_string(),
            "src/model/mod.rs::c".to_string(),
            "doctest:src/cascade/mod.rs".to_string(),
        ];
        assert_eq!(compact_evidence(&tests), "lyapunov×2 model doc:cascade");
        assert_eq!(
            unit_target("src/window.rs"),
            Some(("src/lib.rs".into(), "window".into()))
        );
        assert_eq!(
            unit_target("src/lib.rs"),
            Some(("src/lib.rs".into(), String::new()))
        );
    }
}
