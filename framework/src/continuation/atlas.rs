//! The atlas of cluster branches: from the synchronized state, every branch that bifurcates
//! at its transverse points, without guesses.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rayon::prelude::*;

use super::switching::{splits, Split};
use super::{
    continue_branch_until, step_onto_branch, Branch, BranchStops, ClusterBranchProblem,
    Continuation, SpecialKind, SpecialPoint, StopReason,
};
use crate::equilibria::ClusterState;
use crate::interrupt::Interrupt;
use crate::model::Model;
use crate::reduce::ClusterField;

use crate::tolerance::DEGENERATE_TRANSVERSE as DEGENERATE;

/// Options of an atlas computation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtlasOptions {
    /// Continuation options of every branch.
    pub continuation: Continuation,
    /// Distance of the first point of a switched branch from the branch point.
    pub perturbation: f64,
    /// Most clusters: 2 follows the two-cluster branches from sync; 3 also the three-cluster
    /// branches born at transverse points of the two-cluster branches.
    pub max_clusters: usize,
    /// Most points held over all branches (the number of branches grows with the units, as
    /// N for two clusters and N^2 for three): once reached, no new branch starts and the
    /// atlas ends [`AtlasEnd::PointLimit`]. Branches under way finish, so the atlas may hold
    /// up to one branch's `continuation.max_points` per thread more.
    pub max_total_points: usize,
}

impl AtlasOptions {
    /// The atlas over parameter values in [low, high]: two clusters, switched branches
    /// starting 1e-3 from their branch point, at most 10^7 points in all.
    pub fn within(low: f64, high: f64) -> Self {
        Self {
            continuation: Continuation::within(low, high),
            perturbation: 1e-3,
            max_clusters: 2,
            max_total_points: 10_000_000,
        }
    }
}

/// How an atlas computation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AtlasEnd {
    /// Every branch was followed.
    Completed,
    /// The observer's interrupt stopped it: the branches under way end
    /// [`StopReason::Interrupted`], the others were never started.
    Interrupted,
    /// The branches held [`AtlasOptions::max_total_points`] points: the branches not yet
    /// started were left out.
    PointLimit,
}

/// One branch of the atlas and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct AtlasBranch {
    /// The branch.
    pub branch: Branch,
    /// Index of the branch it bifurcated from (`None` for sync).
    pub parent: Option<usize>,
    /// Parameter value of the branch point it started from.
    pub origin: Option<f64>,
}

/// Every branch found.
#[derive(Debug, Clone, PartialEq)]
pub struct Atlas {
    /// Branch 0 is the synchronized state; the rest in the order found.
    pub branches: Vec<AtlasBranch>,
    /// Whether every branch was followed.
    pub end: AtlasEnd,
}

/// What an atlas computation asks of and tells its caller, by start: start 0 is the
/// synchronized branch, then every (split, direction) leaving each branch's transverse
/// points, numbered in the order the atlas meets them (which does not depend on the thread
/// count).
pub trait AtlasObserver: Sync {
    /// The branch of start `start` when it is already known (`Some(None)`: no branch leaves
    /// there), taken instead of computed; `None` computes it.
    fn known(&self, start: usize) -> Option<Option<Branch>> {
        let _ = start;
        None
    }

    /// The branch of start `start` (`None`: none leaves there) once finished, computed or
    /// known; branches ended by the interrupt are not reported.
    fn found(&self, start: usize, branch: Option<&Branch>) {
        let _ = (start, branch);
    }

    /// The flag every branch polls after each point: once set, the branches under way end
    /// there and no new one starts.
    fn interrupt(&self) -> Option<&Interrupt> {
        None
    }
}

/// An observer that knows nothing and never stops.
impl AtlasObserver for () {}

