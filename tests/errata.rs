//! The errata of `proofs/errata.md`, one test (at least) each, written so that it fails if the
//! code followed the printed paper instead: obligations `E1.rho-bar-squared`,
//! `E2.tanh-saturation`, `E3.reference-velocity`, `E4.reference-acceleration`,
//! `E5.separate-bounds`, `E6.implicit-hypotheses`, `E7.explicit-bounds`, `E8.autonomous-ugas`,
//! `E9.explicit-c`.
//!
//! E7, E8 and E9 correct the paper's *proofs*, not its equations: there is no printed formula to
//! revert to in the code. Their tests check the replacement argument (the explicit bounds, the
//! uniform estimate, the explicit c) and that the run-time check built on it is not vacuous.

mod common;

use ava_control::cascade::Downstream;
use ava_control::desired::Trajectory;
use ava_control::dynamics::TreeModel;
use ava_control::global::{GlobalRole, GlobalSpec, check_slope};
use ava_control::lyapunov::{DownstreamJointReport, DownstreamMonitor, lemma4_window_floor};
use ava_control::verification::{ClosedLoop, UnforcedDownstream};
use ava_control::{
    ConstantInertia, ControlOutput, Desired, GlobalController, ParamError, Parameter,
};
use common::*;
use differential_equations::prelude::*;
use nalgebra::DMatrix;
use num_dual::DualNum;
use proptest::prelude::*;

fn plant() -> ConstantInertia {
    let m = DMatrix::from_row_slice(2, 2, &[2.0, 0.3, 0.3, 1.0]);
    ConstantInertia::new(m, vec![0.5, -1.0]).unwrap()
}

fn tanh(bound: f64, gain: f64) -> GlobalSpec {
    GlobalSpec::Tanh {
        bound: bound.into(),
        gain: gain.into(),
    }
}

/// `E1.rho-bar-squared`: E_ρ = exp(−s²/(2(ρ̄² + ρ²))), the form (3) of E_σ, and not the printed
/// (5) exp(−s²/(2(ρ̄ + ρ²))); at the state chosen the two differ by more than 0.1.
#[test]
fn rho_window_squares_its_width() {
    let mut spec = example_spec();
    spec.rho_bar = [0.5, 2.0].into();
    let gains = spec.validate(2).unwrap();
    let mut ctrl = controller(plant(), &gains, &tanh(1.0, 2.0), &tanh(20.0, 5.0));
    let (sigma, rho) = ([0.3, 0.05], [0.2, 1.5]);
    ctrl.set_state(&sigma, &rho).unwrap();
    let out = ctrl
        .evaluate(
            &[0.05, -0.05],
            &[0.0, 2.95],
            Desired::new(&[0.0; 2], &[0.0; 2], &[0.0; 2]),
        )
        .unwrap()
        .clone();
    for (j, rho_bar) in [0.5f64, 2.0].into_iter().enumerate() {
        let s2 = out.s[j] * out.s[j];
        let squared = (-s2 / (2.0 * (rho_bar * rho_bar + rho[j] * rho[j]))).exp();
        let printed = (-s2 / (2.0 * (rho_bar + rho[j] * rho[j]))).exp();
        assert!(
            (squared - printed).abs() > 0.1,
            "joint {j}: the state does not discriminate"
        );
        assert!(
            (out.e_rho[j] - squared).abs() <= 1e-14,
            "joint {j}: E_rho = {}, exp(-s^2/(2(rho_bar^2 + rho^2))) = {squared}",
            out.e_rho[j]
        );
        // One window implementation for both: E_σ has the same form, with σ̄ = 0.1.
        let x2 = out.xi_tilde[j] * out.xi_tilde[j];
        let e_sigma = (-x2 / (2.0 * (0.01 + sigma[j] * sigma[j]))).exp();
        assert!((out.e_sigma[j] - e_sigma).abs() <= 1e-14);
    }
}

