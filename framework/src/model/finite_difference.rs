//! Central finite differences: the default Jacobian and parameter derivative.
//!
//! Step for component j: h_j = eps^(1/3) * max(1, |x_j|), which balances the O(h^2)
//! truncation error of the central difference against the O(eps/h) rounding error.

use nalgebra::DMatrix;

use super::{FieldError, MeanField, VectorField};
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

/// J(x) v ~ (f(x + h v) - f(x - h v)) / (2 h), h = eps^(1/3) (1 + |x|) / |v|: the default
/// Jacobian-vector product, O(h^2) accurate at two evaluations.
pub fn jacobian_vector_product<F: VectorField + ?Sized>(
    field: &F,
    x: &[f64],
    p: &[f64],
    v: &[f64],
    out: &mut [f64],
) -> Result<(), FieldError> {
    let v_norm = crate::linalg::norm(v);
    if v_norm == 0.0 {
        out.fill(0.0);
        return Ok(());
    }
    let h = CUBE_ROOT_EPSILON * (1.0 + crate::linalg::norm(x)) / v_norm;
    let mut shifted: Vec<f64> = x.iter().zip(v).map(|(x, v)| x + h * v).collect();
    field.eval(&shifted, p, out)?;
    let mut minus = vec![0.0; x.len()];
    for ((s, x), v) in shifted.iter_mut().zip(x).zip(v) {
        *s = x - h * v;
    }
    field.eval(&shifted, p, &mut minus)?;
    for (o, m) in out.iter_mut().zip(&minus) {
        *o = (*o - m) / (2.0 * h);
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
    // On the stack for small systems: collocation asks for this at every point of an orbit.
    let mut buffers = SmallVector::<{ 2 * SMALL }>::zeros(p.len() + n);
    let (shifted, minus) = buffers.split_at_mut(p.len());
    shifted.copy_from_slice(p);
    let h = step(p[k]);
    shifted[k] = p[k] + h;
    field.eval(x, shifted, out)?;
    shifted[k] = p[k] - h;
    field.eval(x, shifted, minus)?;
    for (o, m) in out.iter_mut().zip(minus.iter()) {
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

/// [`MeanField::unit_derivatives`] by central differences of `eval_units`: D_y g (d x d) into
/// `by_state` and D_m g (d x c) into `by_mean`, column-major.
pub fn unit_derivatives<M: MeanField + ?Sized>(
    model: &M,
    y: &[f64],
    mean: &[f64],
    p: &[f64],
    by_state: &mut [f64],
    by_mean: &mut [f64],
) -> Result<(), FieldError> {
    let (d, c) = (y.len(), mean.len());
    // (y, mean) side by side: column k of the combined derivative moves entry k.
    let mut buffers = SmallVector::<64>::zeros(2 * (d + c) + 2 * d);
    let (point, rest) = buffers.split_at_mut(d + c);
    let (shifted, rest) = rest.split_at_mut(d + c);
    let (plus, minus) = rest.split_at_mut(d);
    point[..d].copy_from_slice(y);
    point[d..].copy_from_slice(mean);
    shifted.copy_from_slice(point);
    for k in 0..d + c {
        let h = step(point[k]);
        for (sign, out) in [(1.0, &mut *plus), (-1.0, &mut *minus)] {
            shifted[k] = point[k] + sign * h;
            model.eval_units(&shifted[..d], &shifted[d..], p, out)?;
        }
        shifted[k] = point[k];
        let column = if k < d {
            &mut by_state[k * d..(k + 1) * d]
        } else {
            &mut by_mean[(k - d) * d..(k - d + 1) * d]
        };
        for row in 0..d {
            column[row] = (plus[row] - minus[row]) / (2.0 * h);
        }
    }
    Ok(())
}

/// [`MeanField::coupling_derivative`] by central differences of `add_coupling`: D phi (c x d,
/// column-major) into `out`.
pub fn coupling_derivative<M: MeanField + ?Sized>(
    model: &M,
    y: &[f64],
    out: &mut [f64],
) -> Result<(), FieldError> {
    let (d, c) = (y.len(), model.coupling_dimension());
    let mut buffers = SmallVector::<64>::zeros(d + 2 * c);
    let (shifted, rest) = buffers.split_at_mut(d);
    let (plus, minus) = rest.split_at_mut(c);
    shifted.copy_from_slice(y);
    for col in 0..d {
        let h = step(y[col]);
        plus.fill(0.0);
        minus.fill(0.0);
        shifted[col] = y[col] + h;
        model.add_coupling(shifted, plus)?;
        shifted[col] = y[col] - h;
        model.add_coupling(shifted, minus)?;
        shifted[col] = y[col];
        for row in 0..c {
            out[col * c + row] = (plus[row] - minus[row]) / (2.0 * h);
        }
    }
    Ok(())
}
