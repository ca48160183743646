//! The claims of the paper's two experiments (Section V), on the shipped scenarios: a test
//! fails when a claim stops holding. The runs are made once and shared.

use ava_control::app::{ReproduceReport, reproduce};
use std::sync::OnceLock;

fn report() -> &'static ReproduceReport {
    static REPORT: OnceLock<ReproduceReport> = OnceLock::new();
    REPORT.get_or_init(|| reproduce(None).expect("the shipped experiments run"))
}

fn assert_claim(experiment: &str, starts_with: &str) {
    let r = report();
    let c = r
        .claims
        .iter()
        .find(|c| c.experiment == experiment && c.claim.starts_with(starts_with))
        .unwrap_or_else(|| panic!("no claim `{starts_with}`:\n{}", r.table()));
    assert!(c.held, "claim did not hold: {} ({})", c.claim, c.measured);
}

#[test]
fn experiment1_ava_reaches_the_goal_within_the_limits() {
    assert_claim("experiment1", "AVA reaches the goal");
    let s = &report().experiment1.summary;
    let limit = s.torque_limit.as_ref().unwrap();
    for (t, l) in s.max_abs_torque.iter().zip(limit) {
        assert!(t <= l, "{t} > {l}");
    }
    assert!(s.converged);
}

#[test]
fn experiment1_local_controller_alone_exceeds_the_limits() {
    assert_claim("experiment1", "the local controller alone");
    let s = &report().experiment1_local.summary;
    let limit = s.torque_limit.as_ref().unwrap();
    assert!(s.max_abs_torque.iter().zip(limit).any(|(t, l)| t > l));
    assert!(s.saturation_time > 0.0);
}

#[test]
fn experiment1_sigma_opens_and_closes() {
    assert_claim("experiment1", "sigma opens and closes");
}

#[test]
fn experiment1_transitions_at_different_times() {
    assert_claim("experiment1", "E_sigma transitions");
}

#[test]
fn experiment1_e_rho_stays_close_to_one() {
    assert_claim("experiment1", "with the default rho_bar");
}

#[test]
fn experiment2_saturated_pd_keeps_a_deflection() {
    assert_claim("experiment2", "the saturated PD cannot return");
}

#[test]
fn experiment2_ava_reduces_the_deflection() {
    assert_claim("experiment2", "switching to AVA");
}

#[test]
fn experiment2_windows_stay_open() {
    assert_claim("experiment2", "sigma and rho do not return to 0");
}

#[test]
fn experiment2_mismatch_is_reported_by_the_monitor() {
    assert_claim("experiment2", "the unmodeled payload shows");
}

/// Nine claims, all held; the table lists each.
#[test]
fn the_claims_table_lists_every_claim() {
    let r = report();
    assert_eq!(r.claims.len(), 9);
    let table = r.table();
    for c in &r.claims {
        assert!(table.contains(&c.claim));
    }
    assert!(r.all_held(), "{table}");
}
