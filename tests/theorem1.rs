//! Theorem 1 (Section II): the scalar AVA on the integrator, integrated by Dormand–Prince.
//!
//! Obligations: `T1.gains` (the checked constructor refuses k3 ≥ k2), `T1.gas` (convergence from far away, σ growing then contracting back to 0),
//! `T1.error-monotone` (|ξ| nonincreasing), `T1.sigma-bound` (|σ(t)| ≤ max(|σ0|, σ*(ξ0))),
//! `T1.necessity` (with k3 ≥ k2 the window never contracts), `W.zero-equilibrium` (σ0 = 0
//! never opens the window), `T1.stability` (small initial states stay small). Theorem 1 is Lemma 2's downstream with one joint and no global
//! controller, so these are also evidence of `L2.zero-gas`.

mod common;

use ava_control::theorem1::ScalarAva;
use common::config;
use proptest::prelude::*;

/// Integrator tolerance (relative and absolute).
const ODE_TOL: f64 = 1e-10;
/// Slack of the monotonicity and bound checks: ten times the integrator's tolerance, which
/// bounds its local error (near ξ = 0 the absolute tolerance dominates).
const SLACK: f64 = 10.0 * ODE_TOL;

/// `T1.gas`: from ξ0 = 100 σ̄ the window opens (σ grows by orders of magnitude), ξ converges
/// and σ contracts back to 0. Theorem 1's system is Lemma 2's downstream with one joint and no
/// global controller, so this is also `L2.zero-gas` from far away.
#[test]
fn converges_from_far_away_and_window_closes() {
    let ava = ScalarAva::new(2.0, 4.0, 1.0, 0.1).unwrap();
    let (xi0, sigma0) = (10.0, 0.1);
    let traj = ava.simulate(xi0, sigma0, 60.0, 0.01, ODE_TOL).unwrap();
    let sum = ava.summarize(&traj, 1e-6);
    assert!(sum.xi_final.abs() < 1e-9, "xi(60) = {}", sum.xi_final);
    assert!(
        sum.sigma_peak > 30.0 * sigma0,
        "sigma peaked at {}",
        sum.sigma_peak
    );
    assert!(sum.sigma_peak_time > 0.5 && sum.sigma_peak_time < 20.0);
    assert!(
        sum.sigma_final < 1e-6 * sum.sigma_peak,
        "sigma(60) = {}",
        sum.sigma_final
    );
    assert!(sum.settling_time.is_some());
    // Without adaptation the gain at ξ0 would be k1·exp(−ξ0²/(2(σ̄² + σ0²))) = k1·exp(−2500) = 0
    // in floating point: the window is what moves ξ.
    assert!(ava.window().value(xi0, sigma0) == 0.0);
}

/// `T1.error-monotone` and `T1.sigma-bound` along the same trajectory.
#[test]
fn error_never_grows_and_sigma_stays_below_its_bound() {
    let ava = ScalarAva::new(2.0, 4.0, 1.0, 0.1).unwrap();
    let traj = ava.simulate(-10.0, 0.1, 40.0, 0.005, ODE_TOL).unwrap();
    let bound = ava.sigma_bound(-10.0, 0.1);
    for k in 1..traj.t.len() {
        assert!(traj.xi[k].abs() <= traj.xi[k - 1].abs() * (1.0 + SLACK) + SLACK);
        assert!(
            traj.sigma[k] <= bound * (1.0 + SLACK) + SLACK,
            "sigma {} > bound {bound}",
            traj.sigma[k]
        );
    }
    let peak = traj.sigma.iter().cloned().fold(0.0, f64::max);
    // The bound is tight to within the growth the window can still make near its ceiling.
    assert!(peak > 0.5 * bound, "peak {peak} far below bound {bound}");
}

/// `T1.necessity`: with k3 > k2 the window never contracts (σ grows like exp((k3 − k2)t) at
/// least), so the origin (0, 0) is not attractive; with k3 = k2 σ never decreases. And
/// `T1.gains`: the checked constructor refuses these rates.
#[test]
fn window_fails_to_contract_without_k2_above_k3() {
    let horizon = 30.0;
    for (k2, k3) in [(1.0, 2.0), (1.5, 1.5)] {
        let ava = ScalarAva::with_unchecked_rates(2.0, k2, k3, 0.1).unwrap();
        let traj = ava.simulate(1.0, 0.1, horizon, 0.01, ODE_TOL).unwrap();
        for k in 1..traj.t.len() {
            assert!(
                traj.sigma[k] >= traj.sigma[k - 1] * (1.0 - SLACK) - SLACK,
                "sigma decreased with k3 >= k2"
            );
        }
        let floor = 0.1 * ((k3 - k2) * horizon).exp();
        assert!(*traj.sigma.last().unwrap() >= floor * (1.0 - 1e-6));
    }
    // And the checked constructor refuses these rates.
    assert!(ScalarAva::new(2.0, 1.0, 2.0, 0.1).is_err());
    assert!(ScalarAva::new(2.0, 1.5, 1.5, 0.1).is_err());
}

