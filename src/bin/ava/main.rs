//! The `ava` command line.
fn main() {}
