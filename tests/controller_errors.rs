//! Bad input gets a typed error naming the input and the joint, and a failed call leaves the
//! controller's state (σ, ρ) exactly as it was (obligation `C.checked-door`).

mod common;

use ava_control::controller::MAX_TIME_STEP;
use ava_control::error::{Input, StateError};
use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::{
    ConstantInertia, ControlError, Desired, GainSpec, Global, Parameter, UnitingController,
};
use nalgebra::DMatrix;
use proptest::prelude::*;

fn controller(linear_gain: f64) -> UnitingController<ConstantInertia, Global, Global> {
    let n = 3;
    let model = ConstantInertia::new(DMatrix::identity(n, n) * 2.0, vec![0.1, 0.2, 0.3]).unwrap();
    let spec = common::example_spec();
    let g1 = GlobalSpec::Linear {
        gain: linear_gain.into(),
    }
    .build(GlobalRole::Downstream, n)
    .unwrap();
    let g2 = GlobalSpec::Tanh {
        bound: 5.0.into(),
        gain: 3.0.into(),
    }
    .build(GlobalRole::Upstream, n)
    .unwrap();
    let mut c = UnitingController::new(model, &spec.validate(n).unwrap(), g1, g2).unwrap();
    c.set_state(&[0.3, 0.0, 1.0], &[0.2, 0.4, 0.0]).unwrap();
    c
}

fn state_bits(c: &UnitingController<ConstantInertia, Global, Global>) -> Vec<u64> {
    c.sigma()
        .iter()
        .chain(c.rho())
        .chain(c.sigma_ln())
        .chain(c.rho_ln())
        .map(|x| x.to_bits())
        .collect()
}

/// `C.checked-door`: each input of the wrong length or not finite is named with its joint,
/// and the state is kept. Also `M.joint-space`: the controller's ξ is the model's joint
/// coordinates, one entry per degree of freedom; a state of another length is refused.
#[test]
fn wrong_length_and_non_finite_inputs_are_named() {
    let mut c = controller(1.0);
    let before = state_bits(&c);
    let ok = [0.1, 0.2, 0.3];
    let short = [0.1, 0.2];
    let nan = [0.0, f64::NAN, 0.0];
    let cases: Vec<(Input, [&[f64]; 5])> = vec![
        (Input::Position, [&short, &ok, &ok, &ok, &ok]),
        (Input::Velocity, [&ok, &short, &ok, &ok, &ok]),
        (Input::DesiredPosition, [&ok, &ok, &short, &ok, &ok]),
        (Input::DesiredVelocity, [&ok, &ok, &ok, &short, &ok]),
        (Input::DesiredAcceleration, [&ok, &ok, &ok, &ok, &short]),
    ];
    for (input, [q, v, qd, vd, ad]) in cases {
        let err = c.step(q, v, Desired::new(qd, vd, ad), 1e-3).unwrap_err();
        assert_eq!(
            err,
            ControlError::State(StateError::WrongLength {
                input,
                expected: 3,
                found: 2
            })
        );
        assert_eq!(state_bits(&c), before);
    }
    let err = c
        .step(&ok, &nan, Desired::new(&ok, &ok, &ok), 1e-3)
        .unwrap_err();
    assert!(matches!(
        err,
        ControlError::State(StateError::NonFinite {
            input: Input::Velocity,
            joint: 1,
            ..
        })
    ));
    let err = c
        .evaluate(&ok, &ok, Desired::new(&ok, &ok, &[0.0, 0.0, f64::INFINITY]))
        .unwrap_err();
    assert!(err.to_string().contains("a_d at joint 2"), "{err}");
    for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let err = c
            .step(&ok, &ok, Desired::new(&ok, &ok, &ok), dt)
            .unwrap_err();
        assert!(matches!(
            err,
            ControlError::State(StateError::OutOfDomain {
                input: Input::TimeStep,
                ..
            })
        ));
    }
    // A period beyond MAX_TIME_STEP is a pause, refused with the limit named (`W.update`).
    for dt in [MAX_TIME_STEP * (1.0 + f64::EPSILON), 100.0, 1e300] {
        let err = c
            .step(&ok, &ok, Desired::new(&ok, &ok, &ok), dt)
            .unwrap_err();
        assert_eq!(
            err,
            ControlError::State(StateError::ExceedsLimit {
                input: Input::TimeStep,
                value: dt,
                limit: MAX_TIME_STEP,
            })
        );
    }
    assert_eq!(state_bits(&c), before);
    assert!(
        c.step(&ok, &ok, Desired::new(&ok, &ok, &ok), MAX_TIME_STEP)
            .is_ok()
    );
}