/// Computes the atlas of `model` along parameter `parameter` over `options.continuation.bounds`,
/// from the synchronized state `sync` (one cluster) at the lower bound, other parameters at `p`.
///
/// Four oscillators (the paper's Fig. 5): from sync, the two-cluster branches 3-1 and 2-2 born
/// at its transverse points, with no guess for either.
///
/// ```
/// use clusterfold_framework::continuation::{atlas, AtlasEnd, AtlasOptions};
/// use clusterfold_framework::equilibria::{ClusterState, Newton};
/// use clusterfold_stuart_landau::StuartLandau;
///
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let system = StuartLandau::ensemble(4)
///     .with("c2", 2.0)?
///     .with("alpha", 1.12)?
///     .with("beta", -4.0)?;
/// let p = system.parameters.values().to_vec();
/// let beta = system.parameters.index_of("beta")?;
/// let sync = ClusterState::solve_named(&system.model, "sync", &p, &Newton::default())?;
/// let options = AtlasOptions::within(-4.0, -0.8);
/// let found = atlas(&system.model, beta, &p, &sync, &options);
/// assert_eq!(found.end, AtlasEnd::Completed);
///
/// // Branch 0 is sync; every other one bifurcated from a branch found before it.
/// assert!(found.branches[0].parent.is_none());
/// let mut partitions: Vec<Vec<usize>> = found.branches[1..]
///     .iter()
///     .map(|b| b.branch.points[0].state.partition.sizes().to_vec())
///     .collect();
/// partitions.sort();
/// partitions.dedup();
/// assert_eq!(partitions, vec![vec![2, 2], vec![3, 1]]);
/// # Ok(()) }
/// ```
pub fn atlas(
    model: &dyn Model,
    parameter: usize,
    p: &[f64],
    sync: &ClusterState,
    options: &AtlasOptions,
) -> Atlas {
    observed_atlas(model, parameter, p, sync, options, &())
}

