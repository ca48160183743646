//! A long rest must not kill the adaptation (obligation `W.update`): the controller holds ln σ
//! and ln ρ, so after a rest of T_rest at the target a held error reopens the windows after
//! the delay the mathematics gives, about (c₂ − c₃)·T_rest/c₃, and never "never".
//!
//! The closed loop: one joint, M = 1, no gravity, the torque held over each 1 ms period (the
//! double integrator is integrated exactly under a constant torque), with the gains of
//! `ava_control::app::gains::default_gains` for that joint (K1 = 10, K2 = 20, K3 = 5, σ̄ = 0.1,
//! H1 = 20·M = 20, H2 = 10, H3 = 2, ρ̄ = 0.5, v_g1 = −tanh(2ξ̃), v_g2 = −b·tanh(H1 s/b) with
//! b = 10·H1). After the rest, an unmodeled constant torque d = 19 N·m (a hand holding the
//! arm, or a payload) pushes it away: the upstream holds s at d/H1 = 0.95 rad/s, and with the
//! windows closed the downstream settles where v_g1 balances it, ξ̃ = atanh(0.95)/2 ≈ 0.92 rad,
//! nine σ̄ away, where E_σ ≈ e⁻⁴² and the window must open for the local gain to act. It does,
//! after the delay, and then reduces the deflection.

use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::{ConstantInertia, Desired, GainSpec, Global, UnitingController};
use nalgebra::DMatrix;

const DT: f64 = 1e-3;
const DISTURBANCE: f64 = 19.0;

fn controller() -> UnitingController<ConstantInertia, Global, Global> {
    let model = ConstantInertia::new(DMatrix::from_element(1, 1, 1.0), vec![0.0]).unwrap();
    let gains = GainSpec {
        k1: 10.0.into(),
        k2: 20.0.into(),
        k3: 5.0.into(),
        h1: 20.0.into(),
        h2: 10.0.into(),
        h3: 2.0.into(),
        sigma_bar: 0.1.into(),
        rho_bar: 0.5.into(),
    }
    .validate(1)
    .unwrap();
    let g1 = GlobalSpec::Tanh {
        bound: 1.0.into(),
        gain: 2.0.into(),
    }
    .build(GlobalRole::Downstream, 1)
    .unwrap();
    let g2 = GlobalSpec::Tanh {
        bound: 200.0.into(),
        gain: 20.0.into(),
    }
    .build(GlobalRole::Upstream, 1)
    .unwrap();
    UnitingController::new(model, &gains, g1, g2).unwrap()
}

/// The loop's state and the times it saw.
struct Run {
    c: UnitingController<ConstantInertia, Global, Global>,
    q: f64,
    v: f64,
    t: f64,
}

impl Run {
    fn new() -> Self {
        Self {
            c: controller(),
            q: 0.0,
            v: 0.0,
            t: 0.0,
        }
    }

    /// One period with the disturbance `d`: the controller's step, then the plant under the
    /// held torque, exactly.
    fn period(&mut self, d: f64) {
        let out = self
            .c
            .step(
                &[self.q],
                &[self.v],
                Desired::new(&[0.0], &[0.0], &[0.0]),
                DT,
            )
            .unwrap();
        let a = out.torque[0] + d;
        self.q += self.v * DT + 0.5 * a * DT * DT;
        self.v += a * DT;
        self.t += DT;
    }

    fn run(&mut self, duration: f64, d: f64) {
        for _ in 0..(duration / DT).round() as usize {
            self.period(d);
        }
    }
}

/// What one rest and hold gave: the delays (s, from the onset of the disturbance) until σ
/// exceeds σ̄ and ρ exceeds ρ̄/10, and the deflection then.
#[derive(Debug)]
struct Reopening {
    sigma_delay: f64,
    /// `None` if ρ had not reopened within the budget.
    rho_delay: Option<f64>,
    /// When |ξ̃| first exceeded 3σ̄ after the onset (E_σ(ξ̃, 0) < e^{−4.5}).
    away: f64,
    /// The range of E_ρ from `away` until ρ reopened (s is held, ρ ≪ ρ̄).
    e_rho: (f64, f64),
    held_error: f64,
    final_error: f64,
}

fn rest_then_hold(rest: f64, budget: f64) -> Reopening {
    let mut r = Run::new();
    r.run(rest, 0.0);
    // At rest on the target ξ̃ = 0 exactly, so E = 1 and ln σ fell by exactly (K2 − K3)·rest
    // (to the rounding of the sums).
    let expected = 0.1f64.ln() - 15.0 * rest;
    let got = r.c.sigma_ln()[0];
    assert!(
        (got - expected).abs() <= 1e-9 * expected.abs(),
        "ln sigma {got}, expected {expected}"
    );
    let onset = r.t;
    let (mut sigma_delay, mut rho_delay, mut away) = (None, None, None);
    let mut held_error = 0.0f64;
    let mut e_rho = (1.0f64, 0.0f64);
    while r.t - onset < budget && (sigma_delay.is_none() || rho_delay.is_none()) {
        r.period(DISTURBANCE);
        let e = r.q.abs();
        if away.is_none() && e > 0.3 {
            away = Some(r.t - onset);
        }
        if away.is_some() && rho_delay.is_none() {
            let x = r.c.output().e_rho[0];
            e_rho = (e_rho.0.min(x), e_rho.1.max(x));
        }
        if sigma_delay.is_none() {
            held_error = held_error.max(e);
            if r.c.sigma()[0] > 0.1 {
                sigma_delay = Some(r.t - onset);
            }
        }
        // ρ's ceiling at the held s is 0.17 < ρ̄: "reopened" is ρ back above ρ̄/10.
        if rho_delay.is_none() && r.c.rho()[0] > 0.05 {
            rho_delay = Some(r.t - onset);
        }
    }
    // Let the local controller act.
    r.run(5.0, DISTURBANCE);
    Reopening {
        sigma_delay: sigma_delay.expect("sigma reopens"),
        rho_delay,
        away: away.expect("the disturbance pushes the arm away"),
        e_rho,
        held_error,
        final_error: r.q.abs(),
    }
}

