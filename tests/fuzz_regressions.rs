//! Every input the fuzzers kept or found, replayed through the fuzz targets' own bodies
//! (`fuzz/bodies.rs`) on every `cargo test`: the minimized corpora in
//! `tests/data/fuzz/<target>/` and the crash inputs in `tests/data/fuzz/crashes/<target>/`.
//! A body panics where its property fails (see `docs/reliability.md`, Fuzzing).

#[path = "../fuzz/bodies.rs"]
#[allow(dead_code)]
mod bodies;

use std::path::PathBuf;

/// The files of `tests/data/fuzz/<sub>`, sorted (none if the folder does not exist).
fn inputs(sub: &str) -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/fuzz")
        .join(sub);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|d| {
            d.map(|e| e.unwrap().path())
                .filter(|p| p.is_file())
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

/// Runs `body` on the corpus and the crash inputs of `target`; the corpus must not be empty.
fn replay(target: &str, body: fn(&[u8])) {
    let corpus = inputs(target);
    assert!(!corpus.is_empty(), "tests/data/fuzz/{target} is empty");
    for path in corpus.iter().chain(&inputs(&format!("crashes/{target}"))) {
        let data = std::fs::read(path).unwrap();
        let result = std::panic::catch_unwind(|| body(&data));
        assert!(result.is_ok(), "{target}: {} fails", path.display());
    }
}

#[test]
fn urdf_corpus_and_crashes() {
    replay("urdf", bodies::urdf);
}

#[test]
fn scenario_corpus_and_crashes() {
    replay("scenario", bodies::scenario);
}

#[test]
fn case_file_corpus_and_crashes() {
    replay("case_file", bodies::case_file);
}

#[test]
fn controller_step_corpus_and_crashes() {
    replay("controller_step", |data| {
        bodies::controller_step(data);
    });
    // The corpus reaches the control law: some of its inputs make successful steps.
    let ok: usize = inputs("controller_step")
        .iter()
        .map(|p| bodies::controller_step(&std::fs::read(p).unwrap()))
        .sum();
    assert!(ok > 0, "no input of the corpus makes a successful step");
    eprintln!("controller_step corpus: {ok} successful steps");
}
