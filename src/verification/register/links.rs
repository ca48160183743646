//! The links of an obligation checked at the item: its proof file names it, each code item
//! exists where its path says and carries the marker `// obligation: ID` in its own
//! [region](super::source::Region), and each test exists and names the ID in its own doc
//! comment or body.

use super::marker::{marker, names};
use super::schema::{CodeItem, Evidence, Id, Obligation, ProofItem, Register, Tier};
use super::source::SourceFile;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;
use std::rc::Rc;

/// The files of a crate, read and parsed at most once each: from a directory, or from memory.
pub struct Tree {
    root: Option<PathBuf>,
    texts: RefCell<BTreeMap<String, Option<Rc<str>>>>,
    parsed: RefCell<BTreeMap<String, Rc<Result<SourceFile, String>>>>,
}

impl Tree {
    /// The crate whose root directory is `root`; paths are relative to it.
    pub fn at(root: impl Into<PathBuf>) -> Self {
        Tree {
            root: Some(root.into()),
            texts: RefCell::default(),
            parsed: RefCell::default(),
        }
    }

    /// A crate of the given files (path, text) and no others.
    pub fn in_memory<P: Into<String>, T: AsRef<str>>(
        files: impl IntoIterator<Item = (P, T)>,
    ) -> Self {
        let texts = files
            .into_iter()
            .map(|(p, t)| (p.into(), Some(Rc::from(t.as_ref()))))
            .collect();
        Tree {
            root: None,
            texts: RefCell::new(texts),
            parsed: RefCell::default(),
        }
    }

    /// The text of `file`, if it exists.
    pub fn read(&self, file: &str) -> Option<Rc<str>> {
        if let Some(text) = self.texts.borrow().get(file) {
            return text.clone();
        }
        let text = self
            .root
            .as_ref()
            .and_then(|r| std::fs::read_to_string(r.join(file)).ok())
            .map(Rc::from);
        self.texts
            .borrow_mut()
            .insert(file.to_string(), text.clone());
        text
    }

    /// `file` parsed as Rust: `Err` with the reason if it is missing or does not parse.
    pub fn source(&self, file: &str) -> Rc<Result<SourceFile, String>> {
        if let Some(parsed) = self.parsed.borrow().get(file) {
            return parsed.clone();
        }
        let parsed = Rc::new(match self.read(file) {
            None => Err("does not exist".to_string()),
            Some(text) => SourceFile::parse(&text).map_err(|e| {
                let line = e.span().start().line;
                format!("does not parse (line {line}: {e})")
            }),
        });
        self.parsed
            .borrow_mut()
            .insert(file.to_string(), parsed.clone());
        parsed
    }
}

