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
//!   absent `<limit>` as zeros (URDF 1.2: infinities), so such values are read as "absent". A
//!   negative effort or velocity, or `lower > upper`, is refused ([`UrdfError::InvalidLimit`]).
//! - `<mimic>` is not modelled: the joint stays an independent coordinate, and
//!   [`TreeModel::from_urdf_str_with_warnings`] says so ([`UrdfWarning::MimicIgnored`]); real
//!   grippers (the Panda's fingers) carry one, so it is a warning, not an error.
//! - Limits, checked before the text reaches the parser (whose recursion would overflow the
//!   stack on deep nesting): at most [`MAX_URDF_BYTES`] bytes, [`MAX_XML_DEPTH`] levels of
//!   nesting and [`MAX_XML_ELEMENTS`] elements; after parsing, at most [`MAX_LINKS`] links,
//!   [`MAX_JOINTS`] joints and [`MAX_DOF`] moving joints ([`UrdfError::TooLarge`]).

use super::builder::{JointSpec, ModelError, TreeBuilder};
use super::joint::{JointKind, JointLimits};
use super::spatial::{Inertia, Transform, rotation_rpy};
use super::tree::TreeModel;
use super::xml_scan::{ShapeError, measure};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use std::collections::HashMap;
use std::fmt;
use std::io::Read;
use std::path::Path;

/// The largest URDF text read, in bytes (1 MiB; the Panda's is 14 KB, large humanoids' a few
/// hundred KB). A larger file is refused with [`UrdfError::TooLarge`] before it is read whole.
/// A URDF of this size parses in about half a second.
pub const MAX_URDF_BYTES: usize = 1 << 20;
/// The deepest nesting of XML elements (a URDF needs about 6: robot, link, visual, geometry,
/// mesh).
pub const MAX_XML_DEPTH: usize = 64;
/// The most XML elements in a URDF text (the Panda has 230).
pub const MAX_XML_ELEMENTS: usize = 50_000;
/// The most `<link>` elements.
pub const MAX_LINKS: usize = 1024;
/// The most `<joint>` elements (fixed ones included).
pub const MAX_JOINTS: usize = 1024;
/// The most moving (revolute, continuous, prismatic) joints: the degrees of freedom.
pub const MAX_DOF: usize = 256;

/// Which limit of the reader a URDF exceeds ([`UrdfError::TooLarge`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UrdfLimit {
    /// The text's size in bytes ([`MAX_URDF_BYTES`]).
    Bytes,
    /// The nesting depth of XML elements ([`MAX_XML_DEPTH`]).
    Depth,
    /// The number of XML elements ([`MAX_XML_ELEMENTS`]).
    Elements,
    /// The number of links ([`MAX_LINKS`]).
    Links,
    /// The number of joints ([`MAX_JOINTS`]).
    Joints,
    /// The number of moving joints ([`MAX_DOF`]).
    Dof,
}

impl UrdfLimit {
    /// The limit's value.
    pub fn max(self) -> usize {
        match self {
            UrdfLimit::Bytes => MAX_URDF_BYTES,
            UrdfLimit::Depth => MAX_XML_DEPTH,
            UrdfLimit::Elements => MAX_XML_ELEMENTS,
            UrdfLimit::Links => MAX_LINKS,
            UrdfLimit::Joints => MAX_JOINTS,
            UrdfLimit::Dof => MAX_DOF,
        }
    }

    fn what(self) -> &'static str {
        match self {
            UrdfLimit::Bytes => "bytes",
            UrdfLimit::Depth => "levels of XML nesting",
            UrdfLimit::Elements => "XML elements",
            UrdfLimit::Links => "links",
            UrdfLimit::Joints => "joints",
            UrdfLimit::Dof => "moving joints",
        }
    }
}

/// Something a URDF says that the model does not represent, reported beside the model by
/// [`TreeModel::from_urdf_str_with_warnings`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum UrdfWarning {
    /// A `<mimic>` tag: the joint is kept as an independent coordinate.
    MimicIgnored {
        /// The mimicking joint.
        joint: String,
        /// The joint it mimics.
        mimics: String,
    },
}

