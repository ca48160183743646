//! The control step's batched passes (issue 15: the certified kernels over the joint arrays)
//! give, bit for bit, the per-joint law: [`Downstream::terms`] and [`Upstream::terms`] joint by
//! joint, and the window update [`AdaptiveWindow::advance_ln`] then `state_value`; and the same
//! inputs give the same bits on every call (obligations `C.law`, `W.update`, `F.exp`,
//! `F.tanh`).
//!
//! On the tanh, linear and zero global controllers, inside the windows (every saturation
//! argument below tanh's branch point, where the batched tanh takes its rational-only path) and
//! far outside them (the exponential branch).

use ava_control::cascade::{Downstream, Upstream};
use ava_control::global::{Global, GlobalController, GlobalRole, GlobalSpec};
use ava_control::rng::SplitMix;
use ava_control::window::state_value;
use ava_control::{ConstantInertia, Desired, GainSpec, UnitingController};
use nalgebra::DMatrix;

const N: usize = 7;

/// The numbers of joints the law is compared on: fewer than a chunk of four (one chunk of n in
/// the AVX2 form; in the baseline form the law's passes in chunks of two, overlapping at 3),
/// one chunk, chunks that overlap (7, 9) and chunks that do not (8).
const DOFS: [usize; 7] = [1, 2, 3, 4, N, 8, 9];

/// The first n entries of `values`, repeated as far as needed.
fn per_joint(values: [f64; 7], n: usize) -> Vec<f64> {
    values.iter().copied().cycle().take(n).collect()
}

fn spec(n: usize) -> GainSpec {
    GainSpec {
        k1: per_joint([10.0, 8.0, 12.0, 5.0, 7.0, 9.0, 11.0], n).into(),
        k2: 20.0.into(),
        k3: per_joint([5.0, 4.0, 6.0, 3.0, 5.0, 2.0, 7.0], n).into(),
        h1: 10.0.into(),
        h2: per_joint([10.0, 12.0, 9.0, 14.0, 10.0, 11.0, 13.0], n).into(),
        h3: 2.0.into(),
        sigma_bar: per_joint([0.1, 0.2, 0.15, 0.05, 0.3, 0.12, 0.08], n).into(),
        rho_bar: 0.5.into(),
    }
}

