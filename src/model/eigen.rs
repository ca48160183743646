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

#[cfg(test)]
mod tests {
    use super::*;

    /// `M.eigen-bounds`: the bounds are the extreme eigenvalues of the symmetric part: of diag(1, 3) rotated by
    /// 30°, 1 and 3; a skew part added changes nothing (xᵀ(A − Aᵀ)x = 0).
    #[test]
    fn bounds_are_the_eigenvalues_of_the_symmetric_part() {
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let r = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]);
        let m = &r
            * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 3.0]))
            * r.transpose();
        let skew = DMatrix::from_row_slice(2, 2, &[0.0, 0.7, -0.7, 0.0]);
        for a in [m.clone(), &m + &skew] {
            let b = eigen_bounds(&a);
            assert!(
                (b.min - 1.0).abs() < 1e-14 && (b.max - 3.0).abs() < 1e-14,
                "{b:?}"
            );
        }
    }
}
