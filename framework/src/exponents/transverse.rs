//! Exponents transverse to the synchronized subspace of a model without S_N.
//!
//! A field symmetric under a group transitive on its units but not under all permutations (a
//! lattice's translations: a discretised PDE) keeps the synchronized subspace Fix (all units
//! equal) invariant, and its Jacobian at a state in Fix commutes with the group. The
//! orthogonal complement of Fix (the perturbations of zero mean) is then invariant too, but J
//! does not act on it as copies of one small matrix: each Fourier mode of the lattice has its
//! own exponents. They are the eigenvalues of J restricted to the complement, found here
//! densely. With the Householder reflection H of the unit vector s = (1, ..., 1)/sqrt(N) onto
//! e_0, the matrix (H x I_d) J (H x I_d) is block diagonal: its first d x d block is the
//! reduced Jacobian and the rest, of dimension (N - 1) d, is the restriction.

use crate::linalg::DMatrix;
use crate::model::{FieldError, Model};
use crate::symmetry::phase_rotation;

/// Largest state dimension whose full Jacobian is formed for transverse exponents.
pub const MAX_TRANSVERSE_DIMENSION: usize = 2048;

/// A transverse matrix that cannot be formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TransverseError {
    /// The field is too large for a dense Jacobian.
    #[error(
        "the transverse exponents of a synchronized state of dimension {dimension} need the \
         full Jacobian; dense matrices are formed up to dimension {MAX_TRANSVERSE_DIMENSION}"
    )]
    TooLarge {
        /// The state dimension.
        dimension: usize,
    },
    /// The field could not be evaluated.
    #[error(transparent)]
    Field(#[from] FieldError),
}

/// The co-rotating Jacobian J - omega T of `model` at the synchronized state with unit state
/// `unit`, restricted to the perturbations of zero mean: an (N - 1) d square matrix.
pub fn synchronized_transverse_matrix(
    model: &dyn Model,
    unit: &[f64],
    p: &[f64],
    frequency: Option<f64>,
) -> Result<DMatrix<f64>, TransverseError> {
    let layout = model.layout();
    let (units, d) = (layout.units, layout.unit_dimension);
    let n = units * d;
    if n > MAX_TRANSVERSE_DIMENSION {
        return Err(TransverseError::TooLarge { dimension: n });
    }
    let x: Vec<f64> = (0..units).flat_map(|_| unit.iter().copied()).collect();
    let mut jacobian = dense_jacobian(model, &x, p)?;
    if let Some(omega) = frequency {
        phase_rotation::co_rotate(layout, omega, &mut jacobian);
    }
    // H = I - 2 v v^T with v = (e_0 - s) / |e_0 - s|, s = (1, ..., 1) / sqrt(N): H e_0 = s.
    let s = 1.0 / (units as f64).sqrt();
    let mut v: Vec<f64> = vec![-s; units];
    v[0] += 1.0;
    let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
    v.iter_mut().for_each(|a| *a /= norm);
    // (H x I_d) M = M - 2 (v x I_d)((v x I_d)^T M), applied to rows then (transposed) columns.
    let reflect_rows = |m: &mut DMatrix<f64>| {
        let columns = m.ncols();
        for c in 0..d {
            for col in 0..columns {
                let dot: f64 = (0..units).map(|k| v[k] * m[(k * d + c, col)]).sum();
                for k in 0..units {
                    m[(k * d + c, col)] -= 2.0 * v[k] * dot;
                }
            }
        }
    };
    reflect_rows(&mut jacobian);
    let mut transposed = jacobian.transpose();
    reflect_rows(&mut transposed);
    let reflected = transposed.transpose();
    Ok(reflected.view((d, d), (n - d, n - d)).into_owned())
}

/// The full Jacobian: the model's own where it is analytic, else assembled column by column
/// from J(x) e_j (analytic or the finite-difference default).
fn dense_jacobian(model: &dyn Model, x: &[f64], p: &[f64]) -> Result<DMatrix<f64>, FieldError> {
    let n = x.len();
    let mut jacobian = DMatrix::zeros(n, n);
    if model.has_analytic_jacobian() || !model.has_analytic_jacobian_vector_product() {
        model.jacobian(x, p, &mut jacobian)?;
        return Ok(jacobian);
    }
    let mut direction = vec![0.0; n];
    let mut column = vec![0.0; n];
    for j in 0..n {
        direction[j] = 1.0;
        model.jacobian_vector_product(x, p, &direction, &mut column)?;
        direction[j] = 0.0;
        jacobian.column_mut(j).copy_from_slice(&column);
    }
    Ok(jacobian)
}