fn globals(n: usize) -> Vec<(Global, Global)> {
    let tanh = |b: f64, k: f64| GlobalSpec::Tanh {
        bound: b.into(),
        gain: k.into(),
    };
    let build = |s: GlobalSpec, r| s.build(r, n).unwrap();
    vec![
        (
            build(tanh(1.0, 2.0), GlobalRole::Downstream),
            build(tanh(10.0, 10.0), GlobalRole::Upstream),
        ),
        (
            build(
                GlobalSpec::Linear { gain: 2.0.into() },
                GlobalRole::Downstream,
            ),
            build(tanh(3.0, 0.5), GlobalRole::Upstream),
        ),
        (
            build(GlobalSpec::None, GlobalRole::Downstream),
            build(
                GlobalSpec::Linear { gain: 5.0.into() },
                GlobalRole::Upstream,
            ),
        ),
    ]
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// `C.law`, `F.exp`, `F.tanh`, `W.update`: every output of `evaluate`, and σ, ρ after `step`,
/// equal the per-joint computation bit for bit, near and far from the desired trajectory, on
/// every number of joints of [`DOFS`].
#[test]
fn batched_step_is_the_per_joint_law_bit_for_bit() {
    let mut checked = 0;
    for n in DOFS {
        checked += compare_with_the_per_joint_law(n);
    }
    assert_eq!(checked, DOFS.len() * 3 * 4 * 40);
}

/// The comparison of [`batched_step_is_the_per_joint_law_bit_for_bit`] on n joints; the
/// number of states compared.
fn compare_with_the_per_joint_law(n: usize) -> usize {
    let m = DMatrix::from_fn(n, n, |i, j| if i == j { 2.0 + i as f64 } else { 0.1 });
    let model = ConstantInertia::new(m, vec![0.5; n]).unwrap();
    let gains = spec(n).validate(n).unwrap();
    let mut rng = SplitMix(0xBA7C ^ n as u64);
    let mut checked = 0;
    for (g1, g2) in globals(n) {
        let down = Downstream::new(&gains, g1.clone()).unwrap();
        let up = Upstream::new(&gains, g2.clone()).unwrap();
        let mut ctrl = UnitingController::new(model.clone(), &gains, g1, g2).unwrap();
        for scale in [1e-3, 0.05, 1.0, 30.0] {
            for _ in 0..40 {
                let (qd, vd, ad) = (rng.vector(n, 1.0), rng.vector(n, 1.0), rng.vector(n, 2.0));
                let q: Vec<f64> = qd.iter().map(|x| x + scale * rng.symmetric()).collect();
                let v: Vec<f64> = vd.iter().map(|x| x + scale * rng.symmetric()).collect();
                let sigma: Vec<f64> = (0..n).map(|_| rng.unit() * 0.5).collect();
                let rho: Vec<f64> = (0..n).map(|_| rng.unit() * 2.0).collect();
                ctrl.set_state(&sigma, &rho).unwrap();
                let desired = Desired::new(&qd, &vd, &ad);
                let out = ctrl.evaluate(&q, &v, desired).unwrap().clone();
                for j in 0..n {
                    let e = q[j] - qd[j];
                    let d = down.terms(j, e, v[j] - vd[j], sigma[j], vd[j], ad[j]);
                    let u = up.terms(j, d.sliding, rho[j]);
                    let per_joint = [
                        (out.xi_tilde[j], e),
                        (out.e_sigma[j], d.window),
                        (out.v_g1[j], d.global),
                        (out.s[j], d.sliding),
                        (out.v_r[j], d.reference_velocity),
                        (out.a_r[j], d.reference_acceleration),
                        (out.sigma_dot[j], d.sigma_rate),
                        (out.e_rho[j], u.window),
                        (out.v_g2[j], u.global),
                        (out.feedback[j], u.feedback),
                        (out.rho_dot[j], u.rho_rate),
                    ];
                    for (k, (batched, single)) in per_joint.iter().enumerate() {
                        assert_eq!(
                            batched.to_bits(),
                            single.to_bits(),
                            "{n} joints, quantity {k}, joint {j}, scale {scale}: {batched} vs {single}"
                        );
                    }
                }
                // The update: per joint advance_ln, then the value from the logarithm.
                let (ls, lr) = (ctrl.sigma_ln().to_vec(), ctrl.rho_ln().to_vec());
                let dt = 1e-3;
                let stepped = ctrl.step(&q, &v, desired, dt).unwrap().clone();
                assert_eq!(
                    bits(&stepped.torque),
                    bits(&out.torque),
                    "same inputs, same bits"
                );
                for j in 0..n {
                    let l =
                        down.windows()[j].advance_ln(out.xi_tilde[j], ls[j], out.e_sigma[j], dt);
                    assert_eq!(ctrl.sigma_ln()[j].to_bits(), l.to_bits());
                    assert_eq!(ctrl.sigma()[j].to_bits(), state_value(l).to_bits());
                    let l = up.windows()[j].advance_ln(out.s[j], lr[j], out.e_rho[j], dt);
                    assert_eq!(ctrl.rho_ln()[j].to_bits(), l.to_bits());
                    assert_eq!(ctrl.rho()[j].to_bits(), state_value(l).to_bits());
                }
                checked += 1;
            }
        }
    }
    checked
}

/// `F.tanh`: the batched saturations are the per-joint calls bit for bit (also on fewer joints
/// than the controller has, and across tanh's branch point).
#[test]
fn batched_saturations_are_the_per_joint_calls() {
    let mut rng = SplitMix(7);
    for (g1, g2) in globals(N) {
        for g in [g1, g2] {
            for scale in [0.01, 0.3, 3.0, 300.0] {
                for len in [0, 1, 2, 3, 4, 5, N] {
                    let x: Vec<f64> = (0..len).map(|_| scale * rng.symmetric()).collect();
                    let (mut v, mut s, mut w) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
                    g.values_and_slopes(&x, &mut v, &mut s);
                    g.values(&x, &mut w);
                    for j in 0..len {
                        let (value, slope) = g.value_and_slope(j, x[j]);
                        let plain: f64 = g.value(j, x[j]);
                        assert_eq!(v[j].to_bits(), value.to_bits());
                        assert_eq!(s[j].to_bits(), slope.to_bits());
                        assert_eq!(w[j].to_bits(), plain.to_bits());
                    }
                }
            }
        }
    }
}

/// `C.law`, `W.window`: where a spread w̄² + w² overflows at one joint, `evaluate` takes the
/// windows' rescaled branch for every joint and is still the per-joint law bit for bit; the
/// lane passes alone would give V = ∞/∞ = NaN there. Each window's spread alone and both:
/// σ and the error of 1e200 (then s ≈ 1e201 too), with ρ as usual or also 1e200; ρ and the
/// velocity error of 1e200 with σ and the error as usual.
#[test]
fn the_windows_rescaled_branch_is_the_per_joint_law() {
    let m = DMatrix::from_fn(N, N, |i, j| if i == j { 2.0 + i as f64 } else { 0.1 });
    let model = ConstantInertia::new(m, vec![0.5; N]).unwrap();
    let gains = spec(N).validate(N).unwrap();
    let mut rng = SplitMix(0x5CA1E);
    for (g1, g2) in globals(N) {
        let down = Downstream::new(&gains, g1.clone()).unwrap();
        let up = Upstream::new(&gains, g2.clone()).unwrap();
        let mut ctrl = UnitingController::new(model.clone(), &gains, g1, g2).unwrap();
        // (what it shows, joint, [error, σ, velocity error, ρ] where not as usual)
        let huge = Some(1e200);
        for (case, joint, [error, state, rate, rho_state]) in [
            ("both spreads", 0, [huge, huge, None, huge]),
            ("σ's spread", 3, [huge, huge, None, None]),
            ("σ's spread", N - 1, [huge, huge, None, None]),
            ("ρ's spread", 2, [None, None, huge, huge]),
            ("ρ's spread", N - 1, [None, None, huge, huge]),
            // Not rare: V_σ = ∞, E_σ = 0, whose partials are 0, not 0·∞.
            ("E = 0 at V = ∞", 1, [Some(1e160), None, None, None]),
        ] {
            let (qd, vd, ad) = (rng.vector(N, 1.0), rng.vector(N, 1.0), rng.vector(N, 2.0));
            let mut q: Vec<f64> = qd.iter().map(|x| x + 0.1 * rng.symmetric()).collect();
            let mut v: Vec<f64> = vd.iter().map(|x| x + 0.1 * rng.symmetric()).collect();
            let mut sigma: Vec<f64> = (0..N).map(|_| rng.unit() * 0.5).collect();
            let mut rho: Vec<f64> = (0..N).map(|_| rng.unit() * 2.0).collect();
            if let Some(e) = error {
                q[joint] = qd[joint] + e;
            }
            if let Some(e) = rate {
                v[joint] = vd[joint] + e;
            }
            sigma[joint] = state.unwrap_or(sigma[joint]);
            rho[joint] = rho_state.unwrap_or(rho[joint]);
            ctrl.set_state(&sigma, &rho).unwrap();
            let out = ctrl
                .evaluate(&q, &v, Desired::new(&qd, &vd, &ad))
                .unwrap()
                .clone();
            for j in 0..N {
                let e = q[j] - qd[j];
                let d = down.terms(j, e, v[j] - vd[j], sigma[j], vd[j], ad[j]);
                let u = up.terms(j, d.sliding, rho[j]);
                for (batched, single) in [
                    (out.e_sigma[j], d.window),
                    (out.a_r[j], d.reference_acceleration),
                    (out.sigma_dot[j], d.sigma_rate),
                    (out.e_rho[j], u.window),
                    (out.feedback[j], u.feedback),
                    (out.rho_dot[j], u.rho_rate),
                ] {
                    assert_eq!(
                        batched.to_bits(),
                        single.to_bits(),
                        "{case} at joint {joint}: joint {j}"
                    );
                }
            }
        }
    }
}
