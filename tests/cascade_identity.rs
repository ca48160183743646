//! The closed loop robot + controller, mapped into cascade coordinates (s, ρ, ξ̃, σ), equals the
//! cascade (10a)–(10d) (obligation `C.closed-loop`; errata `E3.reference-velocity` and
//! `E4.reference-acceleration`: the desired trajectories move, so the printed (7) would break
//! the identity).
//!
//! On random states, gains, global controllers and time-varying desired trajectories: the
//! robot's acceleration v̇ = M⁻¹(u − C v − g) under the controller's torque u; the true ṡ is the
//! derivative of s(ξ̃, ξ̃̇, σ) of (6) along that motion, taken exactly with dual numbers (it does
//! not use the controller's closed-form ξ̈_r); and the cascade's ṡ comes from (10a). The other
//! coordinates: ξ̃̇ = v − v_d against (10c), σ̇ and ρ̇ against (10d) and (10b).
//!
//! The same check shows the closed form of ξ̈_r (`C.reference-acceleration`, with the window's
//! partials `W.partials`) is the exact derivative of ξ̇_r, and that the loop has the cascade
//! form of Theorem 3 (`T3.cascade`), whose maps vanish at the origin (`T3.origin-equilibrium`).
//!
//! Tolerance: 1e-10 relative to the size of the quantities that cancel in ṡ = v̇ − ξ̈_r,
//! max(1, |v̇|, |ξ̈_r|), and to max(1, |x|) for the others.

mod common;

use ava_control::cascade::{Cascade, CascadeState};
use ava_control::desired::Trajectory;
use ava_control::dynamics::TreeModel;
use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::{ConstantInertia, Desired, GainSpec, RobotModel};
use common::*;
use nalgebra::DMatrix;
use num_dual::Dual64;
use proptest::prelude::*;

const TOL: f64 = 1e-10;

#[derive(Debug)]
struct Case {
    q: Vec<f64>,
    v: Vec<f64>,
    sigma: Vec<f64>,
    rho: Vec<f64>,
    t: f64,
}

fn case(n: usize) -> impl Strategy<Value = Case> {
    (
        prop::collection::vec(-3.0f64..3.0, n),
        prop::collection::vec(-5.0f64..5.0, n),
        prop::collection::vec(prop_oneof![Just(0.0), 0.0f64..2.0], n),
        prop::collection::vec(prop_oneof![Just(0.0), 0.0f64..5.0], n),
        0.0f64..10.0,
    )
        .prop_map(|(q, v, sigma, rho, t)| Case {
            q,
            v,
            sigma,
            rho,
            t,
        })
}

