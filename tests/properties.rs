//! Property tests of the building blocks (fixed seeds; `PROPTEST_CASES` scales them up).
//!
//! Obligations: `W.window` (E ∈ (0, 1], never NaN), `W.update` (the update of ln|w| is exact
//! for frozen E, keeps the sign, stays finite, moves in the direction of the rate and never
//! crosses the ceiling),
//! `T2.sector-g1`/`T2.sector-g2` (built-ins), `G.slope` (slopes are the derivatives),
//! `T2.gains` and `T2.widths` (validation accepts exactly the hypotheses), `T2.lipschitz`
//! (the built-ins are smooth with exact slopes), `L4.decrease` (U̇ ≤ −sᵀE_ρH1 s on
//! random SPD inertias and passive C).

mod common;

use ava_control::cascade::{Upstream, UpstreamState};
use ava_control::global::{GlobalRole, check_sector_condition, check_slope};
use ava_control::lyapunov::{storage, upstream_report};
use ava_control::window::{AdaptiveWindow, LN_MAX_STATE, WindowRole};
use ava_control::{ControlOutput, GainSpec, GlobalController, ParamError, Parameter};
use common::*;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn window() -> impl Strategy<Value = AdaptiveWindow> {
    (1e-3f64..10.0, 0.01f64..50.0, 1.001f64..50.0).prop_map(|(w, c3, r)| {
        AdaptiveWindow::new(WindowRole::Downstream, 0, w, c3 * r, c3).unwrap()
    })
}

/// Any finite number, from tiny to huge, either sign.
fn any_finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        -10.0f64..10.0,
        (-300.0f64..300.0, any::<bool>()).prop_map(|(e, neg)| if neg {
            -(10f64.powf(e))
        } else {
            10f64.powf(e)
        }),
        Just(0.0),
        Just(f64::MAX),
        Just(-f64::MAX),
    ]
}