/// `E2.tanh-saturation`: v(x) = −b·tanh(k·x/b): bounded by b (a stray factor would scale the
/// bound), slope −k at 0, the sector condition, and the formula at a few points.
#[test]
fn tanh_saturation_has_bound_b_and_slope_k() {
    for role in [GlobalRole::Downstream, GlobalRole::Upstream] {
        let (b, k) = (3.0, 2.0);
        let g = tanh(b, k).build(role, 1).unwrap();
        assert_eq!(g.slope(0, 0.0), -k);
        for x in [-7.0, -1.0, -0.1, 0.0, 0.25, 1.0, 4.0] {
            let v: f64 = g.value(0, x);
            let expected = -b * (k * x / b).tanh();
            assert!(
                (v - expected).abs() <= 1e-15 * b,
                "v({x}) = {v}, expected {expected}"
            );
            assert!(x * v <= 0.0);
        }
        for x in [1e3, 1e12, -1e3, -1e300] {
            let v: f64 = g.value(0, x);
            assert!(v.abs() <= b && v.abs() >= b * (1.0 - 1e-12), "v({x}) = {v}");
        }
    }
}

/// `E3.reference-velocity`: ξ̇_r = ξ̇ − s (so that ξ̇ − ξ̇_r = s and (10a) holds), not the printed
/// ξ̃̇ − s, which differs by ξ̇_d; checked with a moving target (ξ̇_d ≠ 0). The closed loop
/// tracking a sinusoid, which the printed (7) would not, is `tests/lyapunov.rs`.
#[test]
fn reference_velocity_is_velocity_minus_s() {
    let gains = example_spec().validate(2).unwrap();
    let mut ctrl = controller(plant(), &gains, &tanh(1.0, 2.0), &tanh(20.0, 5.0));
    let (q, v) = ([0.3, -0.2], [0.7, 1.1]);
    let (q_d, v_d, a_d) = ([0.1, 0.1], [2.0, -3.0], [0.5, 0.5]);
    let out = ctrl
        .evaluate(&q, &v, Desired::new(&q_d, &v_d, &a_d))
        .unwrap()
        .clone();
    for j in 0..2 {
        assert!((out.v_r[j] - (v[j] - out.s[j])).abs() <= 1e-14 * (1.0 + v[j].abs()));
        let printed = (v[j] - v_d[j]) - out.s[j];
        assert!((out.v_r[j] - printed).abs() >= 1.0, "joint {j}");
    }
}

/// `E3.reference-velocity` in closed loop: a double pendulum (C ≠ 0) tracks a sinusoid, its
/// error and s going to 0. With the printed (7) the loop would be M ṡ = −(C + E_ρH1)s +
/// (I − E_ρ)v_g2 − C ξ̇_d: a persistent disturbance, the error would not converge. (On a plant
/// with C = 0, ξ̇_r does not enter u, which is why this needs a real arm.)
#[test]
fn a_double_pendulum_tracks_a_sinusoid() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/reference/double_pendulum.urdf");
    let model = TreeModel::from_urdf_file(path).unwrap();
    let gains = example_spec().validate(2).unwrap();
    let ctrl = controller(model, &gains, &tanh(1.0, 2.0), &tanh(20.0, 5.0));
    let (sigma0, rho0) = (ctrl.sigma().to_vec(), ctrl.rho().to_vec());
    let traj = Trajectory::Sinusoid {
        center: vec![0.3, -0.2],
        amplitude: vec![0.8, 0.6],
        frequency: vec![0.4, 0.3],
        phase: Some(vec![0.0, 1.0]),
    };
    let closed = ClosedLoop::new(ctrl, traj);
    let mut y0 = vec![1.0, 0.5, 0.0, 0.0];
    y0.extend(&sigma0);
    y0.extend(&rho0);
    y0.extend([0.0; 2]); // ∫|s|
    let sol = IVP::ode(&closed, 0.0, 12.0, y0)
        .method(
            ExplicitRungeKutta::dopri5()
                .rtol(1e-10)
                .atol(1e-10)
                .max_steps(10_000_000),
        )
        .even(0.01)
        .solve()
        .unwrap();
    let mut worst_tail = 0.0f64;
    let mut worst = 0.0f64;
    for (t, y) in sol.t.iter().zip(&sol.y) {
        let out = closed.evaluate(*t, y).unwrap();
        let size = out
            .xi_tilde
            .iter()
            .chain(&out.s)
            .fold(0.0f64, |m, x| m.max(x.abs()));
        worst = worst.max(size);
        if *t >= 10.0 {
            worst_tail = worst_tail.max(size);
        }
    }
    assert!(
        worst > 0.3,
        "the start is not away from the target: {worst}"
    );
    assert!(
        worst_tail < 1e-6,
        "max |xi_tilde|, |s| over t >= 10 s: {worst_tail}"
    );
}

