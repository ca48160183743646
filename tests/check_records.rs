//! The checks' records on fixed cases, to the last bit: every obligation's verdict, margin,
//! worst sample and message on four constant-inertia and three tree cases of seed 2026,
//! against `tests/data/golden/check-records.json`.
//!
//! The suites test verdicts: a right loop passes, a wrong loop of the catalogue fails the
//! check that names it. A check whose formula is off by a term still gives those verdicts
//! (the stage-2 mutation run of issue 11 left 56 such mutants of `SampleChecks::bounds`
//! alive), so this file pins the values themselves. A change that moves them on purpose
//! regenerates the file with `AVA_BLESS=1 cargo test --release --test check_records`, and the
//! diff of the JSON is then part of the change's review.

use ava_control::verification::CheckOptions;
use ava_control::verification::campaign::{Family, Sampler, run_case};

const GOLDEN: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/golden/check-records.json"
);

fn records() -> serde_json::Value {
    let options = CheckOptions::default();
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
    let mut out = Vec::new();
    for (family, sampler, indices) in [("constant", &constant, 0..4), ("trees", &trees, 0..3)] {
        for index in indices {
            let record = run_case(sampler, 2026, index, None, &options);
            out.push(serde_json::json!({ "family": family, "record": record }));
        }
    }
    serde_json::Value::Array(out)
}

/// `T2.ugb`, `T2.rate-bound`, `L4.decrease`, `C.feedback-sector` and every other obligation's
/// record on the seven cases equal the golden file's bit for bit (JSON with round-trip floats).
#[test]
fn the_checks_records_are_the_golden_ones() {
    let now = records();
    if std::env::var_os("AVA_BLESS").is_some() {
        let text = serde_json::to_string_pretty(&now).unwrap() + "\n";
        std::fs::write(GOLDEN, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(GOLDEN).expect("the golden file (AVA_BLESS=1 makes it)");
    let golden: serde_json::Value = serde_json::from_str(&text).unwrap();
    let (now, golden) = (now.as_array().unwrap(), golden.as_array().unwrap());
    assert_eq!(now.len(), golden.len());
    for (a, b) in now.iter().zip(golden) {
        assert!(
            a == b,
            "{} case {}: the records differ from the golden file\nnow:    {}\ngolden: {}",
            a["family"],
            a["record"]["index"],
            serde_json::to_string(a).unwrap(),
            serde_json::to_string(b).unwrap()
        );
    }
}
