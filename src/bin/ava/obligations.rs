//! `ava obligations`: the proof-obligation register `proofs/register.toml` as a table, with the
//! status of each obligation's evidence in a saved libtest log.
//!
//! The register is embedded at compile time, so the binary works from any directory. The log is
//! what `cargo test --release 2>&1 | tee target/ava-test.log` writes (`.ci/run` saves it): cargo's
//! `Running tests/foo.rs (…)`, `Running unittests src/lib.rs (…)` and `Doc-tests ava_control`
//! headers, each followed by libtest's `test NAME ... ok|FAILED|ignored` lines. The register, the
//! log and the statuses are read by `ava_control::verification::register`, the parser
//! `tests/register.rs` checks the register with; this module has the arguments, the table, the
//! JSON and the exit code.

use crate::error::CliError;
use ava_control::verification::register::{
    Evidence, Obligation, Register, Status, TestLog, status,
};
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

The proof checkers append their results to the same log (`bash proofs/coq/check.sh | tee -a
target/ava-test.log`, as .ci/run does): under the header `Running proofs/coq/check.sh`, one line
`test proofs/coq/FILE.v::LEMMA ... ok` per lemma, printed only when every lemma checked.

Status of an obligation: passed (every evidence test ran and passed, and every machine-checked
proof of it was reported checked), failed (one failed; the failing tests are listed),
incomplete (some evidence or proof is not in the log, or was ignored: it did not run), no log
(no log was found). Evidence `tests/FILE.rs::fn` is the test fn of the binary of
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

/// The embedded register.
///
/// # Errors
/// [`CliError::Input`] if it does not parse (the build embedded a broken register).
pub fn register() -> Result<Vec<Obligation>, CliError> {
    Register::parse(REGISTER)
        .map(|r| r.obligations)
        .map_err(|e| CliError::Input(format!("proofs/register.toml (embedded): {e}")))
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
fn compact_evidence(tests: &[Evidence]) -> String {
    let mut files: Vec<(String, usize)> = Vec::new();
    for t in tests {
        let file = match t {
            Evidence::Doctest { file } => format!("doc:{}", stem(file)),
            Evidence::Test { file, .. } => stem(file),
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
        obligations.retain(|o| o.id.as_str().starts_with(prefix.as_str()));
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
        .map(|o| o.id.as_str().chars().count())
        .max()
        .unwrap_or(2)
        .max(2);
    let tier_width = obligations
        .iter()
        .map(|o| o.tier.label().len())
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
            o.tier.label(),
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
        let tests: Vec<Evidence> = [
            "tests/lyapunov.rs::a",
            "tests/lyapunov.rs::b",
            "src/model/mod.rs::c",
            "doctest:src/cascade/mod.rs",
        ]
        .iter()
        .map(|t| t.parse().unwrap())
        .collect();
        assert_eq!(compact_evidence(&tests), "lyapunov×2 model doc:cascade");
    }
}
