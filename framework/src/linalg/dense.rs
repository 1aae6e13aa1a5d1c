//! Dense factorizations of large matrices, by faer.
//!
//! nalgebra serves the small matrices of reduced systems (static sizes, on the stack); from a
//! few dozen unknowns on, faer's blocked and parallel kernels are the better tool. These are
//! the entry points for matrices the framework does form: assembled Jacobians of medium-size
//! fields, and the exact preconditioner [`DenseLu`] that turns GMRES into a direct solve.

use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::Mat;
use nalgebra::{Complex, DMatrix};

use super::{EigenvalueFailure, Preconditioner};

fn to_faer(matrix: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(matrix.nrows(), matrix.ncols(), |i, j| matrix[(i, j)])
}

/// All eigenvalues of a square matrix by faer's dense eigensolver (Hessenberg reduction and a
/// multishift QR), sorted by decreasing real part, then decreasing imaginary part.
pub fn dense_eigenvalues(matrix: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, EigenvalueFailure> {
    let n = matrix.nrows();
    let mut values = to_faer(matrix)
        .eigenvalues()
        .map_err(|_| EigenvalueFailure { dimension: n })?;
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
