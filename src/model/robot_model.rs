//! The [`RobotModel`] trait: checked entry points over the kernels an implementation writes.

use crate::error::{Input, StateError, check_length, check_vector};
use nalgebra::DMatrix;

/// The rigid-body dynamics (4) of a manipulator with `dof` degrees of freedom.
///
/// Implementations provide the inertia matrix M(ξ) (symmetric positive definite), a Coriolis
/// matrix C(ξ, ξ̇) satisfying the passivity property Ṁ = C + Cᵀ (obligation `M.passivity`), and the
/// gravity torque g(ξ), and the term M(ξ)ξ̈_r + C(ξ, ξ̇)ξ̇_r + g(ξ) of the control law (8)
/// ([`RobotModel::do_passivity_torque`]), by an O(n) recursion or from the matrices.
///
/// Matrices are [`nalgebra::DMatrix`] of size `dof × dof`; vectors are slices of length `dof`.
// obligation: M.passivity
pub trait RobotModel {
    /// Preallocated scratch memory for the kernels; see [`RobotModel::workspace`].
    type Workspace;

    /// Degrees of freedom n.
    fn dof(&self) -> usize;

    /// A workspace sized for this model. Allocates; call it once, outside the control loop.
    fn workspace(&self) -> Self::Workspace;

    /// Kernel: writes M(q) into `mass` (`dof × dof`).
    ///
    /// # Panics
    /// May panic if a slice or matrix does not have the model's size; call
    /// [`RobotModel::mass_matrix`] for a checked call.
    fn do_mass_matrix(&self, ws: &mut Self::Workspace, q: &[f64], mass: &mut DMatrix<f64>);

    /// Kernel: writes the Coriolis matrix C(q, v), with Ṁ = C + Cᵀ, into `coriolis`.
    ///
    /// # Panics
    /// May panic on wrongly sized arguments; see [`RobotModel::coriolis_matrix`].
    fn do_coriolis_matrix(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        v: &[f64],
        coriolis: &mut DMatrix<f64>,
    );

    /// Kernel: writes the gravity torque g(q) into `gravity`.
    ///
    /// # Panics
    /// May panic on wrongly sized arguments; see [`RobotModel::gravity`].
    fn do_gravity(&self, ws: &mut Self::Workspace, q: &[f64], gravity: &mut [f64]);

    /// Kernel: writes the passivity torque M(q) a_r + C(q, v) v_r + g(q) of (8) into `torque`.
    ///
    /// It equals the inverse dynamics (RNEA) when v_r = v and a_r = a. A model without an O(n)
    /// recursion forms it from its matrices with [`matrix_passivity_torque`](super::matrix_passivity_torque) (scratch in its own
    /// workspace), or is wrapped in [`MatrixPath`](super::MatrixPath), which does that for any model.
    ///
    /// # Panics
    /// May panic on wrongly sized arguments; see [`RobotModel::passivity_torque`].
    fn do_passivity_torque(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        v: &[f64],
        v_r: &[f64],
        a_r: &[f64],
        torque: &mut [f64],
    );

    /// Checks that `ws` is usable by this model's kernels (for instance, made for a model of
    /// the same size). Every checked entry point below calls it first. The default accepts
    /// every workspace: override it where a foreign workspace would make a kernel panic.
    ///
    /// # Errors
    /// [`StateError`] naming the workspace (`Input::Output`).
    fn check_workspace(&self, ws: &Self::Workspace) -> Result<(), StateError> {
        let _ = ws;
        Ok(())
    }

    /// M(q), checked.
    ///
    /// # Errors
    /// [`StateError`] if the workspace is refused by [`RobotModel::check_workspace`], `q` is not
    /// of length `dof` with finite entries, or `mass` is not `dof × dof`.
    fn mass_matrix(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        mass: &mut DMatrix<f64>,
    ) -> Result<(), StateError> {
        let n = self.dof();
        self.check_workspace(ws)?;
        check_vector(Input::Position, q, n)?;
        check_square(mass, n)?;
        self.do_mass_matrix(ws, q, mass);
        Ok(())
    }

    /// C(q, v), checked.
    ///
    /// # Errors
    /// [`StateError`] if the workspace is refused, `q` or `v` is not of length `dof` with finite
    /// entries, or `coriolis` is not `dof × dof`.
    fn coriolis_matrix(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        v: &[f64],
        coriolis: &mut DMatrix<f64>,
    ) -> Result<(), StateError> {
        let n = self.dof();
        self.check_workspace(ws)?;
        check_vector(Input::Position, q, n)?;
        check_vector(Input::Velocity, v, n)?;
        check_square(coriolis, n)?;
        self.do_coriolis_matrix(ws, q, v, coriolis);
        Ok(())
    }

    /// g(q), checked.
    ///
    /// # Errors
    /// [`StateError`] if the workspace is refused, `q` is not of length `dof` with finite
    /// entries, or `gravity` is not of length `dof`.
    fn gravity(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        gravity: &mut [f64],
    ) -> Result<(), StateError> {
        let n = self.dof();
        self.check_workspace(ws)?;
        check_vector(Input::Position, q, n)?;
        check_length(Input::Output, gravity.len(), n)?;
        self.do_gravity(ws, q, gravity);
        Ok(())
    }

    /// M(q) a_r + C(q, v) v_r + g(q), checked; the model term of the control law (8).
    ///
    /// # Errors
    /// [`StateError`] if the workspace is refused, an input is not of length `dof` with finite
    /// entries, or `torque` is not of length `dof`.
    fn passivity_torque(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        v: &[f64],
        v_r: &[f64],
        a_r: &[f64],
        torque: &mut [f64],
    ) -> Result<(), StateError> {
        let n = self.dof();
        self.check_workspace(ws)?;
        check_vector(Input::Position, q, n)?;
        check_vector(Input::Velocity, v, n)?;
        check_vector(Input::ReferenceVelocity, v_r, n)?;
        check_vector(Input::ReferenceAcceleration, a_r, n)?;
        check_length(Input::Output, torque.len(), n)?;
        self.do_passivity_torque(ws, q, v, v_r, a_r, torque);
        Ok(())
    }
}

fn check_square(m: &DMatrix<f64>, n: usize) -> Result<(), StateError> {
    check_length(Input::Output, m.nrows(), n)?;
    check_length(Input::Output, m.ncols(), n)
}
