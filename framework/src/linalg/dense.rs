//! Dense factorizations of large matrices, by faer.
//!
//! nalgebra serves the small matrices of reduced systems (static sizes, on the stack); from a
//! few dozen unknowns on, faer's blocked and parallel kernels are the better tool. These are
//! the entry points for matrices the framework does form: assembled Jacobians of medium-size
//! fields, and the exact preconditioner [`DenseLu`] that turns GMRES into a direct solve.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{evd_real, evd_scratch, ComputeEigenvectors};
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{Mat, Par};
use nalgebra::{Complex, DMatrix};

use super::{EigenvalueFailure, Preconditioner};

fn to_faer(matrix: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(matrix.nrows(), matrix.ncols(), |i, j| matrix[(i, j)])
}

/// All eigenvalues of a square matrix by faer's dense eigensolver (Hessenberg reduction and a
/// multishift QR), sorted by decreasing real part, then decreasing imaginary part.
///
/// Sequential: on the project machine faer's parallel eigensolver was slower than its
/// sequential one at every size measured, 1.1 to 2 times at n = 128 to 1024
/// (`benches/peers/dense_eigenvalues.py`, docs/benchmarks.md), and the framework's own
/// parallelism (scan points, sweep paths) already runs these calls side by side.
pub fn dense_eigenvalues(matrix: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, EigenvalueFailure> {
    let n = matrix.nrows();
    let failure = EigenvalueFailure { dimension: n };
    if n == 0 {
        return Ok(Vec::new());
    }
    let a = to_faer(matrix);
    let (mut re, mut im) = (Diag::<f64>::zeros(n), Diag::<f64>::zeros(n));
    let none = ComputeEigenvectors::No;
    let scratch = evd_scratch::<f64>(n, none, none, Par::Seq, Default::default());
    let mut buffer = MemBuffer::try_new(scratch).map_err(|_| failure)?;
    evd_real(
        a.as_ref(),
        re.as_mut(),
        im.as_mut(),
        None,
        None,
        Par::Seq,
        MemStack::new(&mut buffer),
        Default::default(),
    )
    .map_err(|_| failure)?;
    let mut values: Vec<Complex<f64>> = re
        .column_vector()
        .iter()
        .zip(im.column_vector().iter())
        .map(|(&re, &im)| Complex::new(re, im))
        .collect();
    values.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    Ok(values)
}

/// The LU factorization with partial pivoting of a dense matrix, by faer; as a
/// [`Preconditioner`] it applies the exact inverse.
pub struct DenseLu {
    lu: PartialPivLu<f64>,
    n: usize,
}

impl DenseLu {
    /// Factors `matrix` (square).
    pub fn new(matrix: &DMatrix<f64>) -> Self {
        Self {
            lu: to_faer(matrix).partial_piv_lu(),
            n: matrix.nrows(),
        }
    }

    /// Overwrites `b` with the solution of A x = b.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let mut rhs = Mat::from_fn(self.n, 1, |i, _| b[i]);
        self.lu.solve_in_place(&mut rhs);
        for (i, x) in b.iter_mut().enumerate() {
            *x = rhs[(i, 0)];
        }
    }
}

impl Preconditioner for DenseLu {
    fn apply(&self, r: &[f64], out: &mut [f64]) {
        out.copy_from_slice(r);
        self.solve_in_place(out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_come_sorted_by_real_then_imaginary_part_and_an_empty_matrix_has_none() {
        // diag(-1, [[0, -3], [3, 0]], 2) permuted: eigenvalues 2, 3i, -3i, -1 in that order.
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                -1.0, 0.0, 0.0, 0.0, //
                0.0, 0.0, 0.0, -3.0, //
                0.0, 0.0, 2.0, 0.0, //
                0.0, 3.0, 0.0, 0.0,
            ],
        );
        let values = dense_eigenvalues(&a).unwrap();
        let expected = [
            Complex::new(2.0, 0.0),
            Complex::new(0.0, 3.0),
            Complex::new(0.0, -3.0),
            Complex::new(-1.0, 0.0),
        ];
        assert_eq!(values.len(), 4);
        for (z, e) in values.iter().zip(&expected) {
            assert!((z - e).norm() < 1e-12, "{values:?}");
        }
        assert!(dense_eigenvalues(&DMatrix::zeros(0, 0)).unwrap().is_empty());
    }
}