impl fmt::Display for UrdfWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UrdfWarning::MimicIgnored { joint, mimics } => write!(
                f,
                "joint `{joint}` mimics `{mimics}`: the mimic is ignored, `{joint}` is an \
                 independent coordinate"
            ),
        }
    }
}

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
    /// A joint's `<limit>` is invalid: a negative `effort` or `velocity` (`value`), or
    /// `lower > upper` (`attribute` is `"lower"`, `value` the lower bound, `other` the upper).
    InvalidLimit {
        /// The joint's name.
        joint: String,
        /// `"effort"`, `"velocity"` or `"lower"`.
        attribute: &'static str,
        /// The value given.
        value: f64,
        /// For `"lower"`: the upper bound it exceeds.
        other: Option<f64>,
    },
    /// The URDF exceeds a limit of the reader (size, nesting, elements, links, joints, moving
    /// joints), checked before the work that limit bounds.
    TooLarge {
        /// Which limit.
        limit: UrdfLimit,
        /// The count found (for [`UrdfLimit::Depth`] and [`UrdfLimit::Elements`], the limit
        /// plus one: the scan stops there).
        found: usize,
        /// The 1-based line where the scan stopped, for depth and elements.
        line: Option<usize>,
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
            Self::InvalidLimit {
                joint,
                attribute,
                value,
                other: Some(upper),
            } => write!(
                f,
                "joint `{joint}`: <limit {attribute}=\"{value}\"> exceeds upper=\"{upper}\" \
                 (lower <= upper is required)"
            ),
            Self::InvalidLimit {
                joint,
                attribute,
                value,
                other: None,
            } => write!(
                f,
                "joint `{joint}`: <limit {attribute}=\"{value}\"> is negative (>= 0 is required; \
                 omit it for no limit)"
            ),
            Self::TooLarge { limit, found, line } => {
                write!(
                    f,
                    "the URDF has more than {} {} ({found}",
                    limit.max(),
                    limit.what()
                )?;
                if let Some(l) = line {
                    write!(f, ", at line {l}")?;
                }
                write!(f, "): the reader's limit")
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
    ///   is an independent coordinate, as Pinocchio's `buildModelFromUrdf`);
    ///   [`TreeModel::from_urdf_str_with_warnings`] reports each one.
    /// - The coordinates are the moving joints in depth-first (pre-)order of the link tree, the
    ///   children of a link visited in the order of their joints' names (urdfdom keeps joints in a
    ///   sorted map; this is the order of Pinocchio's models).
    /// - Axes are normalized (a zero axis is an error); `<origin rpy>` is `R = Rz(y) Ry(p) Rx(r)`;
    ///   the inertia tensor is given about the centre of mass in the `<inertial><origin>` frame.
    /// - A link without `<inertial>` is massless.
    /// - Limits: `(lower, upper)` when finite with `lower < upper` for revolute and prismatic
    ///   joints (none for continuous ones); velocity and effort when positive and finite. urdf-rs
    ///   reads an absent `<limit>` as zeros (URDF 1.2: infinities), so such values are read as
    ///   "absent"; a negative effort or velocity, or `lower > upper`, is refused.
    /// - Sizes: at most [`MAX_URDF_BYTES`] bytes, [`MAX_XML_DEPTH`] levels of nesting and
    ///   [`MAX_XML_ELEMENTS`] elements, checked before parsing; at most [`MAX_LINKS`] links,
    ///   [`MAX_JOINTS`] joints and [`MAX_DOF`] moving joints.
    ///
    /// # Errors
    /// [`UrdfError`] naming the joint or link: parse error, unsupported joint type, missing
    /// link, a link with two parents, a loop, several roots, duplicate names, zero axis,
    /// negative mass, inertia not positive semidefinite or violating the triangle inequality,
    /// non-finite numbers, an invalid limit ([`UrdfError::InvalidLimit`]), a limit of the
    /// reader exceeded ([`UrdfError::TooLarge`]).
    pub fn from_urdf_str(urdf: &str) -> Result<Self, UrdfError> {
        Self::from_urdf_str_with_warnings(urdf).map(|(model, _)| model)
    }

    /// As [`TreeModel::from_urdf_str`], with what the model leaves out
    /// ([`UrdfWarning::MimicIgnored`]), for the caller to show.
    ///
    /// # Errors
    /// As [`TreeModel::from_urdf_str`].
    pub fn from_urdf_str_with_warnings(urdf: &str) -> Result<(Self, Vec<UrdfWarning>), UrdfError> {
        if urdf.len() > MAX_URDF_BYTES {
            return Err(UrdfError::TooLarge {
                limit: UrdfLimit::Bytes,
                found: urdf.len(),
                line: None,
            });
        }
        measure(urdf, MAX_XML_DEPTH, MAX_XML_ELEMENTS).map_err(|e| match e {
            ShapeError::TooDeep { line } => UrdfError::TooLarge {
                limit: UrdfLimit::Depth,
                found: MAX_XML_DEPTH + 1,
                line: Some(line),
            },
            ShapeError::TooManyElements { line } => UrdfError::TooLarge {
                limit: UrdfLimit::Elements,
                found: MAX_XML_ELEMENTS + 1,
                line: Some(line),
            },
            ShapeError::BadName { line, name } => UrdfError::Parse {
                message: format!(
                    "line {line}: `{name}` is not a valid XML name (namespace prefix and local \
                     part must both be non-empty, `xmlns` and `xml` cannot be rebound)"
                ),
            },
        })?;
        // The XML reader under urdf-rs panics on some inputs instead of reporting an error (the
        // fuzz target found names it cannot format; those are refused above). Should another
        // one be found, the caller still gets a typed error and the process goes on.
        let parsed = std::panic::catch_unwind(|| urdf_rs::read_from_string(urdf)).map_err(|p| {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            UrdfError::Parse {
                message: format!("the XML reader failed on this input ({what})"),
            }
        })?;
        let robot = parsed.map_err(|e| {
            // urdf-rs reports an unknown joint type without the joint's name: find it.
            unknown_joint_type(urdf).unwrap_or(UrdfError::Parse {
                message: e.to_string(),
            })
        })?;
        let model = from_robot(&robot)?;
        let warnings = robot
            .joints
            .iter()
            .filter_map(|j| {
                j.mimic.as_ref().map(|m| UrdfWarning::MimicIgnored {
                    joint: j.name.clone(),
                    mimics: m.joint.clone(),
                })
            })
            .collect();
        Ok((model, warnings))
    }

    /// Loads a fixed-base tree from a URDF file; see [`TreeModel::from_urdf_str`]. The file
    /// must be a regular file (not a device or a pipe, which could block or never end) of at
    /// most [`MAX_URDF_BYTES`] bytes; it is never read past that.
    ///
    /// # Errors
    /// [`UrdfError::Io`] if the file cannot be read or is not a regular file,
    /// [`UrdfError::TooLarge`] if it is too large, else as [`TreeModel::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self, UrdfError> {
        Self::from_urdf_file_with_warnings(path).map(|(model, _)| model)
    }

    /// As [`TreeModel::from_urdf_file`], with the warnings of
    /// [`TreeModel::from_urdf_str_with_warnings`].
    ///
    /// # Errors
    /// As [`TreeModel::from_urdf_file`].
    pub fn from_urdf_file_with_warnings(
        path: impl AsRef<Path>,
    ) -> Result<(Self, Vec<UrdfWarning>), UrdfError> {
        let path = path.as_ref();
        let io = |message: String| UrdfError::Io {
            path: path.display().to_string(),
            message,
        };
        let text = read_bounded(path, MAX_URDF_BYTES).map_err(|e| match e {
            BoundedReadError::Io(e) => io(e.to_string()),
            BoundedReadError::NotAFile => io("not a regular file".into()),
            BoundedReadError::TooLarge(found) => UrdfError::TooLarge {
                limit: UrdfLimit::Bytes,
                found,
                line: None,
            },
        })?;
        Self::from_urdf_str_with_warnings(&text)
    }
}

