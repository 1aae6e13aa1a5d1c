//! A simulated state refined to the cluster state its detected partition describes, with
//! that state's full stability.

use crate::clusters::DetectedClusters;
use crate::equilibria::{ClusterStability, ClusterState, Newton};
use crate::model::Model;
use crate::reduce::ClusterField;
use crate::symmetry::Partition;
use crate::tolerance::{MERGED_ALONG_BRANCH, STABILITY};

/// A cluster state found near a simulated one, and its stability in the full ensemble.
#[derive(Debug, Clone, PartialEq)]
pub struct Refined {
    /// The (relative) equilibrium, clusters numbered as detected (largest first).
    pub state: ClusterState,
    /// System-orbit and integrity exponents.
    pub stability: ClusterStability,
}

impl Refined {
    /// All unstable directions of the full system (real part above
    /// [`tolerance::STABILITY`](crate::tolerance::STABILITY)).
    pub fn unstable(&self) -> usize {
        self.stability.unstable
    }

    /// The largest real part among the system-orbit and integrity exponents.
    pub fn leading(&self) -> f64 {
        self.stability
            .integrity
            .iter()
            .map(|c| c.exponents.leading_real_part())
            .fold(self.stability.system_orbit.leading_real_part(), f64::max)
    }
}

/// Newton on the reduction of the detected partition from the detected cluster means (and
/// the observed `frequency`), and the stability of what it finds. `None` when the model has
/// no reduction for the partition (no S_N, unless the state is synchronized), when Newton
/// fails, or when it converges to a state whose clusters merged (a state of another
/// partition).
pub fn refine(
    model: &dyn Model,
    p: &[f64],
    clusters: &DetectedClusters,
    frequency: Option<f64>,
    newton: &Newton,
) -> Option<Refined> {
    let sizes: Vec<usize> = clusters.clusters.iter().map(|c| c.size).collect();
    let partition = Partition::new(&sizes).ok()?;
    let guess: Vec<f64> = clusters
        .clusters
        .iter()
        .flat_map(|c| c.mean.iter().copied())
        .collect();
    solve(model, p, partition, &guess, frequency, newton)
}

/// The same cluster state `state` at other parameters `p`: Newton from it. `None` as for
/// [`refine`]: past a fold the state no longer exists.
pub fn follow(
    model: &dyn Model,
    p: &[f64],
    state: &ClusterState,
    newton: &Newton,
) -> Option<Refined> {
    solve(
        model,
        p,
        state.partition.clone(),
        &state.clusters,
        state.frequency,
        newton,
    )
}

fn solve(
    model: &dyn Model,
    p: &[f64],
    partition: Partition,
    guess: &[f64],
    frequency: Option<f64>,
    newton: &Newton,
) -> Option<Refined> {
    let field = ClusterField::new(model, partition).ok()?;
    let state = ClusterState::solve_reduced(&field, guess, frequency, p, newton).ok()?;
    if state.partition.clusters() > 1
        && state.cluster_separation(model.layout().unit_dimension) < MERGED_ALONG_BRANCH
    {
        return None;
    }
    let stability = state.stability(&field, p, STABILITY).ok()?;
    Some(Refined { state, stability })
}
