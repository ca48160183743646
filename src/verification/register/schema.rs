//! The register's model: [`Register`] of [`Obligation`]s, each with a validated [`Id`], a
//! [`Tier`], its [`CodeItem`]s and its [`Evidence`], parsed from `proofs/register.toml`.
//!
//! Every field is typed at parse time, so that a malformed entry (an ID that is not
//! Prefix.name, an unknown tier, a code item that is not `FILE.rs::Item`) is a parse error
//! naming the entry, never a string compared later. An unknown field is an error too
//! (`deny_unknown_fields`): a field the model does not know would otherwise be silently ignored.
//!
//! Growing the model: a tier is one line of the `tiers!` list below; an optional field is one
//! field of [`Obligation`] with `#[serde(default)]` (and `skip_serializing_if`, so that the
//! JSON of `ava obligations` shows it only where it is set).

use serde::{Deserialize, Serialize};
use std::fmt;

/// Why a register, an ID, a code item or an evidence entry did not parse.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SchemaError {
    /// The TOML did not parse, or did not match the model (the message names the entry).
    Toml(String),
    /// Two entries have the same ID.
    Duplicate(Id),
    /// Not an obligation ID (Prefix.name).
    BadId(String),
    /// Not a tier of [`Tier::ALL`].
    BadTier(String),
    /// Not a code item `src/FILE.rs::Item[::Item...]`.
    BadCodeItem(String),
    /// Not an evidence entry `FILE.rs::test_fn` or `doctest:FILE.rs`.
    BadEvidence(String),
    /// Not a machine-checked proof `proofs/coq/FILE.v::Lemma` or `proofs/fp/FILE.g`.
    BadProof(String),
}

impl fmt::Display for SchemaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SchemaError::Toml(e) => write!(f, "{e}"),
            SchemaError::Duplicate(id) => write!(f, "{id} is listed twice"),
            SchemaError::BadId(s) => write!(f, "{s:?} is not an obligation ID (Prefix.name)"),
            SchemaError::BadTier(s) => {
                let labels: Vec<&str> = Tier::ALL.iter().map(|t| t.label()).collect();
                write!(f, "{s:?} is not a tier (one of {labels:?})")
            }
            SchemaError::BadCodeItem(s) => {
                write!(f, "{s:?} is not a code item (src/FILE.rs::Item::method)")
            }
            SchemaError::BadEvidence(s) => write!(
                f,
                "{s:?} is not evidence (FILE.rs::test_fn or doctest:FILE.rs)"
            ),
            SchemaError::BadProof(s) => write!(
                f,
                "{s:?} is not a machine-checked proof (proofs/coq/FILE.v::Lemma or \
                 proofs/fp/FILE.g)"
            ),
        }
    }
}

impl std::error::Error for SchemaError {}

/// An obligation ID, Prefix.name: the prefix a capital letter then letters and digits
/// (`T2`, `L4`, `E1`, `M`), the name a lowercase letter then lowercase letters, digits and
/// dashes (`ugas`, `sector-g1`).
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Id(String);

impl Id {
    /// Whether `s` has the form of an obligation ID.
    pub fn is_valid(s: &str) -> bool {
        let Some((prefix, name)) = s.split_once('.') else {
            return false;
        };
        prefix
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_uppercase())
            && prefix.chars().all(|c| c.is_ascii_alphanumeric())
            && name.chars().next().is_some_and(|c| c.is_ascii_lowercase())
            && name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
    }

    /// The ID as written in the register.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The prefix before the dot (`T2` of `T2.ugas`).
    pub fn prefix(&self) -> &str {
        self.0.split_once('.').map_or("", |(p, _)| p)
    }
}

impl TryFrom<String> for Id {
    type Error = SchemaError;
    fn try_from(s: String) -> Result<Self, SchemaError> {
        if Id::is_valid(&s) {
            Ok(Id(s))
        } else {
            Err(SchemaError::BadId(s))
        }
    }
}

impl std::str::FromStr for Id {
    type Err = SchemaError;
    fn from_str(s: &str) -> Result<Self, SchemaError> {
        Id::try_from(s.to_string())
    }
}

impl From<Id> for String {
    fn from(id: Id) -> String {
        id.0
    }
}

impl fmt::Display for Id {
    /// The ID, padded to the formatter's width (the table of `ava obligations` aligns on it).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(&self.0)
    }
}

