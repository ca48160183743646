//! The extreme eigenvalues of a symmetric matrix by faer's self-adjoint eigendecomposition,
//! with its scratch memory made once: the one place where the crate's nalgebra matrices meet
//! faer (nalgebra's `DMatrix` is column-major, so faer reads it in place through a slice, as
//! DESIGN.md asks, without faer-ext and its older nalgebra).

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::{MatRef, Par};
use nalgebra::DMatrix;

/// faer's eigendecomposition did not converge (`faer::linalg::evd::EvdError`), or the matrix
/// has a non-finite entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EigenFailure;

/// The eigenvalues of symmetric n×n matrices, computed by faer (`self_adjoint_evd`, no
/// eigenvectors, sequential) in preallocated scratch memory: after [`SymmetricEigenvalues::new`]
/// no call allocates.
pub struct SymmetricEigenvalues {
    n: usize,
    buffer: MemBuffer,
    values: Diag<f64>,
}

impl std::fmt::Debug for SymmetricEigenvalues {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SymmetricEigenvalues")
            .field("n", &self.n)
            .finish_non_exhaustive()
    }
}

impl SymmetricEigenvalues {
    /// Scratch memory for `n`×`n` matrices. Allocates.
    pub fn new(n: usize) -> Self {
        let req = evd::self_adjoint_evd_scratch::<f64>(
            n,
            ComputeEigenvectors::No,
            Par::Seq,
            Default::default(),
        );
        Self {
            n,
            buffer: MemBuffer::new(req),
            values: Diag::zeros(n),
        }
    }

    /// The size the scratch memory is for.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The smallest and the largest eigenvalue (λ_m, λ_M) of the symmetric matrix `m`; only its
    /// lower triangle is read.
    ///
    /// # Errors
    /// [`EigenFailure`] if `m` has a non-finite entry or faer's iteration does not converge.
    ///
    /// # Panics
    /// If `m` is not `dim()`×`dim()` (a programming error: the callers size it from the model).
    pub fn extremes(&mut self, m: &DMatrix<f64>) -> Result<(f64, f64), EigenFailure> {
        let n = self.n;
        assert!(
            m.nrows() == n && m.ncols() == n,
            "SymmetricEigenvalues sized for {n}×{n}, given {}×{}",
            m.nrows(),
            m.ncols()
        );
        if n == 0 {
            return Ok((f64::NAN, f64::NAN));
        }
        if m.iter().any(|x| !x.is_finite()) {
            return Err(EigenFailure);
        }
        // nalgebra stores column-major with stride n: faer reads the same memory.
        let a = MatRef::from_column_major_slice(m.as_slice(), n, n);
        evd::self_adjoint_evd(
            a,
            self.values.as_mut(),
            None,
            Par::Seq,
            MemStack::new(&mut self.buffer),
            Default::default(),
        )
        .map_err(|_| EigenFailure)?;
        // Nondecreasing order.
        let v = self.values.column_vector();
        Ok((v[0], v[n - 1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix;

    /// faer's extremes agree with nalgebra's symmetric eigendecomposition on random SPD
    /// matrices, and the order is (smallest, largest).
    #[test]
    fn extremes_agree_with_nalgebra() {
        let mut rng = SplitMix(3);
        for n in 1..=9 {
            let mut eig = SymmetricEigenvalues::new(n);
            for _ in 0..20 {
                let a = DMatrix::from_fn(n, n, |_, _| rng.symmetric());
                let m = &a * a.transpose() + DMatrix::identity(n, n) * 1e-3;
                let (lo, hi) = eig.extremes(&m).unwrap();
                let e = m.clone().symmetric_eigenvalues();
                let scale = e.max().abs().max(1.0);
                assert!((lo - e.min()).abs() <= 1e-12 * scale, "{lo} vs {}", e.min());
                assert!((hi - e.max()).abs() <= 1e-12 * scale, "{hi} vs {}", e.max());
                assert!(lo <= hi);
            }
        }
    }

    #[test]
    fn non_finite_entries_are_refused() {
        let mut eig = SymmetricEigenvalues::new(2);
        let m = DMatrix::from_row_slice(2, 2, &[1.0, f64::NAN, f64::NAN, 1.0]);
        assert_eq!(eig.extremes(&m), Err(EigenFailure));
    }
}
