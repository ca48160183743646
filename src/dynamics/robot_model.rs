//! The tree as a [`RobotModel`] and a [`ForwardDynamics`] plant: the trait's kernels are the
//! O(n) recursions of [`algorithms`], and the tree's own checked entry points (inverse and
//! forward dynamics, the eigenvalue bounds of M(q)).

use super::tree::{TreeModel, TreeWorkspace};
use super::{algorithms, wide};
use crate::error::{Input, StateError, check_length, check_vector};
use crate::model::{EigenBounds, ForwardDynamics, RobotModel, eigen_bounds};
use nalgebra::DMatrix;

impl RobotModel for TreeModel<f64> {
    type Workspace = TreeWorkspace<f64>;

    fn dof(&self) -> usize {
        self.joints.len()
    }

    fn workspace(&self) -> TreeWorkspace<f64> {
        self.new_workspace()
    }

    /// CRBA ([`algorithms::crba`]; with AVX2 where the CPU has it, [`wide`]).
    fn do_mass_matrix(&self, ws: &mut TreeWorkspace<f64>, q: &[f64], mass: &mut DMatrix<f64>) {
        wide::crba(self, ws, q, mass);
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

    /// The fused O(n) pass [`algorithms::passivity_torque`] (no matrix is formed; with AVX2
    /// where the CPU has it, [`wide`]); equals the default matrix path M a_r + C v_r + g to
    /// rounding.
    fn do_passivity_torque(
        &self,
        ws: &mut TreeWorkspace<f64>,
        q: &[f64],
        v: &[f64],
        v_r: &[f64],
        a_r: &[f64],
        torque: &mut [f64],
    ) {
        wide::passivity_torque(self, ws, q, v, v_r, a_r, torque);
    }

    /// The workspace must be one made for a model of this size: a foreign one would make a
    /// kernel panic. The trait's checked entry points call this first.
    fn check_workspace(&self, ws: &TreeWorkspace<f64>) -> Result<(), StateError> {
        check_length(Input::Output, ws.dof(), self.dof())
    }
}

impl TreeModel<f64> {
    /// Inverse dynamics `τ = M(q) a + C(q, v) v + g(q)` (RNEA, [`algorithms::rnea`]; with AVX2
    /// where the CPU has it, [`wide`]), checked.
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
        wide::rnea(self, ws, q, v, a, tau);
        Ok(())
    }

    /// Forward dynamics: the acceleration `a` with `M(q) a + C(q, v) v + g(q) = τ` (ABA,
    /// [`algorithms::aba`]; with AVX2 where the CPU has it, [`wide`]), checked.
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
        wide::aba(self, ws, q, v, tau, a);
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

impl ForwardDynamics for TreeModel<f64> {
    /// The articulated-body algorithm ([`algorithms::aba`]; with AVX2 where the CPU has it,
    /// [`wide`]), O(n), allocation-free.
    fn do_forward_dynamics(
        &self,
        ws: &mut TreeWorkspace<f64>,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        a: &mut [f64],
    ) {
        wide::aba(self, ws, q, v, tau, a);
    }
}
