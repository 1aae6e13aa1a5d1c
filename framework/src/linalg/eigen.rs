//! Eigenvalues of real square matrices.

use nalgebra::{Complex, DMatrix};

/// The QR iteration of the Schur decomposition did not converge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the eigenvalue iteration did not converge for a {dimension} x {dimension} matrix")]
pub struct EigenvalueFailure {
    /// Size of the matrix.
    pub dimension: usize,
}

/// All eigenvalues of `matrix`, sorted by decreasing real part (then decreasing imaginary part).
///
/// nalgebra's real Schur decomposition; measured faster than faer up to 64 x 64, which covers
/// every reduced system and integrity block the framework forms.
pub fn eigenvalues(matrix: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, EigenvalueFailure> {
    let n = matrix.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let schur = matrix
        .clone()
        .try_schur(1e-14, 10_000 * n.max(10))
        .ok_or(EigenvalueFailure { dimension: n })?;
    let mut values: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    values.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    Ok(values)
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