/// `E4.reference-acceleration`: ξ̈_r = ξ̈ − ṡ contains ξ̈_d with coefficient one (the printed
/// ξ̃̈ − ṡ does not): shifting ξ̈_d by δ shifts ξ̈_r by δ and u by M δ, all else equal.
#[test]
fn reference_acceleration_carries_the_desired_acceleration() {
    let gains = example_spec().validate(2).unwrap();
    let mut ctrl = controller(plant(), &gains, &tanh(1.0, 2.0), &tanh(20.0, 5.0));
    let (q, v, q_d, v_d) = ([0.3, -0.2], [0.7, 1.1], [0.1, 0.1], [2.0, -3.0]);
    let base = ctrl
        .evaluate(&q, &v, Desired::new(&q_d, &v_d, &[0.0, 0.0]))
        .unwrap()
        .clone();
    let delta = [1.5, -4.0];
    let shifted = ctrl
        .evaluate(&q, &v, Desired::new(&q_d, &v_d, &delta))
        .unwrap()
        .clone();
    let m = plant().mass().clone();
    for j in 0..2 {
        assert!((shifted.a_r[j] - base.a_r[j] - delta[j]).abs() <= 1e-12);
        let m_delta = m[(j, 0)] * delta[0] + m[(j, 1)] * delta[1];
        assert!((shifted.torque[j] - base.torque[j] - m_delta).abs() <= 1e-12);
        assert_eq!(shifted.s[j], base.s[j]);
    }
}

/// `E5.separate-bounds`: v_g1 is bounded by a velocity and v_g2 by a torque, given separately.
/// Far from the target (E_σ = E_ρ = 0) ξ̇_r − ξ̇_d = v_g1 reaches its bound 0.5 rad/s and the
/// feedback v = v_g2 its bound 40 N·m; a bad bound is named by its role.
#[test]
fn velocity_and_torque_bounds_are_separate() {
    let gains = example_spec().validate(2).unwrap();
    let (b1, b2) = (0.5, 40.0);
    let mut ctrl = controller(plant(), &gains, &tanh(b1, 2.0), &tanh(b2, 5.0));
    let v = [100.0, -100.0];
    let out = ctrl
        .evaluate(
            &[10.0, -10.0],
            &v,
            Desired::new(&[0.0; 2], &[0.0; 2], &[0.0; 2]),
        )
        .unwrap()
        .clone();
    for j in 0..2 {
        assert_eq!((out.e_sigma[j], out.e_rho[j]), (0.0, 0.0));
        let offset = out.v_r[j];
        assert!(
            offset.abs() <= b1 && offset.abs() >= b1 * (1.0 - 1e-9),
            "{offset}"
        );
        let feedback = out.feedback[j];
        assert!(
            feedback.abs() <= b2 && feedback.abs() >= b2 * (1.0 - 1e-9),
            "{feedback}"
        );
    }
    for (role, name) in [
        (GlobalRole::Downstream, "downstream_global.bound"),
        (GlobalRole::Upstream, "upstream_global.bound"),
    ] {
        let err = tanh(-1.0, 2.0).build(role, 2).unwrap_err();
        assert!(err.to_string().contains(name), "{err}");
    }
}