/// Why [`read_bounded`] read nothing.
#[derive(Debug)]
pub enum BoundedReadError {
    /// The system's error (missing, unreadable, not UTF-8).
    Io(std::io::Error),
    /// Not a regular file (a folder, a device, a pipe).
    NotAFile,
    /// Larger than the bound (the size found, or the bound plus one if the size was unknown).
    TooLarge(usize),
}

impl fmt::Display for BoundedReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BoundedReadError::Io(e) => e.fmt(f),
            BoundedReadError::NotAFile => f.write_str("not a regular file"),
            BoundedReadError::TooLarge(n) => write!(f, "{n} bytes is too large"),
        }
    }
}

impl std::error::Error for BoundedReadError {}

/// Reads a regular file of at most `max` bytes as UTF-8 text, never reading more than
/// `max + 1` bytes (a file that grows while read is caught too).
///
/// # Errors
/// [`BoundedReadError`].
pub fn read_bounded(path: &Path, max: usize) -> Result<String, BoundedReadError> {
    let meta = std::fs::metadata(path).map_err(BoundedReadError::Io)?;
    if !meta.is_file() {
        return Err(BoundedReadError::NotAFile);
    }
    if meta.len() > max as u64 {
        return Err(BoundedReadError::TooLarge(
            usize::try_from(meta.len()).unwrap_or(usize::MAX),
        ));
    }
    let file = std::fs::File::open(path).map_err(BoundedReadError::Io)?;
    let mut text = String::new();
    file.take(max as u64 + 1)
        .read_to_string(&mut text)
        .map_err(BoundedReadError::Io)?;
    if text.len() > max {
        return Err(BoundedReadError::TooLarge(max + 1));
    }
    Ok(text)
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
    let too_many = |limit: UrdfLimit, found: usize| {
        if found > limit.max() {
            Err(UrdfError::TooLarge {
                limit,
                found,
                line: None,
            })
        } else {
            Ok(())
        }
    };
    too_many(UrdfLimit::Links, robot.links.len())?;
    too_many(UrdfLimit::Joints, robot.joints.len())?;
    too_many(
        UrdfLimit::Dof,
        robot
            .joints
            .iter()
            .filter(|j| j.joint_type != urdf_rs::JointType::Fixed)
            .count(),
    )?;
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
            for (attribute, value) in [("effort", l.effort), ("velocity", l.velocity)] {
                if value < 0.0 {
                    return Err(UrdfError::InvalidLimit {
                        joint: name(),
                        attribute,
                        value,
                        other: None,
                    });
                }
            }
            if joint.joint_type != J::Continuous && l.lower > l.upper {
                return Err(UrdfError::InvalidLimit {
                    joint: name(),
                    attribute: "lower",
                    value: l.lower,
                    other: Some(l.upper),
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
