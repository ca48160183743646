//! Every refused URDF gives its typed error, naming the joint or link at fault; and the
//! accepted features (continuous joints, unnormalized axes, fixed-joint merging, massless
//! links, limits) load as documented.

use ava_control::dynamics::{JointKind, TreeModel, UrdfError};

const GOOD_INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{GOOD_INERTIAL}</link>"#)
}

fn link_with(name: &str, mass: &str, inertia: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="0 0 0"/><mass value="{mass}"/>
        <inertia {inertia}/></inertial></link>"#
    )
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
        <origin xyz="0 0 0.2" rpy="0 0 0"/>{extra}</joint>"#
    )
}

fn robot(body: &[String]) -> String {
    format!(
        r#"<?xml version="1.0"?><robot name="test">{}</robot>"#,
        body.concat()
    )
}

fn load(body: &[String]) -> Result<TreeModel, UrdfError> {
    TreeModel::from_urdf_str(&robot(body))
}

fn axis(xyz: &str) -> String {
    format!(r#"<axis xyz="{xyz}"/>"#)
}

#[test]
fn unknown_joint_type_names_the_joint() {
    let err = load(&[link("a"), link("b"), joint("j1", "weird", "a", "b", "")]).unwrap_err();
    assert_eq!(
        err,
        UrdfError::UnsupportedJoint {
            joint: "j1".into(),
            kind: "weird".into()
        }
    );
}

/// The scan that names an unknown joint type (urdf-rs refuses the file without saying which
/// joint) reads attributes as XML does: in single quotes too, only whole attribute names
/// (`subtype` is not `type`), and it skips comments, also a malformed `<!-->` at the very
/// start, without panicking.
#[test]
fn unknown_joint_type_is_found_past_comments_quotes_and_lookalike_attributes() {
    let lookalike = r#"<joint name="j0" subtype="odd" type="revolute"><parent link="a"/>
        <child link="b"/></joint>"#;
    let single_quoted = r#"<!-- <joint name="hidden" type="bogus"> --><joint name='j1'
        type='weird'><parent link="b"/><child link="c"/></joint>"#;
    let text = format!(
        "<!-->{}",
        robot(&[
            link("a"),
            link("b"),
            link("c"),
            lookalike.to_string(),
            single_quoted.to_string(),
        ])
    );
    assert_eq!(
        TreeModel::from_urdf_str(&text).unwrap_err(),
        UrdfError::UnsupportedJoint {
            joint: "j1".into(),
            kind: "weird".into()
        }
    );
}

#[test]
fn floating_and_planar_joints_are_refused() {
    for kind in ["floating", "planar"] {
        let err = load(&[link("a"), link("b"), joint("free", kind, "a", "b", "")]).unwrap_err();
        assert_eq!(
            err,
            UrdfError::UnsupportedJoint {
                joint: "free".into(),
                kind: kind.into()
            },
            "{kind}"
        );
    }
}

#[test]
fn link_with_two_parents_names_link_and_joints() {
    let err = load(&[
        link("a"),
        link("b"),
        link("c"),
        joint("j1", "revolute", "a", "b", ""),
        joint("j2", "revolute", "b", "c", ""),
        joint("j3", "revolute", "a", "c", ""),
    ])
    .unwrap_err();
    assert_eq!(
        err,
        UrdfError::LinkWithTwoParents {
            link: "c".into(),
            first: "j2".into(),
            second: "j3".into()
        }
    );
}

#[test]
fn closed_loop_is_refused() {
    // A root a → b, and a cycle x → y → x unreachable from it.
    let err = load(&[
        link("a"),
        link("b"),
        link("x"),
        link("y"),
        joint("j1", "revolute", "a", "b", ""),
        joint("jx", "revolute", "x", "y", ""),
        joint("jy", "revolute", "y", "x", ""),
    ])
    .unwrap_err();
    assert!(
        matches!(&err, UrdfError::Loop { link } if link == "x" || link == "y"),
        "{err:?}"
    );
    // Every link has a parent: no root at all.
    let err = load(&[
        link("x"),
        link("y"),
        joint("jx", "revolute", "x", "y", ""),
        joint("jy", "revolute", "y", "x", ""),
    ])
    .unwrap_err();
    assert!(matches!(err, UrdfError::Loop { .. }), "{err:?}");
}

#[test]
fn missing_parent_or_child_link_is_named() {
    let err = load(&[link("a"), joint("j1", "revolute", "ghost", "a", "")]).unwrap_err();
    assert_eq!(
        err,
        UrdfError::MissingLink {
            joint: "j1".into(),
            link: "ghost".into()
        }
    );
    let err = load(&[link("a"), joint("j1", "revolute", "a", "nowhere", "")]).unwrap_err();
    assert_eq!(
        err,
        UrdfError::MissingLink {
            joint: "j1".into(),
            link: "nowhere".into()
        }
    );
}

#[test]
fn zero_axis_names_the_joint() {
    let err = load(&[
        link("a"),
        link("b"),
        joint("j1", "prismatic", "a", "b", &axis("0 0 0")),
    ])
    .unwrap_err();
    assert_eq!(err, UrdfError::ZeroAxis { joint: "j1".into() });
}

#[test]
fn negative_mass_names_the_link() {
    let inertia = r#"ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01""#;
    let err = load(&[
        link("a"),
        link_with("heavy", "-1", inertia),
        joint("j1", "revolute", "a", "heavy", ""),
    ])
    .unwrap_err();
    assert_eq!(
        err,
        UrdfError::NegativeMass {
            link: "heavy".into(),
            mass: -1.0
        }
    );
}

#[test]
fn inertia_not_positive_semidefinite_names_the_link() {
    // Positive diagonal, but eigenvalues (−1, 1, 3).
    let inertia = r#"ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1""#;
    let err = load(&[
        link("a"),
        link_with("odd", "1", inertia),
        joint("j1", "revolute", "a", "odd", ""),
    ])
    .unwrap_err();
    match err {
        UrdfError::InertiaNotPositiveSemidefinite { link, min_moment } => {
            assert_eq!(link, "odd");
            assert!((min_moment + 1.0).abs() < 1e-12, "{min_moment}");
        }
        other => panic!("{other:?}"),
    }
}

/// The two inertia checks allow 1e-12·(1 + |trace|) of rounding, and the limits themselves: a
/// thin rod (moments 0, 15, 15: the triangle inequality with equality), a slightly negative
/// moment on a small body, and a moment of exactly −tolerance or a largest moment exactly at
/// the sum plus tolerance (fixed points of the tolerance's own formula; the eigenvalues of a
/// diagonal tensor are its entries, exactly) all load; beyond them, they are refused.
#[test]
fn inertia_checks_allow_rounding_and_the_limits() {
    let diagonal = |d: [f64; 3]| {
        format!(
            r#"ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}""#,
            d[0], d[1], d[2]
        )
    };
    let load_diagonal = |d: [f64; 3]| {
        load(&[
            link("a"),
            link_with("b", "1", &diagonal(d)),
            joint("j1", "revolute", "a", "b", &axis("0 0 1")),
        ])
    };
    let tolerance = |d: [f64; 3]| 1e-12 * (1.0 + (d[0] + d[1] + d[2]).abs());
    assert!(load_diagonal([0.0, 15.0, 15.0]).is_ok(), "thin rod");
    assert!(load_diagonal([-1e-13, 1e-3, 1e-3]).is_ok(), "small body");
    assert!(matches!(
        load_diagonal([-1e-11, 1e-3, 1e-3]),
        Err(UrdfError::InertiaNotPositiveSemidefinite { .. })
    ));
    // A smallest moment of exactly −tolerance.
    let mut t = 3e-12;
    for _ in 0..10 {
        t = tolerance([-t, 1.0, 1.0]);
    }
    assert_eq!(t, tolerance([-t, 1.0, 1.0]));
    assert!(load_diagonal([-t, 1.0, 1.0]).is_ok(), "moment -{t}");
    assert!(load_diagonal([-2.0 * t, 1.0, 1.0]).is_err());
    // A largest moment of exactly 1 + 1 + tolerance.
    let mut c = 2.0;
    for _ in 0..10 {
        c = 2.0 + tolerance([1.0, 1.0, c]);
    }
    assert_eq!(c, 1.0 + 1.0 + tolerance([1.0, 1.0, c]));
    assert!(c > 2.0);
    assert!(load_diagonal([1.0, 1.0, c]).is_ok(), "largest moment {c}");
    assert!(matches!(
        load_diagonal([1.0, 1.0, 2.0 + 1e-9]),
        Err(UrdfError::InertiaTriangleInequality { .. })
    ));
}

#[test]
fn inertia_violating_triangle_inequality_names_the_link() {
    let inertia = r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.5""#;
    let err = load(&[
        link("a"),
        link_with("flat", "1", inertia),
        joint("j1", "revolute", "a", "flat", ""),
    ])
    .unwrap_err();
    assert_eq!(
        err,
        UrdfError::InertiaTriangleInequality {
            link: "flat".into(),
            moments: [0.1, 0.1, 0.5]
        }
    );
}

#[test]
fn non_finite_numbers_name_the_element() {
    let inertia = r#"ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01""#;
    let err = load(&[
        link("a"),
        link_with("b", "inf", inertia),
        joint("j1", "revolute", "a", "b", ""),
    ])
    .unwrap_err();
    assert_eq!(
        err,
        UrdfError::NonFinite {
            element: "b".into(),
            what: "mass"
        }
    );
    let bad_inertia = r#"ixx="NaN" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01""#;
    let err = load(&[
        link("a"),
        link_with("b", "1", bad_inertia),
        joint("j1", "revolute", "a", "b", ""),
    ])
    .unwrap_err();
    assert_eq!(
        err,
        UrdfError::NonFinite {
            element: "b".into(),
            what: "inertia"
        }
    );
    let err = load(&[
        link("a"),
        link("b"),
        joint("j1", "revolute", "a", "b", &axis("nan 0 1")),
    ])
    .unwrap_err();
    assert_eq!(
        err,
        UrdfError::NonFinite {
            element: "j1".into(),
            what: "axis"
        }
    );
    let text = robot(&[link("a"), link("b"), joint("j1", "revolute", "a", "b", "")])
        .replace(r#"<origin xyz="0 0 0.2""#, r#"<origin xyz="0 inf 0.2""#);
    assert_eq!(
        TreeModel::from_urdf_str(&text).unwrap_err(),
        UrdfError::NonFinite {
            element: "j1".into(),
            what: "origin"
        }
    );
    // The inertial origin, in its position and in its orientation alone.
    for (from, to) in [
        (
            r#"<origin xyz="0 0 0.1" rpy="0 0 0"/>"#,
            r#"<origin xyz="0 0 nan" rpy="0 0 0"/>"#,
        ),
        (
            r#"<origin xyz="0 0 0.1" rpy="0 0 0"/>"#,
            r#"<origin xyz="0 0 0.1" rpy="0 inf 0"/>"#,
        ),
    ] {
        let text = robot(&[link("a"), link("b"), joint("j1", "revolute", "a", "b", "")])
            .replacen(from, to, 1);
        assert_eq!(
            TreeModel::from_urdf_str(&text).unwrap_err(),
            UrdfError::NonFinite {
                element: "a".into(),
                what: "origin"
            },
            "{to}"
        );
    }
}

#[test]
fn malformed_xml_is_a_parse_error() {
    let err = TreeModel::from_urdf_str(r#"<robot name="x"><link name="a">"#).unwrap_err();
    assert!(matches!(err, UrdfError::Parse { .. }), "{err:?}");
    let err = TreeModel::from_urdf_str("this is not xml").unwrap_err();
    assert!(matches!(err, UrdfError::Parse { .. }), "{err:?}");
}

#[test]
fn duplicates_several_roots_and_no_moving_joint_are_refused() {
    let err = load(&[link("a"), link("a")]).unwrap_err();
    assert_eq!(err, UrdfError::DuplicateLink { link: "a".into() });
    let err = load(&[
        link("a"),
        link("b"),
        link("c"),
        joint("j", "revolute", "a", "b", ""),
        joint("j", "revolute", "b", "c", ""),
    ])
    .unwrap_err();
    assert_eq!(err, UrdfError::DuplicateJoint { joint: "j".into() });
    let err = load(&[link("a"), link("b")]).unwrap_err();
    assert_eq!(
        err,
        UrdfError::MultipleRoots {
            links: vec!["a".into(), "b".into()]
        }
    );
    let err = load(&[link("a"), link("b"), joint("weld", "fixed", "a", "b", "")]).unwrap_err();
    assert_eq!(err, UrdfError::NoMovingJoint);
}

#[test]
fn missing_file_is_an_io_error() {
    let err = TreeModel::from_urdf_file("/nonexistent/robot.urdf").unwrap_err();
    assert!(matches!(err, UrdfError::Io { .. }), "{err:?}");
}

/// Continuous joints are revolute without position limits; axes are normalized; limits are
/// read; a massless link without `<inertial>` loads; fixed joints merge their child into the
/// parent body, and the joints after them get the composed placement; the coordinates are in
/// depth-first order with siblings sorted by joint name.
#[test]
fn accepted_features_load_as_documented() {
    let text = robot(&[
        link("base"),
        "<link name=\"empty\"/>".to_string(),
        link("l1"),
        link("tip"),
        link("b_branch"),
        link("a_branch"),
        joint("spin", "continuous", "base", "empty", &axis("0 0 2")),
        joint("weld", "fixed", "empty", "l1", ""),
        joint(
            "zz_slide",
            "prismatic",
            "l1",
            "tip",
            &format!(
                "{}<limit lower=\"-0.1\" upper=\"0.2\" effort=\"30\" velocity=\"0.5\"/>",
                axis("1 1 0")
            ),
        ),
        joint("b", "revolute", "l1", "b_branch", &axis("0 1 0")),
        joint("a", "revolute", "base", "a_branch", &axis("1 0 0")),
    ]);
    let model = TreeModel::from_urdf_str(&text).unwrap();
    let names: Vec<&str> = model.joint_names().collect();
    // base's children sorted by joint name: "a" before "spin"; under l1: "b" before "zz_slide".
    assert_eq!(names, ["a", "spin", "b", "zz_slide"]);
    let spin = &model.joints()[1];
    assert_eq!(spin.kind(), JointKind::Revolute);
    assert_eq!(spin.limits().position, None);
    assert!((spin.axis() - nalgebra::Vector3::z()).norm() < 1e-15);
    let slide = &model.joints()[3];
    assert_eq!(slide.kind(), JointKind::Prismatic);
    assert_eq!(slide.parent(), Some(1));
    assert_eq!(slide.limits().position, Some((-0.1, 0.2)));
    assert_eq!(slide.limits().velocity, Some(0.5));
    assert_eq!(slide.limits().effort, Some(30.0));
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!((slide.axis() - nalgebra::Vector3::new(s, s, 0.0)).norm() < 1e-15);
    // Composed placement: weld (z 0.2) then zz_slide (z 0.2) in the body of `spin`.
    assert!((slide.placement().translation.z - 0.4).abs() < 1e-15);
    // The body of `spin` is the massless `empty` plus l1 (mass 1, com 0.1 above its origin,
    // which is 0.2 above the spin frame).
    // No <limit>: every limit absent.
    assert_eq!(
        model.joints()[2].limits(),
        &ava_control::dynamics::JointLimits::default()
    );
    let body = spin.inertia();
    assert!((body.mass - 1.0).abs() < 1e-15);
    assert!((body.com().unwrap().z - 0.3).abs() < 1e-15);

    // The Panda's limits as written in its URDF.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/reference/panda.urdf"
    );
    let panda = TreeModel::from_urdf_file(path).unwrap();
    let l = panda.joints()[0].limits();
    assert_eq!(l.position, Some((-2.8973, 2.8973)));
    assert_eq!(l.velocity, Some(2.175));
    assert_eq!(l.effort, Some(87.0));
}

/// No input makes the loader panic: the Panda URDF with random cuts, duplications and
/// replacements (of numbers by `nan`/`-1`/`inf`, of attribute values, of tags) either loads or
/// gives a typed error. Seeded; 300 mutated texts.
#[test]
fn mutated_urdf_never_panics() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/reference/panda.urdf"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let mut state = 0x1234_5678_9ABC_DEF0u64;
    let mut next = |n: usize| -> usize {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as usize
    };
    let replacements = [
        "nan",
        "-1",
        "inf",
        "0 0 0",
        "floating",
        "planar",
        "",
        "<",
        "\"",
        "panda_link0",
    ];
    let (mut loaded, mut refused) = (0, 0);
    for _ in 0..300 {
        let mut t = text.clone().into_bytes();
        for _ in 0..1 + next(3) {
            let at = next(t.len());
            let len = 1 + next(40).min(t.len() - at - 1);
            match next(3) {
                0 => {
                    t.drain(at..at + len);
                }
                1 => {
                    let copy: Vec<u8> = t[at..at + len].to_vec();
                    let to = next(t.len());
                    t.splice(to..to, copy);
                }
                _ => {
                    let r = replacements[next(replacements.len())].as_bytes();
                    t.splice(at..at + len.min(8), r.iter().copied());
                }
            }
        }
        let mutated = String::from_utf8_lossy(&t).into_owned();
        match std::panic::catch_unwind(|| TreeModel::from_urdf_str(&mutated)) {
            Ok(Ok(_)) => loaded += 1,
            Ok(Err(_)) => refused += 1,
            Err(_) => panic!("the loader panicked on:\n{mutated}"),
        }
    }
    assert!(
        refused > 0 && loaded + refused == 300,
        "{loaded} loaded, {refused} refused"
    );
}

/// `M.spd`: a moving joint whose child link has no `<inertial>` (and nothing beyond it) moves
/// no inertia, so M would be singular at every q; it is refused, naming the joint.
#[test]
fn massless_moving_joint_is_refused() {
    let inertia = r#"ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01""#;
    let err = load(&[
        link("base"),
        link_with("arm", "1", inertia),
        r#"<link name="sensor"/>"#.to_string(),
        joint("j1", "revolute", "base", "arm", ""),
        joint("j2", "revolute", "arm", "sensor", ""),
    ])
    .unwrap_err();
    assert_eq!(
        err,
        UrdfError::Model(ava_control::dynamics::ModelError::NoInertia { joint: "j2".into() })
    );
    assert!(err.to_string().contains("j2"), "{err}");
}
