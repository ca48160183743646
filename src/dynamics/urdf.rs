//! Loading a [`TreeModel`] from a URDF (with `urdf-rs`; mesh files are never opened).
//!
//! - Fixed base: the root link (the one link without a parent joint) is the base; its
//!   inertia, and that of links welded to it by fixed joints, does not enter the dynamics.
//! - `revolute` and `continuous` joints become [`JointKind::Revolute`], `prismatic` ones
//!   [`JointKind::Prismatic`]; `fixed` joints merge their child link's inertia, with its
//!   placement, into the parent body, and the child's own joints get the composed placement.
//!   `floating`, `planar` and `spherical` joints are refused. Mimic tags are ignored (each joint
//!   is an independent coordinate, as Pinocchio's `buildModelFromUrdf`).
//! - The coordinates are the moving joints in depth-first (pre-)order of the link tree, the
//!   children of a link visited in the order of their joints' names (urdfdom keeps joints in a
//!   sorted map; this is the order of Pinocchio's models).
//! - Axes are normalized (a zero axis is an error); `<origin rpy>` is `R = Rz(y) Ry(p) Rx(r)`;
//!   the inertia tensor is given about the centre of mass in the `<inertial><origin>` frame.
//! - A link without `<inertial>` is massless.
//! - Limits: `(lower, upper)` when finite with `lower < upper` for revolute and prismatic joints
//!   (none for continuous ones); velocity and effort when positive and finite. urdf-rs reads an
//!   absent `<limit>` as zeros (URDF 1.2: infinities), so such values are read as "absent".

use super::builder::{JointSpec, ModelError, TreeBuilder};
use super::joint::{JointKind, JointLimits};
use super::spatial::{Inertia, Transform, rotation_rpy};
use super::tree::TreeModel;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use std::collections::HashMap;
use std::fmt;
use std::path::Path;

