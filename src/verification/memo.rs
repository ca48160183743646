//! Values of a matrix function kept until the matrix changes bit for bit: a constant inertia's
//! eigenvalue range and Cholesky factor are computed once per case instead of at every sample
//! and every right-hand side, with the same bits as a recomputation.

use nalgebra::DMatrix;

/// Whether `a` and `b` hold the same bits (shape included).
pub(super) fn same_bits(a: &DMatrix<f64>, b: &DMatrix<f64>) -> bool {
    // Through the contiguous storage: nalgebra's element iterator is several times slower.
    a.shape() == b.shape()
        && a.as_slice()
            .iter()
            .zip(b.as_slice())
            .all(|(x, y)| x.to_bits() == y.to_bits())
}

/// f(M) for the last M it was asked for, recomputed only when M changes bit for bit (f must be
/// a function of M's bits alone).
pub(super) struct MatrixMemo<T> {
    of: DMatrix<f64>,
    value: Option<T>,
}

impl<T: Copy> MatrixMemo<T> {
    /// An empty memo for n × n matrices.
    pub fn new(n: usize) -> Self {
        Self {
            of: DMatrix::zeros(n, n),
            value: None,
        }
    }

    /// f(m), from the memo when `m` is the matrix of the last call.
    pub fn get(&mut self, m: &DMatrix<f64>, f: impl FnOnce(&DMatrix<f64>) -> T) -> T {
        match self.value {
            Some(v) if same_bits(&self.of, m) => v,
            _ => {
                let v = f(m);
                self.of.copy_from(m);
                self.value = Some(v);
                v
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    #[test]
    fn a_value_is_recomputed_exactly_when_the_matrix_changes() {
        let calls = Cell::new(0);
        let trace = |m: &DMatrix<f64>| {
            calls.set(calls.get() + 1);
            m.trace()
        };
        let mut memo = MatrixMemo::new(2);
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(memo.get(&a, trace), 5.0);
        assert_eq!(memo.get(&a.clone(), trace), 5.0);
        assert_eq!(calls.get(), 1);
        // One entry off by its sign bit only: another matrix.
        let mut b = a.clone();
        b[(0, 1)] = 0.0;
        let mut c = b.clone();
        c[(0, 1)] = -0.0;
        assert_eq!(memo.get(&b, trace), 5.0);
        assert_eq!(memo.get(&c, trace), 5.0);
        assert_eq!(calls.get(), 3);
        // A zero matrix at first: the empty memo computes it.
        let mut fresh = MatrixMemo::new(2);
        assert_eq!(fresh.get(&DMatrix::zeros(2, 2), trace), 0.0);
        assert_eq!(calls.get(), 4);
        assert!(!same_bits(&a, &DMatrix::zeros(3, 3)));
    }
}
