//! Mean-coupled ensembles evaluated on weighted units.

use super::FieldError;

/// The field of a mean-coupled ensemble in which unit k carries weight w_k.
///
/// For an ensemble x_k' = g(x_k, <x>; p) with mean field <x> = (1/N) sum_l x_l, a cluster state
/// in which n_k units share the value y_k satisfies y_k' = g(y_k, sum_j w_j y_j; p) with
/// w_j = n_j / N. Models that can evaluate this directly give the cluster reduction an O(k)
/// path instead of embedding into the full N-unit space. Weights sum to one and need not be
/// rational, so the cluster fraction can be continued as a parameter.
pub trait WeightedUnits: Send + Sync {
    /// Writes the weighted-unit field into `dx`; `x` and `dx` hold `weights.len()` units.
    fn eval_weighted(
        &self,
        weights: &[f64],
        x: &[f64],
        p: &[f64],
        dx: &mut [f64],
    ) -> Result<(), FieldError>;
}