/// `W.zero-equilibrium`: σ0 = 0 stays 0 and, far from the goal, ξ practically does not move.
#[test]
fn zero_sigma_never_opens_the_window() {
    let ava = ScalarAva::new(2.0, 4.0, 1.0, 0.1).unwrap();
    let traj = ava.simulate(5.0, 0.0, 60.0, 0.1, ODE_TOL).unwrap();
    assert!(traj.sigma.iter().all(|&s| s == 0.0));
    // ξ̇ = −k1 exp(−1250) ξ = 0 in floating point: stuck.
    assert_eq!(*traj.xi.last().unwrap(), 5.0);
}

proptest! {
    #![proptest_config(config(256, 0x7E01))]

    /// `T1.error-monotone`, `T1.sigma-bound`, finiteness, on random gains and initial states.
    #[test]
    fn random_gains_keep_the_derived_bounds(
        k1 in 0.1f64..20.0, k3 in 0.1f64..10.0, ratio in 1.05f64..10.0,
        sigma_bar in 0.01f64..1.0, xi0 in -10.0f64..10.0, sigma0 in 0.0f64..2.0,
    ) {
        let ava = ScalarAva::new(k1, k3 * ratio, k3, sigma_bar).unwrap();
        let traj = ava.simulate(xi0, sigma0, 10.0, 0.01, ODE_TOL).unwrap();
        let bound = ava.sigma_bound(xi0, sigma0);
        for k in 0..traj.t.len() {
            prop_assert!(traj.xi[k].is_finite() && traj.sigma[k].is_finite());
            prop_assert!(traj.sigma[k] <= bound * (1.0 + SLACK) + SLACK);
            if k > 0 {
                prop_assert!(traj.xi[k].abs() <= traj.xi[k - 1].abs() * (1.0 + SLACK) + SLACK);
            }
        }
    }
}

/// Arguments out of their domain are errors, not panics or hangs; the peak of a constant σ is
/// at t = 0; the horizon is sampled once.
#[test]
fn simulate_checks_its_arguments_and_samples_cleanly() {
    let ava = ScalarAva::new(2.0, 4.0, 1.0, 0.1).unwrap();
    for (h, dt, tol) in [
        (-1.0, 0.01, 1e-9),
        (1.0, -0.01, 1e-9),
        (1.0, 0.01, 0.0),
        (f64::NAN, 0.01, 1e-9),
    ] {
        assert!(
            ava.simulate(1.0, 0.1, h, dt, tol).is_err(),
            "{h} {dt} {tol}"
        );
    }
    assert!(ava.simulate(f64::INFINITY, 0.1, 1.0, 0.01, 1e-9).is_err());
    let traj = ava.simulate(5.0, 0.0, 60.0, 0.01, ODE_TOL).unwrap();
    let sum = ava.summarize(&traj, 1e-6);
    assert_eq!(sum.sigma_peak_time, 0.0);
    let k = traj.t.len();
    assert_eq!(traj.t[k - 1], 60.0);
    assert!(traj.t[k - 1] - traj.t[k - 2] > 0.5 * 0.01);
}

/// `T1.stability`: step (c) of the proof. From |ξ0| < σ̄√(2 ln(k2/k3)) the ceiling σ*(ξ0) is 0,
/// so σ never grows and |ξ| never grows: small initial states stay small. Just above that
/// radius σ does grow, so the radius is the right one.
#[test]
fn small_initial_states_stay_small() {
    let ava = ScalarAva::new(2.0, 4.0, 1.0, 0.1).unwrap();
    let radius = 0.1 * (2.0 * 4f64.ln()).sqrt();
    for (xi0, sigma0) in [
        (0.99 * radius, 0.05),
        (-0.5 * radius, 0.3),
        (0.1 * radius, 0.0),
    ] {
        assert_eq!(ava.window().ceiling(xi0), 0.0);
        let traj = ava.simulate(xi0, sigma0, 10.0, 0.01, ODE_TOL).unwrap();
        for k in 1..traj.t.len() {
            assert!(traj.sigma[k] <= traj.sigma[k - 1] * (1.0 + SLACK) + SLACK);
            assert!(traj.xi[k].abs() <= xi0.abs() * (1.0 + SLACK) + SLACK);
        }
    }
    let traj = ava
        .simulate(3.0 * radius, 0.05, 1.0, 0.01, ODE_TOL)
        .unwrap();
    assert!(traj.sigma[1] > 0.05, "sigma should grow above the radius");
}