/// `E6.implicit-hypotheses`: σ̄ > 0, ρ̄ > 0 and finite parameters, which Theorem 2 leaves
/// implicit, are refused when violated (at σ̄ = σ = 0, V of (3) would be 0/0); and a global
/// controller whose slope is not the derivative of its value is caught (ξ̈_r uses v_g1′).
#[test]
fn implicit_hypotheses_are_enforced() {
    let mut spec = example_spec();
    spec.sigma_bar = [0.1, 0.0].into();
    assert_eq!(
        spec.validate(2).unwrap_err(),
        ParamError::NotPositive {
            parameter: Parameter::DownstreamWidth,
            joint: 1,
            value: 0.0
        }
    );
    let mut spec = example_spec();
    spec.rho_bar = 0.0.into();
    assert!(matches!(
        spec.validate(2),
        Err(ParamError::NotPositive {
            parameter: Parameter::UpstreamWidth,
            ..
        })
    ));
    let mut spec = example_spec();
    spec.k1 = [10.0, f64::INFINITY].into();
    assert!(matches!(
        spec.validate(2),
        Err(ParamError::NotFinite {
            parameter: Parameter::LocalGain,
            joint: 1,
            ..
        })
    ));

    struct WrongSlope;
    impl GlobalController for WrongSlope {
        fn value<D: DualNum<Primitive = f64> + Copy>(&self, _: usize, x: D) -> D {
            -(x * 2.0).tanh()
        }
        fn slope(&self, _: usize, _: f64) -> f64 {
            -2.0
        }
        fn dof(&self) -> Option<usize> {
            None
        }
    }
    assert!(check_slope(&WrongSlope, 0, 0.0, 1e-9).is_ok());
    assert!(check_slope(&WrongSlope, 0, 1.0, 1e-9).is_err());
}

fn empty_report() -> DownstreamJointReport {
    DownstreamJointReport::default()
}

/// `E7.explicit-bounds`: the end-set argument is replaced by |ξ̃(t)| ≤ |ξ̃(0)| + ∫|s| and the σ
/// ceiling, numbers the monitor checks; it accepts a sample within them and reports one beyond.
#[test]
fn downstream_bounds_are_explicit_and_checked() {
    let gains = example_spec().validate(1).unwrap();
    let windows = gains.downstream_windows();
    let mut reports = [empty_report()];
    let mut out = ControlOutput::zeros(1);
    // ξ̃(0) = 1, s = 4 over 0.1 s: the reach is 1.4.
    let mut monitor = DownstreamMonitor::new(windows, &[1.0], &[0.1], &[4.0], 1e-12).unwrap();
    out.xi_tilde[0] = 1.35;
    out.s[0] = 4.0;
    monitor.update(0.1, &out, &[0.1], &mut reports).unwrap();
    assert!(reports[0].error.holds() && reports[0].sigma.holds());
    assert!((reports[0].error.bound - 1.4).abs() < 1e-12);
    assert_eq!(monitor.violations, 0);
    // Beyond the reach: the error bound fails.
    out.xi_tilde[0] = 2.0;
    out.s[0] = 0.0;
    monitor.update(0.1, &out, &[0.1], &mut reports).unwrap();
    assert!(!reports[0].error.holds());
    // Above the ceiling σ*(reach) and σ(0): the σ bound fails.
    out.xi_tilde[0] = 1.0;
    let ceiling = windows[0].ceiling(reports[0].error.bound);
    monitor
        .update(0.1, &out, &[2.0 * ceiling.max(0.1)], &mut reports)
        .unwrap();
    assert!(!reports[0].sigma.holds());
    assert_eq!(monitor.violations, 2);
}

