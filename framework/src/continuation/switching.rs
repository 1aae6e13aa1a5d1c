//! Branch switching at transverse points: the finer cluster states born where a cluster's
//! integrity exponent crosses zero.
//!
//! At a transverse point of cluster j (size n), the integrity matrix A_j has a real zero
//! eigenvalue with eigenvector v. The partition with cluster j split into pieces of sizes
//! n_a + n_b = n has a fixed subspace in which this point is a simple branch point: the new
//! branch leaves along y_a = y_j + (n_b / n) delta v, y_b = y_j - (n_a / n) delta v (the mean
//! field is unchanged to first order). One split per unordered pair (n_a >= n_b), every one
//! from the same eigenvector: the equivariant branch point of the coarse partition unfolds
//! into simple ones in the fixed subspaces of all the finer isotropy subgroups.

use crate::equilibria::{ClusterState, DEFAULT_TOLERANCE};
use crate::linalg::{eigenvalues, null_vectors, DMatrix};
use crate::model::Model;
use crate::symmetry::Partition;

/// A starting point of a branch in a finer partition.
#[derive(Debug, Clone, PartialEq)]
pub struct Split {
    /// The finer partition (cluster j replaced by its two pieces), clusters largest first.
    pub partition: Partition,
    /// The bifurcating state (still equal to the coarse one) in the finer partition's
    /// coordinates.
    pub clusters: Vec<f64>,
    /// The direction of the new branch in those coordinates (unit norm).
    pub direction: Vec<f64>,
    /// True when the two pieces have equal size: then +direction and -direction give the same
    /// branch up to the swap of the pieces.
    pub equal_pieces: bool,
}

/// The real null vector of the co-rotating integrity matrix of `cluster` at `state`.
pub(super) fn null_vector(
    model: &dyn Model,
    state: &ClusterState,
    p: &[f64],
    cluster: usize,
) -> Option<Vec<f64>> {
    let d = model.layout().unit_dimension;
    let weights = state.partition.weights();
    let (a, _) = state
        .co_rotating_integrity(model, &weights, p, cluster)
        .ok()?;
    // The eigenvalue closest to zero must be real.
    let values = eigenvalues(&a).ok()?;
    let lambda = values.iter().min_by(|x, y| x.norm().total_cmp(&y.norm()))?;
    if lambda.im.abs() > crate::tolerance::REAL_EIGENVALUE
        || lambda.re.abs() > 1e3 * DEFAULT_TOLERANCE.max(1e-6)
    {
        return None;
    }
    // The right singular vector of the smallest singular value of A - lambda I.
    let shifted = a - DMatrix::identity(d, d) * lambda.re;
    null_vectors(&shifted).map(|(right, _)| right)
}

/// A finer partition of a cluster state: one cluster split into two pieces, and the state
/// (unchanged) in its coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct SplitPartition {
    /// The finer partition, clusters largest first.
    pub partition: Partition,
    /// The state in its coordinates: the split cluster's coordinates repeated.
    pub clusters: Vec<f64>,
    /// Size of the smaller piece.
    pub small: usize,
    /// The finer partition's clusters in the order before sorting (`order[i]` is the unsorted
    /// index of sorted cluster i).
    order: Vec<usize>,
}

impl SplitPartition {
    /// Coordinates in the unsorted order (the coarse clusters with the split one's two
    /// pieces in its place, large then small) rearranged to the partition's order.
    pub fn reorder(&self, values: &[f64], d: usize) -> Vec<f64> {
        self.order
            .iter()
            .flat_map(|&c| values[c * d..(c + 1) * d].iter().copied())
            .collect()
    }
}

/// Every partition finer than `state`'s by a split of `cluster` (n units) into pieces
/// n - x >= x >= 1, with the state in it; d is the unit dimension. At a transverse point the
/// branches born there live in these partitions' fixed subspaces.
pub fn split_partitions(state: &ClusterState, cluster: usize, d: usize) -> Vec<SplitPartition> {
    let sizes = state.partition.sizes();
    let n = sizes[cluster];
    let y = &state.clusters[cluster * d..(cluster + 1) * d];
    let mut out = Vec::new();
    for small in 1..=n / 2 {
        let mut new_sizes = sizes.to_vec();
        new_sizes.splice(cluster..=cluster, [n - small, small]);
        let mut clusters = state.clusters.clone();
        clusters.splice(
            cluster * d..(cluster + 1) * d,
            y.iter().chain(y.iter()).copied(),
        );
        // List clusters largest first (stable), so a partition has one label: 2-1-1, not 1-1-2.
        let mut order: Vec<usize> = (0..new_sizes.len()).collect();
        order.sort_by(|&a, &b| new_sizes[b].cmp(&new_sizes[a]));
        let sorted: Vec<usize> = order.iter().map(|&c| new_sizes[c]).collect();
        let Ok(partition) = Partition::new(&sorted) else {
            continue;
        };
        let mut split = SplitPartition {
            partition,
            clusters: Vec::new(),
            small,
            order,
        };
        split.clusters = split.reorder(&clusters, d);
        out.push(split);
    }
    out
}

/// Every split of `cluster` at the transverse point `state`, with parameters `p`.
pub fn splits(model: &dyn Model, state: &ClusterState, p: &[f64], cluster: usize) -> Vec<Split> {
    let d = model.layout().unit_dimension;
    let n = state.partition.sizes()[cluster];
    let Some(v) = null_vector(model, state, p, cluster) else {
        return Vec::new();
    };
    split_partitions(state, cluster, d)
        .into_iter()
        .map(|split| {
            let (small, large) = (split.small, n - split.small);
            let mut direction = vec![0.0; split.clusters.len()];
            for c in 0..d {
                direction[cluster * d + c] = small as f64 / n as f64 * v[c];
                direction[(cluster + 1) * d + c] = -(large as f64) / n as f64 * v[c];
            }
            let norm = direction.iter().map(|x| x * x).sum::<f64>().sqrt();
            direction.iter_mut().for_each(|x| *x /= norm);
            Split {
                direction: split.reorder(&direction, d),
                partition: split.partition,
                clusters: split.clusters,
                equal_pieces: large == small,
            }
        })
        .collect()
}