/// Declares [`Tier`]: one line per tier, `Variant = "label", "what it means";`.
macro_rules! tiers {
    ($($variant:ident = $label:literal, $doc:literal;)*) => {
        /// How much of an obligation is proved, and by whom (`proofs/README.md`, the tiers).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        #[serde(try_from = "String", into = "&'static str")]
        pub enum Tier {
            $(#[doc = $doc] $variant,)*
        }

        impl Tier {
            /// Every tier, in the order of `proofs/README.md`.
            pub const ALL: &[Tier] = &[$(Tier::$variant),*];

            /// The tier as written in the register (`proved-in-paper`).
            pub const fn label(self) -> &'static str {
                match self {
                    $(Tier::$variant => $label,)*
                }
            }
        }
    };
}

tiers! {
    ProvedInPaper = "proved-in-paper", "The paper gives the argument; the proof file restates it.";
    DerivedHere = "derived-here", "The argument is this crate's own (a gap, a deferral or an erratum of the paper).";
    CheckedAtRunTime = "checked-at-run-time", "A hypothesis the code enforces: a validated type or a run-time monitor.";
    TestedOnly = "tested-only", "No proof is claimed: the evidence is tests alone.";
    MachineChecked = "machine-checked", "A proof assistant checked the argument, from the statement the proof file gives.";
    Assumption = "assumption", "Taken as given, not proved: a hypothesis about the world the crate is used in.";
}

impl TryFrom<String> for Tier {
    type Error = SchemaError;
    fn try_from(s: String) -> Result<Self, SchemaError> {
        Tier::ALL
            .iter()
            .copied()
            .find(|t| t.label() == s)
            .ok_or(SchemaError::BadTier(s))
    }
}

impl From<Tier> for &'static str {
    fn from(t: Tier) -> &'static str {
        t.label()
    }
}

impl fmt::Display for Tier {
    /// The label, padded to the formatter's width.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.label())
    }
}

/// Whether `s` is a Rust identifier (ASCII; `r#` raw identifiers are not used in paths).
fn is_ident(s: &str) -> bool {
    s.chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Splits `FILE.rs::a::b` into the file and its nonempty identifier segments.
fn split_path(s: &str) -> Option<(String, Vec<String>)> {
    let (file, rest) = s.split_once("::")?;
    let segments: Vec<String> = rest.split("::").map(String::from).collect();
    let ok = file.ends_with(".rs") && !file.contains(' ') && segments.iter().all(|x| is_ident(x));
    ok.then(|| (file.to_string(), segments))
}

/// A code item `src/FILE.rs::Item[::Item...]`: a function, a type (struct, enum, trait, type
/// alias), a constant or static, a method of a type (`Type::method`, from an inherent or a
/// trait impl) or of a trait (`Trait::method`), or an item of an inline module
/// (`module::Item`), nested exactly as the path says.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct CodeItem {
    /// The file, relative to the crate root (`src/window.rs`).
    pub file: String,
    /// The path inside the file (`["AdaptiveWindow", "advance"]`).
    pub path: Vec<String>,
}

impl TryFrom<String> for CodeItem {
    type Error = SchemaError;
    fn try_from(s: String) -> Result<Self, SchemaError> {
        match split_path(&s) {
            Some((file, path)) if file.starts_with("src/") => Ok(CodeItem { file, path }),
            _ => Err(SchemaError::BadCodeItem(s)),
        }
    }
}

impl std::str::FromStr for CodeItem {
    type Err = SchemaError;
    fn from_str(s: &str) -> Result<Self, SchemaError> {
        CodeItem::try_from(s.to_string())
    }
}

impl From<CodeItem> for String {
    fn from(c: CodeItem) -> String {
        c.to_string()
    }
}

impl fmt::Display for CodeItem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}::{}", self.file, self.path.join("::"))
    }
}

/// A test listed as evidence.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Evidence {
    /// `tests/FILE.rs::name` (a test fn of an integration test) or `src/FILE.rs::name` (a unit
    /// test of the module of FILE, at any depth of its inline modules).
    Test {
        /// The file (`tests/lyapunov.rs`).
        file: String,
        /// The test function's name.
        name: String,
    },
    /// `doctest:FILE`: the doctests of FILE, among them a `compile_fail` one.
    Doctest {
        /// The file (`src/cascade/mod.rs`).
        file: String,
    },
}

impl Evidence {
    /// The file the evidence is in.
    pub fn file(&self) -> &str {
        match self {
            Evidence::Test { file, .. } | Evidence::Doctest { file } => file,
        }
    }
}

