//! The passivity torque M a_r + C v_r + g formed from the three matrices: O(n²) after their
//! cost, the reference that a fused O(n) recursion must equal to rounding.

use super::forward::ForwardDynamics;
use super::robot_model::RobotModel;
use crate::error::{Input, StateError, check_length};
use nalgebra::DMatrix;

/// Scratch for the matrix path: M, C and g of one evaluation, sized once.
#[derive(Clone, Debug, Default)]
pub struct MatrixScratch {
    mass: DMatrix<f64>,
    coriolis: DMatrix<f64>,
    gravity: Vec<f64>,
}

impl MatrixScratch {
    /// Scratch for a model with `dof` degrees of freedom. Allocates.
    pub fn new(dof: usize) -> Self {
        Self {
            mass: DMatrix::zeros(dof, dof),
            coriolis: DMatrix::zeros(dof, dof),
            gravity: vec![0.0; dof],
        }
    }
}

/// M(q) a_r + C(q, v) v_r + g(q) from `model`'s matrix kernels, into `torque`, with `scratch`
/// sized for the model. For an implementation of [`RobotModel::do_passivity_torque`] that has
/// no fused recursion. Allocates nothing.
///
/// # Panics
/// If a slice or the scratch does not have the model's size (the caller's kernel contract).
#[allow(clippy::too_many_arguments)] // the kernel's six arguments, and the two scratches
pub fn matrix_passivity_torque<R: RobotModel + ?Sized>(
    model: &R,
    ws: &mut R::Workspace,
    scratch: &mut MatrixScratch,
    q: &[f64],
    v: &[f64],
    v_r: &[f64],
    a_r: &[f64],
    torque: &mut [f64],
) {
    model.do_mass_matrix(ws, q, &mut scratch.mass);
    model.do_coriolis_matrix(ws, q, v, &mut scratch.coriolis);
    model.do_gravity(ws, q, &mut scratch.gravity);
    let n = model.dof();
    for (i, out) in torque.iter_mut().enumerate().take(n) {
        let mut acc = scratch.gravity[i];
        for j in 0..n {
            acc += scratch.mass[(i, j)] * a_r[j] + scratch.coriolis[(i, j)] * v_r[j];
        }
        *out = acc;
    }
}

/// `M` with its passivity torque formed from the matrices ([`matrix_passivity_torque`]) instead
/// of its own kernel: the reference path, to check a fused recursion against, or to run a model
/// whose fused kernel is in doubt. Every other kernel is `M`'s.
#[derive(Clone, Debug, PartialEq)]
pub struct MatrixPath<M>(pub M);

/// The workspace of a [`MatrixPath`]: the wrapped model's, and the matrices' scratch.
#[derive(Clone, Debug)]
pub struct MatrixPathWorkspace<W> {
    /// The wrapped model's workspace.
    pub inner: W,
    /// M, C, g.
    pub scratch: MatrixScratch,
}

impl<M: RobotModel> RobotModel for MatrixPath<M> {
    type Workspace = MatrixPathWorkspace<M::Workspace>;

    fn dof(&self) -> usize {
        self.0.dof()
    }

    fn workspace(&self) -> Self::Workspace {
        MatrixPathWorkspace {
            inner: self.0.workspace(),
            scratch: MatrixScratch::new(self.0.dof()),
        }
    }

    fn do_mass_matrix(&self, ws: &mut Self::Workspace, q: &[f64], mass: &mut DMatrix<f64>) {
        self.0.do_mass_matrix(&mut ws.inner, q, mass);
    }

    fn do_coriolis_matrix(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        v: &[f64],
        coriolis: &mut DMatrix<f64>,
    ) {
        self.0.do_coriolis_matrix(&mut ws.inner, q, v, coriolis);
    }

    fn do_gravity(&self, ws: &mut Self::Workspace, q: &[f64], gravity: &mut [f64]) {
        self.0.do_gravity(&mut ws.inner, q, gravity);
    }

    fn do_passivity_torque(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        v: &[f64],
        v_r: &[f64],
        a_r: &[f64],
        torque: &mut [f64],
    ) {
        matrix_passivity_torque(
            &self.0,
            &mut ws.inner,
            &mut ws.scratch,
            q,
            v,
            v_r,
            a_r,
            torque,
        );
    }

    fn check_workspace(&self, ws: &Self::Workspace) -> Result<(), StateError> {
        self.0.check_workspace(&ws.inner)?;
        check_length(Input::Output, ws.scratch.gravity.len(), self.0.dof())
    }
}

impl<M: ForwardDynamics> ForwardDynamics for MatrixPath<M> {
    fn do_forward_dynamics(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        a: &mut [f64],
    ) {
        self.0.do_forward_dynamics(&mut ws.inner, q, v, tau, a);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A model with a nonzero C and a deliberately wrong fused kernel: the matrix path must use
    /// the three matrices and never the model's own fused torque.
    struct Spinning;

    impl RobotModel for Spinning {
        type Workspace = ();
        fn dof(&self) -> usize {
            2
        }
        fn workspace(&self) {}
        fn do_mass_matrix(&self, _: &mut (), _: &[f64], m: &mut DMatrix<f64>) {
            m.copy_from(&DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0]));
        }
        fn do_coriolis_matrix(&self, _: &mut (), _: &[f64], v: &[f64], c: &mut DMatrix<f64>) {
            c.copy_from(&DMatrix::from_row_slice(2, 2, &[0.0, v[0], -v[0], 0.0]));
        }
        fn do_gravity(&self, _: &mut (), _: &[f64], g: &mut [f64]) {
            g.copy_from_slice(&[0.1, -0.2]);
        }
        fn do_passivity_torque(
            &self,
            _: &mut (),
            _: &[f64],
            _: &[f64],
            _: &[f64],
            _: &[f64],
            torque: &mut [f64],
        ) {
            torque.fill(f64::NAN);
        }
    }

    #[test]
    fn the_matrix_path_is_m_ar_plus_c_vr_plus_g() {
        let model = MatrixPath(Spinning);
        let mut ws = model.workspace();
        let (q, v, vr, ar) = ([0.3, -0.1], [1.0, 2.0], [0.5, -0.5], [3.0, -4.0]);
        let mut torque = [0.0; 2];
        model
            .passivity_torque(&mut ws, &q, &v, &vr, &ar, &mut torque)
            .unwrap();
        let expected = [
            2.0 * 3.0 + 0.5 * -4.0 + 0.1 + 1.0 * -0.5,
            0.5 * 3.0 + 1.0 * -4.0 - 0.2 - 1.0 * 0.5,
        ];
        for i in 0..2 {
            assert!((torque[i] - expected[i]).abs() < 1e-15, "{torque:?}");
        }
        // A workspace sized for another model is refused at the door.
        let mut foreign = MatrixPathWorkspace {
            inner: (),
            scratch: MatrixScratch::new(3),
        };
        assert!(
            model
                .passivity_torque(&mut foreign, &q, &v, &vr, &ar, &mut torque)
                .is_err()
        );
    }
}