proptest! {
    #![proptest_config(config(2048, 0x5EED_0001))]

    /// `W.window`: E ∈ [0, 1] and never NaN for any finite input; E > 0 where V < 700.
    #[test]
    fn window_is_in_unit_interval(w in window(), x in any_finite(), s in any_finite()) {
        let e: f64 = w.value(x, s);
        prop_assert!((0.0..=1.0).contains(&e), "E = {e}");
        let v: f64 = w.energy(x, s);
        prop_assert!(v >= 0.0 && !v.is_nan());
        if v < 700.0 { prop_assert!(e > 0.0); }
        let ev = w.evaluate(x, s);
        prop_assert!(ev.d_error.is_finite() && ev.d_state.is_finite() || e == 0.0);
    }

    /// `W.update`, held as ln|w| (what the controller holds): from any finite state ln|w|
    /// (or −∞) and any dt, the new ln|w| is never NaN and at most ln(f64::MAX); −∞ stays −∞ and
    /// a finite one stays finite; it moves in the direction of the rate and never crosses
    /// ln w*(x) (growing: at most max(ln|w|, ln w*); contracting from above: at least
    /// min(ln|w|, ln w*)); where no limit applies it is exactly the one rounded sum
    /// ln|w| + (c₃ − c₂E)dt. The value reported keeps the sign and is exp of it to the rounding
    /// of the sum, 4ε(1 + |ln|w|| + |(c₃ − c₂E)dt|) relative.
    #[test]
    fn window_update_keeps_sign_and_stays_finite(
        w in window(), x in any_finite(), s in any_finite(),
        l in prop_oneof![Just(None), (-1e6f64..700.0).prop_map(Some)],
        dt in prop_oneof![1e-300f64..1e-9, 1e-9f64..1.0, 1.0f64..1e300],
    ) {
        // The state: the value s, or a logarithm far outside the range of values.
        let l0 = l.unwrap_or(s.abs().ln());
        let state = if l.is_some() { l0.exp() } else { s.abs() };
        let e: f64 = w.value(x, state);
        let rate = w.expansion_rate() - w.contraction_rate() * e;
        let l1 = w.advance_ln(x, l0, e, dt);
        prop_assert!(!l1.is_nan() && l1 <= LN_MAX_STATE, "ln state {l1}");
        prop_assert_eq!(l0 == f64::NEG_INFINITY, l1 == f64::NEG_INFINITY);
        let cap = w.ln_ceiling(x);
        let free = l0 + rate * dt;
        if l0 == f64::NEG_INFINITY {
            // W.zero-equilibrium.
        } else if rate > 0.0 {
            prop_assert!(l1 >= l0 && l1 <= l0.max(cap), "{l0} -> {l1}, cap {cap}");
            if free < cap { prop_assert_eq!(l1, free); }
        } else if rate < 0.0 {
            prop_assert!(l1 <= l0 && l1 >= l0.min(cap).max(f64::MIN), "{l0} -> {l1}, cap {cap}");
            if free > cap && free > f64::MIN { prop_assert_eq!(l1, free); }
        } else {
            prop_assert_eq!(l1, l0);
        }
        if l.is_none() {
            let new = w.advance(x, s, dt);
            prop_assert!(new.is_finite(), "state {new}");
            prop_assert!(new * s >= 0.0 && (s != 0.0 || new == 0.0), "sign: {s} -> {new}");
            prop_assert_eq!(new, s.signum() * l1.exp());
            // Where no limit applies, the exact w·exp((c₃ − c₂E)dt), wherever it is a normal
            // number: formed as w·e^{h}·e^{h}, h = (c₃ − c₂E)dt/2, so that no factor leaves the
            // normal range where the result does not (e^{−733} alone is subnormal).
            let unlimited = (rate > 0.0 && free < cap) || (rate < 0.0 && free > cap);
            let half = (0.5 * rate * dt).exp();
            let exact = s * half * half;
            if s != 0.0 && unlimited && exact.is_normal() && half.is_normal() && (s * half).is_normal() {
                let tol = 4.0 * f64::EPSILON * (1.0 + l0.abs() + (rate * dt).abs());
                prop_assert!((new - exact).abs() <= tol * exact.abs(), "{new} vs {exact}");
            }
        }
    }

    /// `T2.sector-g1`, `T2.sector-g2`, `G.slope`: the built-ins satisfy x·v(x) ≤ 0 and report
    /// their exact slopes (for the tanh saturation of `E2.tanh-saturation`, slope −k at 0);
    /// `T2.lipschitz`: the slope checked against dual numbers at every x is the derivative, so
    /// the built-ins are differentiable with the reported slope.
    #[test]
    fn built_in_globals_satisfy_sector_and_slope(
        spec in global_spec(3), xs in prop::collection::vec(-1e4f64..1e4, 16),
        role in prop_oneof![Just(GlobalRole::Downstream), Just(GlobalRole::Upstream)],
    ) {
        let g = spec.build(role, 3).unwrap();
        for j in 0..3 {
            check_sector_condition(&g, j, xs.iter().copied()).map_err(|e| TestCaseError::fail(e.to_string()))?;
            for &x in &xs {
                check_slope(&g, j, x, 1e-12).map_err(|e| TestCaseError::fail(e.to_string()))?;
            }
        }
    }
}

/// A parameter value that may violate its hypothesis.
fn maybe_bad() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => 0.01f64..100.0,
        1 => -10.0f64..0.0,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
    ]
}

proptest! {
    #![proptest_config(config(4096, 0x5EED_0002))]

    /// `T2.gains`: validation accepts exactly the gains with K1, H1, σ̄, ρ̄, K3, H3 > 0,
    /// K2 > K3, H2 > H3, all finite; a refusal names a parameter whose hypothesis fails. The
    /// σ̄, ρ̄ > 0 (`T2.widths`) and finiteness parts are those Theorem 2 leaves implicit
    /// (`E6.implicit-hypotheses`).
    #[test]
    fn validation_accepts_exactly_the_hypotheses(v in prop::collection::vec(maybe_bad(), 8)) {
        let [k1, k2, k3, h1, h2, h3, sb, rb] = [v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]];
        let spec = GainSpec {
            k1: k1.into(), k2: k2.into(), k3: k3.into(), h1: h1.into(), h2: h2.into(),
            h3: h3.into(), sigma_bar: sb.into(), rho_bar: rb.into(),
        };
        let pos = |x: f64| x.is_finite() && x > 0.0;
        let holds = pos(k1) && pos(k3) && pos(h1) && pos(h3) && pos(sb) && pos(rb)
            && k2.is_finite() && h2.is_finite() && k2 > k3 && h2 > h3;
        match spec.validate(2) {
            Ok(g) => {
                prop_assert!(holds);
                prop_assert_eq!(g.local_gain(), &[k1, k1]);
            }
            Err(err) => {
                prop_assert!(!holds);
                let value = |p: Parameter| match p {
                    Parameter::LocalGain => k1, Parameter::DownstreamContraction => k2,
                    Parameter::DownstreamExpansion => k3, Parameter::Damping => h1,
                    Parameter::UpstreamContraction => h2, Parameter::UpstreamExpansion => h3,
                    Parameter::DownstreamWidth => sb, Parameter::UpstreamWidth => rb,
                    other => panic!("unexpected parameter {other:?}"),
                };
                let named_fails = match &err {
                    ParamError::NotFinite { parameter, .. } => !value(*parameter).is_finite(),
                    ParamError::NotPositive { parameter, .. } => value(*parameter).partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater),
                    ParamError::NotGreater { larger, smaller, .. } => value(*larger).partial_cmp(&value(*smaller)) != Some(std::cmp::Ordering::Greater),
                    other => panic!("unexpected error {other:?}"),
                };
                prop_assert!(named_fails, "{err} names a hypothesis that holds");
                prop_assert_eq!(err.joint(), Some(0));
            }
        }
    }
}

