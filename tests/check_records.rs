//! The checks' records on fixed cases, to the last bit: every obligation's verdict, margin,
//! worst sample and message on four constant-inertia and three tree cases of seed 2026,
//! against `tests/data/golden/check-records.json`, and on every continuous-time wrong loop of
//! the catalogue (one constant-inertia and one tree case each, 5 s budget) against
//! `tests/data/golden/check-records-faults.json`.
//!
//! The suites test verdicts: a right loop passes, a wrong loop of the catalogue fails the
//! check that names it. A check whose formula is off by a term still gives those verdicts
//! (the stage-2 mutation run of issue 11 left 56 such mutants of `SampleChecks::bounds`
//! alive), so this file pins the values themselves. A change that moves them on purpose
//! regenerates the file with `AVA_BLESS=1 cargo test --release --test check_records`, and the
//! diff of the JSON is then part of the change's review.

use ava_control::verification::campaign::{Family, Sampler, run_case};
use ava_control::verification::{CheckOptions, Fault};

const GOLDEN: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/golden/check-records.json"
);

const GOLDEN_FAULTS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/golden/check-records-faults.json"
);

/// The two families of the campaign of record, at its settings.
fn samplers() -> (Sampler, Sampler) {
    let constant = Sampler::new(
        Family::Constant {
            dof_min: 1,
            dof_max: 3,
            max_condition: 1e2,
        },
        None,
    )
    .unwrap();
    let trees = Sampler::new(
        Family::Trees {
            dof_min: 1,
            dof_max: 3,
        },
        None,
    )
    .unwrap();
    (constant, trees)
}

fn records() -> serde_json::Value {
    let options = CheckOptions::default();
    let (constant, trees) = samplers();
    let mut out = Vec::new();
    for (family, sampler, indices) in [("constant", &constant, 0..4), ("trees", &trees, 0..3)] {
        for index in indices {
            let record = run_case(sampler, 2026, index, None, &options);
            out.push(serde_json::json!({ "family": family, "record": record }));
        }
    }
    serde_json::Value::Array(out)
}

/// The wrong loops of the catalogue on the first case of each family: the paths a right loop
/// never takes (a diverging run stopped early, the unforced downstream of a wrong law, states
/// where a window decides "inside") are in these records.
fn fault_records() -> serde_json::Value {
    // A budget of 5 s: a wrong loop that neither diverges nor converges would otherwise be
    // integrated for the default 100 s; the records of the first 5 s are as discriminating.
    let options = CheckOptions {
        max_time: 5.0,
        ..CheckOptions::default()
    };
    let (constant, trees) = samplers();
    let mut out = Vec::new();
    // `late-torque` has no continuous-time law: `tests/sampled_loop.rs` runs it.
    for fault in Fault::CATALOGUE
        .into_iter()
        .filter(|f| *f != Fault::LateTorque)
    {
        for (family, sampler) in [("constant", &constant), ("trees", &trees)] {
            let started = std::time::Instant::now();
            let record = run_case(sampler, 2026, 0, Some(fault), &options);
            if std::env::var_os("AVA_BLESS").is_some() {
                eprintln!("{} {family}: {:?}", fault.name(), started.elapsed());
            }
            out.push(serde_json::json!({
                "fault": fault.name(),
                "family": family,
                "record": record,
            }));
        }
    }
    serde_json::Value::Array(out)
}

/// `now` against the golden file `path` bit for bit, or `now` written there under `AVA_BLESS`.
fn compare_with_golden(path: &str, now: serde_json::Value) {
    if std::env::var_os("AVA_BLESS").is_some() {
        let text = serde_json::to_string_pretty(&now).unwrap() + "\n";
        std::fs::write(path, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(path).expect("the golden file (AVA_BLESS=1 makes it)");
    let golden: serde_json::Value = serde_json::from_str(&text).unwrap();
    let (now, golden) = (now.as_array().unwrap(), golden.as_array().unwrap());
    assert_eq!(now.len(), golden.len());
    for (a, b) in now.iter().zip(golden) {
        assert!(
            a == b,
            "{} case {} (fault {}): the records differ from the golden file\nnow:    {}\ngolden: {}",
            a["family"],
            a["record"]["index"],
            a["fault"],
            serde_json::to_string(a).unwrap(),
            serde_json::to_string(b).unwrap()
        );
    }
}

/// `T2.ugb`, `T2.rate-bound`, `L4.decrease`, `C.feedback-sector` and every other obligation's
/// record on the seven cases equal the golden file's bit for bit (JSON with round-trip floats).
#[test]
fn the_checks_records_are_the_golden_ones() {
    compare_with_golden(GOLDEN, records());
}

/// The same for the catalogue's twelve continuous-time wrong loops, one case of each family.
#[test]
fn the_wrong_loops_records_are_the_golden_ones() {
    compare_with_golden(GOLDEN_FAULTS, fault_records());
}
