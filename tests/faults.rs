//! The catalogue of wrong closed loops (`ava_control::verification::faults`) against the
//! checks: each wrong loop, on a campaign case of seed 2026 where the right loop passes, fails
//! the obligation that names it. The full table over 100 cases per loop is
//! `.ci/discrimination` (`docs/verification.md`, "Discrimination"); the sampled loop's wrong
//! loop (`late-torque`) is in `tests/sampled_loop.rs`.

use ava_control::verification::campaign::{Family, Sampler, run_case};
use ava_control::verification::{CheckOptions, Fault};

const SEED: u64 = 2026;

/// The campaign's default family (`ava campaign --dof-max 3`).
fn sampler() -> Sampler {
    Sampler::new(
        Family::Constant {
            dof_min: 1,
            dof_max: 3,
            max_condition: 1e2,
        },
        None,
    )
    .unwrap()
}

/// `L4.decrease` (on the plant: U + the step's dissipation against U at the step's start),
/// `C.feedback-sector` (the pointwise (17) on the law's output, a check of the code),
/// `L1.sigma-ceiling` and `T2.ugb`: every wrong loop of the catalogue with a continuous-time
/// law fails the check named beside it on the campaign case named beside it (the case with
/// the smallest index where it does, in the 100-case table), while the right loop passes
/// every obligation on that case. E_ρ ≡ 1 is the exception the table shows: more dissipative
/// than the claim, it meets every bound derived from (17) (`proofs/verification.md`, "The
/// wrong loops of the catalogue"), and the test asserts that it does, so that the day a check
/// starts flagging it the documentation is revisited.
#[test]
fn each_wrong_loop_fails_the_check_that_names_it() {
    let sampler = sampler();
    let options = CheckOptions::default();
    let caught: [(Fault, u64, &str); 12] = [
        (Fault::PrintedReferenceVelocity, 1, "L4.decrease"),
        (Fault::SigmaWindowOne, 2, "T2.ugb"),
        (Fault::RhoBarNotSquared, 1, "L4.decrease"),
        (Fault::FlippedDownstreamGlobal, 2, "T2.rate-bound"),
        (Fault::FlippedUpstreamGlobal, 1, "C.feedback-sector"),
        (
            Fault::ExpansionAboveContraction { ratio: 1.5 },
            0,
            "L1.sigma-ceiling",
        ),
        (Fault::CoriolisPlusIdentity { alpha: 1.0 }, 1, "L4.decrease"),
        (Fault::CoriolisNonSkew { beta: 1.0 }, 2, "L4.decrease"),
        (Fault::InertiaScaled { factor: 0.8 }, 1, "L4.decrease"),
        (Fault::InertiaScaled { factor: 1.2 }, 1, "L4.decrease"),
        (Fault::GravityMissing, 0, "L4.decrease"),
        (Fault::FlippedUpstreamGlobal, 1, "L4.decrease"),
    ];
    for (fault, index, id) in caught {
        let right = run_case(&sampler, SEED, index, None, &options);
        assert!(
            right.holds,
            "case {index}: the right loop fails: {:?}",
            right.outcomes
        );
        let wrong = run_case(&sampler, SEED, index, Some(fault), &options);
        let outcome = wrong
            .outcomes
            .iter()
            .find(|o| o.id.as_str() == id)
            .unwrap_or_else(|| panic!("{}: no outcome {id}", fault.name()));
        println!(
            "{:20} case {index}: {id} margin {:e} at t = {} s: {}",
            fault.name(),
            outcome.margin,
            outcome.at,
            outcome.detail
        );
        assert!(
            !outcome.holds,
            "{} on case {index}: {id} holds",
            fault.name()
        );
        assert!(!wrong.holds);
    }
    for index in 0..3 {
        let wrong = run_case(&sampler, SEED, index, Some(Fault::RhoWindowOne), &options);
        assert!(
            wrong.outcomes.iter().all(|o| o.holds),
            "e-rho-one on case {index}: {:?}",
            wrong.outcomes
        );
    }
}

/// `C.sampled-loop`: the sampled loop's wrong loop has no continuous-time law: the campaign
/// refuses it with a typed error rather than checking the right loop in its place.
#[test]
fn the_late_torque_has_no_continuous_law() {
    let case = sampler().case(SEED, 0);
    let err = case
        .check_fault(Fault::LateTorque, &CheckOptions::default())
        .unwrap_err();
    assert!(err.to_string().contains("late-torque"), "{err}");
}
