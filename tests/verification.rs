//! Theorem 2 and its lemmas on random closed loops, checked against the bounds and horizons
//! derived in `proofs/verification.md` (fixed seeds; `PROPTEST_CASES` scales them up, and
//! `ava campaign` runs the same checks on many more cases).
//!
//! Obligations: `T2.ugas`, `T2.upstream-ugas`, `T2.ugb`, `T2.rate-bound`, `T2.horizon`,
//! `L1.error-envelope`, `L1.error-bound`, `L1.sigma-ceiling`, `L2.zero-gas`, `L3.rho-ceiling`,
//! `L3.converging-input`, `L4.decrease`, `L4.uniform-c`, `T3.cascade` (every closed-loop
//! case); `L3.iss` (ρ driven by prescribed inputs); `T1.necessity`, `L3.necessity` (the
//! hypotheses matter); `W.zero-equilibrium` (σ(0) = 0 never opens the window).

mod common;

use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::verification::strategies::{
    constant_inertia_case, gain_spec, global_spec, tree_case,
};
use ava_control::verification::{
    CLOSED_LOOP_OBLIGATIONS, CaseReport, CheckOptions, ClosedLoop, check_unforced_downstream,
};
use ava_control::window::{AdaptiveWindow, WindowRole};
use ava_control::{Global, UnitingController};
use common::{config, log_uniform};
use differential_equations::prelude::*;
use proptest::prelude::*;

/// Every obligation of the case held; a convergence not seen is inconclusive only where the
/// run ended before the derived horizon (the budget ran out, or no finite horizon exists:
/// `Global::None` with a window closed far away), never because a check could not judge.
fn assert_case(report: &CaseReport) -> Result<(), TestCaseError> {
    prop_assert_eq!(report.outcomes.len(), CLOSED_LOOP_OBLIGATIONS.len());
    for o in &report.outcomes {
        prop_assert!(
            o.holds && !o.margin.is_nan(),
            "{}: margin {:e} at t = {} s: {}",
            o.id,
            o.margin,
            o.at,
            o.detail
        );
        prop_assert!(
            !o.inconclusive || report.simulated < report.horizon,
            "{} inconclusive at the horizon: {}",
            o.id,
            o.detail
        );
    }
    if report.conclusive() {
        prop_assert!(report.convergence_time.is_some_and(|t| t <= report.horizon));
    }
    Ok(())
}

fn options() -> CheckOptions {
    CheckOptions {
        max_time: 200.0,
        ..CheckOptions::default()
    }
}

proptest! {
    #![proptest_config(config(48, 0x5EED_0B01))]

    /// Every closed-loop obligation on random constant inertias (condition number up to 1e3),
    /// gains, global controllers, initial conditions and desired trajectories: `T2.ugas`,
    /// `T2.upstream-ugas`, `T2.ugb`, `T2.rate-bound`, `T2.horizon`, `L1.error-envelope`,
    /// `L1.error-bound`, `L1.sigma-ceiling`, `L2.zero-gas`, `L3.rho-ceiling`,
    /// `L3.converging-input`, `L4.decrease`, `L4.uniform-c`, `T3.cascade`, `C.feedback-sector`.
    #[test]
    fn closed_loops_on_constant_inertias_meet_every_obligation(
        case in (1usize..=3).prop_flat_map(|n| constant_inertia_case(n, 1e3))
    ) {
        assert_case(&case.check(&options()).unwrap())?;
    }
}

proptest! {
    #![proptest_config(config(8, 0x5EED_0B02))]

    /// The same obligations on random kinematic trees of 1 to 4 joints, where M and C vary
    /// along the motion (the eigenvalue range is taken along the path, widened by the sampling
    /// term): `T2.ugas`, `T2.upstream-ugas`, `T2.ugb`, `T2.rate-bound`, `T2.horizon`,
    /// `L1.error-envelope`, `L1.error-bound`, `L1.sigma-ceiling`, `L2.zero-gas`,
    /// `L3.rho-ceiling`, `L3.converging-input`, `L4.decrease`, `L4.uniform-c`, `T3.cascade`,
    /// `C.feedback-sector`.
    #[test]
    fn closed_loops_on_random_trees_meet_every_obligation(case in tree_case(1..=4)) {
        assert_case(&case.check(&options()).unwrap())?;
    }
}

