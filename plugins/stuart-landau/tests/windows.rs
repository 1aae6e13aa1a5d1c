//! Stability windows of (N - x, x) states from the reduction with a continuous cluster
//! fraction, against the atlas of integer partitions (Fig. 6: N = 16, c2 = 2, alpha = 1.12);
//! the atlas under an observer (known branches, an interrupt) against the atlas.

use std::collections::{BTreeMap, HashMap};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use clusterfold_framework::continuation::{
    atlas, observed_atlas, stability_windows, windows_of, AtlasEnd, AtlasObserver, AtlasOptions,
    Branch, Continuation, Fraction, StabilityWindow, StopReason,
};
use clusterfold_framework::equilibria::{ClusterState, Newton};
use clusterfold_framework::interrupt::Interrupt;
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
            ..AtlasOptions::within(-4.0, -0.8)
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

/// Records what an atlas reports, hands out `known` branches, and sets its interrupt once
/// `stop_after` branches were reported.
struct Observer {
    found: Mutex<BTreeMap<usize, Option<Branch>>>,
    known: HashMap<usize, Option<Branch>>,
    taken: AtomicUsize,
    interrupt: Interrupt,
    stop_after: usize,
}

impl Observer {
    fn new(known: HashMap<usize, Option<Branch>>, stop_after: usize) -> Self {
        Self {
            found: Mutex::new(BTreeMap::new()),
            known,
            taken: AtomicUsize::new(0),
            interrupt: Interrupt::new(),
            stop_after,
        }
    }
}

impl AtlasObserver for Observer {
    fn known(&self, start: usize) -> Option<Option<Branch>> {
        let known = self.known.get(&start).cloned()?;
        self.taken.fetch_add(1, Ordering::Relaxed);
        Some(known)
    }

    fn found(&self, start: usize, branch: Option<&Branch>) {
        let mut found = self.found.lock().unwrap();
        assert!(
            found.insert(start, branch.cloned()).is_none(),
            "start {start} twice"
        );
        if found.len() >= self.stop_after {
            self.interrupt.request();
        }
    }

    fn interrupt(&self) -> Option<&Interrupt> {
        Some(&self.interrupt)
    }
}

/// What `run --resume` and Ctrl-C stand on: an atlas taking some branches from its observer
/// is the atlas computed whole, a known branch is taken as given (not computed again), and an
/// interrupt ends the atlas with the branches found so far, each the whole atlas' branch or
/// the start of it.
#[test]
fn an_atlas_from_known_branches_or_interrupted_agrees_with_the_whole_atlas() {
    let (system, beta, sync) = sixteen();
    let p = system.parameters.values();
    let options = AtlasOptions {
        max_clusters: 3,
        ..AtlasOptions::within(-4.0, -0.8)
    };
    let whole = Observer::new(HashMap::new(), usize::MAX);
    let computed = observed_atlas(&system.model, beta, p, &sync, &options, &whole);
    assert_eq!(computed.end, AtlasEnd::Completed);
    assert_eq!(computed, atlas(&system.model, beta, p, &sync, &options));
    let found = whole.found.into_inner().unwrap();
    // Every start reported once, numbered from 0 without gaps; a few give no branch.
    assert_eq!(
        found.keys().copied().collect::<Vec<_>>(),
        (0..found.len()).collect::<Vec<_>>()
    );
    let branches = found.values().flatten().count();
    assert_eq!(branches, computed.branches.len());
    assert!(branches > 100, "{branches} branches");

    // Every second start known, and sync's branch one point short: the rest is computed, and
    // the known sync is the one in the atlas.
    let mut known: HashMap<usize, Option<Branch>> = found
        .iter()
        .filter(|(start, _)| *start % 2 == 0)
        .map(|(&start, branch)| (start, branch.clone()))
        .collect();
    if let Some(Some(sync_branch)) = known.get_mut(&0) {
        sync_branch.points.pop();
    }
    let resumed = Observer::new(known.clone(), usize::MAX);
    let from_known = observed_atlas(&system.model, beta, p, &sync, &options, &resumed);
    assert_eq!(resumed.taken.load(Ordering::Relaxed), known.len());
    assert_eq!(resumed.found.into_inner().unwrap().len(), found.len());
    let first = &from_known.branches[0].branch;
    assert_eq!(
        first.points.len() + 1,
        computed.branches[0].branch.points.len()
    );
    assert_eq!(from_known.branches[1..], computed.branches[1..]);

    // Interrupted once 5 starts were reported.
    let interrupted = Observer::new(HashMap::new(), 5);
    let cut = observed_atlas(&system.model, beta, p, &sync, &options, &interrupted);
    assert_eq!(cut.end, AtlasEnd::Interrupted);
    assert!(cut.branches.len() < computed.branches.len());
    let reported = interrupted.found.into_inner().unwrap();
    assert!(reported.len() >= 5);
    for (b, whole) in cut.branches.iter().zip(&computed.branches) {
        assert_eq!((b.parent, b.origin), (whole.parent, whole.origin));
        if b.branch.stop == StopReason::Interrupted {
            let n = b.branch.points.len();
            assert!(n < whole.branch.points.len());
            assert_eq!(b.branch.points[..], whole.branch.points[..n]);
        } else {
            assert_eq!(b.branch, whole.branch);
        }
    }
    assert!(cut
        .branches
        .iter()
        .any(|b| b.branch.stop == StopReason::Interrupted));
}

/// The limit on the points of all branches: once the branches hold it, no new branch starts
/// and the atlas says so; below it, the atlas is the whole one.
#[test]
fn an_atlas_stops_starting_branches_at_its_point_limit() {
    let (system, beta, sync) = sixteen();
    let p = system.parameters.values();
    let options = AtlasOptions {
        max_clusters: 3,
        ..AtlasOptions::within(-4.0, -0.8)
    };
    let whole = atlas(&system.model, beta, p, &sync, &options);
    let points = |a: &clusterfold_framework::continuation::Atlas| -> usize {
        a.branches.iter().map(|b| b.branch.points.len()).sum()
    };
    let total = points(&whole);
    let enough = AtlasOptions {
        max_total_points: total,
        ..options
    };
    // Every branch starts while fewer than the limit are held: the last one may reach it.
    assert_eq!(atlas(&system.model, beta, p, &sync, &enough), whole);
    let limit = total / 4;
    let limited = atlas(
        &system.model,
        beta,
        p,
        &sync,
        &AtlasOptions {
            max_total_points: limit,
            ..options
        },
    );
    assert_eq!(limited.end, AtlasEnd::PointLimit);
    assert!(limited.branches.len() < whole.branches.len());
    // Each branch that started was below the limit: at most one branch per thread over it.
    let longest = whole
        .branches
        .iter()
        .map(|b| b.branch.points.len())
        .max()
        .unwrap();
    let held = points(&limited);
    assert!(
        held >= limit && held < limit + rayon_threads() * longest,
        "{held} of {limit}"
    );
    assert_eq!(limited.branches[0], whole.branches[0]);
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
