//! The constant-inertia model: M constant symmetric positive definite, C = 0, g constant.
//!
//! Ṁ = 0 = C + Cᵀ holds trivially, so it is the simplest plant on which Theorem 2 applies
//! (a decoupled or coupled set of masses), and the plant of the `constant_inertia` reference
//! vectors.

use super::robot_model::RobotModel;
use nalgebra::DMatrix;
use std::fmt;

/// A plant with constant inertia M (symmetric positive definite), no Coriolis matrix (C = 0)
/// and constant gravity torque g.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantInertia {
    mass: DMatrix<f64>,
    gravity: Vec<f64>,
}

/// Why a constant-inertia model was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum ConstantInertiaError {
    /// The mass matrix is not square, or `gravity` does not have one entry per row.
    Shape {
        /// Rows of the mass matrix.
        rows: usize,
        /// Columns of the mass matrix.
        cols: usize,
        /// Length of the gravity vector.
        gravity: usize,
    },
    /// An entry is NaN or infinite (`row`, `col`; gravity entries have `col = None`).
    NonFinite {
        /// Row (or gravity index).
        row: usize,
        /// Column, `None` for the gravity vector.
        col: Option<usize>,
    },
    /// M(row, col) ≠ M(col, row) beyond rounding (relative 1e-12).
    NotSymmetric {
        /// Row.
        row: usize,
        /// Column.
        col: usize,
    },
    /// The Cholesky factorization failed: M is not positive definite.
    NotPositiveDefinite,
}

impl fmt::Display for ConstantInertiaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Shape {
                rows,
                cols,
                gravity,
            } => write!(
                f,
                "mass matrix is {rows}x{cols} and gravity has {gravity} entries: need n x n and n"
            ),
            Self::NonFinite { row, col: Some(c) } => {
                write!(f, "mass matrix entry ({row}, {c}) is not finite")
            }
            Self::NonFinite { row, col: None } => {
                write!(f, "gravity entry {row} is not finite")
            }
            Self::NotSymmetric { row, col } => {
                write!(f, "mass matrix is not symmetric at ({row}, {col})")
            }
            Self::NotPositiveDefinite => write!(f, "mass matrix is not positive definite"),
        }
    }
}

impl std::error::Error for ConstantInertiaError {}

impl ConstantInertia {
    /// A constant-inertia model from M (`n × n`) and g (`n`).
    ///
    /// # Errors
    /// [`ConstantInertiaError`] if the shapes disagree, an entry is not finite, M is not
    /// symmetric (relative 1e-12) or not positive definite (obligation `M.spd`).
    pub fn new(mass: DMatrix<f64>, gravity: Vec<f64>) -> Result<Self, ConstantInertiaError> {
        let (rows, cols) = mass.shape();
        if rows != cols || gravity.len() != rows {
            return Err(ConstantInertiaError::Shape {
                rows,
                cols,
                gravity: gravity.len(),
            });
        }
        for r in 0..rows {
            for c in 0..cols {
                if !mass[(r, c)].is_finite() {
                    return Err(ConstantInertiaError::NonFinite {
                        row: r,
                        col: Some(c),
                    });
                }
            }
        }
        if let Some(i) = gravity.iter().position(|g| !g.is_finite()) {
            return Err(ConstantInertiaError::NonFinite { row: i, col: None });
        }
        let scale = mass.amax().max(f64::MIN_POSITIVE);
        for r in 0..rows {
            for c in (r + 1)..cols {
                if (mass[(r, c)] - mass[(c, r)]).abs() > 1e-12 * scale {
                    return Err(ConstantInertiaError::NotSymmetric { row: r, col: c });
                }
            }
        }
        // obligation: M.spd
        if mass.clone().cholesky().is_none() {
            return Err(ConstantInertiaError::NotPositiveDefinite);
        }
        Ok(Self { mass, gravity })
    }

    /// A model from a row-major nested list, as in the reference files.
    ///
    /// # Errors
    /// As [`ConstantInertia::new`]; ragged rows are a [`ConstantInertiaError::Shape`] error.
    pub fn from_rows(rows: &[Vec<f64>], gravity: Vec<f64>) -> Result<Self, ConstantInertiaError> {
        let n = rows.len();
        if let Some(bad) = rows.iter().find(|r| r.len() != n) {
            return Err(ConstantInertiaError::Shape {
                rows: n,
                cols: bad.len(),
                gravity: gravity.len(),
            });
        }
        Self::new(DMatrix::from_fn(n, n, |r, c| rows[r][c]), gravity)
    }

    /// The constant inertia matrix M.
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// The constant gravity torque g.
    pub fn gravity_torque(&self) -> &[f64] {
        &self.gravity
    }
}

impl RobotModel for ConstantInertia {
    /// Nothing: every kernel reads the constant matrices.
    type Workspace = ();

    fn dof(&self) -> usize {
        self.gravity.len()
    }

    fn workspace(&self) {}

    fn do_mass_matrix(&self, _: &mut (), _q: &[f64], mass: &mut DMatrix<f64>) {
        mass.copy_from(&self.mass);
    }

    fn do_coriolis_matrix(&self, _: &mut (), _q: &[f64], _v: &[f64], coriolis: &mut DMatrix<f64>) {
        coriolis.fill(0.0);
    }

    fn do_gravity(&self, _: &mut (), _q: &[f64], gravity: &mut [f64]) {
        gravity.copy_from_slice(&self.gravity);
    }