/// `C.checked-door`: a torque that overflows is an error naming the joint, not a NaN, and the
/// state is kept.
#[test]
fn overflow_is_an_error_not_a_nan_torque() {
    // v_g1 = −1e10·ξ̃ overflows at ξ̃ = 1e300.
    let mut c = controller(1e10);
    let before = state_bits(&c);
    let err = c
        .step(
            &[1e300, 0.0, 0.0],
            &[0.0; 3],
            Desired::new(&[0.0; 3], &[0.0; 3], &[0.0; 3]),
            1e-3,
        )
        .unwrap_err();
    assert!(
        matches!(err, ControlError::NonFiniteOutput { joint: 0, .. }),
        "{err:?}"
    );
    assert_eq!(state_bits(&c), before);
}

/// `C.checked-door`: a negative, non-finite or wrong-length initial window is refused, naming
/// the parameter and joint, and the old state is kept.
#[test]
fn set_state_refuses_bad_windows_and_keeps_the_old_state() {
    let mut c = controller(1.0);
    let before = state_bits(&c);
    let err = c.set_state(&[0.0, -1.0, 0.0], &[0.0; 3]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "sigma0 (initial sigma) at joint 1 is -1, the hypothesis sigma0 >= 0 fails"
    );
    assert!(c.set_state(&[0.0; 3], &[0.0, 0.0, f64::NAN]).is_err());
    assert!(matches!(
        c.set_state(&[0.0; 2], &[0.0; 3]),
        Err(ControlError::Param(ava_control::ParamError::WrongLength {
            parameter: Parameter::InitialSigma,
            ..
        }))
    ));
    assert_eq!(state_bits(&c), before);
    // By logarithms (`W.update`): NaN or a value beyond f64 refused, the joint named, the state
    // kept; −∞ (σ = 0) and states far below the smallest f64 accepted and held exactly.
    let err = c
        .set_ln_state(&[0.0, 0.0, 0.0], &[0.0, f64::NAN, 0.0])
        .unwrap_err();
    assert!(matches!(
        err,
        ControlError::Param(ava_control::ParamError::NotFinite {
            parameter: Parameter::InitialRho,
            joint: 1,
            ..
        })
    ));
    assert!(c.set_ln_state(&[0.0, 710.0, 0.0], &[0.0; 3]).is_err());
    assert!(c.set_ln_state(&[0.0; 2], &[0.0; 3]).is_err());
    assert_eq!(state_bits(&c), before);
    c.set_ln_state(&[-5000.0, f64::NEG_INFINITY, 0.5], &[0.0; 3])
        .unwrap();
    assert_eq!(c.sigma_ln(), &[-5000.0, f64::NEG_INFINITY, 0.5]);
    assert_eq!(c.sigma()[..2], [0.0, 0.0]);
    assert_eq!(c.sigma()[2], 0.5f64.exp());
    // set_state keeps the values exactly and their logarithms beside them.
    c.set_state(&[0.3, 0.0, 1e-310], &[0.2, 0.4, 0.0]).unwrap();
    assert_eq!(c.sigma(), &[0.3, 0.0, 1e-310]);
    assert_eq!(c.sigma_ln()[1], f64::NEG_INFINITY);
    assert_eq!(c.sigma_ln()[2], 1e-310f64.ln());
}

