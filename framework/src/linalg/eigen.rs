//! Eigenvalues of real square matrices.

use nalgebra::{Complex, DMatrix};

/// The QR iteration of the Schur decomposition did not converge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the eigenvalue iteration did not converge for a {dimension} x {dimension} matrix")]
pub struct EigenvalueFailure {
    /// Size of the matrix.
    pub dimension: usize,
}

/// The eigenvalues of an N x N matrix through nalgebra's statically sized Schur decomposition.
macro_rules! fixed {
    ($matrix:expr, $n:literal) => {{
        let m = nalgebra::SMatrix::<f64, $n, $n>::from_fn(|i, j| $matrix[(i, j)]);
        let schur = m
            .try_schur(TOLERANCE, iterations($n))
            .ok_or(EigenvalueFailure { dimension: $n })?;
        schur.complex_eigenvalues().iter().copied().collect()
    }};
}

/// Above this size (with the `faer` feature) [`eigenvalues`] hands the matrix to faer.
pub const FAER_FROM: usize = 64;

/// All eigenvalues of `matrix`, sorted by decreasing real part (then decreasing imaginary part).
///
/// nalgebra's real Schur decomposition up to [`FAER_FROM`] x [`FAER_FROM`] (measured faster
/// than faer there, and every reduced system and integrity block the framework forms is that
/// small), faer's dense eigensolver above it when the `faer` feature is on: nalgebra's Schur
/// iteration is slower there and fails to converge on some matrices of a few hundred rows
/// (it did on a random 1024 x 1024 matrix).
pub fn eigenvalues(matrix: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, EigenvalueFailure> {
    let n = matrix.nrows();
    #[cfg(feature = "faer")]
    if n > FAER_FROM {
        return super::dense::dense_eigenvalues(matrix);
    }
    let mut values = match n {
        0 => Vec::new(),
        // Fixed sizes keep the small matrices of reduced systems and integrity blocks on the
        // stack: scans compute millions of them.
        1 => vec![Complex::new(matrix[(0, 0)], 0.0)],
        2 => fixed!(matrix, 2),
        3 => fixed!(matrix, 3),
        4 => fixed!(matrix, 4),
        5 => fixed!(matrix, 5),
        6 => fixed!(matrix, 6),
        7 => fixed!(matrix, 7),
        8 => fixed!(matrix, 8),
        _ => {
            let schur = matrix
                .clone()
                .try_schur(TOLERANCE, iterations(n))
                .ok_or(EigenvalueFailure { dimension: n })?;
            schur.complex_eigenvalues().iter().copied().collect()
        }
    };
    values.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    Ok(values)
}

/// Deflation tolerance of the Schur iteration (f64::EPSILON fails to converge on matrices with
/// many repeated eigenvalues, such as full Jacobians at cluster states).
const TOLERANCE: f64 = 1e-14;

fn iterations(n: usize) -> usize {
    10_000 * n.max(10)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_a_rotation_and_a_triangular_matrix() {
        let rotation = DMatrix::from_row_slice(2, 2, &[0.0, -2.0, 2.0, 0.0]);
        let values = eigenvalues(&rotation).unwrap();
        assert!((values[0].re).abs() < 1e-14 && (values[0].im - 2.0).abs() < 1e-14);
        assert!((values[1].im + 2.0).abs() < 1e-14);
        let triangular =
            DMatrix::from_row_slice(3, 3, &[1.0, 5.0, 7.0, 0.0, -3.0, 2.0, 0.0, 0.0, 0.5]);
        let values = eigenvalues(&triangular).unwrap();
        let real: Vec<f64> = values.iter().map(|v| v.re).collect();
        for (got, want) in real.iter().zip([1.0, 0.5, -3.0]) {
            assert!((got - want).abs() < 1e-13, "{real:?}");
        }
    }
}