/// Random unforced-downstream setups: gains, a global controller of each kind (none, linear,
/// tanh), errors up to ±10 and σ(0) > 0 (with no global controller and σ(0) = 0 the window
/// never opens and the error converges only through E_σ K1, which underflows far away).
fn downstream_setup()
-> impl Strategy<Value = (ava_control::UnitingGains, Global, Vec<f64>, Vec<f64>)> {
    (1usize..=3).prop_flat_map(|n| {
        (
            gain_spec(n),
            prop_oneof![Just(GlobalSpec::None), global_spec(n)],
            proptest::collection::vec(-10.0f64..10.0, n),
            log_uniform(n, 1e-3, 2.0),
        )
            .prop_map(move |(spec, g1, xi, sigma)| {
                let gains = spec.validate(n).unwrap();
                let g1 = g1.build(GlobalRole::Downstream, n).unwrap();
                (gains, g1, xi, sigma)
            })
    })
}

proptest! {
    #![proptest_config(config(64, 0x5EED_0B03))]

    /// `L2.zero-gas`: the downstream with s ≡ 0 stays below its derived envelope
    /// (`L1.error-envelope` with A = 0) and is inside the tolerances by the derived horizon
    /// (`T2.horizon`), with each kind of global controller.
    #[test]
    fn unforced_downstream_converges_by_its_derived_horizon(
        (gains, g1, xi, sigma) in downstream_setup()
    ) {
        let options = CheckOptions { max_time: 1e4, ..CheckOptions::default() };
        let (outcome, since) = check_unforced_downstream(&gains, &g1, &xi, &sigma, &options).unwrap();
        prop_assert!(outcome.holds && !outcome.inconclusive, "{outcome:?}");
        prop_assert!(since.is_some());
    }
}

/// ρ̇ = (H3 − H2 E_ρ(s(t), ρ)) ρ for a prescribed input s(t) = S·shape(t).
struct RhoDriven {
    window: AdaptiveWindow,
    amplitude: f64,
    decay: f64,
    frequency: f64,
}

impl RhoDriven {
    fn input(&self, t: f64) -> f64 {
        self.amplitude * (-self.decay * t).exp() * (self.frequency * t).cos()
    }
}

impl ODE<f64, f64> for RhoDriven {
    fn diff(&self, t: f64, rho: &f64, d: &mut f64) {
        let rho = rho.max(0.0);
        *d = self.window.rate(self.window.value(self.input(t), rho), rho);
    }
}

