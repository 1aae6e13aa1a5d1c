//! Stability windows of (N - x, x) states from the reduction with a continuous cluster
//! fraction, against the atlas of integer partitions (Fig. 6: N = 16, c2 = 2, alpha = 1.12).

use clusterfold_framework::continuation::{
    atlas, stability_windows, windows_of, AtlasOptions, Continuation, Fraction, StabilityWindow,
};
use clusterfold_framework::equilibria::{ClusterState, Newton};
use clusterfold_framework::model::{Model, System};
use clusterfold_stuart_landau::StuartLandau;

fn sixteen() -> (System<StuartLandau>, usize, ClusterState) {
    let system = StuartLandau::ensemble(16)
        .with("c2", 2.0)
        .unwrap()
        .with("alpha", 1.12)
        .unwrap()
        .with("beta", -4.0)
        .unwrap();
    let beta = system.parameters.index_of("beta").unwrap();
    let p = system.parameters.values();
    let guess = system.model.named_state("sync", p).unwrap();
    let sync = ClusterState::solve(
        &system.model,
        guess.partition,
        &guess.clusters,
        guess.frequency,
        p,
        &Newton::default(),
    )
    .unwrap();
    (system, beta, sync)
}

#[test]
fn windows_from_the_cluster_fraction_are_the_atlas_windows_of_integer_partitions() {
    let (system, beta, sync) = sixteen();
    let p = system.parameters.values();
    let options = Continuation::within(-4.0, -0.8);
    let fractions: Vec<Fraction> = (1..=8).map(|x| Fraction::of(16, x)).collect();
    let windows = stability_windows(&system.model, beta, p, &sync, &fractions, &options).unwrap();
    let atlas = atlas(
        &system.model,
        beta,
        p,
        &sync,
        &AtlasOptions {
            continuation: options,
            perturbation: 1e-3,
            max_clusters: 2,
        },
    );
    // The paper's staircases: every unbalanced state is stable in two windows, the balanced
    // one in one (bounded by its T points -1.8508 and -1.3750, Fig. 4(b)).
    assert_eq!(windows[7].windows.len(), 1);
    assert!((windows[7].windows[0].low + 1.850768).abs() < 1e-6);
    assert!((windows[7].windows[0].high + 1.374993).abs() < 1e-6);
    for found in &windows[..7] {
        assert_eq!(found.windows.len(), 2, "{found:?}");
    }
    for (x, found) in (1..=8).zip(&windows) {
        let label = format!("{}-{x}", 16 - x);
        let mut expected: Vec<StabilityWindow> = atlas
            .branches
            .iter()
            .filter(|b| {
                b.branch
                    .points
                    .first()
                    .is_some_and(|q| q.state.partition.label() == label)
            })
            .flat_map(|b| windows_of(&b.branch))
            .collect();
        expected.sort_by(|a, b| a.low.total_cmp(&b.low));

        assert_eq!(found.windows.len(), expected.len(), "{label}");
        for (w, e) in found.windows.iter().zip(&expected) {
            assert!(
                (w.low - e.low).abs() < 1e-6 && (w.high - e.high).abs() < 1e-6,
                "{label}: {w:?} {e:?}"
            );
        }
    }
}
