//! Lemma 4's storage function U(t, s) = ½ sᵀ M(ξ(t)) s, (16).

use crate::error::{Input, StateError, check_square_matrix, check_vector};
use nalgebra::DMatrix;

/// U(t, s) = ½ sᵀ M s, equation (16).
///
/// # Errors
/// [`StateError`] if `mass` is not `s.len() × s.len()` or an entry is not finite.
// obligation: L4.decrease
pub fn storage(mass: &DMatrix<f64>, s: &[f64]) -> Result<f64, StateError> {
    let n = s.len();
    check_square_matrix(Input::MassMatrix, mass, n)?;
    check_vector(Input::Sliding, s, n)?;
    Ok(quadratic_form(mass, s))
}

/// ½ sᵀ M s on checked inputs.
pub(super) fn quadratic_form(mass: &DMatrix<f64>, s: &[f64]) -> f64 {
    let n = s.len();
    let mut acc = 0.0;
    for i in 0..n {
        let mut row = 0.0;
        for j in 0..n {
            row += mass[(i, j)] * s[j];
        }
        acc += s[i] * row;
    }
    0.5 * acc
}
