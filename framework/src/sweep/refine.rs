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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::models::{CoupledLinear, StraightMerger};

    fn solved(model: &dyn Model, sizes: &[usize], guess: &[f64], p: &[f64]) -> ClusterState {
        let field = ClusterField::new(model, Partition::new(sizes).unwrap()).unwrap();
        ClusterState::solve_reduced(&field, guess, None, p, &Newton::default()).unwrap()
    }

    #[test]
    fn the_leading_exponent_is_the_largest_of_the_system_orbit_and_integrity_exponents() {
        // x_k' = a x_k + b <x>: at sync (x = 0) the system-orbit exponent is a + b, every
        // integrity exponent a.
        let model = CoupledLinear::new(3);
        let state = solved(&model, &[3], &[0.3], &[-2.0, 0.5]);
        for (b, leading, unstable) in [(0.5, -1.5, 0), (2.5, 0.5, 1), (-1.0, -2.0, 0)] {
            let there = follow(&model, &[-2.0, b], &state, &Newton::default())
                .unwrap_or_else(|| panic!("b = {b}: not followed"));
            assert!(
                (there.leading() - leading).abs() < 1e-9,
                "b = {b}: {}",
                there.leading()
            );
            assert_eq!(there.unstable(), unstable, "b = {b}");
            assert!(
                there.state.clusters[0].abs() < 1e-9,
                "{:?}",
                there.state.clusters
            );
        }
    }

    #[test]
    fn a_followed_two_cluster_state_is_refused_once_its_clusters_have_merged() {
        // The (2, 1) branch of three units is (y_1, y_2) = (alpha, -2 alpha), alpha = lambda - a:
        // its clusters are 3 |alpha| apart and merge at alpha = 0.
        let model = StraightMerger::new(3);
        let p = |alpha: f64| [alpha, 0.0, 20.0];
        let state = solved(&model, &[2, 1], &[0.011, -0.019], &p(0.01));
        assert!(
            (state.clusters[0] - 0.01).abs() < 1e-7,
            "{:?}",
            state.clusters
        );
        let newton = Newton::default();
        let there = follow(&model, &p(0.005), &state, &newton).expect("still two clusters");
        assert!(
            (there.state.clusters[0] - 0.005).abs() < 1e-7,
            "{:?}",
            there.state.clusters
        );
        assert!((there.state.clusters[1] + 0.01).abs() < 1e-7);
        const { assert!(3.0 * 1e-7 < MERGED_ALONG_BRANCH) };
        assert_eq!(follow(&model, &p(1e-7), &state, &newton), None);
        // One cluster has no pair to merge.
        let sync = solved(&model, &[3], &[0.0], &p(0.01));
        assert!(follow(&model, &p(0.005), &sync, &newton).is_some());
    }
}