proptest! {
    #![proptest_config(config(512, 0x5EED_0004))]

    /// `L4.decrease`: on a random SPD M (condition up to 1e4) and a random C with Ṁ := C + Cᵀ
    /// (passivity), the rate of U = ½ sᵀ M s along (10a), computed independently as
    /// ½ sᵀ Ṁ s + sᵀ M ṡ with ṡ from the upstream vector field, equals sᵀ v and is
    /// ≤ −sᵀ E_ρ H1 s; the monitor's margin is ≥ 0.
    #[test]
    fn lemma4_bound_on_random_inertia(
        (mass, c_entries, spec, g2, s, rho) in (1usize..=8).prop_flat_map(|n| (
            spd_matrix(n, 1e4), prop::collection::vec(-5.0f64..5.0, n * n), gain_spec(n),
            global_spec(n), prop::collection::vec(-10.0f64..10.0, n), prop::collection::vec(0.0f64..3.0, n)))
    ) {
        let n = s.len();
        let gains = spec.validate(n).unwrap();
        let up = Upstream::new(&gains, g2.build(GlobalRole::Upstream, n).unwrap()).unwrap();
        let coriolis = DMatrix::from_column_slice(n, n, &c_entries);
        let m_dot = &coriolis + coriolis.transpose();
        let z1 = UpstreamState { s: s.clone(), rho: rho.clone() };
        let mut dz1 = UpstreamState::zeros(n);
        up.derivative(&mass, &coriolis, &z1, &mut dz1).unwrap();
        let sv = DVector::from_column_slice(&s);
        let u_dot = 0.5 * sv.dot(&(&m_dot * &sv)) + sv.dot(&(&mass * DVector::from_column_slice(&dz1.s)));
        let mut out = ControlOutput { s: s.clone(), ..ControlOutput::default() };
        out.e_rho = vec![0.0; n];
        out.feedback = vec![0.0; n];
        out.v_g2 = vec![0.0; n];
        let mut bound = 0.0;
        for j in 0..n {
            let t = up.terms(j, s[j], rho[j]);
            out.e_rho[j] = t.window;
            out.feedback[j] = t.feedback;
            out.v_g2[j] = t.global;
            bound -= t.window * gains.damping()[j] * s[j] * s[j];
        }
        let report = upstream_report(&mass, &out, gains.damping(), 1e-12).unwrap();
        let scale = sv.norm() * (sv.norm() * (mass.norm() + m_dot.norm()) + DVector::from_column_slice(&out.feedback).norm()) * mass.norm()
            / mass.symmetric_eigenvalues().min();
        prop_assert!((u_dot - report.rate).abs() <= 1e-9 * scale.max(1.0), "U_dot {u_dot} vs s.v {}", report.rate);
        prop_assert!((report.bound - bound).abs() <= 1e-12 * bound.abs().max(1.0));
        prop_assert!(report.holds() && report.margin >= 0.0, "{report:?}");
        prop_assert!((report.value - storage(&mass, &s).unwrap()).abs() == 0.0);
        let _ = up.global().dof();
    }
}