impl TryFrom<String> for Evidence {
    type Error = SchemaError;
    fn try_from(s: String) -> Result<Self, SchemaError> {
        if let Some(file) = s.strip_prefix("doctest:") {
            if file.ends_with(".rs") && !file.contains("::") {
                return Ok(Evidence::Doctest {
                    file: file.to_string(),
                });
            }
            return Err(SchemaError::BadEvidence(s));
        }
        match split_path(&s) {
            Some((file, mut path)) if path.len() == 1 => Ok(Evidence::Test {
                file,
                name: path.remove(0),
            }),
            _ => Err(SchemaError::BadEvidence(s)),
        }
    }
}

impl std::str::FromStr for Evidence {
    type Err = SchemaError;
    fn from_str(s: &str) -> Result<Self, SchemaError> {
        Evidence::try_from(s.to_string())
    }
}

impl From<Evidence> for String {
    fn from(e: Evidence) -> String {
        e.to_string()
    }
}

impl fmt::Display for Evidence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Evidence::Test { file, name } => write!(f, "{file}::{name}"),
            Evidence::Doctest { file } => write!(f, "doctest:{file}"),
        }
    }
}

/// A machine-checked proof of an obligation: a Coq lemma `proofs/coq/FILE.v::Lemma`, named
/// after the ID (dots and dashes as underscores) and announced by `(* obligation: ID *)`, or a
/// Gappa script `proofs/fp/FILE.g` (its every claim). `proofs/coq/check.sh` and
/// `proofs/fp/check.sh` check them and print, when every one holds, a libtest-like line
/// `test ITEM ... ok` per item, which `ava obligations` reads from the saved log.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum ProofItem {
    /// A Coq lemma.
    Coq {
        /// The file (`proofs/coq/Theorem1.v`).
        file: String,
        /// The lemma (`T1_sigma_bound`).
        lemma: String,
    },
    /// A Gappa script.
    Gappa {
        /// The file (`proofs/fp/tanh.g`).
        file: String,
    },
}

impl ProofItem {
    /// The file the proof is in.
    pub fn file(&self) -> &str {
        match self {
            ProofItem::Coq { file, .. } | ProofItem::Gappa { file } => file,
        }
    }

    /// The Coq lemma name an obligation `id` must have: its ID with `.` and `-` as `_`.
    pub fn coq_name(id: &Id) -> String {
        id.as_str().replace(['.', '-'], "_")
    }
}

impl TryFrom<String> for ProofItem {
    type Error = SchemaError;
    fn try_from(s: String) -> Result<Self, SchemaError> {
        if let Some((file, lemma)) = s.split_once("::")
            && file.starts_with("proofs/coq/")
            && file.ends_with(".v")
            && is_ident(lemma)
        {
            return Ok(ProofItem::Coq {
                file: file.to_string(),
                lemma: lemma.to_string(),
            });
        }
        if s.starts_with("proofs/fp/") && s.ends_with(".g") && !s.contains("::") {
            return Ok(ProofItem::Gappa { file: s });
        }
        Err(SchemaError::BadProof(s))
    }
}

impl From<ProofItem> for String {
    fn from(p: ProofItem) -> String {
        p.to_string()
    }
}

impl fmt::Display for ProofItem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProofItem::Coq { file, lemma } => write!(f, "{file}::{lemma}"),
            ProofItem::Gappa { file } => f.write_str(file),
        }
    }
}

/// One entry of the register (its fields: `proofs/README.md`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Obligation {
    /// The ID (`L4.decrease`).
    pub id: Id,
    /// The claim, in one line.
    pub statement: String,
    /// Where it is in the paper.
    pub paper: String,
    /// How much of it is proved, and by whom.
    pub tier: Tier,
    /// The file of `proofs/` that states and argues it (`lemma-4.md`).
    pub proof: String,
    /// The code items that rely on it or check it; each carries the marker `// obligation: ID`.
    pub code: Vec<CodeItem>,
    /// The tests that fail if the claim or the code is wrong; each names the ID.
    pub tests: Vec<Evidence>,
    /// The machine-checked proofs, for the tier `machine-checked` (and only for it).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub machine: Vec<ProofItem>,
}

/// The file layout of `register.toml`: an array of tables `[[obligation]]`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    obligation: Vec<Obligation>,
}

/// The register: every obligation, in the order of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Register {
    /// The entries, in the order of `register.toml`.
    pub obligations: Vec<Obligation>,
}