/// What is wrong with one link of an obligation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Problem {
    /// No code item is listed.
    NoCode,
    /// No test is listed.
    NoTests,
    /// The proof file `proofs/FILE` does not exist.
    NoProof(String),
    /// The proof file does not name the ID.
    ProofDoesNotName(String),
    /// A file the entry names is missing or is not valid Rust.
    BadFile(String, String),
    /// No definition of the code item, nested as its path says.
    NoSuchItem(CodeItem),
    /// The code item's path names several definitions (their first lines).
    Ambiguous(CodeItem, Vec<usize>),
    /// The code item (defined at this line) does not carry the marker.
    NoMarker(CodeItem, usize),
    /// The file has no test fn of this name.
    NoSuchTest(Evidence),
    /// The test (defined at this line) does not name the ID in its doc comment or body.
    TestDoesNotName(Evidence, usize),
    /// The file has no `compile_fail` doctest.
    NoCompileFail(String),
    /// Neither the file nor the obligation's proof ties its doctests to the obligation.
    DoctestNotTied(String),
    /// The tier is `machine-checked` but no machine-checked proof is listed, or proofs are
    /// listed for another tier.
    MachineTier,
    /// The machine-checked proof's file does not exist.
    NoProofFile(ProofItem),
    /// The Coq lemma is not named after the ID (`T1_sigma_bound` for `T1.sigma-bound`).
    LemmaName(ProofItem),
    /// The Coq file has no `Lemma NAME` announced by `(* obligation: ID *)` on the line above.
    NoSuchLemma(ProofItem),
    /// The Gappa script does not name the ID in a comment (`# obligation: ID`).
    ScriptDoesNotName(ProofItem),
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::NoCode => write!(f, "no code item relies on or checks it"),
            Problem::NoTests => write!(f, "no test is listed as evidence"),
            Problem::NoProof(p) => write!(f, "proof file proofs/{p} does not exist"),
            Problem::ProofDoesNotName(p) => write!(f, "proofs/{p} does not name it"),
            Problem::BadFile(file, why) => write!(f, "{file} {why}"),
            Problem::NoSuchItem(item) => write!(f, "{item}: no such item, nested as written"),
            Problem::Ambiguous(item, lines) => {
                write!(f, "{item}: names several definitions (lines {lines:?})")
            }
            Problem::NoMarker(item, line) => write!(
                f,
                "{item} (line {line}) carries no marker `// obligation: ID` above it or in its body"
            ),
            Problem::NoSuchTest(t) => write!(f, "{t}: no such #[test] fn"),
            Problem::TestDoesNotName(t, line) => write!(
                f,
                "{t} (line {line}) does not name the obligation in its doc comment or body"
            ),
            Problem::NoCompileFail(file) => write!(f, "{file} has no compile_fail doctest"),
            Problem::DoctestNotTied(file) => {
                write!(
                    f,
                    "neither {file} nor the proof file ties its doctest to it"
                )
            }
            Problem::MachineTier => write!(
                f,
                "the tier machine-checked and the `machine` proofs go together (one without the other)"
            ),
            Problem::NoProofFile(p) => write!(f, "{p}: the file does not exist"),
            Problem::LemmaName(p) => write!(f, "{p}: a lemma must be named after its ID"),
            Problem::NoSuchLemma(p) => write!(
                f,
                "{p}: no `Lemma` of that name right after `(* obligation: ID *)`"
            ),
            Problem::ScriptDoesNotName(p) => {
                write!(
                    f,
                    "{p}: the script does not name the ID (`# obligation: ID`)"
                )
            }
        }
    }
}

/// Checks every link of `obligation` against the crate `tree`; empty if all hold.
pub fn check(obligation: &Obligation, tree: &Tree) -> Vec<Problem> {
    let id = &obligation.id;
    let mut problems = Vec::new();
    let proof_path = format!("proofs/{}", obligation.proof);
    let proof = tree.read(&proof_path);
    match &proof {
        None => problems.push(Problem::NoProof(obligation.proof.clone())),
        Some(text) if !names(text, id.as_str()) => {
            problems.push(Problem::ProofDoesNotName(obligation.proof.clone()));
        }
        Some(_) => {}
    }
    if obligation.code.is_empty() {
        problems.push(Problem::NoCode);
    }
    if obligation.tests.is_empty() {
        problems.push(Problem::NoTests);
    }
    for item in &obligation.code {
        problems.extend(check_code_item(id, item, tree));
    }
    for test in &obligation.tests {
        problems.extend(check_evidence(id, test, proof.as_deref(), tree));
    }
    let machine = obligation.tier == Tier::MachineChecked;
    if machine == obligation.machine.is_empty() {
        problems.push(Problem::MachineTier);
    }
    for item in &obligation.machine {
        problems.extend(check_proof(id, item, tree));
    }
    problems
}