proptest! {
    #![proptest_config(config(64, 0xE8_0A7))]

    /// `E8.autonomous-ugas`: the unforced downstream (12b) is autonomous and its convergence is
    /// uniform: |ξ̃ᵢ(t)| ≤ |ξ̃ᵢ(0)| exp(−K1ᵢ c₀ᵢ t) with c₀ᵢ = exp(−ξ̃ᵢ(0)²/(2σ̄ᵢ²)), a rate that
    /// depends on the initial state only (`proofs/theorem-1.md` (d), with the sector condition).
    #[test]
    fn unforced_downstream_decays_at_a_uniform_rate(
        (spec, g1, xi0, sigma0) in (1usize..=3).prop_flat_map(|n| (
            gain_spec(n), global_spec(n),
            prop::collection::vec(-3.0f64..3.0, n), prop::collection::vec(0.0f64..1.0, n)))
    ) {
        let n = xi0.len();
        let gains = spec.validate(n).unwrap();
        let down = Downstream::new(&gains, g1.build(GlobalRole::Downstream, n).unwrap()).unwrap();
        let xi0: Vec<f64> = xi0.iter().zip(gains.downstream_windows())
            .map(|(x, w)| x * w.width()).collect();
        let mut y0 = xi0.clone();
        y0.extend(&sigma0);
        let sol = IVP::ode(&UnforcedDownstream::new(&down), 0.0, 10.0, y0)
            .method(ExplicitRungeKutta::dopri5().rtol(1e-10).atol(1e-12).max_steps(10_000_000))
            .even(0.05)
            .solve()
            .unwrap();
        for (t, y) in sol.t.iter().zip(&sol.y) {
            for j in 0..n {
                let w = &gains.downstream_windows()[j];
                let c0 = (-xi0[j] * xi0[j] / (2.0 * w.width() * w.width())).exp();
                let bound = xi0[j].abs() * (-gains.local_gain()[j] * c0 * t).exp();
                prop_assert!(y[j].abs() <= bound * (1.0 + 1e-7) + 1e-11,
                    "t = {t}, joint {j}: |xi| = {} > {bound}", y[j].abs());
            }
        }
    }

    /// `E9.explicit-c`: c = minᵢ exp(−(λ_M/λ_m)|s(0)|²/(2ρ̄ᵢ²)) is what `lemma4_window_floor`
    /// returns, and it bounds E_ρ,i(s, ρ) from below for every s that (16)–(17) allow
    /// (|s|² ≤ (λ_M/λ_m)|s(0)|²) and every ρ: it does not depend on ρ(·).
    #[test]
    fn window_floor_is_explicit_and_independent_of_rho(
        (spec, s0, dir, scale, rho) in (1usize..=4).prop_flat_map(|n| (
            gain_spec(n),
            prop::collection::vec(-3.0f64..3.0, n),
            prop::collection::vec(-1.0f64..1.0, n),
            0.0f64..=1.0,
            prop::collection::vec(prop_oneof![Just(0.0), 0.0f64..100.0], n)))
    ) {
        let n = s0.len();
        let gains = spec.validate(n).unwrap();
        let windows = gains.upstream_windows();
        let (lmin, lmax) = (0.5, 3.0);
        let c = lemma4_window_floor(windows, &s0, lmin, lmax);
        let reach: f64 = lmax / lmin * s0.iter().map(|x| x * x).sum::<f64>();
        let formula = windows.iter()
            .map(|w| (-reach / (2.0 * w.width() * w.width())).exp())
            .fold(1.0f64, f64::min);
        prop_assert!((c - formula).abs() <= 1e-14 * formula.max(f64::MIN_POSITIVE) + 1e-300);
        // A point of the ball |s|² ≤ reach.
        let norm = dir.iter().map(|x| x * x).sum::<f64>().sqrt();
        for j in 0..n {
            let s = if norm > 0.0 { dir[j] / norm * scale * reach.sqrt() } else { 0.0 };
            let e: f64 = windows[j].value(s, rho[j]);
            prop_assert!(e >= c * (1.0 - 1e-12), "joint {j}: E = {e} < c = {c}");
        }
    }
}