impl Register {
    /// Parses the text of `register.toml`.
    ///
    /// # Errors
    /// [`SchemaError::Toml`] if it does not parse or an entry does not match the model (the
    /// message names the entry and field), [`SchemaError::Duplicate`] if two entries share an ID.
    pub fn parse(text: &str) -> Result<Self, SchemaError> {
        let file: File = toml::from_str(text).map_err(|e| SchemaError::Toml(e.to_string()))?;
        let mut seen = std::collections::BTreeSet::new();
        for o in &file.obligation {
            if !seen.insert(&o.id) {
                return Err(SchemaError::Duplicate(o.id.clone()));
            }
        }
        Ok(Register {
            obligations: file.obligation,
        })
    }

    /// The entry with ID `id`.
    pub fn get(&self, id: &str) -> Option<&Obligation> {
        self.obligations.iter().find(|o| o.id.as_str() == id)
    }

    /// Whether some entry's ID starts with `prefix` (`E3.`, `T2.`).
    pub fn has_prefix(&self, prefix: &str) -> bool {
        self.obligations
            .iter()
            .any(|o| o.id.as_str().starts_with(prefix))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ENTRY: &str = "[[obligation]]\nid = \"X.y\"\nstatement = \"a claim\"\n\
        paper = \"(1)\"\ntier = \"tested-only\"\nproof = \"controller.md\"\n\
        code = [\"src/a.rs::Foo::bar\"]\ntests = [\"tests/b.rs::t\", \"doctest:src/a.rs\"]\n";

    #[test]
    fn ids_have_the_form_prefix_dot_name() {
        for ok in ["L4.decrease", "T2.sector-g1", "M.spd", "E1.rho-bar-squared"] {
            assert!(Id::is_valid(ok), "{ok}");
        }
        for bad in [
            "lyapunov.rs",
            "E3",
            "T2.",
            "A.B",
            ".x",
            "t2.ugas",
            "T2.ugas x",
        ] {
            assert!(!Id::is_valid(bad), "{bad}");
        }
        let id: Id = "T2.ugas".parse().unwrap();
        assert_eq!(id.prefix(), "T2");
        // Displayed like the string it is, width and all.
        assert_eq!(
            format!("{id:9}|{:>13}|", Tier::TestedOnly),
            "T2.ugas  |  tested-only|"
        );
    }

    #[test]
    fn an_entry_parses_into_its_types_and_back() {
        let reg = Register::parse(ENTRY).unwrap();
        let o = &reg.obligations[0];
        assert_eq!(o.tier, Tier::TestedOnly);
        assert_eq!(o.code[0].file, "src/a.rs");
        assert_eq!(o.code[0].path, ["Foo", "bar"]);
        assert_eq!(
            o.tests,
            [
                Evidence::Test {
                    file: "tests/b.rs".into(),
                    name: "t".into()
                },
                Evidence::Doctest {
                    file: "src/a.rs".into()
                }
            ]
        );
        // The JSON of `ava obligations` shows every field as the register writes it.
        let json = serde_json::to_value(o).unwrap();
        assert_eq!(json["tier"], "tested-only");
        assert_eq!(json["code"][0], "src/a.rs::Foo::bar");
        assert_eq!(json["tests"][1], "doctest:src/a.rs");
        assert!(reg.get("X.y").is_some() && reg.has_prefix("X.") && !reg.has_prefix("Y."));
    }

    #[test]
    fn every_tier_round_trips_and_the_new_ones_parse() {
        for t in Tier::ALL {
            assert_eq!(Tier::try_from(t.label().to_string()), Ok(*t));
        }
        let machine = ENTRY.replace("tested-only", "machine-checked");
        assert_eq!(
            Register::parse(&machine).unwrap().obligations[0].tier,
            Tier::MachineChecked
        );
        let assumed = ENTRY.replace("tested-only", "assumption");
        assert_eq!(
            Register::parse(&assumed).unwrap().obligations[0].tier,
            Tier::Assumption
        );
    }

    #[test]
    fn malformed_entries_are_refused() {
        for (from, to) in [
            ("\"X.y\"", "\"x.y\""),
            ("tested-only", "tested"),
            ("src/a.rs::Foo::bar", "src/a.rs"),
            ("src/a.rs::Foo::bar", "tests/a.rs::Foo"),
            ("src/a.rs::Foo::bar", "src/a.rs::Foo::"),
            ("tests/b.rs::t", "tests/b.rs::m::t"),
            ("doctest:src/a.rs", "doctest:src/a"),
            ("proof = ", "unknown = 1\nproof = "),
        ] {
            let text = ENTRY.replace(from, to);
            assert!(Register::parse(&text).is_err(), "{to} was accepted");
        }
        let twice = format!("{ENTRY}{ENTRY}");
        assert_eq!(
            Register::parse(&twice),
            Err(SchemaError::Duplicate("X.y".parse().unwrap()))
        );
    }
}
