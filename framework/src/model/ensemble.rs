//! Mean-coupled ensembles, written unit by unit.

use super::FieldError;
use crate::linalg::SmallVector;

/// An ensemble of N identical units coupled only through a mean field:
///
/// ```text
/// x_k' = g(x_k, m; p),   m = (1/N) sum_l phi(x_l),   k = 1..N,
/// ```
///
/// with `phi` mapping a unit to `coupling_dimension()` numbers (for the Stuart-Landau
/// ensemble phi(W) = W, two reals). A model offering this structure gets, from the framework:
///
/// - cluster reduction on weighted units: a cluster state in which n_j units share the value
///   y_j satisfies y_j' = g(y_j, sum_i w_i phi(y_i); p), w_i = n_i / N
///   ([`MeanField::eval_weighted`]), an O(k) evaluation for k clusters, with weights that may
///   vary continuously (the cluster fraction as a parameter);
/// - fused, cache-blocked integrators that evaluate blocks of units against a known mean,
///   instead of sweeping the whole state once per evaluation.
///
/// Both methods work on blocks of whole units; `x.len()` is a multiple of the unit dimension.
pub trait MeanField: Send + Sync {
    /// Real coordinates per unit, d (the state has N d of them).
    fn unit_dimension(&self) -> usize;

    /// Length of the coupling quantity phi(x_k).
    fn coupling_dimension(&self) -> usize;

    /// Adds sum_k phi(x_k), over the units in the block `x`, to `sum`.
    fn add_coupling(&self, x: &[f64], sum: &mut [f64]) -> Result<(), FieldError>;

    /// Writes g(x_k, mean; p) for every unit of the block `x` into `dx`.
    fn eval_units(
        &self,
        x: &[f64],
        mean: &[f64],
        p: &[f64],
        dx: &mut [f64],
    ) -> Result<(), FieldError>;

    /// The field on weighted units: `x` holds `weights.len()` units, unit j carrying weight
    /// w_j (the weights sum to one), and the mean field is sum_j w_j phi(x_j).
    fn eval_weighted(
        &self,
        weights: &[f64],
        x: &[f64],
        p: &[f64],
        dx: &mut [f64],
    ) -> Result<(), FieldError> {
        let c = self.coupling_dimension();
        let d = x.len() / weights.len().max(1);
        // Coupling quantities are small: keep them on the stack (this runs inside Newton and
        // scans, millions of times).
        let mut buffers = SmallVector::<32>::zeros(2 * c);
        let (mean, single) = buffers.split_at_mut(c);
        for (unit, &w) in x.chunks_exact(d).zip(weights) {
            single.fill(0.0);
            self.add_coupling(unit, single)?;
            for (m, s) in mean.iter_mut().zip(single.iter()) {
                *m += w * s;
            }
        }
        self.eval_units(x, mean, p, dx)
    }
}
