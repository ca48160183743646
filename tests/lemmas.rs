//! Lemmas 2 and 3 of the appendix on the subsystems alone, integrated by Dormand–Prince.
//!
//! Obligations: `L2.zero-gas` (the downstream with s ≡ 0 converges, with each global
//! controller, |ξ̃_i| nonincreasing and σ_i below its ceiling bound), `L3.rho-ceiling`
//! (|ρ(t)| ≤ max(|ρ0|, ρ*(sup|s|)) for a bounded input), `L3.converging-input` (s → 0 gives
//! ρ → 0), `L3.necessity` (with H3 ≥ H2 the ρ window never contracts), `L3.asymptotic-gain`
//! (from above its gain ρ decays into the ball of radius ρ*(sup|s|)); together, `L3.iss`.

mod common;

use ava_control::cascade::Downstream;
use ava_control::global::GlobalRole;
use ava_control::verification::UnforcedDownstream;
use ava_control::window::{AdaptiveWindow, WindowRole};
use common::*;
use differential_equations::prelude::*;
use proptest::prelude::*;

const ODE_TOL: f64 = 1e-10;
/// Ten times the integrator tolerance, as in tests/theorem1.rs.
const SLACK: f64 = 10.0 * ODE_TOL;

proptest! {
    #![proptest_config(config(128, 0x1E44A2))]

    /// `L2.zero-gas`: from errors up to 20 σ̄ (where the window starts nearly closed) the
    /// unforced downstream converges with tanh or linear v_g1, |ξ̃_i| never grows and σ_i stays
    /// below max(σ_i(0), σ*(ξ̃_i(0))).
    #[test]
    fn downstream_without_input_converges(
        (spec, g1, xi0, sigma0) in (1usize..=4).prop_flat_map(|n| (
            gain_spec(n), global_spec(n),
            prop::collection::vec(-20.0f64..20.0, n), prop::collection::vec(0.05f64..1.0, n)))
    ) {
        let n = xi0.len();
        let gains = spec.validate(n).unwrap();
        let g1 = g1.build(GlobalRole::Downstream, n).unwrap();
        let down = Downstream::new(&gains, g1).unwrap();
        let xi0: Vec<f64> = xi0.iter().zip(gains.downstream_windows()).map(|(x, w)| x * w.width()).collect();
        let mut y0 = xi0.clone();
        y0.extend(&sigma0);
        let horizon = 60.0;
        let sol = IVP::ode(&UnforcedDownstream::new(&down), 0.0, horizon, y0)
            .method(ExplicitRungeKutta::dopri5().rtol(ODE_TOL).atol(ODE_TOL).max_steps(10_000_000))
            .even(0.05)
            .solve()
            .unwrap();
        for j in 0..n {
            let w = &gains.downstream_windows()[j];
            let bound = sigma0[j].max(w.ceiling(xi0[j]));
            for k in 1..sol.t.len() {
                let (prev, now) = (&sol.y[k - 1], &sol.y[k]);
                prop_assert!(now[j].abs() <= prev[j].abs() * (1.0 + SLACK) + SLACK);
                prop_assert!(now[n + j] <= bound * (1.0 + SLACK) + SLACK);
            }
        }
        let last = sol.y.last().unwrap();
        // Convergence to 1e-3 of the initial error by a fixed 60 s horizon: an empirical
        // horizon for these gain ranges, not a derived one (deriving it from the gains is
        // the work of the verification campaign).
        for j in 0..n {
            prop_assert!(last[j].abs() < 1e-3 * xi0[j].abs().max(1e-6) + 1e-9, "xi[{j}] = {}", last[j]);
        }
    }
}

/// Integrates ρ̇ = (H3 − H2 E_ρ(s(t), ρ)) ρ for a prescribed input s(t).
struct RhoDriven<F: Fn(f64) -> f64> {
    window: AdaptiveWindow,
    input: F,
}

impl<F: Fn(f64) -> f64> ODE<f64, f64> for RhoDriven<F> {
    fn diff(&self, t: f64, rho: &f64, d: &mut f64) {
        let s = (self.input)(t);
        *d = self.window.rate(self.window.value(s, *rho), *rho);
    }
}

