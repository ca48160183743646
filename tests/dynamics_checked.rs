//! The checked entry points of the tree model: typed `StateError`s for bad inputs.

use ava_control::dynamics::TreeModel;

/// The checked entry points refuse wrong lengths, non-finite entries and a workspace made for
/// another model, with a [`StateError`](ava_control::error::StateError) naming the input and
/// the joint, and leave the outputs alone.
#[test]
fn checked_entry_points_refuse_bad_states() {
    use ava_control::error::{Input, StateError};
    use ava_control::model::RobotModel;
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/reference/ur5_robot.urdf"
    );
    let model = TreeModel::from_urdf_file(path).unwrap();
    let n = model.dof();
    let mut ws = model.workspace();
    let ok = vec![0.1; n];
    let mut bad = ok.clone();
    bad[4] = f64::NAN;
    let mut out = vec![7.0; n];
    let err = model
        .passivity_torque(&mut ws, &ok, &ok, &bad, &ok, &mut out)
        .unwrap_err();
    assert!(matches!(
        err,
        StateError::NonFinite {
            input: Input::ReferenceVelocity,
            joint: 4,
            ..
        }
    ));
    assert_eq!(out, vec![7.0; n], "a refused call leaves the output alone");
    let err = model
        .inverse_dynamics(&mut ws, &ok[..5], &ok, &ok, &mut out)
        .unwrap_err();
    assert_eq!(
        err,
        StateError::WrongLength {
            input: Input::Position,
            expected: n,
            found: 5
        }
    );
    let err = model
        .forward_dynamics(&mut ws, &ok, &ok, &bad, &mut out)
        .unwrap_err();
    assert!(matches!(
        err,
        StateError::NonFinite {
            input: Input::Torque,
            joint: 4,
            ..
        }
    ));
    let mut small = nalgebra::DMatrix::zeros(n, n - 1);
    assert!(model.mass_matrix(&mut ws, &ok, &mut small).is_err());
    assert!(
        model
            .coriolis_matrix(&mut ws, &ok, &bad, &mut small)
            .is_err()
    );
    let mut g = vec![0.0; n + 1];
    assert!(model.gravity(&mut ws, &ok, &mut g).is_err());
    // A workspace for another model.
    let mut foreign = ava_control::dynamics::TreeWorkspace::<f64>::new(2);
    let err = model
        .passivity_torque(&mut foreign, &ok, &ok, &ok, &ok, &mut out)
        .unwrap_err();
    assert!(matches!(
        err,
        StateError::WrongLength {
            input: Input::Output,
            ..
        }
    ));
}

/// `M.spd` at construction: a joint that moves nothing, and two coaxial joints at one origin
/// moving one body (every diagonal of M positive, M singular), are both refused.
#[test]
fn builder_refuses_singular_mass_matrices() {
    use ava_control::dynamics::{JointKind, JointSpec, ModelError, TreeBuilder};
    use nalgebra::{Matrix3, Vector3};
    let massless = |name: &str, parent| {
        let mut j = JointSpec::new(name, JointKind::Revolute, parent);
        j.mass = 0.0;
        j.inertia_com = Matrix3::zeros();
        j
    };
    let mut b = TreeBuilder::new("dead end");
    let first = b
        .add_joint(JointSpec::new("first", JointKind::Revolute, None))
        .unwrap();
    b.add_joint(massless("idle", Some(first))).unwrap();
    assert_eq!(
        b.build().unwrap_err(),
        ModelError::NoInertia {
            joint: "idle".into()
        }
    );

    let mut b = TreeBuilder::new("coaxial");
    let outer = b.add_joint(massless("outer", None)).unwrap();
    let mut inner = JointSpec::new("inner", JointKind::Revolute, Some(outer));
    inner.com = Vector3::new(0.3, 0.0, 0.0);
    inner.inertia_com = Matrix3::zeros();
    b.add_joint(inner).unwrap();
    let err = b.build().unwrap_err();
    assert_eq!(err, ModelError::SingularInertia);
    assert!(err.to_string().contains("singular"), "{err}");
}
