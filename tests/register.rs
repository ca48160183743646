//! The proof-obligation register `proofs/register.toml` is complete and honest, its links
//! checked at the item (`ava_control::verification::register`, the parser `ava obligations`
//! reads it with too): every obligation has a statement, a tier, a proof file that names it,
//! code items that exist where their paths say and carry its marker `// obligation: ID`, and
//! tests that exist and name it in their own doc comment or body; its IDs are exactly the
//! constants of `ava_control::obligation`; every marker is well formed; and every obligation
//! ID that the code, the tests or the proofs cite is in the register.

use ava_control::verification::register::cite::{cited_ids, cited_results, errata_entries};
use ava_control::verification::register::links::stray_markers;
use ava_control::verification::register::marker::malformed_markers;
use ava_control::verification::register::{Register, Tier, Tree, check};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn register() -> Register {
    Register::parse(&read(&root().join("proofs/register.toml")))
        .unwrap_or_else(|e| panic!("proofs/register.toml: {e}"))
}

/// The `.rs` files under `dir`, recursively.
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

/// The `.rs` files of `src/` and `tests/`.
fn crate_sources() -> Vec<PathBuf> {
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    rust_files(&root().join("tests"), &mut files);
    assert!(files.len() > 20, "found only {files:?}");
    files
}

#[test]
fn every_obligation_has_its_links_at_the_item() {
    let reg = register();
    assert!(!reg.obligations.is_empty());
    let tree = Tree::at(root());
    let mut problems = Vec::new();
    for o in &reg.obligations {
        if o.statement.trim().is_empty() || o.paper.trim().is_empty() {
            problems.push(format!("{}: empty statement or paper location", o.id));
        }
        problems.extend(check(o, &tree).iter().map(|p| format!("{}: {p}", o.id)));
    }
    assert!(
        problems.is_empty(),
        "register problems:\n{}",
        problems.join("\n")
    );
}

/// A typo in a constant of `ava_control::obligation`, a constant missing, or one the register
/// does not have, fails here: the constants list exactly the register's IDs, in its order.
#[test]
fn the_obligation_constants_are_the_register() {
    let registered: Vec<String> = register()
        .obligations
        .iter()
        .map(|o| o.id.to_string())
        .collect();
    let constants: Vec<String> = ava_control::obligation::ALL
        .iter()
        .map(|id| id.as_str().to_string())
        .collect();
    assert_eq!(constants, registered);
}

#[test]
fn every_marker_is_well_formed() {
    let mut malformed = Vec::new();
    for file in crate_sources() {
        for (line, text) in malformed_markers(&read(&file)) {
            malformed.push(format!("{}:{line}: {text}", file.display()));
        }
    }
    assert!(
        malformed.is_empty(),
        "not the marker `// obligation: ID` (one ID, on a comment line of its own; \
         proofs/README.md):\n{}",
        malformed.join("\n")
    );
}

/// The other direction of the link: a marker sits only on a code item the register lists under
/// its ID, so `grep -rn 'obligation: ID' src/` finds exactly the register's items of ID.
#[test]
fn every_marker_is_on_a_registered_item() {
    let reg = register();
    let tree = Tree::at(root());
    let mut strays = Vec::new();
    for file in crate_sources() {
        let relative = file
            .strip_prefix(root())
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        for (line, id) in stray_markers(&reg, &relative, &tree) {
            strays.push(format!("{relative}:{line}: {id}"));
        }
    }
    assert!(
        strays.is_empty(),
        "markers on items the register does not list under their ID:\n{}",
        strays.join("\n")
    );
}

#[test]
fn every_tier_is_documented() {
    let readme = read(&root().join("proofs/README.md"));
    for tier in Tier::ALL {
        assert!(
            readme.contains(&format!("| `{}` |", tier.label())),
            "proofs/README.md has no row for the tier {tier}"
        );
    }
}