/// The machine-checked proof exists: a Coq lemma named after `id`, announced by the comment
/// `(* obligation: ID *)` on the line above its `Lemma` line, or a Gappa script that names
/// `id`. That the proof checks is `check.sh`'s job (its result is in the saved log).
pub fn check_proof(id: &Id, item: &ProofItem, tree: &Tree) -> Option<Problem> {
    let Some(text) = tree.read(item.file()) else {
        return Some(Problem::NoProofFile(item.clone()));
    };
    match item {
        ProofItem::Coq { lemma, .. } => {
            if *lemma != ProofItem::coq_name(id) {
                return Some(Problem::LemmaName(item.clone()));
            }
            // The announcement, then (after the statement's comment) the first `Lemma` line.
            let announce = format!("(* obligation: {id} *)");
            let lines: Vec<&str> = text.lines().collect();
            let found = lines.iter().enumerate().any(|(i, l)| {
                l.trim() == announce
                    && lines[i + 1..]
                        .iter()
                        .find(|l| l.trim_start().starts_with("Lemma "))
                        .is_some_and(|l| {
                            let name = l.split_whitespace().nth(1).unwrap_or("");
                            name.trim_end_matches(':') == lemma.as_str()
                        })
            });
            (!found).then(|| Problem::NoSuchLemma(item.clone()))
        }
        ProofItem::Gappa { .. } => {
            let named = text
                .lines()
                .any(|l| l.trim() == format!("# obligation: {id}"));
            (!named).then(|| Problem::ScriptDoesNotName(item.clone()))
        }
    }
}

/// The code item exists, once, and carries the marker of `id`.
pub fn check_code_item(id: &Id, item: &CodeItem, tree: &Tree) -> Option<Problem> {
    let source = tree.source(&item.file);
    let source = match source.as_ref() {
        Ok(s) => s,
        Err(why) => return Some(Problem::BadFile(item.file.clone(), why.clone())),
    };
    match source.find_item(&item.path).as_slice() {
        [] => Some(Problem::NoSuchItem(item.clone())),
        [region] => (!source.markers(*region).contains(id))
            .then(|| Problem::NoMarker(item.clone(), region.item)),
        many => Some(Problem::Ambiguous(
            item.clone(),
            many.iter().map(|r| r.item).collect(),
        )),
    }
}

/// The test exists and names `id` in its own text (every test of that name, if a file has
/// several in different modules: the log counts them all); a doctest file has a
/// `compile_fail` doctest that names `id`, or the proof file (`proof`) names the file.
pub fn check_evidence(
    id: &Id,
    test: &Evidence,
    proof: Option<&str>,
    tree: &Tree,
) -> Option<Problem> {
    match test {
        Evidence::Doctest { file } => {
            let Some(text) = tree.read(file) else {
                return Some(Problem::BadFile(file.clone(), "does not exist".into()));
            };
            if !text.contains("```compile_fail") {
                Some(Problem::NoCompileFail(file.clone()))
            } else if !names(&text, id.as_str())
                && !proof.is_some_and(|p| p.contains(file.as_str()))
            {
                Some(Problem::DoctestNotTied(file.clone()))
            } else {
                None
            }
        }
        Evidence::Test { file, name } => {
            let source = tree.source(file);
            let source = match source.as_ref() {
                Ok(s) => s,
                Err(why) => return Some(Problem::BadFile(file.clone(), why.clone())),
            };
            let regions = source.find_tests(name);
            if regions.is_empty() {
                return Some(Problem::NoSuchTest(test.clone()));
            }
            regions
                .iter()
                .find(|r| !source.lines(**r).any(|l| names(l, id.as_str())))
                .map(|r| Problem::TestDoesNotName(test.clone(), r.item))
        }
    }
}

