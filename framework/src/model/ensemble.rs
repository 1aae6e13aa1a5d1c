//! Mean-coupled ensembles, written unit by unit.

use nalgebra::DMatrix;

use super::{finite_difference, FieldError};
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

    /// Whether [`unit_derivatives`](Self::unit_derivatives) and
    /// [`coupling_derivative`](Self::coupling_derivative) are analytic (true) or the
    /// central-difference defaults (false).
    fn has_analytic_unit_derivatives(&self) -> bool {
        false
    }

    /// The derivatives of the unit law g(y, m; p) at one unit `y` (d numbers) against the mean
    /// field `mean` (c numbers): D_y g (d x d) into `by_state` and D_m g (d x c) into
    /// `by_mean`, both column-major. Default: central differences of
    /// [`eval_units`](Self::eval_units).
    fn unit_derivatives(
        &self,
        y: &[f64],
        mean: &[f64],
        p: &[f64],
        by_state: &mut [f64],
        by_mean: &mut [f64],
    ) -> Result<(), FieldError> {
        finite_difference::unit_derivatives(self, y, mean, p, by_state, by_mean)
    }

    /// D phi (c x d, column-major) at one unit `y` into `out`. Default: central differences
    /// of [`add_coupling`](Self::add_coupling).
    fn coupling_derivative(&self, y: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        finite_difference::coupling_derivative(self, y, out)
    }

    /// The Jacobian of [`eval_weighted`](Self::eval_weighted) from the unit derivatives:
    ///
    /// ```text
    /// d g(y_i, m) / d y_j = delta_ij D_y g(y_i, m) + w_j D_m g(y_i, m) D phi(y_j),
    /// m = sum_l w_l phi(y_l).
    /// ```
    ///
    /// k weighted units cost k unit-derivative calls instead of the 2 k d field evaluations of
    /// central differences.
    fn jacobian_weighted(
        &self,
        weights: &[f64],
        x: &[f64],
        p: &[f64],
        jacobian: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let k = weights.len();
        let d = x.len() / k.max(1);
        let c = self.coupling_dimension();
        // The mean field, then D phi of every unit (c x d each), then one unit's D_y g and D_m g.
        let mut buffers = SmallVector::<48>::zeros(2 * c + k * c * d + d * d + d * c);
        let (mean, rest) = buffers.split_at_mut(c);
        let (single, rest) = rest.split_at_mut(c);
        let (coupling, rest) = rest.split_at_mut(k * c * d);
        let (by_state, by_mean) = rest.split_at_mut(d * d);
        for ((unit, &w), derivative) in x
            .chunks_exact(d)
            .zip(weights)
            .zip(coupling.chunks_exact_mut(c * d))
        {
            single.fill(0.0);
            self.add_coupling(unit, single)?;
            for (m, s) in mean.iter_mut().zip(single.iter()) {
                *m += w * s;
            }
            self.coupling_derivative(unit, derivative)?;
        }
        // Scale each D phi(y_j) by its weight once.
        for (derivative, &w) in coupling.chunks_exact_mut(c * d).zip(weights) {
            for v in derivative {
                *v *= w;
            }
        }
        let n = x.len();
        let entries = jacobian.as_mut_slice();
        for (i, unit) in x.chunks_exact(d).enumerate() {
            self.unit_derivatives(unit, mean, p, by_state, by_mean)?;
            for (j, derivative) in coupling.chunks_exact(c * d).enumerate() {
                let diagonal = (i == j).then_some(&*by_state);
                // Block (i, j) of the column-major Jacobian starts at row i d of column j d.
                let block = &mut entries[j * d * n + i * d..];
                let sums = WeightedBlock {
                    n,
                    by_mean,
                    derivative,
                    diagonal,
                };
                if (d, c) == (2, 2) {
                    // Complex units coupled through a complex mean field (Stuart-Landau,
                    // Ginzburg-Landau): the same sums with the sizes known to the compiler.
                    sums.write(block, 2, 2);
                } else {
                    sums.write(block, d, c);
                }
            }
        }
        Ok(())
    }
}

/// The pieces of one d x d block (i, j) of [`MeanField::jacobian_weighted`]:
/// D_m g(y_i) (d x c), w_j D phi(y_j) (c x d), and D_y g(y_i) when i = j.
struct WeightedBlock<'a> {
    /// Leading dimension of the Jacobian.
    n: usize,
    by_mean: &'a [f64],
    derivative: &'a [f64],
    diagonal: Option<&'a [f64]>,
}

impl WeightedBlock<'_> {
    /// Writes block = D_m g w_j D phi (+ D_y g) column-major into `block`. Always inlined, so
    /// that a call with literal sizes compiles to straight-line code.
    #[inline(always)]
    fn write(&self, block: &mut [f64], d: usize, c: usize) {
        let (by_mean, derivative) = (&self.by_mean[..d * c], &self.derivative[..c * d]);
        for col in 0..d {
            for row in 0..d {
                let mut entry = self.diagonal.map_or(0.0, |a| a[col * d + row]);
                for s in 0..c {
                    entry += by_mean[s * d + row] * derivative[col * c + s];
                }
                block[col * self.n + row] = entry;
            }
        }
    }
}
