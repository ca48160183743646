//! Closed-form models with written-out M, C (Christoffel) and g, to cross-check the tree
//! algorithms.

use crate::model::{MatrixScratch, RobotModel, matrix_passivity_torque};
use nalgebra::DMatrix;

/// Workspace of the closed-form models: the [`MatrixScratch`] of their passivity torque, which
/// they form from their written-out matrices.
#[derive(Clone, Debug)]
pub struct ClosedFormWorkspace {
    scratch: MatrixScratch,
}

/// The passivity torque of a closed-form model from its matrices: its kernels ignore the
/// workspace, so the scratch can be lent to the matrix path.
macro_rules! passivity_from_matrices {
    () => {
        /// M a_r + C v_r + g from the written-out matrices ([`matrix_passivity_torque`]).
        fn do_passivity_torque(
            &self,
            ws: &mut ClosedFormWorkspace,
            q: &[f64],
            v: &[f64],
            v_r: &[f64],
            a_r: &[f64],
            torque: &mut [f64],
        ) {
            let mut scratch = std::mem::take(&mut ws.scratch);
            matrix_passivity_torque(self, ws, &mut scratch, q, v, v_r, a_r, torque);
            ws.scratch = scratch;
        }
    };
}

/// A single pendulum about a horizontal axis: mass `mass` at distance `length` from the pivot,
/// rotational inertia `inertia_com` about its centre of mass (about the pivot axis), gravity
/// `gravity` (> 0, m/s²). q = 0 hangs straight down.
///
/// `M = I_c + m l²`, `C = 0`, `g(q) = m g₀ l sin q`.
///
/// The equivalent tree: one revolute joint about x, centre of mass at `(0, 0, −l)` in the body
/// frame, gravity `(0, 0, −g₀)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pendulum {
    /// Mass m (kg).
    pub mass: f64,
    /// Distance l from the pivot to the centre of mass (m).
    pub length: f64,
    /// Rotational inertia about the centre of mass, about the pivot axis (kg·m²).
    pub inertia_com: f64,
    /// Gravity g₀ (m/s²).
    pub gravity: f64,
}

impl RobotModel for Pendulum {
    type Workspace = ClosedFormWorkspace;

    fn dof(&self) -> usize {
        1
    }

    fn workspace(&self) -> ClosedFormWorkspace {
        ClosedFormWorkspace {
            scratch: MatrixScratch::new(1),
        }
    }

    fn do_mass_matrix(&self, _: &mut ClosedFormWorkspace, _q: &[f64], mass: &mut DMatrix<f64>) {
        mass[(0, 0)] = self.inertia_com + self.mass * self.length * self.length;
    }

    fn do_coriolis_matrix(
        &self,
        _: &mut ClosedFormWorkspace,
        _q: &[f64],
        _v: &[f64],
        coriolis: &mut DMatrix<f64>,
    ) {
        coriolis[(0, 0)] = 0.0;
    }

    fn do_gravity(&self, _: &mut ClosedFormWorkspace, q: &[f64], gravity: &mut [f64]) {
        gravity[0] = self.mass * self.gravity * self.length * q[0].sin();
    }

    passivity_from_matrices!();
}

/// A planar two-link arm in a vertical plane (Spong's textbook model). Both joints rotate
/// about parallel horizontal axes; `q₁` is measured from the horizontal, `q₂` relative to the
/// first link. Link i has mass `m_i`, centre of mass at `lc_i` along the link, rotational inertia `I_i`
/// about its centre of mass (about the joint axis); link 1 has length `l₁`.
///
/// With `h = −m₂ l₁ lc₂ sin q₂`:
///
/// ```text
/// M₁₁ = m₁lc₁² + m₂(l₁² + lc₂² + 2 l₁ lc₂ cos q₂) + I₁ + I₂
/// M₁₂ = M₂₁ = m₂(lc₂² + l₁ lc₂ cos q₂) + I₂,   M₂₂ = m₂lc₂² + I₂
/// C = [[h q̇₂, h (q̇₁ + q̇₂)], [−h q̇₁, 0]]          (Christoffel symbols of M)
/// g₁ = (m₁lc₁ + m₂l₁) g₀ cos q₁ + m₂lc₂ g₀ cos(q₁ + q₂),   g₂ = m₂lc₂ g₀ cos(q₁ + q₂)
/// ```
///
/// The equivalent tree: revolute joints about x, links along the body y axis (joint 2 at
/// `(0, l₁, 0)` in body 1, centres of mass at `(0, lc_i, 0)`), gravity `(0, 0, −g₀)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLinkArm {
    /// Masses m₁, m₂ (kg).
    pub masses: [f64; 2],
    /// Length l₁ of link 1 (m).
    pub length1: f64,
    /// Distances lc₁, lc₂ of the centres of mass from their joints (m).
    pub com: [f64; 2],
    /// Rotational inertias I₁, I₂ about the centres of mass (kg·m²).
    pub inertia_com: [f64; 2],
    /// Gravity g₀ (m/s²).
    pub gravity: f64,
}

impl RobotModel for TwoLinkArm {
    type Workspace = ClosedFormWorkspace;

    fn dof(&self) -> usize {
        2
    }

    fn workspace(&self) -> ClosedFormWorkspace {
        ClosedFormWorkspace {
            scratch: MatrixScratch::new(2),
        }
    }

    fn do_mass_matrix(&self, _: &mut ClosedFormWorkspace, q: &[f64], mass: &mut DMatrix<f64>) {
        let [m1, m2] = self.masses;
        let [lc1, lc2] = self.com;
        let [i1, i2] = self.inertia_com;
        let l1 = self.length1;
        let c2 = q[1].cos();
        mass[(0, 0)] = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        mass[(0, 1)] = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        mass[(1, 0)] = mass[(0, 1)];
        mass[(1, 1)] = m2 * lc2 * lc2 + i2;
    }

    fn do_coriolis_matrix(
        &self,
        _: &mut ClosedFormWorkspace,
        q: &[f64],
        v: &[f64],
        coriolis: &mut DMatrix<f64>,
    ) {
        // obligation: M.christoffel (the Christoffel symbols of M, written out)
        let h = -self.masses[1] * self.length1 * self.com[1] * q[1].sin();
        coriolis[(0, 0)] = h * v[1];
        coriolis[(0, 1)] = h * (v[0] + v[1]);
        coriolis[(1, 0)] = -h * v[0];
        coriolis[(1, 1)] = 0.0;
    }

    fn do_gravity(&self, _: &mut ClosedFormWorkspace, q: &[f64], gravity: &mut [f64]) {
        let [m1, m2] = self.masses;
        let [lc1, lc2] = self.com;
        let g0 = self.gravity;
        let c12 = (q[0] + q[1]).cos();
        gravity[0] = (m1 * lc1 + m2 * self.length1) * g0 * q[0].cos() + m2 * lc2 * g0 * c12;
        gravity[1] = m2 * lc2 * g0 * c12;
    }

    passivity_from_matrices!();
}