#[test]
fn dof_mismatch_is_refused() {
    let model = ConstantInertia::new(DMatrix::identity(2, 2), vec![0.0; 2]).unwrap();
    let spec = GainSpec {
        k1: 1.0.into(),
        k2: 2.0.into(),
        k3: 1.0.into(),
        h1: 1.0.into(),
        h2: 2.0.into(),
        h3: 1.0.into(),
        sigma_bar: 1.0.into(),
        rho_bar: 1.0.into(),
    };
    let g3 = GlobalSpec::Linear { gain: 1.0.into() }
        .build(GlobalRole::Downstream, 3)
        .unwrap();
    let g2 = GlobalSpec::Linear { gain: 1.0.into() }
        .build(GlobalRole::Upstream, 2)
        .unwrap();
    let err = UnitingController::new(
        model.clone(),
        &spec.validate(3).unwrap(),
        g2.clone(),
        g2.clone(),
    )
    .err()
    .unwrap();
    assert_eq!(
        err,
        ControlError::DofMismatch(ava_control::error::DofMismatch {
            what: "gains",
            expected: 2,
            found: 3
        })
    );
    let err = UnitingController::new(model, &spec.validate(2).unwrap(), g3, g2)
        .err()
        .unwrap();
    assert!(
        err.to_string()
            .contains("downstream global controller has 3"),
        "{err}"
    );
}

proptest! {
    #![proptest_config(common::config(2048, 0xBAD1))]

    /// `C.checked-door`: no input reachable from the API panics or returns a non-finite torque:
    /// every call either succeeds with finite outputs, or fails and leaves (σ, ρ) unchanged.
    #[test]
    fn any_finite_or_not_input_is_handled(
        q in prop::collection::vec(prop_oneof![-1e3f64..1e3, Just(f64::NAN), Just(1e300), Just(-1e300), Just(f64::INFINITY)], 3),
        v in prop::collection::vec(prop_oneof![-1e3f64..1e3, Just(1e300)], 3),
        dt in prop_oneof![1e-6f64..1.0, Just(1e300), Just(0.0)],
    ) {
        let mut c = controller(1.0);
        let before = state_bits(&c);
        let zeros = [0.0; 3];
        match c.step(&q, &v, Desired::new(&zeros, &zeros, &zeros), dt) {
            Ok(out) => {
                prop_assert!(out.torque.iter().all(|x| x.is_finite()));
                prop_assert!(c.sigma().iter().chain(c.rho()).all(|x| x.is_finite() && *x >= 0.0));
            }
            Err(_) => prop_assert_eq!(state_bits(&c), before),
        }
    }
}

/// `C.checked-door`: an overflow is named by the first quantity it reaches, in the order of
/// the law (ξ̇_r, then ξ̈_r before the model; then u), with its joint, and the state is kept.
/// ξ̃ = 1e300 overflows the linear v_g1 = −1e10·ξ̃ in ξ̇_r; ξ̃̇ = 1e308 overflows ξ̈_r ≈ −K1·ξ̃̇
/// alone; ξ̃̇ = 1.5e307 leaves ξ̈_r ≈ −1.5e308 finite and overflows u = 2·ξ̈_r + ….
#[test]
fn an_overflow_names_the_quantity_it_reaches_first() {
    let zero = [0.0; 3];
    for (q, v, quantity, joint) in [
        ([1e300, 0.0, 0.0], zero, Input::ReferenceVelocity, 0),
        (zero, [0.0, 1e308, 0.0], Input::ReferenceAcceleration, 1),
        (zero, [0.0, 0.0, 1.5e307], Input::Torque, 2),
    ] {
        let mut c = controller(1e10);
        let before = state_bits(&c);
        let err = c
            .step(&q, &v, Desired::new(&zero, &zero, &zero), 1e-3)
            .unwrap_err();
        assert_eq!(
            err,
            ControlError::NonFiniteOutput { quantity, joint },
            "{q:?}, {v:?}"
        );
        assert_eq!(state_bits(&c), before);
    }
}
