//! The README stays true: its Rust tour is `examples/quickstart.rs` verbatim but for the file's
//! header (cargo compiles the example, so the tour compiles), and `.ci/run` runs the test
//! command the README gives.

use std::path::Path;

fn read(relative: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn the_tour_is_the_quickstart_example() {
    let readme = read("README.md");
    let start = readme.find("```rust\n").expect("README has a Rust block") + "```rust\n".len();
    let block = &readme[start..start + readme[start..].find("```").expect("closed block")];
    // The example file opens with its own `//!` header, which the README does not repeat.
    let example = read("examples/quickstart.rs");
    let code: Vec<&str> = example
        .lines()
        .skip_while(|l| l.starts_with("//!"))
        .collect();
    assert_eq!(
        block.trim(),
        code.join("\n").trim(),
        "README tour and examples/quickstart.rs differ"
    );
}

#[test]
fn ci_runs_the_readme_test_command() {
    let readme = read("README.md");
    let command = readme
        .lines()
        .map(str::trim)
        .find(|l| l.starts_with("cargo test"))
        .expect("README gives a test command");
    let command = command.split('#').next().unwrap().trim();
    assert!(
        read(".ci/run").contains(command),
        ".ci/run does not run `{command}`"
    );
}

/// The guide's example of the public strategies is the test `a_step_from_anywhere_is_finite`
/// of `tests/strategies.rs` (from its `proptest!` on, but for the test's doc comment), so the
/// example compiles and passes.
#[test]
fn the_guide_strategies_example_is_a_test() {
    let guide = read("docs/guide.md");
    let section = &guide[guide
        .find("## Property tests of your own")
        .expect("guide has the section")..];
    let start = section.find("```rust\n").expect("section has a Rust block") + "```rust\n".len();
    let block = &section[start..start + section[start..].find("```").expect("closed block")];
    let example = &block[block.find("proptest! {").expect("a proptest! block")..];
    let tests = read("tests/strategies.rs");
    let at = tests
        .find("fn a_step_from_anywhere_is_finite")
        .expect("the test exists");
    let test = &tests[tests[..at].rfind("proptest! {").expect("inside proptest!")..];
    let test: Vec<&str> = test
        .lines()
        .filter(|l| !l.trim_start().starts_with("///"))
        .collect();
    assert_eq!(
        example.trim(),
        test.join("\n").trim(),
        "the guide's example and tests/strategies.rs differ"
    );
}
