//! Rigid-body dynamics of fixed-base kinematic trees: the M, C, g of (4) and the fused
//! passivity torque M a_r + C v_r + g of the control law (8).
//!
//! - [`spatial`]: spatial algebra (motions, forces, transforms, inertias) generic over the
//!   scalar; conventions of Pinocchio (`[linear; angular]`, body frames).
//! - [`Joint`]: one joint and the body it moves, with its joint-space kernels.
//! - [`TreeModel`], [`TreeWorkspace`]: the validated model and its preallocated workspace
//!   (Pinocchio's Model/Data split); [`TreeBuilder`] builds one in code, joint by joint, and
//!   [`TreeModel::from_urdf_str`], [`TreeModel::from_urdf_file`] load one from a URDF.
//! - [`algorithms`]: RNEA, the fused Christoffel passivity torque, CRBA, the Coriolis matrix,
//!   gravity and ABA, generic over the scalar (dual numbers give exact derivatives).
//! - [`TreeModel`] implements [`RobotModel`](crate::model::RobotModel) and
//!   [`ForwardDynamics`](crate::model::ForwardDynamics) (ABA); [`Pendulum`] and
//!   [`TwoLinkArm`] are closed-form models for cross-checking.
//!
//! See `docs/dynamics.md` for the conventions and the derivation of the fused pass.
//!
//! # Example
//!
//! ```
//! use ava_control::dynamics::{JointKind, JointSpec, TreeBuilder, TreeModel};
//! use ava_control::model::{RobotModel, eigen_bounds};
//! use nalgebra::{DMatrix, Vector3};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // A model from a URDF (meshes are never opened) ...
//! let panda = TreeModel::from_urdf_file(concat!(
//!     env!("CARGO_MANIFEST_DIR"),
//!     "/tests/data/reference/panda.urdf"
//! ))?;
//! assert_eq!(panda.dof(), 9);
//!
//! // ... or built in code; the builder validates each joint and names it in its errors.
//! let mut b = TreeBuilder::new("arm");
//! let mut shoulder = JointSpec::new("shoulder", JointKind::Revolute, None);
//! shoulder.axis = Vector3::new(0.0, 1.0, 1.0); // normalized by the builder
//! shoulder.com = Vector3::new(0.0, 0.0, 0.2);
//! let s = b.add_joint(shoulder)?;
//! b.add_joint(JointSpec::new("slide", JointKind::Prismatic, Some(s)))?;
//! let arm = b.build()?;
//! assert_eq!(arm.dof(), 2);
//!
//! // One workspace per model, made once; no call below allocates.
//! let n = panda.dof();
//! let mut ws = panda.workspace();
//! let (q, v, v_r, a_r) = (vec![0.1; n], vec![0.2; n], vec![-0.3; n], vec![0.4; n]);
//! let mut tau = vec![0.0; n];
//! // The fused M a_r + C v_r + g (Christoffel C), checked, O(n).
//! panda.passivity_torque(&mut ws, &q, &v, &v_r, &a_r, &mut tau)?;
//! // The same from the matrices.
//! let (mut m, mut c, mut g) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n), vec![0.0; n]);
//! panda.mass_matrix(&mut ws, &q, &mut m)?;
//! panda.coriolis_matrix(&mut ws, &q, &v, &mut c)?;
//! panda.gravity(&mut ws, &q, &mut g)?;
//! let matrix_path = &m * nalgebra::DVector::from_column_slice(&a_r)
//!     + &c * nalgebra::DVector::from_column_slice(&v_r)
//!     + nalgebra::DVector::from_column_slice(&g);
//! assert!((matrix_path - nalgebra::DVector::from_column_slice(&tau)).amax() < 1e-12);
//! // Forward dynamics inverts the inverse dynamics.
//! let mut acc = vec![0.0; n];
//! panda.inverse_dynamics(&mut ws, &q, &v, &a_r, &mut tau)?;
//! panda.forward_dynamics(&mut ws, &q, &v, &tau, &mut acc)?;
//! assert!(acc.iter().zip(&a_r).all(|(x, y)| (x - y).abs() < 1e-9));
//! // λ_m and λ_M of M(q), for the bound (16).
//! let bounds = eigen_bounds(&m);
//! assert!(0.0 < bounds.min && bounds.min <= bounds.max);
//! # Ok(())
//! # }
//! ```

pub mod algorithms;
mod body_chunks;
mod builder;
mod closed_form;
mod joint;
mod robot_model;
pub mod spatial;
mod tree;
mod urdf;
pub mod wide;
mod xml_scan;

pub use builder::{JointSpec, ModelError, TreeBuilder};
pub use closed_form::{ClosedFormWorkspace, Pendulum, TwoLinkArm};
pub use joint::{Joint, JointKind, JointLimits};
pub use tree::{TreeModel, TreeWorkspace};
pub use urdf::{
    BoundedReadError, MAX_DOF, MAX_JOINTS, MAX_LINKS, MAX_URDF_BYTES, MAX_XML_DEPTH,
    MAX_XML_ELEMENTS, UrdfError, UrdfLimit, UrdfWarning, read_bounded,
};
