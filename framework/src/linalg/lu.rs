//! LU factorization with partial pivoting, in place, without allocation after construction.
//!
//! P A = L U, with L unit lower triangular and U upper triangular stored together in one
//! n x n buffer (the usual compact form). Implicit integrators refactor every step, so the
//! buffers are allocated once and reused.

use nalgebra::DMatrix;

/// The matrix was singular to working precision: a zero pivot in the given column.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("matrix is singular to working precision (zero pivot in column {column})")]
pub struct SingularMatrix {
    /// The column whose pivot vanished.
    pub column: usize,
}

/// A reusable LU factorization of n x n matrices.
#[derive(Debug, Clone)]
pub struct LuFactorization {
    factors: DMatrix<f64>,
    pivots: Vec<usize>,
}

impl LuFactorization {
    /// Workspace for n x n matrices.
    pub fn new(n: usize) -> Self {
        Self {
            factors: DMatrix::zeros(n, n),
            pivots: vec![0; n],
        }
    }

    /// Mutable access to the matrix to be factored; fill it, then call [`factor`](Self::factor).
    pub fn matrix_mut(&mut self) -> &mut DMatrix<f64> {
        &mut self.factors
    }

    /// Factors the matrix currently held (overwriting it with L and U).
    pub fn factor(&mut self) -> Result<(), SingularMatrix> {
        let n = self.factors.nrows();
        let a = &mut self.factors;
        for k in 0..n {
            let (mut pivot_row, mut pivot_abs) = (k, a[(k, k)].abs());
            for i in k + 1..n {
                if a[(i, k)].abs() > pivot_abs {
                    (pivot_row, pivot_abs) = (i, a[(i, k)].abs());
                }
            }
            self.pivots[k] = pivot_row;
            if pivot_abs == 0.0 || !pivot_abs.is_finite() {
                return Err(SingularMatrix { column: k });
            }
            if pivot_row != k {
                a.swap_rows(k, pivot_row);
            }
            let inverse_pivot = 1.0 / a[(k, k)];
            for i in k + 1..n {
                a[(i, k)] *= inverse_pivot;
            }
            for j in k + 1..n {
                let akj = a[(k, j)];
                if akj != 0.0 {
                    for i in k + 1..n {
                        a[(i, j)] -= a[(i, k)] * akj;
                    }
                }
            }
        }
        Ok(())
    }

    /// The determinant of the last factored matrix: the product of U's diagonal, with the sign
    /// of the row permutation.
    pub fn determinant(&self) -> f64 {
        let n = self.factors.nrows();
        let mut det = 1.0;
        for k in 0..n {
            det *= self.factors[(k, k)];
            if self.pivots[k] != k {
                det = -det;
            }
        }
        det
    }

    /// Solves A y = b in place (b is overwritten with y), using the last factorization.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.factors.nrows();
        let a = &self.factors;
        for k in 0..n {
            b.swap(k, self.pivots[k]);
        }
        for j in 0..n {
            let bj = b[j];
            if bj != 0.0 {
                for i in j + 1..n {
                    b[i] -= a[(i, j)] * bj;
                }
            }
        }
        for j in (0..n).rev() {
            b[j] /= a[(j, j)];
            let bj = b[j];
            for i in 0..j {
                b[i] -= a[(i, j)] * bj;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_needing_pivoting() {
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 4.0, -1.0, 3.0]);
        let x = [1.0, -2.0, 3.0];
        let mut b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| a[(i, j)] * x[j]).sum())
            .collect();
        let mut lu = LuFactorization::new(3);
        lu.matrix_mut().copy_from(&a);
        lu.factor().unwrap();
        lu.solve_in_place(&mut b);
        for (bi, xi) in b.iter().zip(x) {
            assert!((bi - xi).abs() < 1e-14, "{b:?}");
        }
    }

    #[test]
    fn singular_matrix_is_reported() {
        let mut lu = LuFactorization::new(2);
        lu.matrix_mut()
            .copy_from(&DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]));
        assert_eq!(lu.factor(), Err(SingularMatrix { column: 1 }));
    }
}
