//! The closed loop's vector field on a tree model (the ur5), against independent computations:
//! the plant is the robot (4), solved by ABA instead of the loop's M, C, g and kept Cholesky
//! factor; the kept factor follows M from state to state (a fresh loop gives the same bits);
//! a wrong law of the catalogue sees the integrated state's σ, ρ clamped at 0. The last two
//! no check pins: a stale factor on a tree, or a wrong law fed the wrong window state, still
//! gives the verdicts the suites test (issue 11's mutation run, stage 2, and its review).

mod common;

use ava_control::UnitingController;
use ava_control::desired::{Desired, Trajectory};
use ava_control::dynamics::TreeModel;
use ava_control::global::GlobalSpec;
use ava_control::model::RobotModel;
use ava_control::rng::SplitMix;
use ava_control::verification::{ClosedLoop, Law};
use differential_equations::prelude::ODE;

fn ur5() -> TreeModel {
    TreeModel::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/reference/ur5_robot.urdf"
    ))
    .unwrap()
}

fn claimed() -> UnitingController<TreeModel, ava_control::Global, ava_control::Global> {
    let gains = common::example_spec().validate(6).unwrap();
    let g = |bound: f64, gain: f64| GlobalSpec::Tanh {
        bound: bound.into(),
        gain: gain.into(),
    };
    common::controller(ur5(), &gains, &g(1.0, 2.0), &g(40.0, 30.0))
}

fn trajectory() -> Trajectory {
    Trajectory::Sinusoid {
        center: vec![0.0, -1.0, 1.0, -1.5, -1.5, 0.0],
        amplitude: vec![0.4, 0.3, 0.3, 0.4, 0.4, 0.5],
        frequency: vec![0.2, 0.25, 0.3, 0.35, 0.4, 0.5],
        phase: None,
    }
}

/// A state y = [ξ, ξ̇, σ, ρ, ∫|s|] away from the trajectory, the window states positive.
fn state(rng: &mut SplitMix) -> Vec<f64> {
    let n = 6;
    let mut y = vec![0.0; 5 * n];
    for (k, x) in y[..4 * n].iter_mut().enumerate() {
        *x = match k / n {
            0 => 3.0 * rng.symmetric(),
            1 => 2.0 * rng.symmetric(),
            _ => 0.05 + rng.unit(),
        };
    }
    y
}

fn field<L: ODE<f64, Vec<f64>>>(ode: &L, t: f64, y: &[f64]) -> Vec<f64> {
    let mut dydt = vec![0.0; y.len()];
    ode.diff(t, &y.to_vec(), &mut dydt);
    dydt
}

/// The plant of the checks: ξ̈ of the loop's field is the robot's forward dynamics under
/// the law's torque, by ABA (no M, C or g assembled), to 1e-10 of its size; ξ̇ is the state's
/// velocity, σ̇, ρ̇ the law's, the last slots |s|. Flags a plant with C ξ̇ or g mis-signed or
/// mis-multiplied, or a solve by a stale factor.
#[test]
fn the_plant_is_the_robot_solved_by_aba() {
    let closed = ClosedLoop::new(claimed(), trajectory());
    let model = ur5();
    let mut ws = model.workspace();
    let mut rng = SplitMix(0xc105ed);
    let n = 6;
    for k in 0..40 {
        let (t, y) = (0.1 * k as f64, state(&mut rng));
        let dydt = field(&closed, t, &y);
        let out = closed.law_output(t, &y).unwrap();
        let mut a = vec![0.0; n];
        model
            .forward_dynamics(&mut ws, &y[..n], &y[n..2 * n], &out.torque, &mut a)
            .unwrap();
        let scale = a.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        for i in 0..n {
            assert_eq!(dydt[i], y[n + i], "ξ̇ {i}");
            assert!(
                (dydt[n + i] - a[i]).abs() <= 1e-10 * scale,
                "state {k}, joint {i}: ξ̈ {} against ABA's {}",
                dydt[n + i],
                a[i]
            );
            assert_eq!(dydt[2 * n + i], out.sigma_dot[i], "σ̇ {i}");
            assert_eq!(dydt[3 * n + i], out.rho_dot[i], "ρ̇ {i}");
            assert_eq!(dydt[4 * n + i], out.s[i].abs(), "|s| {i}");
        }
    }
}

/// The kept Cholesky factor of M is refreshed whenever M changes: a loop that has visited
/// other states gives, at each state, the field of a loop built fresh for it, bit for bit
/// (and so does the same state visited twice).
#[test]
fn the_kept_factor_follows_m_from_state_to_state() {
    let visited = ClosedLoop::new(claimed(), trajectory());
    let mut rng = SplitMix(0xfac7);
    let states: Vec<Vec<f64>> = (0..12).map(|_| state(&mut rng)).collect();
    for (k, y) in states.iter().chain(states.iter().rev()).enumerate() {
        let t = 0.05 * k as f64;
        let fresh = ClosedLoop::new(claimed(), trajectory());
        let (a, b) = (field(&visited, t, y), field(&fresh, t, y));
        assert!(
            a.iter().zip(&b).all(|(x, z)| x.to_bits() == z.to_bits()),
            "visit {k}: {a:?} against a fresh loop's {b:?}"
        );
    }
}

/// The harness of the fault catalogue: the law that drives the plant is given the integrated state's
/// σ, ρ clamped at 0 and the trajectory's sample at t; `law_output` and `law_output_into` are
/// that law's output, bit for bit, whatever the previous call.
#[test]
fn a_wrong_law_sees_the_states_windows_clamped_at_zero() {
    let n = 6;
    // The claimed controller itself as the "other" law, so that its output can be computed
    // independently with `evaluate_at`.
    let closed = ClosedLoop::with_law(claimed(), Box::new(claimed()), trajectory());
    assert!(closed.has_law());
    let mut reference = claimed();
    let mut rng = SplitMix(0x1a3);
    let mut into = closed.law_output(0.0, &state(&mut rng)).unwrap();
    for k in 0..20 {
        let t = 0.3 * k as f64;
        let mut y = state(&mut rng);
        // Integrator rounding can leave a window state just below 0.
        y[2 * n + k % n] = -1e-12;
        y[3 * n + (k + 1) % n] = -3e-9;
        let clamped: Vec<f64> = y[2 * n..4 * n].iter().map(|x| x.max(0.0)).collect();
        let (mut qd, mut vd, mut ad) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        trajectory().sample(t, &mut qd, &mut vd, &mut ad);
        let expected = Law::output(
            &mut reference,
            &y[..n],
            &y[n..2 * n],
            &clamped[..n],
            &clamped[n..],
            Desired::new(&qd, &vd, &ad),
        )
        .unwrap()
        .clone();
        let got = closed.law_output(t, &y).unwrap();
        closed.law_output_into(t, &y, &mut into).unwrap();
        for (what, a, b) in [
            ("torque", &got.torque, &expected.torque),
            ("sigma_dot", &got.sigma_dot, &expected.sigma_dot),
            ("rho_dot", &got.rho_dot, &expected.rho_dot),
            ("s", &got.s, &expected.s),
            ("torque (into)", &into.torque, &expected.torque),
            ("rho_dot (into)", &into.rho_dot, &expected.rho_dot),
        ] {
            assert!(
                a.iter()
                    .zip(b.iter())
                    .all(|(x, z)| x.to_bits() == z.to_bits()),
                "call {k}, {what}: {a:?} against {b:?}"
            );
        }
    }
}
