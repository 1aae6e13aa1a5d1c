//! The integrity matrix A_j of one cluster.

use crate::linalg::DMatrix;
use crate::model::{FieldError, Model};
use crate::symmetry::{FixedSubspace, Partition};

/// How an integrity matrix was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegrityRoute {
    /// Mean-coupled model: A_j = dg/dy (y_j, m) at fixed mean field m (a transverse
    /// perturbation leaves the mean unchanged), from the model's unit derivatives (analytic,
    /// or central differences of one unit).
    MeanField,
    /// Analytic full Jacobian: A_j = J_aa - J_ab read off two units of the cluster.
    JacobianBlocks,
    /// Central differences of the full field along v = e_a (x) u - e_b (x) u.
    Directional,
    /// A model without S_N (a lattice field): the full co-rotating Jacobian restricted to the
    /// perturbations of zero mean of a synchronized state, every exponent with multiplicity 1
    /// ([`synchronized_transverse_matrix`](super::synchronized_transverse_matrix)).
    Transverse,
}

/// Largest full state dimension for which the analytic full Jacobian is formed.
const MAX_FULL_JACOBIAN: usize = 2048;

fn step(value: f64) -> f64 {
    6.055_454_452_393_339_5e-6 * value.abs().max(1.0)
}

/// A_j of `cluster` for the cluster state with cluster coordinates `clusters` (k units of
/// dimension d) and weights `weights` (n_i / N, or a continuous cluster fraction; used only on
/// the mean-field route, the others need the integer partition and a cluster of size >= 2).
pub fn integrity_matrix(
    model: &dyn Model,
    partition: &Partition,
    weights: &[f64],
    clusters: &[f64],
    p: &[f64],
    cluster: usize,
) -> Result<(DMatrix<f64>, IntegrityRoute), FieldError> {
    if !model.symmetry().permutes_units() {
        // Without S_N the units of a cluster are not interchangeable and A_j does not exist.
        return Err(FieldError::Domain(format!(
            "model `{}` does not declare S_N, so its clusters have no integrity matrix (the \
             synchronized state's transverse exponents come from the full Jacobian)",
            model.info().name
        )));
    }
    let d = model.layout().unit_dimension;
    let mut a = DMatrix::zeros(d, d);
    let y = &clusters[cluster * d..(cluster + 1) * d];
    if let Some(mean_field) = model.mean_field() {
        let c = mean_field.coupling_dimension();
        let mut mean = vec![0.0; c];
        let mut single = vec![0.0; c];
        for (unit, &w) in clusters.chunks_exact(d).zip(weights) {
            single.fill(0.0);
            mean_field.add_coupling(unit, &mut single)?;
            for (m, s) in mean.iter_mut().zip(&single) {
                *m += w * s;
            }
        }
        let mut by_mean = vec![0.0; d * c];
        mean_field.unit_derivatives(y, &mean, p, a.as_mut_slice(), &mut by_mean)?;
        return Ok((a, IntegrityRoute::MeanField));
    }
    let first = partition.first_units()[cluster];
    let (ua, ub) = (first, first + 1);
    let fixed = FixedSubspace::new(partition.clone(), d);
    let mut x = vec![0.0; fixed.ambient_dimension()];
    fixed.embed(clusters, &mut x);
    let n = x.len();
    if model.has_analytic_jacobian() && n <= MAX_FULL_JACOBIAN {
        let mut jacobian = DMatrix::zeros(n, n);
        model.jacobian(&x, p, &mut jacobian)?;
        for row in 0..d {
            for col in 0..d {
                a[(row, col)] =
                    jacobian[(ua * d + row, ua * d + col)] - jacobian[(ua * d + row, ub * d + col)];
            }
        }
        return Ok((a, IntegrityRoute::JacobianBlocks));
    }
    let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
    let mut shifted = x.clone();
    for col in 0..d {
        let h = step(x[ua * d + col]);
        for (sign, out) in [(1.0, &mut plus), (-1.0, &mut minus)] {
            shifted[ua * d + col] = x[ua * d + col] + sign * h;
            shifted[ub * d + col] = x[ub * d + col] - sign * h;
            model.eval(&shifted, p, out)?;
        }
        shifted[ua * d + col] = x[ua * d + col];
        shifted[ub * d + col] = x[ub * d + col];
        for row in 0..d {
            a[(row, col)] = (plus[ua * d + row] - minus[ua * d + row]) / (2.0 * h);
        }
    }
    Ok((a, IntegrityRoute::Directional))
}