fn integrate<F: Fn(f64) -> f64>(
    window: AdaptiveWindow,
    input: F,
    rho0: f64,
    horizon: f64,
) -> (Vec<f64>, Vec<f64>) {
    let sol = IVP::ode(&RhoDriven { window, input }, 0.0, horizon, rho0)
        .method(
            ExplicitRungeKutta::dopri5()
                .rtol(ODE_TOL)
                .atol(ODE_TOL)
                .max_steps(10_000_000),
        )
        .even(0.01)
        .solve()
        .unwrap();
    (sol.t, sol.y)
}

/// `L3.rho-ceiling`: a bounded input |s| ≤ S keeps ρ below max(ρ0, ρ*(S)), and the bound is
/// approached when the input stays at S (so the gain is not loose): the global stability
/// estimate of `L3.iss`.
#[test]
fn rho_stays_below_its_input_gain() {
    let w = AdaptiveWindow::new(WindowRole::Upstream, 0, 0.5, 10.0, 2.0).unwrap();
    let big = 20.0;
    let (_, rho) = integrate(
        w,
        |t| big * (3.0 * t).sin().signum() * (1.0 - (-t).exp()),
        0.1,
        40.0,
    );
    let bound = 0.1f64.max(w.ceiling(big));
    assert!(rho.iter().all(|r| *r <= bound * (1.0 + SLACK) + SLACK));
    let (_, rho) = integrate(w, |_| big, 0.1, 40.0);
    assert!(
        (rho.last().unwrap() - bound).abs() < 1e-3 * bound,
        "{} vs {bound}",
        rho.last().unwrap()
    );
}

/// `L3.converging-input`: an input decaying to 0 drives ρ to 0 (the converging-input property
/// of an `L3.iss` system).
#[test]
fn rho_converges_when_the_input_does() {
    let w = AdaptiveWindow::new(WindowRole::Upstream, 0, 0.5, 10.0, 2.0).unwrap();
    let (_, rho) = integrate(w, |t| 30.0 * (-0.5 * t).exp(), 0.2, 60.0);
    let peak = rho.iter().cloned().fold(0.0, f64::max);
    assert!(peak > 10.0 * 0.2, "the window opened (peak {peak})");
    assert!(
        *rho.last().unwrap() < 1e-6,
        "rho(60) = {}",
        rho.last().unwrap()
    );
}

/// `L3.necessity`: with H3 ≥ H2 the ρ window never contracts, even with s ≡ 0.
#[test]
fn rho_window_fails_to_contract_without_h2_above_h3() {
    for (h2, h3) in [(2.0, 3.0), (2.0, 2.0)] {
        let w = AdaptiveWindow::with_unchecked_rates(WindowRole::Upstream, 0, 0.5, h2, h3).unwrap();
        let (_, rho) = integrate(w, |_| 0.0, 0.2, 20.0);
        for k in 1..rho.len() {
            assert!(rho[k] >= rho[k - 1] * (1.0 - SLACK) - SLACK);
        }
        assert!(*rho.last().unwrap() >= 0.2 * ((h3 - h2) * 20.0f64).exp() * (1.0 - 1e-6));
    }
    assert!(AdaptiveWindow::new(WindowRole::Upstream, 0, 0.5, 2.0, 3.0).is_err());
}

/// `L3.asymptotic-gain`: from far above its gain, ρ driven by a bounded input |s| ≤ r decays
/// into the ball of radius ρ*(r): limsup |ρ| ≤ ρ*(limsup |s|), the asymptotic-gain half of ISS
/// (`L3.iss`).
#[test]
fn rho_decays_to_its_input_gain_from_above() {
    let w = AdaptiveWindow::new(WindowRole::Upstream, 0, 0.5, 10.0, 2.0).unwrap();
    let r = 20.0;
    let gain = w.ceiling(r);
    let inputs: [fn(f64) -> f64; 2] = [|_| 20.0, |t| 20.0 * (3.0 * t).sin()];
    for input in inputs {
        let (t, rho) = integrate(w, input, 10.0 * gain, 60.0);
        for k in 1..rho.len() {
            // Above the gain ρ never grows.
            if rho[k - 1] > gain * (1.0 + 1e-9) {
                assert!(rho[k] <= rho[k - 1] * (1.0 + SLACK) + SLACK);
            }
        }
        let tail = t.iter().zip(&rho).filter(|(t, _)| **t >= 50.0);
        for (t, r) in tail {
            assert!(
                *r <= gain * (1.0 + 1e-3),
                "t = {t}: rho = {r} > gain {gain}"
            );
        }
    }
}