fn check_identity<R: RobotModel>(
    model: R,
    spec: &GainSpec,
    g1: &GlobalSpec,
    g2: &GlobalSpec,
    traj: &Trajectory,
    c: &Case,
) -> Result<(), TestCaseError> {
    let n = model.dof();
    let gains = spec.validate(n).unwrap();
    let mut ws = model.workspace();
    let mut mass = DMatrix::zeros(n, n);
    let mut coriolis = DMatrix::zeros(n, n);
    model.mass_matrix(&mut ws, &c.q, &mut mass).unwrap();
    model
        .coriolis_matrix(&mut ws, &c.q, &c.v, &mut coriolis)
        .unwrap();
    let cascade = Cascade::from_gains(
        &gains,
        g1.build(GlobalRole::Downstream, n).unwrap(),
        g2.build(GlobalRole::Upstream, n).unwrap(),
    )
    .unwrap();

    let (mut qd, mut vd, mut ad) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    traj.sample(c.t, &mut qd, &mut vd, &mut ad);
    let mut ctrl = controller(model, &gains, g1, g2);
    ctrl.set_state(&c.sigma, &c.rho).unwrap();
    let out = ctrl
        .evaluate(&c.q, &c.v, Desired::new(&qd, &vd, &ad))
        .unwrap()
        .clone();
    let v_dot = forward_dynamics(ctrl.model(), &mut ws, &c.q, &c.v, &out.torque);

    // The robot + controller vector field in cascade coordinates.
    let down = cascade.downstream();
    let mut s_dot_true = vec![0.0; n];
    for j in 0..n {
        let e = Dual64::new(c.q[j] - qd[j], c.v[j] - vd[j]);
        let e_rate = Dual64::new(c.v[j] - vd[j], v_dot[j] - ad[j]);
        let sigma = Dual64::new(c.sigma[j], out.sigma_dot[j]);
        let s = down.sliding(j, e, e_rate, sigma);
        prop_assert!((s.re - out.s[j]).abs() <= TOL * out.s[j].abs().max(1.0));
        s_dot_true[j] = s.eps;
    }

    // The cascade (10).
    let mut z = CascadeState::zeros(n);
    z.upstream.s.copy_from_slice(&out.s);
    z.upstream.rho.copy_from_slice(&c.rho);
    z.downstream.xi_tilde.copy_from_slice(&out.xi_tilde);
    z.downstream.sigma.copy_from_slice(&c.sigma);
    let mut dz = CascadeState::zeros(n);
    cascade.derivative(&mass, &coriolis, &z, &mut dz).unwrap();

    for j in 0..n {
        let scale = 1f64.max(v_dot[j].abs()).max(out.a_r[j].abs());
        prop_assert!(
            (dz.upstream.s[j] - s_dot_true[j]).abs() <= TOL * scale,
            "s_dot[{j}]: cascade {} robot {} (scale {scale})",
            dz.upstream.s[j],
            s_dot_true[j]
        );
        let e_rate = c.v[j] - vd[j];
        prop_assert!((dz.downstream.xi_tilde[j] - e_rate).abs() <= TOL * e_rate.abs().max(1.0));
        prop_assert!(
            (dz.downstream.sigma[j] - out.sigma_dot[j]).abs()
                <= TOL * out.sigma_dot[j].abs().max(1.0)
        );
        prop_assert!(
            (dz.upstream.rho[j] - out.rho_dot[j]).abs() <= TOL * out.rho_dot[j].abs().max(1.0)
        );
        // The closed form of ξ̈_r is the exact derivative of ξ̇_r = ξ̇ − s: ξ̈_r = v̇ − ṡ.
        let a_r_exact = v_dot[j] - s_dot_true[j];
        prop_assert!(
            (out.a_r[j] - a_r_exact).abs() <= TOL * scale,
            "a_r[{j}] {} vs {}",
            out.a_r[j],
            a_r_exact
        );
    }
    Ok(())
}

/// The shipped URDF robots (Coriolis and gravity of real arms, and a tree: panda's fingers).
fn urdf_robot() -> impl Strategy<Value = TreeModel> {
    prop_oneof![
        Just("panda.urdf"),
        Just("ur5_robot.urdf"),
        Just("double_pendulum.urdf")
    ]
    .prop_map(|f| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/reference")
            .join(f);
        TreeModel::from_urdf_file(path).unwrap()
    })
}

proptest! {
    #![proptest_config(config(384, 0xC45C_ADE2))]

    /// `C.closed-loop` on real arms (C ≠ 0, configuration-dependent M and g), along moving
    /// desired trajectories, where v − v_r = s needs the reference velocity of
    /// `E3.reference-velocity`.
    #[test]
    fn closed_loop_equals_cascade_urdf_robots(
        (model, spec, g1, g2, traj, c) in urdf_robot().prop_flat_map(|m| {
            let n = m.dof();
            (Just(m), gain_spec(n), global_spec(n), global_spec(n), sinusoid(n), case(n))
        })
    ) {
        check_identity::<TreeModel>(model, &spec, &g1, &g2, &traj, &c)?;
    }
}

proptest! {
    #![proptest_config(config(1024, 0xC45C_ADE1))]

    /// `C.closed-loop` on constant-inertia plants (C = 0) with condition numbers up to 1e3; the
    /// controller's closed-form ξ̈_r against the exact derivative of ξ̇_r
    /// (`C.reference-acceleration`, with the window's partials `W.partials`, and carrying ξ̈_d
    /// with coefficient one along moving targets: `E4.reference-acceleration`); the loop in the
    /// cascade form of Theorem 3, the downstream driven by s alone (`T3.cascade`).
    #[test]
    fn closed_loop_equals_cascade_constant_inertia(
        (model, spec, g1, g2, traj, c) in (1usize..=7).prop_flat_map(|n| (
            constant_inertia(n, 1e3), gain_spec(n), global_spec(n), global_spec(n), sinusoid(n), case(n)))
    ) {
        check_identity::<ConstantInertia>(model, &spec, &g1, &g2, &traj, &c)?;
    }
}

