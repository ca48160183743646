//! Rigid-body dynamics of fixed-base kinematic trees: the M, C, g of (4) and the fused
//! passivity torque M a_r + C v_r + g of the control law (8).
//!
//! - [`spatial`]: spatial algebra (motions, forces, transforms, inertias) generic over the
//!   scalar; conventions of Pinocchio (`[linear; angular]`, body frames).
//! - [`TreeModel`], [`TreeBuilder`], [`TreeWorkspace`]: the validated model, built in code or
//!   loaded from a URDF ([`TreeModel::from_urdf_str`], [`TreeModel::from_urdf_file`]), and its
//!   preallocated workspace (Pinocchio's Model/Data split).
//! - [`algorithms`]: RNEA, the fused Christoffel passivity torque, CRBA, the Coriolis matrix,
//!   gravity and ABA, generic over the scalar (dual numbers give exact derivatives).
//! - [`TreeModel`] implements [`RobotModel`]; [`Pendulum`] and [`TwoLinkArm`] are closed-form
//!   models for cross-checking.
//! - [`eigen_bounds`]: λ_m, λ_M of M(q), used by the bound (16) of Lemma 4.
//!
//! See `docs/dynamics.md` for the conventions and the derivation of the fused pass.
//!
//! # Example
//!
//! ```
//! use ava_control::dynamics::{JointKind, JointSpec, TreeBuilder, TreeModel, eigen_bounds};
//! use ava_control::model::RobotModel;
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
mod closed_form;
pub mod spatial;
mod tree;
mod urdf;

pub use closed_form::{ClosedFormWorkspace, Pendulum, TwoLinkArm};
pub use tree::{
    Joint, JointKind, JointLimits, JointSpec, ModelError, TreeBuilder, TreeModel, TreeWorkspace,
};
pub use urdf::UrdfError;

use crate::error::{Input, StateError, check_length, check_vector};
use crate::model::RobotModel;
use nalgebra::{DMatrix, SymmetricEigen};

impl RobotModel for TreeModel<f64> {
    type Workspace = TreeWorkspace<f64>;

    fn dof(&self) -> usize {
        self.joints.len()
    }

    fn workspace(&self) -> TreeWorkspace<f64> {
        self.new_workspace()
    }

    /// CRBA ([`algorithms::crba`]).
    fn do_mass_matrix(&self, ws: &mut TreeWorkspace<f64>, q: &[f64], mass: &mut DMatrix<f64>) {
        algorithms::crba(self, ws, q, mass);
    }

    /// The Christoffel-consistent C ([`algorithms::coriolis_matrix`]).
    fn do_coriolis_matrix(
        &self,
        ws: &mut TreeWorkspace<f64>,
        q: &[f64],
        v: &[f64],
        coriolis: &mut DMatrix<f64>,
    ) {
        // obligation: M.passivity (Ṁ = C + Cᵀ for the Christoffel C)
        algorithms::coriolis_matrix(self, ws, q, v, coriolis);
    }

    /// [`algorithms::gravity`].
    fn do_gravity(&self, ws: &mut TreeWorkspace<f64>, q: &[f64], gravity: &mut [f64]) {
        algorithms::gravity(self, ws, q, gravity);
    }

    /// The fused O(n) pass [`algorithms::passivity_torque`] (no matrix is formed); equals
    /// the default matrix path M a_r + C v_r + g to rounding.
    fn do_passivity_torque(
        &self,
        ws: &mut TreeWorkspace<f64>,
        q: &[f64],
        v: &[f64],
        v_r: &[f64],
        a_r: &[f64],
        torque: &mut [f64],
    ) {
        algorithms::passivity_torque(self, ws, q, v, v_r, a_r, torque);
    }

    /// The workspace must be one made for a model of this size: a foreign one would make a
    /// kernel panic. The trait's checked entry points call this first.
    fn check_workspace(&self, ws: &TreeWorkspace<f64>) -> Result<(), StateError> {
        check_length(Input::Output, ws.dof(), self.dof())
    }
}

impl TreeModel<f64> {
    /// Inverse dynamics `τ = M(q) a + C(q, v) v + g(q)` (RNEA, [`algorithms::rnea`]), checked.
    ///
    /// # Errors
    /// [`StateError`] if `q`, `v` or `a` is not of length `dof` with finite entries, or `tau`
    /// is not of length `dof`.
    pub fn inverse_dynamics(
        &self,
        ws: &mut TreeWorkspace<f64>,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        tau: &mut [f64],
    ) -> Result<(), StateError> {
        let n = self.dof();
        self.check_workspace(ws)?;
        check_vector(Input::Position, q, n)?;
        check_vector(Input::Velocity, v, n)?;
        check_vector(Input::Acceleration, a, n)?;
        check_length(Input::Output, tau.len(), n)?;
        algorithms::rnea(self, ws, q, v, a, tau);
        Ok(())
    }

    /// Forward dynamics: the acceleration `a` with `M(q) a + C(q, v) v + g(q) = τ` (ABA,
    /// [`algorithms::aba`]), checked.
    ///
    /// # Errors
    /// [`StateError`] if `q`, `v` or `tau` is not of length `dof` with finite entries, or `a`
    /// is not of length `dof`.
    pub fn forward_dynamics(
        &self,
        ws: &mut TreeWorkspace<f64>,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        a: &mut [f64],
    ) -> Result<(), StateError> {
        let n = self.dof();
        self.check_workspace(ws)?;
        check_vector(Input::Position, q, n)?;
        check_vector(Input::Velocity, v, n)?;
        check_vector(Input::Torque, tau, n)?;
        check_length(Input::Output, a.len(), n)?;
        algorithms::aba(self, ws, q, v, tau, a);
        Ok(())
    }

    /// λ_m(M(q)) and λ_M(M(q)) at one configuration (see [`eigen_bounds`]). Allocates (an
    /// eigen-decomposition); not for the control loop.
    ///
    /// # Errors
    /// [`StateError`] if `q` is not of length `dof` with finite entries.
    pub fn mass_eigen_bounds(
        &self,
        ws: &mut TreeWorkspace<f64>,
        q: &[f64],
    ) -> Result<EigenBounds, StateError> {
        let n = self.dof();
        let mut m = DMatrix::zeros(n, n);
        self.mass_matrix(ws, q, &mut m)?;
        Ok(eigen_bounds(&m))
    }
}

/// The extreme eigenvalues of a symmetric matrix, here the mass matrix:
/// `λ_m |x|² ≤ xᵀ M x ≤ λ_M |x|²` for every x (obligation: M.eigen-bounds, used by the bound
/// (16) of Lemma 4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EigenBounds {
    /// λ_m, the smallest eigenvalue (positive for a mass matrix).
    pub min: f64,
    /// λ_M, the largest eigenvalue.
    pub max: f64,
}

/// λ_m and λ_M of the symmetric part of `m` (nalgebra's symmetric eigen-decomposition).
/// Allocates.
///
/// # Panics
/// If `m` is not square.
pub fn eigen_bounds(m: &DMatrix<f64>) -> EigenBounds {
    // obligation: M.eigen-bounds (the extreme eigenvalues of the symmetric M bound its
    // quadratic form)
    let sym = (m + m.transpose()) * 0.5;
    let e = SymmetricEigen::new(sym).eigenvalues;
    EigenBounds {
        min: e.min(),
        max: e.max(),
    }
}