proptest! {
    #![proptest_config(config(128, 0x5EED_0B04))]

    /// `L3.iss`, `L3.rho-ceiling`, `L3.converging-input`: for random windows H2 > H3 and inputs
    /// |s(t)| ≤ S e^{−at} (a = 0: merely bounded), ρ(t) ≤ max(ρ(0), ρ*(sup_{τ≤t}|s|)) at every
    /// step, and with a > 0, ρ is below 1e-6 ρ̄ by the derived horizon: s's bound enters the
    /// radius ρ̄√ln(H2/H3) at t_c = ln(S/radius)/a, after which ρ decays at √(H2H3) − H3 (the ρ
    /// part of `T2.horizon`).
    #[test]
    fn rho_is_input_to_state_stable_with_input_s(
        rho_bar in 0.05f64..5.0,
        h3 in 0.5f64..20.0,
        ratio in 1.05f64..20.0,
        amplitude in 0.0f64..50.0,
        decay in prop_oneof![Just(0.0), 0.05f64..2.0],
        frequency in 0.0f64..10.0,
        rho0 in 0.0f64..5.0,
    ) {
        let window = AdaptiveWindow::new(WindowRole::Upstream, 0, rho_bar, h3 * ratio, h3).unwrap();
        let system = RhoDriven { window, amplitude, decay, frequency };
        let radius = rho_bar * window.growth_threshold().sqrt();
        let rate = (h3 * ratio * h3).sqrt() - h3;
        let bound0 = rho0.max(window.ceiling(amplitude));
        let onset = if amplitude > radius && decay > 0.0 { (amplitude / radius).ln() / decay } else { 0.0 };
        let level = 1e-6 * rho_bar;
        let horizon = if decay > 0.0 || amplitude <= radius {
            onset + (bound0 / level).max(1.0).ln() / rate
        } else {
            40.0
        };
        let sol = IVP::ode(&system, 0.0, horizon, rho0)
            .method(ExplicitRungeKutta::dopri5().rtol(1e-10).atol(1e-14).max_steps(10_000_000))
            .solve()
            .unwrap();
        let mut sup = 0.0f64;
        let mut last_t = 0.0;
        for (t, rho) in sol.t.iter().zip(&sol.y) {
            // sup|s| over [last_t, t]: the input's envelope at last_t bounds it.
            sup = sup.max(amplitude * (-decay * last_t).exp().min(1.0));
            let gain = rho0.max(window.ceiling(sup));
            prop_assert!(*rho <= gain * (1.0 + 1e-6) + 1e-12, "t = {t}: rho {rho} > {gain}");
            last_t = *t;
        }
        if decay > 0.0 || amplitude <= radius {
            let end = *sol.y.last().unwrap();
            prop_assert!(end <= level * (1.0 + 1e-6) + 1e-14, "rho({horizon}) = {end} > {level}");
        }
    }

    /// `T1.necessity`, `L3.necessity`: with c₃ ≥ c₂ (K3 ≥ K2 or H3 ≥ H2, refused by the
    /// validated constructors and built here on the unchecked dynamics) the window state never
    /// contracts, for any error and any step: the hypothesis c₂ > c₃ is what closes it.
    #[test]
    fn window_never_contracts_without_the_rate_hypothesis(
        width in 0.01f64..5.0,
        c2 in 0.1f64..20.0,
        excess in 1.0f64..5.0,
        error in -100.0f64..100.0,
        state in 1e-6f64..10.0,
        dt in 1e-4f64..1.0,
    ) {
        for role in [WindowRole::Downstream, WindowRole::Upstream] {
            let w = AdaptiveWindow::with_unchecked_rates(role, 0, width, c2, c2 * excess).unwrap();
            let rate: f64 = w.rate(w.value(error, state), state);
            prop_assert!(rate >= 0.0);
            prop_assert!(w.advance(error, state, dt) >= state);
        }
    }
}

/// The closed loop's y = [ξ, ξ̇, σ, ρ, ∫|s|] from a case's initial condition.
fn initial_state(case: &ava_control::verification::Case) -> Vec<f64> {
    let n = case.dof();
    let (mut qd, mut vd, mut ad) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    case.trajectory.sample(0.0, &mut qd, &mut vd, &mut ad);
    let i = &case.initial;
    (0..n)
        .map(|j| qd[j] + i.error[j])
        .chain(i.velocity.iter().copied())
        .chain(i.sigma.iter().copied())
        .chain(i.rho.iter().copied())
        .chain(std::iter::repeat_n(0.0, n))
        .collect()
}