    /// M a_r + g, since C = 0.
    fn do_passivity_torque(
        &self,
        _: &mut (),
        _q: &[f64],
        _v: &[f64],
        _v_r: &[f64],
        a_r: &[f64],
        torque: &mut [f64],
    ) {
        let n = self.dof();
        for (i, out) in torque.iter_mut().enumerate() {
            let mut acc = self.gravity[i];
            for (j, a) in a_r.iter().enumerate().take(n) {
                acc += self.mass[(i, j)] * a;
            }
            *out = acc;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> ConstantInertia {
        ConstantInertia::from_rows(&[vec![2.0, 0.5], vec![0.5, 1.0]], vec![0.1, -0.2]).unwrap()
    }

    /// `M.spd`: only symmetric positive definite, finite matrices are accepted.
    #[test]
    fn rejects_bad_matrices() {
        let bad = |rows: &[Vec<f64>]| ConstantInertia::from_rows(rows, vec![0.0; rows.len()]);
        assert_eq!(
            bad(&[vec![1.0, 2.0], vec![0.0, 1.0]]),
            Err(ConstantInertiaError::NotSymmetric { row: 0, col: 1 })
        );
        assert_eq!(
            bad(&[vec![1.0, 2.0], vec![2.0, 1.0]]),
            Err(ConstantInertiaError::NotPositiveDefinite)
        );
        assert_eq!(
            bad(&[vec![1.0, f64::NAN], vec![0.0, 1.0]]),
            Err(ConstantInertiaError::NonFinite {
                row: 0,
                col: Some(1)
            })
        );
        assert!(matches!(
            bad(&[vec![1.0], vec![0.0, 1.0]]),
            Err(ConstantInertiaError::Shape { .. })
        ));
    }

    /// The fused M a_r + g equals the matrix path M a_r + C v_r + g with C = 0.
    #[test]
    fn fused_torque_equals_matrix_path() {
        let m = model();
        let (q, v, vr, ar) = ([0.3, -0.1], [1.0, 2.0], [0.5, -0.5], [3.0, -4.0]);
        let mut fused = [0.0; 2];
        m.passivity_torque(&mut (), &q, &v, &vr, &ar, &mut fused)
            .unwrap();
        let reference = crate::model::matrix_path::MatrixPath(m.clone());
        let mut matrix = [0.0; 2];
        reference
            .passivity_torque(&mut reference.workspace(), &q, &v, &vr, &ar, &mut matrix)
            .unwrap();
        let expected = [2.0 * 3.0 + 0.5 * -4.0 + 0.1, 0.5 * 3.0 + 1.0 * -4.0 - 0.2];
        for i in 0..2 {
            assert!((fused[i] - expected[i]).abs() < 1e-15, "{fused:?}");
            assert!((matrix[i] - expected[i]).abs() < 1e-15, "{matrix:?}");
        }
    }

    /// The accessors return what was given, and each refusal says which entry or shape.
    #[test]
    fn accessors_and_error_messages() {
        let m = model();
        assert_eq!(m.gravity_torque(), &[0.1, -0.2]);
        let shape = ConstantInertiaError::Shape {
            rows: 2,
            cols: 3,
            gravity: 1,
        };
        assert_eq!(
            shape.to_string(),
            "mass matrix is 2x3 and gravity has 1 entries: need n x n and n"
        );
        let entry = ConstantInertiaError::NonFinite {
            row: 1,
            col: Some(0),
        };
        assert_eq!(entry.to_string(), "mass matrix entry (1, 0) is not finite");
        let gravity = ConstantInertiaError::NonFinite { row: 2, col: None };
        assert_eq!(gravity.to_string(), "gravity entry 2 is not finite");
        let asymmetric = ConstantInertiaError::NotSymmetric { row: 0, col: 1 };
        assert_eq!(
            asymmetric.to_string(),
            "mass matrix is not symmetric at (0, 1)"
        );
        assert_eq!(
            ConstantInertiaError::NotPositiveDefinite.to_string(),
            "mass matrix is not positive definite"
        );
    }

    /// `M.passivity`: Ṁ = 0 and C = 0, so Ṁ = C + Cᵀ at every state.
    #[test]
    fn passivity_holds_trivially() {
        let m = model();
        let ws = &mut (); // a constant model needs no scratch
        let mut c = DMatrix::from_element(2, 2, 1.0);
        m.coriolis_matrix(ws, &[0.3, -2.0], &[5.0, 1.0], &mut c)
            .unwrap();
        assert_eq!(c, DMatrix::zeros(2, 2));
        let mut m0 = DMatrix::zeros(2, 2);
        let mut m1 = DMatrix::zeros(2, 2);
        m.mass_matrix(ws, &[0.0, 0.0], &mut m0).unwrap();
        m.mass_matrix(ws, &[1.0, -1.0], &mut m1).unwrap();
        assert_eq!(m0, m1, "M does not depend on q, so dM/dt = 0");
    }

    #[test]
    fn checked_calls_reject_bad_states() {
        let m = model();
        let ws = &mut ();
        let mut out = [0.0; 2];
        assert!(m.gravity(ws, &[0.0], &mut out).is_err());
        assert!(
            m.passivity_torque(
                ws,
                &[0.0; 2],
                &[f64::NAN, 0.0],
                &[0.0; 2],
                &[0.0; 2],
                &mut out
            )
            .is_err()
        );
        let mut wrong = DMatrix::zeros(3, 3);
        assert!(m.mass_matrix(ws, &[0.0; 2], &mut wrong).is_err());
    }
}