#[test]
fn every_cited_obligation_is_registered() {
    let reg = register();
    let registered: BTreeSet<&str> = reg.obligations.iter().map(|o| o.id.as_str()).collect();
    let mut missing = Vec::new();
    for file in crate_sources() {
        for id in cited_ids(&read(&file), false) {
            if !registered.contains(id.as_str()) {
                missing.push(format!("{}: {id}", file.display()));
            }
        }
    }
    for entry in std::fs::read_dir(root().join("proofs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|x| x == "md") {
            for id in cited_ids(&read(&path), true) {
                if !registered.contains(id.as_str()) {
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
        .filter(|prefix| !reg.has_prefix(prefix))
        .collect();
    assert!(
        missing.is_empty(),
        "errata without an obligation: {missing:?}"
    );
}

/// Every Theorem N and Lemma N of the paper that the proofs name has its file
/// `proofs/theorem-N.md` or `proofs/lemma-N.md` and at least one obligation TN.name or
/// LN.name, unless its file says that no obligation depends on it (Theorem 4, whose argument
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
        let text = read(&path).split_whitespace().collect::<Vec<_>>().join(" ");
        let exempt = text.contains(&format!(
            "No obligation of the register depends on {word} {n}"
        ));
        if exempt {
            for o in &reg.obligations {
                if cited_results(&o.paper).contains(&(prefix, n)) {
                    problems.push(format!(
                        "{}: relies on {word} {n}, which proofs/{file} says nothing depends on",
                        o.id
                    ));
                }
            }
        } else if !reg.has_prefix(&id_prefix) {
            problems.push(format!("{word} {n}: no obligation {id_prefix}name"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The Coq files of `proofs/coq/`.
fn coq_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("proofs/coq"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "v"))
        .collect();
    files.sort();
    files
}

/// Whether `text` has the word `word` (not as a part of a longer identifier).
fn has_word(text: &str, word: &str) -> bool {
    text.match_indices(word).any(|(at, _)| {
        let before = text[..at].chars().next_back();
        let after = text[at + word.len()..].chars().next();
        let ident = |c: char| c.is_alphanumeric() || c == '_' || c == '\'';
        !before.is_some_and(ident) && !after.is_some_and(ident)
    })
}

/// No Coq file admits anything or declares an axiom of its own: the words `Admitted`, `admit`,
/// `Abort`, `Axiom`, `Parameter`, `Conjecture` appear nowhere, comments included (a proof that
/// resisted is reported in `proofs/coq/README.md`, not left in a file). `proofs/coq/check.sh`
/// checks the same, and that everything compiles; this test runs without Coq installed.
#[test]
fn no_coq_proof_is_admitted_or_assumed() {
    let files = coq_files();
    assert!(files.len() >= 10, "{files:?}");
    let mut found = Vec::new();
    for file in &files {
        let text = read(file);
        for word in [
            "Admitted",
            "admit",
            "Abort",
            "Axiom",
            "Axioms",
            "Parameter",
            "Parameters",
            "Conjecture",
        ] {
            if has_word(&text, word) {
                found.push(format!("{}: {word}", file.display()));
            }
        }
    }
    assert!(found.is_empty(), "{found:?}");
    assert!(has_word("Proof. admit. Qed.", "admit") && !has_word("admits", "admit"));
}

/// The recorded `Print Assumptions` (`proofs/coq/assumptions.txt`, written by check.sh) has a
/// block for every Coq lemma the register lists, and no axiom in it is other than the standard
/// ones of Coq's reals and Coquelicot's; at least 12 obligations are machine-checked.
#[test]
fn every_machine_checked_lemma_rests_on_the_standard_axioms_only() {
    const ALLOWED: [&str; 4] = [
        "ClassicalDedekindReals.sig_forall_dec",
        "ClassicalDedekindReals.sig_not_dec",
        "FunctionalExtensionality.functional_extensionality_dep",
        "Classical_Prop.classic",
    ];
    let record = read(&root().join("proofs/coq/assumptions.txt"));
    let reg = register();
    let machine: Vec<_> = reg
        .obligations
        .iter()
        .filter(|o| o.tier == Tier::MachineChecked)
        .collect();
    assert!(machine.len() >= 12, "{} machine-checked", machine.len());
    for o in &machine {
        for p in &o.machine {
            if let ava_control::verification::register::ProofItem::Coq { file, lemma } = p {
                let name = file.trim_start_matches("proofs/coq/");
                let header = format!("== {} ({name}, {lemma})", o.id);
                assert!(record.contains(&header), "no block {header}");
            }
        }
    }
    let mut in_axioms = false;
    for line in record.lines() {
        if line.starts_with("==") || line.is_empty() || line.starts_with('#') {
            in_axioms = false;
            continue;
        }
        if line == "Axioms:" {
            in_axioms = true;
            continue;
        }
        if line == "Closed under the global context" {
            continue;
        }
        if in_axioms && !line.starts_with(' ') {
            let name = line.split_whitespace().next().unwrap_or("");
            assert!(ALLOWED.contains(&name), "a lemma rests on {line}");
        }
    }
}