/// `W.update`: after a rest of T_rest the held error reopens σ after (K2 − K3)T_rest/K3 plus at
/// most what the way out costs. While σ ≪ σ̄, d ln σ/dt = K3 − K2 E_σ(ξ̃, σ) with E_σ at most 1
/// until |ξ̃| > 3σ̄ (the time `away`) and below e^{−4.5} after, so ln σ, which has (K2 − K3)T_rest
/// to climb back to ln σ̄, needs between (K2 − K3)T_rest/K3 and that plus
/// (K2/K3)(away + e^{−4.5}·delay). ρ, whose input s is held at about 0.95 rad/s, grows at
/// H3 − H2 E_ρ with E_ρ ≈ e^{−1.8} (s is not far beyond ρ̄ here): its delay is
/// ((H2 − H3)T_rest − ln 10)/(H3 − H2 E_ρ) to reach ρ̄/10 (its ceiling there is 0.35ρ̄), about
/// 22 T_rest rather than 4 T_rest, checked with the range of E_ρ seen. Then the local controller reduces the deflection. With σ held as a value it stalled
/// at a subnormal and never reopened (the 1.63e-322).
#[test]
fn a_held_error_reopens_the_windows_after_the_derived_delay() {
    println!(
        "| rest T (s) | σ back to σ̄ after (s) | (K2 − K3)T/K3 | ρ back to ρ̄/10 after (s) | ((H2 − H3)T − ln 10)/(H3 − H2 E_ρ) |"
    );
    for rest in [10.0, 60.0, 600.0] {
        // ρ is waited for on the shorter rests only (its delay is 22 T_rest here).
        let budget = if rest < 100.0 {
            25.0 * rest + 20.0
        } else {
            5.0 * rest
        };
        let r = rest_then_hold(rest, budget);
        let sigma_formula = 15.0 * rest / 5.0;
        let rho_rate = |e: f64| 2.0 - 10.0 * e;
        let climb = 8.0 * rest - 10f64.ln();
        let rho_formula = (climb / rho_rate(r.e_rho.0), climb / rho_rate(r.e_rho.1));
        println!(
            "| {rest} | {:.2} | {sigma_formula} | {:?} | {:.1}–{:.1} |",
            r.sigma_delay, r.rho_delay, rho_formula.0, rho_formula.1
        );
        let way_out = 4.0 * ((-4.5f64).exp() * r.sigma_delay + r.away);
        assert!(
            r.sigma_delay >= sigma_formula - DT
                && r.sigma_delay <= sigma_formula + way_out + 2.0 * DT,
            "{r:?}"
        );
        if rest < 100.0 {
            let rho = r.rho_delay.expect("rho reopens within the budget");
            // The way out, where E_ρ was not yet in its range, costs at most `away`·H2/rate.
            let slack = r.away * 10.0 / rho_rate(r.e_rho.1) + 2.0 * DT;
            assert!(
                rho >= rho_formula.0 - slack && rho <= rho_formula.1 + slack,
                "{r:?}"
            );
        }
        assert!(
            r.held_error > 0.8 && r.final_error < 0.5 * r.held_error,
            "{r:?}"
        );
    }
}

/// `W.update`: a controller that did not rest opens σ at once under the same push: in a tenth
/// of the 30 s it needs after a rest of 10 s (the delay is the rest's, not the disturbance's),
/// before the error has gone far, and the deflection is then reduced.
#[test]
fn without_a_rest_the_window_opens_at_once() {
    let r = rest_then_hold(0.0, 20.0);
    assert!(r.sigma_delay < 0.1 * 30.0, "{r:?}");
    assert!(
        r.held_error > 0.3 && r.final_error < 0.6 * r.held_error,
        "{r:?}"
    );
}

/// `W.update`: the controller's state after an hour at rest is e^{−54 000}·σ̄, far below the
/// smallest f64 (σ as a value is 0), and it is still a state: restored from its logarithm, a
/// held error grows it back at exactly K3 per second while E_σ(ξ̃, σ) is negligible.
#[test]
fn an_hour_at_rest_is_still_a_state() {
    let mut c = controller();
    let q = [0.0];
    let zero = [0.0];
    for _ in 0..3600 {
        c.step(&q, &zero, Desired::new(&zero, &zero, &zero), 1.0)
            .unwrap();
    }
    let l = c.sigma_ln()[0];
    assert!((l - (0.1f64.ln() - 15.0 * 3600.0)).abs() < 1e-9 * l.abs());
    assert_eq!(c.sigma()[0], 0.0);
    // ξ̃ = 5 held (q = 5, v = 0): E_σ(5, σ) = exp(−1250) = 0, so ln σ grows by 5·dt per step.
    let mut saved = c.sigma_ln().to_vec();
    let rho = c.rho_ln().to_vec();
    let mut fresh = controller();
    fresh.set_ln_state(&saved, &rho).unwrap();
    for _ in 0..1000 {
        fresh
            .step(&[5.0], &zero, Desired::new(&zero, &zero, &zero), 1e-3)
            .unwrap();
        saved[0] += 5.0 * 1e-3;
    }
    assert!((fresh.sigma_ln()[0] - saved[0]).abs() < 1e-9 * saved[0].abs());
}
