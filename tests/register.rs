//! The proof-obligation register `proofs/register.toml` is complete and honest: every
//! obligation has a statement, a tier, a proof file that names it, and evidence (tests) that
//! exist and name it; every code item it lists exists; and every obligation ID that the code,
//! the tests or the proofs cite is in the register.

use serde::Deserialize;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

const TIERS: &[&str] = &[
    "proved-in-paper",
    "derived-here",
    "checked-at-run-time",
    "tested-only",
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Obligation {
    id: String,
    statement: String,
    paper: String,
    tier: String,
    proof: String,
    code: Vec<String>,
    tests: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Register {
    obligation: Vec<Obligation>,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn register() -> Register {
    toml::from_str(&read(&root().join("proofs/register.toml")))
        .expect("proofs/register.toml parses")
}

/// An obligation ID: `Prefix.name`, the prefix a capital letter and alphanumerics, the name
/// lowercase, digits and dashes.
fn is_id(s: &str) -> bool {
    let Some((prefix, name)) = s.split_once('.') else {
        return false;
    };
    prefix
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_uppercase())
        && prefix.chars().all(|c| c.is_ascii_alphanumeric())
        && !name.is_empty()
        && name.chars().next().is_some_and(|c| c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
}

fn is_word_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Whether `text` defines `name` as an item: `fn name`, `struct name`, `impl ... name`, ...
fn defines(text: &str, name: &str) -> bool {
    const KEYWORDS: &[&str] = &[
        "fn", "struct", "enum", "trait", "type", "const", "mod", "static", "impl", "for",
    ];
    let mut rest = text;
    while let Some(at) = rest.find(name) {
        let before = &rest[..at];
        let after = &rest[at + name.len()..];
        let bounded = !before.chars().last().is_some_and(is_word_char)
            && !after.chars().next().is_some_and(is_word_char);
        if bounded {
            let prev_word: String = before
                .trim_end()
                .trim_end_matches(|c: char| {
                    c == '>'
                        || c == '<'
                        || c.is_alphanumeric()
                        || c == '_'
                        || c == ','
                        || c == ' '
                        || c == ':'
                })
                .chars()
                .collect();
            let last_word = before
                .trim_end()
                .rsplit(|c: char| !is_word_char(c))
                .next()
                .unwrap_or("");
            if KEYWORDS.contains(&last_word) || prev_word.trim_end().ends_with("impl") {
                return true;
            }
        }
        rest = &rest[at + name.len()..];
    }
    false
}

/// Whether `text` has a test function `name` (`#[test]` among the attributes right above it).
fn has_test(text: &str, name: &str) -> bool {
    let lines: Vec<&str> = text.lines().collect();
    let needle = format!("fn {name}(");
    lines.iter().enumerate().any(|(i, line)| {
        line.trim_start().starts_with(&needle)
            && lines[..i]
                .iter()
                .rev()
                .map(|l| l.trim())
                .take_while(|l| l.starts_with("#[") || l.starts_with("//"))
                .any(|l| l == "#[test]")
    })
}

/// Obligation IDs cited in `text`: after `obligation:`, and in backticks on comment lines and
/// on lines that mention obligations (code and tests), or in any backticks (proofs). (Comment
/// lines count whole: an ID continued from the line that says "obligations" is still cited.)
fn cited_ids(text: &str, any_backticks: bool) -> Vec<String> {
    let mut ids = Vec::new();
    for line in text.lines() {
        if let Some((_, tail)) = line.split_once("obligation: ") {
            ids.extend(
                tail.split([',', ' '])
                    .map(str::trim)
                    .filter(|s| is_id(s))
                    .map(String::from),
            );
        }
        if any_backticks || line.contains("bligation") || line.trim_start().starts_with("//") {
            ids.extend(
                line.split('`')
                    .skip(1)
                    .step_by(2)
                    .filter(|s| is_id(s))
                    .map(String::from),
            );
        }
    }
    ids
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|x| x == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_obligation_has_existing_evidence_that_names_it() {
    let reg = register();
    assert!(!reg.obligation.is_empty());
    let mut seen = BTreeSet::new();
    let mut problems = Vec::new();
    for o in &reg.obligation {
        let id = &o.id;
        if !is_id(id) {
            problems.push(format!("{id}: not an obligation ID (Prefix.name)"));
        }
        if !seen.insert(id.clone()) {
            problems.push(format!("{id}: listed twice"));
        }
        if !TIERS.contains(&o.tier.as_str()) {
            problems.push(format!("{id}: tier {} is not one of {TIERS:?}", o.tier));
        }
        if o.statement.trim().is_empty() || o.paper.trim().is_empty() {
            problems.push(format!("{id}: empty statement or paper location"));
        }
        let proof = root().join("proofs").join(&o.proof);
        if !proof.exists() {
            problems.push(format!(
                "{id}: proof file proofs/{} does not exist",
                o.proof
            ));
        } else if !read(&proof).contains(id.as_str()) {
            problems.push(format!("{id}: proofs/{} does not name it", o.proof));
        }
        if o.tests.is_empty() {
            problems.push(format!("{id}: no test is listed as evidence"));
        }
        if o.code.is_empty() {
            problems.push(format!("{id}: no code item relies on or checks it"));
        }
        for item in &o.code {
            let Some((file, path)) = item.split_once("::") else {
                problems.push(format!("{id}: code item {item} is not FILE::ITEM"));
                continue;
            };
            let file_path = root().join(file);
            if !file_path.exists() {
                problems.push(format!("{id}: {file} does not exist"));
                continue;
            }
            let text = read(&file_path);
            for segment in path.split("::") {
                if !defines(&text, segment) {
                    problems.push(format!(
                        "{id}: {file} does not define {segment} (of {item})"
                    ));
                }
            }
        }
        for test in &o.tests {
            if let Some(file) = test.strip_prefix("doctest:") {
                let path = root().join(file);
                if !path.exists() || !read(&path).contains("```compile_fail") {
                    problems.push(format!("{id}: {file} has no compile_fail doctest"));
                } else if !read(&path).contains(id.as_str())
                    && !read(&root().join("proofs").join(&o.proof)).contains(file)
                {
                    problems.push(format!(
                        "{id}: neither {file} nor its proof ties the doctest to it"
                    ));
                }
                continue;
            }
            let Some((file, name)) = test.split_once("::") else {
                problems.push(format!("{id}: test {test} is not FILE::NAME"));
                continue;
            };
            let path = root().join(file);
            if !path.exists() {
                problems.push(format!("{id}: test file {file} does not exist"));
                continue;
            }
            let text = read(&path);
            if !has_test(&text, name) {
                problems.push(format!("{id}: {file} has no test fn {name}"));
            }
            if !text.contains(id.as_str()) {
                problems.push(format!(
                    "{id}: {file} (evidence) does not name the obligation"
                ));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "register problems:\n{}",
        problems.join("\n")
    );
}

#[test]
fn every_cited_obligation_is_registered() {
    let registered: BTreeSet<String> = register().obligation.into_iter().map(|o| o.id).collect();
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    rust_files(&root().join("tests"), &mut files);
    // This file writes IDs as examples of the format.
    files.retain(|f| !f.ends_with("tests/register.rs"));
    let mut missing = Vec::new();
    for file in &files {
        for id in cited_ids(&read(file), false) {
            if !registered.contains(&id) {
                missing.push(format!("{}: {id}", file.display()));
            }
        }
    }
    for entry in std::fs::read_dir(root().join("proofs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|x| x == "md") {
            for id in cited_ids(&read(&path), true) {
                if !registered.contains(&id) {
                    missing.push(format!("{}: {id}", path.display()));
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "cited but not in proofs/register.toml:\n{}",
        missing.join("\n")
    );
}

#[test]
fn the_checker_recognizes_ids_items_and_tests() {
    assert!(is_id("L4.decrease") && is_id("T2.sector-g1") && is_id("M.spd"));
    assert!(is_id("E1.rho-bar-squared") && is_id("E9.explicit-c"));
    assert!(!is_id("lyapunov.rs") && !is_id("E3") && !is_id("T2.") && !is_id("A.B"));
    let src = "pub struct Foo;\nimpl<G: X> Foo<G> {\n    /// doc\n    pub fn bar(&self) {}\n}\n";
    assert!(defines(src, "Foo") && defines(src, "bar") && !defines(src, "baz"));
    let tests = "/// `X.y`\n#[test]\nfn real() {}\nfn helper() {}\n";
    assert!(has_test(tests, "real") && !has_test(tests, "helper"));
    assert_eq!(
        cited_ids(
            "// obligation: L4.decrease\n/// obligations `T2.gains`, `W.update`",
            false
        ),
        ["L4.decrease", "T2.gains", "W.update"]
    );
    assert_eq!(
        cited_ids(
            "//! obligations: see\n//! `W.rate` too\nlet x = `T2.gains`;",
            false
        ),
        ["W.rate"]
    );
    assert_eq!(
        errata_entries("# Errata\n## E1 — (5)\ntext\n## E12 — x\n### E3 not a heading"),
        [1, 12]
    );
    assert_eq!(
        cited_results("Theorem 3 ([16]) and Lemma 4, [20, Theorem 4.9], Theorem 12."),
        [("T", 3), ("L", 4), ("T", 12)]
    );
}

/// The numbers k of the errata headings `## E<k> ...` of errata.md.
fn errata_entries(text: &str) -> Vec<u32> {
    text.lines()
        .filter_map(|l| l.strip_prefix("## E"))
        .filter_map(|rest| {
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            digits.parse().ok()
        })
        .collect()
}

/// The paper's results that `text` names: `Theorem N` as ("T", N), `Lemma N` as ("L", N);
/// a numbered result of a cited reference (`Theorem 4.9` of [20]) is not one of them.
fn cited_results(text: &str) -> Vec<(&'static str, u32)> {
    let mut found = Vec::new();
    for (word, prefix) in [("Theorem ", "T"), ("Lemma ", "L")] {
        for (at, _) in text.match_indices(word) {
            let rest = &text[at + word.len()..];
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            let after = &rest[digits.len()..];
            let dotted =
                after.starts_with('.') && after[1..].starts_with(|c: char| c.is_ascii_digit());
            if let (Ok(n), false) = (digits.parse(), dotted) {
                found.push((at, prefix, n));
            }
        }
    }
    found.sort();
    found.into_iter().map(|(_, p, n)| (p, n)).collect()
}

/// Every erratum `## E<k>` of errata.md has an obligation `E<k>.name`, whose tests (checked
/// above) fail if the code followed the printed text.
#[test]
fn every_erratum_has_an_obligation() {
    let reg = register();
    let errata = errata_entries(&read(&root().join("proofs/errata.md")));
    assert!(!errata.is_empty(), "errata.md has no `## E<k>` entries");
    let missing: Vec<String> = errata
        .iter()
        .map(|k| format!("E{k}."))
        .filter(|prefix| {
            !reg.obligation
                .iter()
                .any(|o| o.id.starts_with(prefix.as_str()))
        })
        .collect();
    assert!(
        missing.is_empty(),
        "errata without an obligation: {missing:?}"
    );
}

/// Every Theorem N and Lemma N of the paper that the proofs name has its file
/// `proofs/theorem-N.md` or `proofs/lemma-N.md` and at least one obligation `TN.name` or
/// `LN.name`, unless its file says that no obligation depends on it (Theorem 4, whose argument
/// this crate replaces); such a result must then be named in no obligation's `paper` field.
#[test]
fn every_result_the_proofs_use_has_an_obligation() {
    let reg = register();
    let mut results = BTreeSet::new();
    for entry in std::fs::read_dir(root().join("proofs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|x| x == "md") {
            results.extend(cited_results(&read(&path)));
        }
    }
    assert!(results.contains(&("T", 2)) && results.contains(&("L", 4)));
    let mut problems = Vec::new();
    for (prefix, n) in results {
        let (word, file) = match prefix {
            "T" => ("Theorem", format!("theorem-{n}.md")),
            _ => ("Lemma", format!("lemma-{n}.md")),
        };
        let path = root().join("proofs").join(&file);
        if !path.exists() {
            problems.push(format!(
                "{word} {n} is named in proofs/ but proofs/{file} does not exist"
            ));
            continue;
        }
        let id_prefix = format!("{prefix}{n}.");
        let has_obligation = reg.obligation.iter().any(|o| o.id.starts_with(&id_prefix));
        let text = read(&path).split_whitespace().collect::<Vec<_>>().join(" ");
        let exempt = text.contains(&format!(
            "No obligation of the register depends on {word} {n}"
        ));
        if exempt {
            for o in &reg.obligation {
                if cited_results(&o.paper).contains(&(prefix, n)) {
                    problems.push(format!(
                        "{}: relies on {word} {n}, which proofs/{file} says nothing depends on",
                        o.id
                    ));
                }
            }
        } else if !has_obligation {
            problems.push(format!("{word} {n}: no obligation {id_prefix}name"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
