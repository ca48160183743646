//! The proof-obligation register `proofs/register.toml`, read by one parser for
//! `tests/register.rs` (which checks it against the sources) and `ava obligations` (which
//! reports the status of its evidence in a saved test log). Cargo feature `register`.
//!
//! - [`schema`]: the typed model ([`Register`], [`Obligation`], [`Id`], [`Tier`],
//!   [`CodeItem`], [`Evidence`]) and its parser;
//! - [`marker`]: the one accepted marker `// obligation: ID`, and what names an ID;
//! - [`source`]: code items and tests located at their definition in a Rust file (`syn`),
//!   `proptest!` blocks included;
//! - [`links`]: the links of an obligation checked at the item ([`check`], [`Problem`]);
//! - [`cite`]: the IDs, errata and results that prose and comments cite;
//! - [`log`]: a saved libtest log ([`TestLog`]) and each obligation's [`Status`] in it.
//!
//! The format of the register, the tiers, the marker and how to review an obligation:
//! `proofs/README.md`.

pub mod cite;
pub mod links;
pub mod log;
pub mod marker;
pub mod schema;
pub mod source;

pub use links::{Problem, Tree, check};
pub use log::{Status, TestLog, TestResult, status};
pub use schema::{CodeItem, Evidence, Id, Obligation, ProofItem, Register, SchemaError, Tier};