proptest! {
    #![proptest_config(config(24, 0x5EED_0B05))]

    /// `W.zero-equilibrium`: σ(0) = 0 never opens the window: σ̇ = (K3 − K2E)σ vanishes with σ, so σ stays exactly 0
    /// along the closed loop, whatever the error (the window is then the fixed Gaussian of σ̄).
    #[test]
    fn sigma_zero_never_opens_the_window(
        case in (1usize..=3).prop_flat_map(|n| constant_inertia_case(n, 1e2))
    ) {
        let mut case = case;
        let n = case.dof();
        case.initial.sigma = vec![0.0; n];
        let ava_control::verification::CaseModel::Constant(model) = case.model.clone() else {
            unreachable!("constant_inertia_case makes constant inertias")
        };
        let gains = case.gains.validate(n).unwrap();
        let g1 = case.downstream_global.build(GlobalRole::Downstream, n).unwrap();
        let g2 = case.upstream_global.build(GlobalRole::Upstream, n).unwrap();
        let controller = UnitingController::new(model, &gains, g1, g2).unwrap();
        let closed = ClosedLoop::new(controller, case.trajectory.clone());
        let sol = IVP::ode(&closed, 0.0, 5.0, initial_state(&case))
            .method(ExplicitRungeKutta::dopri5().rtol(1e-8).atol(1e-10).max_steps(10_000_000))
            .solve()
            .unwrap();
        for y in &sol.y {
            prop_assert!(y[2 * n..3 * n].iter().all(|s| *s == 0.0), "sigma {:?}", &y[2 * n..3 * n]);
        }
    }
}

/// `L2.zero-gas`, a regression: campaign seed 2026, case 13624. The error of joint 1 decays
/// to 1e-154 and σ of joint 0 to 1e-299; restarting the integrator there at its own first-step
/// guess (which scales with |y|) stopped it with "step size too small" at t = 57 s. With an
/// explicit first step the run goes on and the downstream converges by its horizon.
#[test]
fn unforced_downstream_survives_a_restart_on_tiny_states() {
    let gains = ava_control::GainSpec {
        k1: vec![7.566319618177894, 38.54174135866411].into(),
        k2: vec![15.870198373602168, 18.858474738375953].into(),
        k3: vec![3.831545975978918, 15.074216207549563].into(),
        h1: vec![109.08784204935036, 404.320401743257].into(),
        h2: vec![247.42112125375638, 10.218688561404578].into(),
        h3: vec![12.789924667932812, 1.8541219694420743].into(),
        sigma_bar: vec![0.03182949824036744, 0.01108443202405352].into(),
        rho_bar: vec![0.1943218112749313, 1.1868090134754].into(),
    }
    .validate(2)
    .unwrap();
    let g1 = GlobalSpec::Tanh {
        bound: vec![3.236145123125488, 95.23020396858956].into(),
        gain: vec![33.548219005792035, 0.10007867411751495].into(),
    }
    .build(GlobalRole::Downstream, 2)
    .unwrap();
    let (outcome, since) = check_unforced_downstream(
        &gains,
        &g1,
        &[0.09911689691959875, -4.642335223966422],
        &[0.13503638737612741, 0.0],
        &CheckOptions::default(),
    )
    .unwrap();
    assert!(outcome.holds && !outcome.inconclusive, "{outcome:?}");
    assert!(since.is_some_and(|t| t > 40.0), "{since:?}");
}

/// `L2.zero-gas`, a regression: campaign seed 2026, case 37593. The converged error reaches
/// 1.8e-160, where DOP853's error norm degenerates and every step from there was rejected (the
/// run stopped at its step limit at t = 81 s); the integrator now restarts from the origin's
/// exact value there, and the downstream converges by its horizon.
#[test]
fn unforced_downstream_survives_a_subnormal_state() {
    let gains = ava_control::GainSpec {
        k1: 46.01409414399726.into(),
        k2: 12.619375664259227.into(),
        k3: 1.5199572695713541.into(),
        h1: 0.06766129891453272.into(),
        h2: 11.134560237395979.into(),
        h3: 1.1975214036696542.into(),
        sigma_bar: 0.01460779228714058.into(),
        rho_bar: 4.5812829954849885.into(),
    }
    .validate(1)
    .unwrap();
    let g1 = GlobalSpec::Tanh {
        bound: 0.10842425884971663.into(),
        gain: 4.347785538162538.into(),
    }
    .build(GlobalRole::Downstream, 1)
    .unwrap();
    // ξ̃(0) as the closed loop computes it for that case: the error drawn.
    let (outcome, since) = check_unforced_downstream(
        &gains,
        &g1,
        &[-7.898773945192324],
        &[0.0],
        &CheckOptions::default(),
    )
    .unwrap();
    assert!(outcome.holds && !outcome.inconclusive, "{outcome:?}");
    assert!(since.is_some());
}