/// The markers of `file` that lie in no code item the register lists under their ID, as
/// (line, ID): a marker the register does not know of, so that `grep 'obligation: ID'` finds
/// exactly the register's code items of ID. Empty if `file` is missing or does not parse (the
/// register's own checks report those).
pub fn stray_markers(register: &Register, file: &str, tree: &Tree) -> Vec<(usize, Id)> {
    let source = tree.source(file);
    let Ok(source) = source.as_ref() else {
        return Vec::new();
    };
    let mut regions = Vec::new();
    for o in &register.obligations {
        for item in o.code.iter().filter(|c| c.file == file) {
            regions.extend(source.find_item(&item.path).into_iter().map(|r| (&o.id, r)));
        }
    }
    source
        .text()
        .lines()
        .enumerate()
        .filter_map(|(i, line)| Some((i + 1, marker(line)?)))
        .filter(|(n, id)| {
            !regions
                .iter()
                .any(|(rid, r)| *rid == id && (r.first..=r.last).contains(n))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::marker::tests::sample;
    use super::super::schema::Register;
    use super::*;

    /// A crate in which the obligation X.y is relied on by `Foo::bar` and checked by `t` (`@`
    /// stands for `obligation:`, see [`sample`]).
    fn tree(src: &str, test: &str) -> Tree {
        Tree::in_memory([
            ("src/a.rs", sample(src)),
            ("tests/b.rs", sample(test)),
            ("proofs/p.md", "`X.y` holds because...".to_string()),
        ])
    }

    const SRC: &str = "pub struct Foo;\n\
        pub struct Baz;\n\
        impl Foo {\n    // @ X.y\n    pub fn bar(&self) {}\n    pub fn other(&self) {}\n}\n\
        impl Baz {\n    pub fn bar(&self) {}\n}\n";

    const TEST: &str = "/// Checks X.y.\n#[test]\nfn t() {}\n";

    fn problems(src: &str, test: &str, code: &str, evidence: &str) -> Vec<Problem> {
        let text = format!(
            "[[obligation]]\nid = \"X.y\"\nstatement = \"s\"\npaper = \"p\"\n\
             tier = \"derived-here\"\nproof = \"p.md\"\ncode = [\"{code}\"]\n\
             tests = [\"{evidence}\"]\n"
        );
        let reg = Register::parse(&text).unwrap();
        check(&reg.obligations[0], &tree(src, test))
    }

    #[test]
    fn links_that_hold_pass() {
        assert_eq!(
            problems(SRC, TEST, "src/a.rs::Foo::bar", "tests/b.rs::t"),
            []
        );
        // The marker in the body counts, and so does the ID in the test's body.
        let in_body = SRC.replace(
            "// @ X.y\n    pub fn bar(&self) {}",
            "pub fn bar(&self) {\n        // @ X.y\n    }",
        );
        let test_body = "#[test]\nfn t() {\n    check(\"X.y\");\n}\n";
        assert_eq!(
            problems(&in_body, test_body, "src/a.rs::Foo::bar", "tests/b.rs::t"),
            []
        );
    }

    #[test]
    fn a_marker_on_another_item_does_not_count() {
        // The marker is on Foo::bar, not on Foo::other.
        let p = problems(SRC, TEST, "src/a.rs::Foo::other", "tests/b.rs::t");
        assert!(matches!(p.as_slice(), [Problem::NoMarker(_, 6)]), "{p:?}");
        // Nor on Baz::bar, the method of the same name of another type.
        let p = problems(SRC, TEST, "src/a.rs::Baz::bar", "tests/b.rs::t");
        assert!(matches!(p.as_slice(), [Problem::NoMarker(_, 9)]), "{p:?}");
        // Nor does a marker of another ID.
        let other = SRC.replace("X.y", "X.z");
        let p = problems(&other, TEST, "src/a.rs::Foo::bar", "tests/b.rs::t");
        assert!(matches!(p.as_slice(), [Problem::NoMarker(_, 5)]), "{p:?}");
        // Nor a malformed one.
        let listed = SRC.replace("X.y", "X.y, X.z");
        assert!(!problems(&listed, TEST, "src/a.rs::Foo::bar", "tests/b.rs::t").is_empty());
    }

    #[test]
    fn a_path_must_nest_as_written() {
        // `other` and `Baz` both exist in the file, but `other` is not a method of `Baz`.
        let p = problems(SRC, TEST, "src/a.rs::Baz::other", "tests/b.rs::t");
        assert!(matches!(p.as_slice(), [Problem::NoSuchItem(_)]), "{p:?}");
        let p = problems(SRC, TEST, "src/a.rs::bar", "tests/b.rs::t");
        assert!(matches!(p.as_slice(), [Problem::NoSuchItem(_)]), "{p:?}");
        let p = problems(SRC, TEST, "src/c.rs::Foo", "tests/b.rs::t");
        assert!(matches!(p.as_slice(), [Problem::BadFile(..)]), "{p:?}");
    }

    #[test]
    fn a_test_must_name_the_id_itself() {
        // The file names X.y, in another test's doc comment: `t` does not.
        let elsewhere = "/// Checks X.y.\n#[test]\nfn u() {}\n\n#[test]\nfn t() {}\n";
        let p = problems(SRC, elsewhere, "src/a.rs::Foo::bar", "tests/b.rs::t");
        assert!(
            matches!(p.as_slice(), [Problem::TestDoesNotName(_, 5)]),
            "{p:?}"
        );
        // A fn that is not a test is not evidence.
        let helper = "/// Checks X.y.\nfn t() {}\n";
        let p = problems(SRC, helper, "src/a.rs::Foo::bar", "tests/b.rs::t");
        assert!(matches!(p.as_slice(), [Problem::NoSuchTest(_)]), "{p:?}");
        // Inside proptest!, the same: the ID in the block but in another test's doc fails.
        let prop = "proptest! {\n    /// Checks X.y.\n    #[test]\n    fn u(x in 0..1u8) {}\n\n    \
                    #[test]\n    fn t(x in 0..1u8) {}\n}\n";
        let p = problems(SRC, prop, "src/a.rs::Foo::bar", "tests/b.rs::u");
        assert_eq!(p, []);
        let p = problems(SRC, prop, "src/a.rs::Foo::bar", "tests/b.rs::t");
        assert!(
            matches!(p.as_slice(), [Problem::TestDoesNotName(_, 6)]),
            "{p:?}"
        );
    }

    #[test]
    fn a_marker_outside_the_registered_items_is_stray() {
        let text = "[[obligation]]\nid = \"X.y\"\nstatement = \"s\"\npaper = \"p\"\n\
             tier = \"derived-here\"\nproof = \"p.md\"\ncode = [\"src/a.rs::Foo::bar\"]\n\
             tests = [\"tests/b.rs::t\"]\n";
        let reg = Register::parse(text).unwrap();
        assert_eq!(stray_markers(&reg, "src/a.rs", &tree(SRC, TEST)), []);
        // The same marker on Baz::bar, which the register does not list.
        let moved = SRC
            .replace("    // @ X.y\n", "")
            .replace("impl Baz {\n", "impl Baz {\n    // @ X.y\n");
        let strays = stray_markers(&reg, "src/a.rs", &tree(&moved, TEST));
        assert_eq!(strays, [(8, "X.y".parse().unwrap())]);
        // A marker of an ID the item is not listed under.
        let other = SRC.replace("X.y", "X.z");
        assert_eq!(
            stray_markers(&reg, "src/a.rs", &tree(&other, TEST)).len(),
            1
        );
    }

    #[test]
    fn doctests_and_proofs() {
        let doc = "//! ```compile_fail\n//! bad();\n//! ```\npub struct Foo;\n";
        // Not tied: neither the file nor the proof file names the other.
        let p = problems(doc, TEST, "src/a.rs::Foo", "doctest:src/a.rs");
        assert!(
            p.contains(&Problem::DoctestNotTied("src/a.rs".into())),
            "{p:?}"
        );
        let named = doc.replace("bad();", "bad(); // X.y");
        let p = problems(&named, TEST, "src/a.rs::Foo", "doctest:src/a.rs");
        assert!(
            !p.contains(&Problem::DoctestNotTied("src/a.rs".into())),
            "{p:?}"
        );
        let p = problems(SRC, TEST, "src/a.rs::Foo::bar", "doctest:src/a.rs");
        assert_eq!(p, [Problem::NoCompileFail("src/a.rs".into())]);
        let tree = Tree::in_memory([("proofs/p.md", "nothing")]);
        let reg = Register::parse(
            "[[obligation]]\nid = \"X.y\"\nstatement = \"s\"\npaper = \"p\"\n\
             tier = \"derived-here\"\nproof = \"p.md\"\ncode = []\ntests = []\n",
        )
        .unwrap();
        assert_eq!(
            check(&reg.obligations[0], &tree),
            [
                Problem::ProofDoesNotName("p.md".into()),
                Problem::NoCode,
                Problem::NoTests
            ]
        );
    }

    /// `machine-checked` needs its proofs and the proofs need that tier; a Coq lemma must be
    /// named after the ID and announced by `(* obligation: ID *)`; a Gappa script must name it.
    #[test]
    fn machine_checked_proofs_are_found_at_their_lemma() {
        let coq = sample(
            "(* @ X.y *)\n(* the statement *)\nLemma X_y (t : R) : True.\n\
             Proof. trivial. Qed.\n(* @ X.z *)\nLemma other : True.\n",
        );
        let tree = Tree::in_memory([
            ("proofs/p.md", "X.y".to_string()),
            ("proofs/coq/A.v", coq.clone()),
            (
                "proofs/fp/k.g",
                sample("# @ X.y\n{ x in [0,1] -> x <= 1 }\n"),
            ),
            ("src/a.rs", sample("// @ X.y\npub fn f() {}\n")),
            ("tests/b.rs", "/// X.y\n#[test]\nfn t() {}\n".into()),
        ]);
        let entry = |tier: &str, machine: &str| {
            Register::parse(&format!(
                "[[obligation]]\nid = \"X.y\"\nstatement = \"s\"\npaper = \"p\"\n\
                 tier = \"{tier}\"\nproof = \"p.md\"\ncode = [\"src/a.rs::f\"]\n\
                 tests = [\"tests/b.rs::t\"]\nmachine = [{machine}]\n"
            ))
            .unwrap()
            .obligations
            .remove(0)
        };
        let ok = entry(
            "machine-checked",
            "\"proofs/coq/A.v::X_y\", \"proofs/fp/k.g\"",
        );
        assert_eq!(check(&ok, &tree), []);
        // The tier and the proofs go together.
        assert_eq!(
            check(&entry("machine-checked", ""), &tree),
            [Problem::MachineTier]
        );
        assert_eq!(
            check(&entry("derived-here", "\"proofs/coq/A.v::X_y\""), &tree),
            [Problem::MachineTier]
        );
        // A lemma under another name, one not announced, a missing file, an unnamed script.
        let p = check(
            &entry("machine-checked", "\"proofs/coq/A.v::other\""),
            &tree,
        );
        assert!(matches!(p.as_slice(), [Problem::LemmaName(_)]), "{p:?}");
        let unannounced = coq.replace(&sample("(* @ X.y *)"), "(* X.y *)");
        let tree2 = Tree::in_memory([
            ("proofs/p.md", "X.y".to_string()),
            ("proofs/coq/A.v", unannounced),
            ("src/a.rs", sample("// @ X.y\npub fn f() {}\n")),
            ("tests/b.rs", "/// X.y\n#[test]\nfn t() {}\n".into()),
            ("proofs/fp/k.g", "{ x in [0,1] -> x <= 1 }\n".into()),
        ]);
        let p = check(&entry("machine-checked", "\"proofs/coq/A.v::X_y\""), &tree2);
        assert!(matches!(p.as_slice(), [Problem::NoSuchLemma(_)]), "{p:?}");
        let p = check(&entry("machine-checked", "\"proofs/coq/B.v::X_y\""), &tree);
        assert!(matches!(p.as_slice(), [Problem::NoProofFile(_)]), "{p:?}");
        let p = check(&entry("machine-checked", "\"proofs/fp/k.g\""), &tree2);
        assert!(
            matches!(p.as_slice(), [Problem::ScriptDoesNotName(_)]),
            "{p:?}"
        );
    }
}