/// `T3.origin-equilibrium`: the maps of Theorem 3 vanish at the origin (Appendix I): on the
/// target with zero windows, s = 0, the cascade (10) has zero derivative, the feedback v is 0 and
/// the torque is the model's feedforward M ξ̈_d + C ξ̇_d + g, for every global controller.
#[test]
fn the_origin_is_an_equilibrium() {
    let n = 3;
    let gains = example_spec().validate(n).unwrap();
    let mass = DMatrix::from_row_slice(3, 3, &[2.0, 0.3, 0.1, 0.3, 1.5, -0.2, 0.1, -0.2, 0.8]);
    let globals = [
        GlobalSpec::Tanh {
            bound: 1.0.into(),
            gain: 2.0.into(),
        },
        GlobalSpec::Linear { gain: 0.5.into() },
    ];
    for g in &globals {
        let cascade = Cascade::from_gains(
            &gains,
            g.build(GlobalRole::Downstream, n).unwrap(),
            g.build(GlobalRole::Upstream, n).unwrap(),
        )
        .unwrap();
        let z = CascadeState::zeros(n);
        let mut dz = CascadeState::zeros(n);
        dz.upstream.s.fill(1.0);
        let coriolis =
            DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -1.0, 0.0, 2.0, 0.5, 0.0, 0.0]);
        cascade.derivative(&mass, &coriolis, &z, &mut dz).unwrap();
        for x in dz
            .upstream
            .s
            .iter()
            .chain(&dz.upstream.rho)
            .chain(&dz.downstream.xi_tilde)
            .chain(&dz.downstream.sigma)
        {
            assert_eq!(*x, 0.0);
        }

        let model = ConstantInertia::new(mass.clone(), vec![0.5, -1.2, 3.0]).unwrap();
        let mut ctrl = controller(model, &gains, g, g);
        ctrl.set_state(&[0.0; 3], &[0.0; 3]).unwrap();
        let (q_d, v_d, a_d) = ([0.2, -0.4, 1.0], [0.3, 0.0, -1.0], [1.0, 2.0, -0.5]);
        let out = ctrl
            .evaluate(&q_d, &v_d, Desired::new(&q_d, &v_d, &a_d))
            .unwrap();
        for j in 0..n {
            assert_eq!((out.s[j], out.feedback[j]), (0.0, 0.0));
            assert_eq!((out.sigma_dot[j], out.rho_dot[j]), (0.0, 0.0));
            let feedforward =
                (0..n).map(|k| mass[(j, k)] * a_d[k]).sum::<f64>() + [0.5, -1.2, 3.0][j];
            assert!((out.torque[j] - feedforward).abs() <= 1e-12);
        }
    }
}

/// `Downstream::drift_sigma_slope` (the σ̇ coefficient of ξ̈_r, which the sampled decrease
/// check of `C.sampled-loop` charges for a frozen σ̇) is ∂w/∂σ of the drift w(ξ̃, σ) of (6),
/// taken here with dual numbers in σ, at errors inside and outside the window and with both
/// global controllers (`C.reference-acceleration`).
#[test]
fn the_drift_sigma_slope_is_the_partial_of_the_drift() {
    let n = 2;
    let gains = example_spec().validate(n).unwrap();
    for g in [
        GlobalSpec::Tanh {
            bound: 1.0.into(),
            gain: 2.0.into(),
        },
        GlobalSpec::Linear { gain: 0.5.into() },
        GlobalSpec::None,
    ] {
        let down =
            ava_control::Downstream::new(&gains, g.build(GlobalRole::Downstream, n).unwrap())
                .unwrap();
        for (error, sigma) in [(0.3, 0.2), (-1.5, 0.05), (4.0, 1.0), (0.0, 0.7)] {
            for joint in 0..n {
                let dual = down.drift(joint, Dual64::from(error), Dual64::new(sigma, 1.0));
                let slope = down.drift_sigma_slope(joint, error, sigma);
                assert!(
                    (slope - dual.eps).abs() <= 1e-12 * (1.0 + dual.eps.abs()),
                    "{g:?} at (ξ̃, σ) = ({error}, {sigma}), joint {joint}: {slope} vs {}",
                    dual.eps
                );
            }
        }
    }
}