/// [`atlas`] under `observer`: each start's branch is taken from it where it knows it and
/// reported to it once finished, and its interrupt stops the computation. A branch depends
/// only on its start (the transverse point of its parent branch), so any mix of known and
/// computed branches gives the atlas that computing all of them gives.
pub fn observed_atlas(
    model: &dyn Model,
    parameter: usize,
    p: &[f64],
    sync: &ClusterState,
    options: &AtlasOptions,
    observer: &dyn AtlasObserver,
) -> Atlas {
    let mut branches = Vec::new();
    let stops = BranchStops {
        interrupt: observer.interrupt().cloned(),
        ..BranchStops::closed_branches()
    };
    let (low, _) = options.continuation.bounds;
    let mut base = p.to_vec();
    base[parameter] = low;
    let Ok(field) = ClusterField::new(model, sync.partition.clone()) else {
        return Atlas {
            branches,
            end: AtlasEnd::Completed,
        };
    };
    // The points held, and whether a branch was left out for the limit on them.
    let held = AtomicUsize::new(0);
    let limited = AtomicBool::new(false);
    // A branch of `start`: known to the observer or computed, then reported when finished;
    // none once the branches hold the most points allowed.
    let take = |start: usize, compute: &dyn Fn() -> Option<Branch>| {
        if held.load(Ordering::Relaxed) >= options.max_total_points {
            limited.store(true, Ordering::Relaxed);
            return None;
        }
        let branch = observer.known(start).unwrap_or_else(compute);
        if branch
            .as_ref()
            .is_none_or(|b| b.stop != StopReason::Interrupted)
        {
            observer.found(start, branch.as_ref());
        }
        if let Some(b) = &branch {
            held.fetch_add(b.points.len(), Ordering::Relaxed);
        }
        branch
    };
    let synchronized = take(0, &|| {
        let mut problem =
            ClusterBranchProblem::new(field.clone(), parameter, base.clone(), &sync.clusters);
        let z = problem.pack(sync, low);
        let mut up = vec![0.0; z.len()];
        up[z.len() - 1] = 1.0;
        Some(continue_branch_until(
            &mut problem,
            &z,
            &up,
            &options.continuation,
            &stops,
        ))
    });
    branches.extend(synchronized.map(|branch| AtlasBranch {
        branch,
        parent: None,
        origin: None,
    }));
    let mut started = 1;
    let mut next = 0;
    let stopped = || stops.interrupted() || limited.load(Ordering::Relaxed);
    while next < branches.len() && !stopped() {
        let parent = next;
        next += 1;
        let clusters = branches[parent]
            .branch
            .points
            .first()
            .map_or(0, |p| p.state.partition.clusters());
        if clusters >= options.max_clusters {
            continue;
        }
        // Switch at the first transverse point of each cluster: the branches born at the
        // second one of sync are the same branches arriving from the first.
        let mut seen_clusters = Vec::new();
        let specials = branches[parent].branch.special.clone();
        for special in specials {
            let SpecialKind::Transverse { cluster, frequency } = special.kind else {
                continue;
            };
            if frequency != 0.0 || (parent == 0 && seen_clusters.contains(&cluster)) {
                continue;
            }
            // A transverse point where two clusters coincide is where the branch meets a state
            // of larger isotropy (it ends there); the branches born there belong to that state.
            let d = model.layout().unit_dimension;
            if parent != 0 && special.state.cluster_separation(d) < DEGENERATE {
                continue;
            }
            if stopped() {
                break;
            }
            seen_clusters.push(cluster);
            let mut point_parameters = base.clone();
            point_parameters[parameter] = special.parameter;
            // Every split and direction is an independent branch: follow them in parallel,
            // keeping the order (and so the output) independent of the thread count.
            let starts: Vec<(usize, Split, f64)> =
                splits(model, &special.state, &point_parameters, cluster)
                    .into_iter()
                    .flat_map(|split| {
                        let signs: &[f64] = if split.equal_pieces {
                            &[1.0]
                        } else {
                            &[1.0, -1.0]
                        };
                        signs.iter().map(move |&sign| (split.clone(), sign))
                    })
                    .enumerate()
                    .map(|(i, (split, sign))| (started + i, split, sign))
                    .collect();
            started += starts.len();
            let born: Vec<Option<Branch>> = starts
                .par_iter()
                .map(|(start, split, sign)| {
                    take(*start, &|| {
                        follow_split(
                            model, parameter, &base, &special, split, *sign, options, &stops,
                        )
                    })
                })
                .collect();
            branches.extend(born.into_iter().flatten().map(|branch| AtlasBranch {
                branch,
                parent: Some(parent),
                origin: Some(special.parameter),
            }));
        }
    }
    let end = if stops.interrupted() {
        AtlasEnd::Interrupted
    } else if limited.into_inner() {
        AtlasEnd::PointLimit
    } else {
        AtlasEnd::Completed
    };
    Atlas { branches, end }
}

/// The branch of `split` leaving the transverse point `special` along `sign` times the split's
/// direction; `None` when no point next to the branch point converges.
#[allow(clippy::too_many_arguments)]
fn follow_split(
    model: &dyn Model,
    parameter: usize,
    base: &[f64],
    special: &SpecialPoint,
    split: &Split,
    sign: f64,
    options: &AtlasOptions,
    stops: &BranchStops,
) -> Option<Branch> {
    let field = ClusterField::new(model, split.partition.clone()).ok()?;
    let state = ClusterState {
        partition: split.partition.clone(),
        clusters: split.clusters.clone(),
        frequency: special.state.frequency,
        residual: 0.0,
    };
    let mut problem = ClusterBranchProblem::new(field, parameter, base.to_vec(), &split.clusters);
    let z0 = problem.pack(&state, special.parameter);
    let mut direction = vec![0.0; z0.len()];
    for (d, v) in direction.iter_mut().zip(&split.direction) {
        *d = sign * v;
    }
    let start = step_onto_branch(
        &problem,
        &z0,
        &direction,
        options.perturbation,
        &options.continuation,
    )?;
    problem.set_reference(&start);
    Some(continue_branch_until(
        &mut problem,
        &start,
        &direction,
        &options.continuation,
        stops,
    ))
}
