//! Cluster reduction: the field of an S_N-equivariant model restricted to the fixed subspace of
//! an isotropy subgroup, and the S^1 reduction to amplitudes and phase differences.
//!
//! Nothing here is written per model: [`ClusterField`] needs only a model that permutes its
//! units (and uses the weighted-unit path when the model is mean-coupled), and [`PolarField`]
//! only a field on complex units with the phase rotation. The paper's three-dimensional
//! two-cluster system is `PolarField::new(ClusterField::new(&model, [N1, N2]))`, and its
//! seven-dimensional four-oscillator system the same with four clusters.

mod cluster;
mod polar;

pub use cluster::{ClusterField, ReducedDerivative, CLUSTER_FRACTION};
pub use polar::PolarField;

/// A reduction that does not apply to the model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReductionError {
    /// The model does not declare S_N permuting its units.
    #[error("model `{model}` does not declare the symmetric group S_N; its cluster subspaces are not invariant (only the synchronized one is, when its group is transitive on the units)")]
    NotPermutationSymmetric {
        /// The model's name.
        model: String,
    },
    /// The partition does not cover the model's units.
    #[error(transparent)]
    Partition(#[from] crate::symmetry::PartitionError),
    /// The cluster fraction needs a mean-coupled model and two clusters.
    #[error("the cluster fraction `eps` is a parameter only of two-cluster reductions of mean-coupled models")]
    NoClusterFraction,
    /// The polar reduction needs one complex coordinate per unit and the phase rotation.
    #[error(
        "the polar reduction needs units of one complex coordinate and the phase rotation S^1"
    )]
    NotComplexUnits,
}