/// Why a URDF was refused. Each variant names the joint or link at fault.
#[derive(Clone, Debug, PartialEq)]
pub enum UrdfError {
    /// The file could not be read.
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
    /// The XML is malformed or does not follow the URDF schema (urdf-rs's message).
    Parse {
        /// The parser's message.
        message: String,
    },
    /// A `floating`, `planar` or `spherical` joint.
    UnsupportedJoint {
        /// The joint's name.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A joint's parent or child link does not exist.
    MissingLink {
        /// The joint's name.
        joint: String,
        /// The missing link's name.
        link: String,
    },
    /// A link is the child of two joints.
    LinkWithTwoParents {
        /// The link.
        link: String,
        /// The first joint naming it as child.
        first: String,
        /// The second one.
        second: String,
    },
    /// The joints form a closed loop through this link (it cannot be reached from the root).
    Loop {
        /// A link on the loop.
        link: String,
    },
    /// More than one link has no parent joint.
    MultipleRoots {
        /// The links without a parent.
        links: Vec<String>,
    },
    /// Two links have the same name.
    DuplicateLink {
        /// The repeated link name.
        link: String,
    },
    /// Two joints have the same name.
    DuplicateJoint {
        /// The repeated joint name.
        joint: String,
    },
    /// A moving joint has a zero axis.
    ZeroAxis {
        /// The joint's name.
        joint: String,
    },
    /// A link has a negative mass.
    NegativeMass {
        /// The link.
        link: String,
        /// The mass.
        mass: f64,
    },
    /// A link's inertia tensor is not symmetric positive semidefinite.
    InertiaNotPositiveSemidefinite {
        /// The link.
        link: String,
        /// The smallest principal moment.
        min_moment: f64,
    },
    /// A link's principal moments violate the triangle inequality I₁ ≤ I₂ + I₃ (no rigid body
    /// has such an inertia).
    InertiaTriangleInequality {
        /// The link.
        link: String,
        /// The principal moments, ascending.
        moments: [f64; 3],
    },
    /// A number in a joint or link is NaN or infinite.
    NonFinite {
        /// The joint or link name.
        element: String,
        /// Which quantity (`"origin"`, `"axis"`, `"mass"`, `"inertia"`, `"limit"`).
        what: &'static str,
    },
    /// The robot has no link.
    NoLink,
    /// The robot has no revolute, continuous or prismatic joint.
    NoMovingJoint,
    /// The model builder refused a body (cannot happen after the checks above; kept typed).
    Model(ModelError),
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io { path, message } => write!(f, "cannot read `{path}`: {message}"),
            Self::Parse { message } => write!(f, "URDF parse error: {message}"),
            Self::UnsupportedJoint { joint, kind } => {
                write!(f, "joint `{joint}` has unsupported type `{kind}`")
            }
            Self::MissingLink { joint, link } => {
                write!(
                    f,
                    "joint `{joint}` names link `{link}`, which does not exist"
                )
            }
            Self::LinkWithTwoParents {
                link,
                first,
                second,
            } => write!(
                f,
                "link `{link}` is the child of two joints, `{first}` and `{second}`"
            ),
            Self::Loop { link } => write!(f, "link `{link}` is on a closed kinematic loop"),
            Self::MultipleRoots { links } => {
                write!(f, "more than one root link: {}", links.join(", "))
            }
            Self::DuplicateLink { link } => write!(f, "link `{link}` is defined twice"),
            Self::DuplicateJoint { joint } => write!(f, "joint `{joint}` is defined twice"),
            Self::ZeroAxis { joint } => write!(f, "joint `{joint}` has a zero axis"),
            Self::NegativeMass { link, mass } => {
                write!(f, "link `{link}` has negative mass {mass}")
            }
            Self::InertiaNotPositiveSemidefinite { link, min_moment } => write!(
                f,
                "link `{link}`: inertia is not positive semidefinite (principal moment {min_moment})"
            ),
            Self::InertiaTriangleInequality { link, moments } => write!(
                f,
                "link `{link}`: principal moments {moments:?} violate the triangle inequality"
            ),
            Self::NonFinite { element, what } => {
                write!(f, "`{element}`: {what} has a non-finite number")
            }
            Self::NoLink => write!(f, "the robot has no link"),
            Self::NoMovingJoint => write!(f, "the robot has no moving joint"),
            Self::Model(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for UrdfError {}

impl From<ModelError> for UrdfError {
    fn from(e: ModelError) -> Self {
        Self::Model(e)
    }
}

impl TreeModel<f64> {
    /// Loads a fixed-base tree from URDF text; gravity `(0, 0, −9.81)`. Mesh files are never
    /// opened.
    ///
    /// - Fixed base: the root link (the one link without a parent joint) is the base; its
    ///   inertia, and that of links welded to it by fixed joints, does not enter the dynamics.
    /// - `revolute` and `continuous` joints become [`JointKind::Revolute`], `prismatic` ones
    ///   [`JointKind::Prismatic`]; `fixed` joints merge their child link's inertia, with its
    ///   placement, into the parent body, and the child's own joints get the composed placement.
    ///   `floating`, `planar` and `spherical` joints are refused. Mimic tags are ignored (each joint
    ///   is an independent coordinate, as Pinocchio's `buildModelFromUrdf`).
    /// - The coordinates are the moving joints in depth-first (pre-)order of the link tree, the
    ///   children of a link visited in the order of their joints' names (urdfdom keeps joints in a
    ///   sorted map; this is the order of Pinocchio's models).
    /// - Axes are normalized (a zero axis is an error); `<origin rpy>` is `R = Rz(y) Ry(p) Rx(r)`;
    ///   the inertia tensor is given about the centre of mass in the `<inertial><origin>` frame.
    /// - A link without `<inertial>` is massless.
    /// - Limits: `(lower, upper)` when finite with `lower < upper` for revolute and prismatic
    ///   joints (none for continuous ones); velocity and effort when positive and finite. urdf-rs
    ///   reads an absent `<limit>` as zeros (URDF 1.2: infinities), so such values are read as
    ///   "absent".
    ///
    /// # Errors
    /// [`UrdfError`] naming the joint or link: parse error, unsupported joint type, missing
    /// link, a link with two parents, a loop, several roots, duplicate names, zero axis,
    /// negative mass, inertia not positive semidefinite or violating the triangle inequality,
    /// non-finite numbers.
    pub fn from_urdf_str(urdf: &str) -> Result<Self, UrdfError> {
        let robot = urdf_rs::read_from_string(urdf).map_err(|e| {
            // urdf-rs reports an unknown joint type without the joint's name: find it.
            unknown_joint_type(urdf).unwrap_or(UrdfError::Parse {
                message: e.to_string(),
            })
        })?;
        from_robot(&robot)
    }

    /// Loads a fixed-base tree from a URDF file; see [`TreeModel::from_urdf_str`].
    ///
    /// # Errors
    /// [`UrdfError::Io`] if the file cannot be read, else as [`TreeModel::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self, UrdfError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| UrdfError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_urdf_str(&text)
    }
}

/// The first `<joint name=.. type=..>` start tag whose type is not a URDF joint type.
fn unknown_joint_type(text: &str) -> Option<UrdfError> {
    const KNOWN: [&str; 7] = [
        "revolute",
        "continuous",
        "prismatic",
        "fixed",
        "floating",
        "planar",
        "spherical",
    ];
    let mut rest = text;
    let mut clean = String::with_capacity(text.len());
    // Drop comments.
    while let Some(start) = rest.find("<!--") {
        clean.push_str(&rest[..start]);
        rest = match rest[start..].find("-->") {
            Some(end) => &rest[start + end + 3..],
            None => "",
        };
    }
    clean.push_str(rest);
    let attr = |tag: &str, key: &str| -> Option<String> {
        let mut from = 0;
        while let Some(k) = tag[from..].find(key) {
            let at = from + k;
            let before_ok = at == 0 || tag.as_bytes()[at - 1].is_ascii_whitespace();
            let after = tag[at + key.len()..].trim_start();
            if before_ok && let Some(after) = after.strip_prefix('=') {
                let after = after.trim_start();
                let quote = after.chars().next()?;
                if quote == '"' || quote == '\'' {
                    let body = &after[1..];
                    return body.find(quote).map(|e| body[..e].to_string());
                }
            }
            from = at + key.len();
        }
        None
    };
    let mut from = 0;
    while let Some(k) = clean[from..].find("<joint") {
        let start = from + k;
        let end = clean[start..].find('>').map_or(clean.len(), |e| start + e);
        let tag = &clean[start + "<joint".len()..end];
        from = end;
        if !tag.starts_with(|c: char| c.is_ascii_whitespace()) {
            continue;
        }
        if let Some(kind) = attr(tag, "type")
            && !KNOWN.contains(&kind.as_str())
        {
            return Some(UrdfError::UnsupportedJoint {
                joint: attr(tag, "name").unwrap_or_default(),
                kind,
            });
        }
    }
    None
}

fn finite3(x: &[f64; 3]) -> bool {
    x.iter().all(|v| v.is_finite())
}

fn pose(p: &urdf_rs::Pose) -> Transform<f64> {
    Transform::new(
        rotation_rpy(p.rpy[0], p.rpy[1], p.rpy[2]),
        Vector3::from(p.xyz.0),
    )
}

fn link_inertia(link: &urdf_rs::Link) -> Result<Inertia<f64>, UrdfError> {
    let name = || link.name.clone();
    let i = &link.inertial;
    let t = &i.inertia;
    let raw = [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    if !finite3(&i.origin.xyz.0) || !finite3(&i.origin.rpy.0) {
        return Err(UrdfError::NonFinite {
            element: name(),
            what: "origin",
        });
    }
    if !i.mass.value.is_finite() {
        return Err(UrdfError::NonFinite {
            element: name(),
            what: "mass",
        });
    }
    if !raw.iter().all(|v| v.is_finite()) {
        return Err(UrdfError::NonFinite {
            element: name(),
            what: "inertia",
        });
    }
    if i.mass.value < 0.0 {
        return Err(UrdfError::NegativeMass {
            link: name(),
            mass: i.mass.value,
        });
    }
    let tensor = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    let mut moments: Vec<f64> = SymmetricEigen::new(tensor)
        .eigenvalues
        .iter()
        .copied()
        .collect();
    moments.sort_by(f64::total_cmp);
    let scale = 1e-12 * (1.0 + tensor.trace().abs());
    if moments[0] < -scale {
        return Err(UrdfError::InertiaNotPositiveSemidefinite {
            link: name(),
            min_moment: moments[0],
        });
    }
    if moments[2] > moments[0] + moments[1] + scale {
        return Err(UrdfError::InertiaTriangleInequality {
            link: name(),
            moments: [moments[0], moments[1], moments[2]],
        });
    }
    let frame = pose(&i.origin);
    let r = frame.rotation;
    Ok(Inertia::from_com(
        i.mass.value,
        frame.translation,
        r * tensor * r.transpose(),
    ))
}

fn from_robot(robot: &urdf_rs::Robot) -> Result<TreeModel<f64>, UrdfError> {
    if robot.links.is_empty() {
        return Err(UrdfError::NoLink);
    }
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    let mut inertias = Vec::with_capacity(robot.links.len());
    for (k, link) in robot.links.iter().enumerate() {
        if link_index.insert(link.name.as_str(), k).is_some() {
            return Err(UrdfError::DuplicateLink {
                link: link.name.clone(),
            });
        }
        inertias.push(link_inertia(link)?);
    }
    let mut seen_joints: HashMap<&str, usize> = HashMap::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (k, joint) in robot.joints.iter().enumerate() {
        let name = || joint.name.clone();
        if seen_joints.insert(joint.name.as_str(), k).is_some() {
            return Err(UrdfError::DuplicateJoint { joint: name() });
        }
        use urdf_rs::JointType as J;
        match joint.joint_type {
            J::Revolute | J::Continuous | J::Prismatic | J::Fixed => {}
            ref other => {
                return Err(UrdfError::UnsupportedJoint {
                    joint: name(),
                    kind: format!("{other:?}").to_lowercase(),
                });
            }
        }
        let find = |l: &str| {
            link_index
                .get(l)
                .copied()
                .ok_or_else(|| UrdfError::MissingLink {
                    joint: name(),
                    link: l.to_string(),
                })
        };
        let parent = find(&joint.parent.link)?;
        let child = find(&joint.child.link)?;
        if !finite3(&joint.origin.xyz.0) || !finite3(&joint.origin.rpy.0) {
            return Err(UrdfError::NonFinite {
                element: name(),
                what: "origin",
            });
        }
        if joint.joint_type != J::Fixed {
            if !finite3(&joint.axis.xyz.0) {
                return Err(UrdfError::NonFinite {
                    element: name(),
                    what: "axis",
                });
            }
            if Vector3::from(joint.axis.xyz.0).norm() == 0.0 {
                return Err(UrdfError::ZeroAxis { joint: name() });
            }
            let l = &joint.limit;
            if [l.lower, l.upper, l.effort, l.velocity]
                .iter()
                .any(|v| v.is_nan())
            {
                return Err(UrdfError::NonFinite {
                    element: name(),
                    what: "limit",
                });
            }
        }
        if let Some(first) = parent_joint[child] {
            return Err(UrdfError::LinkWithTwoParents {
                link: joint.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: name(),
            });
        }
        parent_joint[child] = Some(k);
        children[parent].push(k);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [] => {
            return Err(UrdfError::Loop {
                link: robot.links[0].name.clone(),
            });
        }
        [r] => *r,
        many => {
            return Err(UrdfError::MultipleRoots {
                links: many.iter().map(|&l| robot.links[l].name.clone()).collect(),
            });
        }
    };
    for c in &mut children {
        c.sort_by(|&a, &b| {
            robot.joints[a]
                .name
                .as_bytes()
                .cmp(robot.joints[b].name.as_bytes())
        });
    }

    // Depth-first (pre-order) walk. Each link belongs to a moving body (None: the base) at a
    // placement in that body's frame. A moving joint's body is numbered when its child link is
    // popped, so that the numbering is the pre-order.
    enum Attach {
        Body(Option<usize>, Transform<f64>),
        NewBody(Box<JointSpec>),
    }
    let mut bodies: Vec<(JointSpec, Inertia<f64>)> = Vec::new();
    let mut visited = vec![false; robot.links.len()];
    let mut stack: Vec<(usize, Attach)> = vec![(root, Attach::Body(None, Transform::identity()))];
    while let Some((link, attach)) = stack.pop() {
        visited[link] = true;
        let (body, x_body_link) = match attach {
            Attach::Body(b, x) => (b, x),
            Attach::NewBody(spec) => {
                bodies.push((*spec, Inertia::zero()));
                (Some(bodies.len() - 1), Transform::identity())
            }
        };
        if let Some(b) = body {
            let moved = x_body_link.act_inertia(&inertias[link]);
            bodies[b].1 += moved;
        }
        for &k in children[link].iter().rev() {
            let joint = &robot.joints[k];
            let child = link_index[joint.child.link.as_str()];
            let origin = x_body_link.compose(&pose(&joint.origin));
            use urdf_rs::JointType as J;
            let kind = match joint.joint_type {
                J::Fixed => {
                    stack.push((child, Attach::Body(body, origin)));
                    continue;
                }
                J::Prismatic => JointKind::Prismatic,
                _ => JointKind::Revolute,
            };
            let l = &joint.limit;
            // Absent limits: zeros (URDF < 1.2, as urdf-rs reads them) or infinities (1.2).
            let limits = JointLimits {
                position: (joint.joint_type != J::Continuous
                    && l.lower < l.upper
                    && l.lower.is_finite()
                    && l.upper.is_finite())
                .then_some((l.lower, l.upper)),
                velocity: (l.velocity > 0.0 && l.velocity.is_finite()).then_some(l.velocity),
                effort: (l.effort > 0.0 && l.effort.is_finite()).then_some(l.effort),
            };
            let mut spec = JointSpec::new(joint.name.clone(), kind, body);
            spec.axis = Vector3::from(joint.axis.xyz.0);
            spec.placement = origin;
            spec.limits = limits;
            stack.push((child, Attach::NewBody(Box::new(spec))));
        }
    }
    if let Some(l) = visited.iter().position(|v| !v) {
        return Err(UrdfError::Loop {
            link: robot.links[l].name.clone(),
        });
    }
    if bodies.is_empty() {
        return Err(UrdfError::NoMovingJoint);
    }
    let mut builder = TreeBuilder::new(robot.name.clone());
    for (mut spec, inertia) in bodies {
        spec.mass = inertia.mass;
        spec.com = inertia.com().unwrap_or_else(Vector3::zeros);
        spec.inertia_com = inertia.rotational_about_com();
        builder.add_joint(spec)?;
    }
    Ok(builder.build()?)
}