/// `T2.horizon`, `T2.ugas`: with no global controllers (β = 0) and closed windows far from the
/// target (|ξ̃(0)| = 10 = 1000σ̄, σ(0) = ρ(0) = 0), E_σ K1 underflows to 0 and no finite horizon
/// can be derived. That is inconclusive, not failed: before, the tail of the error envelope was
/// NaN there, the derived horizon came out as 6e-61 s and a correct controller was reported
/// failing `T2.horizon` and `T2.ugas`. Every bound that is checked still holds.
#[test]
fn no_global_controller_far_away_is_inconclusive_not_failed() {
    let n = 1;
    let model =
        ava_control::ConstantInertia::new(nalgebra::DMatrix::from_element(1, 1, 1.0), vec![0.0])
            .unwrap();
    let gains = ava_control::GainSpec {
        k1: 2.0.into(),
        k2: 10.0.into(),
        k3: 2.0.into(),
        h1: 3.0.into(),
        h2: 8.0.into(),
        h3: 2.0.into(),
        sigma_bar: 0.01.into(),
        rho_bar: 0.5.into(),
    }
    .validate(n)
    .unwrap();
    let none = GlobalSpec::None.build(GlobalRole::Downstream, n).unwrap();
    let initial = ava_control::verification::InitialCondition {
        error: vec![10.0],
        velocity: vec![0.0],
        sigma: vec![0.0],
        rho: vec![0.0],
    };
    let report = ava_control::verification::check_closed_loop(
        model,
        &gains,
        &none,
        &none,
        &initial,
        &ava_control::desired::Trajectory::Hold {
            position: vec![0.0],
        },
        &CheckOptions {
            max_time: 5.0,
            ..CheckOptions::default()
        },
    )
    .unwrap();
    assert_eq!(report.horizon, f64::INFINITY);
    for o in &report.outcomes {
        assert!(o.holds && !o.margin.is_nan(), "{o:?}");
    }
    let ugas = report.outcome("T2.ugas").unwrap();
    assert!(ugas.inconclusive, "{ugas:?}");
    assert!(!report.conclusive());
}

/// `L2.zero-gas`, a regression: campaign seed 2026, case 876 (and 1790, the same kind). With
/// `Global::None` and σ(0) = 0 far from the target (ξ̃ = −9.76, σ̄ = 0.37), the downstream does
/// not move: σ = 0 is an equilibrium and E_σK1ξ̃ = 5.4e-151. Every DOP853 step was rejected at
/// t = 0 (its error norm divided by a subnormal: "maximum step count reached"); the integrator
/// now takes such rates as 0, and the run ends the only way the mathematics allows: not inside
/// by the budget, the derived horizon (about 1.8e155 s) beyond it, inconclusive, not failed.
#[test]
fn unforced_downstream_frozen_by_a_closed_window_is_inconclusive_not_failed() {
    let gains = ava_control::GainSpec {
        k1: 10.906049612761713.into(),
        k2: 9.924710711125327.into(),
        k3: 0.9254763386494945.into(),
        h1: 1.2030769962997285.into(),
        h2: 78.57997242898273.into(),
        h3: 9.805643593531684.into(),
        sigma_bar: 0.36841969225957877.into(),
        rho_bar: 0.9874134653925469.into(),
    }
    .validate(1)
    .unwrap();
    let g1 = GlobalSpec::None.build(GlobalRole::Downstream, 1).unwrap();
    let (outcome, since) = check_unforced_downstream(
        &gains,
        &g1,
        &[-9.75689674551748],
        &[0.0],
        &CheckOptions::default(),
    )
    .unwrap();
    assert!(outcome.holds && outcome.inconclusive, "{outcome:?}");
    assert!(outcome.detail.contains("budget"), "{outcome:?}");
    assert_eq!(since, None);
}
