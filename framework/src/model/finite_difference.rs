//! Central finite differences: the default Jacobian and parameter derivative.
//!
//! Step for component j: h_j = eps^(1/3) * max(1, |x_j|), which balances the O(h^2)
//! truncation error of the central difference against the O(eps/h) rounding error.

use nalgebra::DMatrix;

use super::{FieldError, VectorField};
use crate::linalg::SmallVector;

/// Dimensions up to this use stack buffers.
const SMALL: usize = 32;

/// eps^(1/3) for f64.
const CUBE_ROOT_EPSILON: f64 = 6.055_454_452_393_339_5e-6;

fn step(value: f64) -> f64 {
    CUBE_ROOT_EPSILON * value.abs().max(1.0)
}

/// J_ij ~ (f_i(x + h_j e_j) - f_i(x - h_j e_j)) / (2 h_j).
pub fn jacobian<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    out: &mut DMatrix<f64>,
) -> Result<(), FieldError> {
    jacobian_with_step(field, x, p, CUBE_ROOT_EPSILON, out)
}

/// The same with h_j = `relative_step` * max(1, |x_j|). A Jacobian that is differentiated
/// once more (inside a test function continued by Newton's method) wants a larger step than
/// eps^(1/3): its rounding error eps/h is noise to the outer iteration, while the truncation
/// error h^2 f'''/6 varies smoothly (and vanishes for fields quadratic in the state).
pub fn jacobian_with_step<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    relative_step: f64,
    out: &mut DMatrix<f64>,
) -> Result<(), FieldError> {
    let n = field.dimension();
    let step = |value: f64| relative_step * value.abs().max(1.0);
    // Small systems (reduced fields, scans) work on the stack.
    let mut buffers = SmallVector::<{ 3 * SMALL }>::zeros(3 * n);
    let (shifted, rest) = buffers.split_at_mut(n);
    let (plus, minus) = rest.split_at_mut(n);
    shifted.copy_from_slice(x);
    for j in 0..n {
        let h = step(x[j]);
        shifted[j] = x[j] + h;
        field.eval(shifted, p, plus)?;
        shifted[j] = x[j] - h;
        field.eval(shifted, p, minus)?;
        shifted[j] = x[j];
        let width = 2.0 * h;
        for i in 0..n {
            out[(i, j)] = (plus[i] - minus[i]) / width;
        }
    }
    Ok(())
}

/// d f / d p_k ~ (f(x; p + h e_k) - f(x; p - h e_k)) / (2 h).
pub fn parameter_derivative<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    k: usize,
    out: &mut [f64],
) -> Result<(), FieldError> {
    let n = field.dimension();
    let mut shifted = p.to_vec();
    let mut minus = vec![0.0; n];
    let h = step(p[k]);
    shifted[k] = p[k] + h;
    field.eval(x, &shifted, out)?;
    shifted[k] = p[k] - h;
    field.eval(x, &shifted, &mut minus)?;
    for (o, m) in out.iter_mut().zip(&minus) {
        *o = (*o - m) / (2.0 * h);
    }
    Ok(())
}

/// Largest |J_analytic - J_fd| relative to max(1, |J_fd|) over all entries: the check behind
/// every model's "analytic Jacobian equals finite differences" test.
pub fn jacobian_mismatch<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
) -> Result<f64, FieldError> {
    let n = field.dimension();
    let mut analytic = DMatrix::zeros(n, n);
    let mut numeric = DMatrix::zeros(n, n);
    field.jacobian(x, p, &mut analytic)?;
    jacobian(field, x, p, &mut numeric)?;
    Ok(analytic
        .iter()
        .zip(numeric.iter())
        .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
        .fold(0.0, f64::max))
}
