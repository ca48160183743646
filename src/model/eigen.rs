//! The extreme eigenvalues λ_m, λ_M of a mass matrix, which bound its quadratic form (16).

use nalgebra::{DMatrix, SymmetricEigen};

/// The extreme eigenvalues of a symmetric matrix, here the mass matrix:
/// `λ_m |x|² ≤ xᵀ M x ≤ λ_M |x|²` for every x (`M.eigen-bounds`, used by the
/// bound (16) of Lemma 4).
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
