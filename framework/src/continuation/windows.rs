//! Stability windows of the two-cluster states (N - x, x) for any N, from the reduction with
//! the cluster fraction as a parameter.
//!
//! The reduced field of a two-cluster state depends on N and x only through the weights
//! (1 - eps, eps), eps = x / N, and so do its integrity matrices; the size of a cluster only
//! sets the multiplicity of its integrity exponents (n_j - 1), which matters for counting
//! unstable directions but not for whether there is one, except that a cluster of one unit has
//! none. So the interval of the parameter where the (N - x, x) state is stable is a property
//! of eps (and of whether x = 1): one branch per distinct fraction, whatever N, each of
//! constant cost. Every branch is born at the first transverse point of the synchronized state
//! (a transcritical bifurcation, a pitchfork for eps = 1/2) and followed both ways from it.

use rayon::prelude::*;

use super::switching::null_vector;
use super::{
    continue_branch, step_onto_branch, Branch, ClusterBranchProblem, Continuation, SpecialKind,
};
use crate::equilibria::ClusterState;
use crate::model::Model;
use crate::reduce::ClusterField;
use crate::symmetry::Partition;

/// One fraction's two-cluster state: a larger cluster of 1 - eps of the units and a smaller of
/// eps; `single` when the smaller is one unit (it then has no integrity exponents).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fraction {
    /// The share of the smaller cluster, in (0, 1/2].
    pub eps: f64,
    /// The smaller cluster is a single unit.
    pub single: bool,
}

impl Fraction {
    /// The (N - x, x) state's fraction.
    pub fn of(units: usize, smaller: usize) -> Self {
        Self {
            eps: smaller as f64 / units as f64,
            single: smaller == 1,
        }
    }
}

/// An interval of the parameter where a state is stable, with what bounds it (`LP`, `T`,
/// `HB`, `BP`, or `end` where the branch ended while stable).
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityWindow {
    /// Its lower end.
    pub low: f64,
    /// Its upper end.
    pub high: f64,
    /// What happens at the lower end.
    pub low_kind: &'static str,
    /// What happens at the upper end.
    pub high_kind: &'static str,
}

impl StabilityWindow {
    /// The kinds a window's end can have: the special points where stability changes, and
    /// `end` where the branch ended while stable.
    pub const END_KINDS: [&'static str; 5] = ["LP", "BP", "HB", "T", "end"];

    /// The end kind written `text` (one of [`END_KINDS`](Self::END_KINDS)).
    pub fn end_kind(text: &str) -> Option<&'static str> {
        Self::END_KINDS.into_iter().find(|kind| *kind == text)
    }
}

/// The stability windows of one fraction's branch.
#[derive(Debug, Clone, PartialEq)]
pub struct FractionWindows {
    /// The fraction.
    pub fraction: Fraction,
    /// Its windows, in increasing order of the parameter.
    pub windows: Vec<StabilityWindow>,
    /// The branch points computed (both halves).
    pub points: usize,
}

/// Why no windows could be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WindowsError {
    /// The synchronized state has no real transverse point in the range.
    #[error("the synchronized state has no real transverse point in the range")]
    NoTransversePoint,
    /// The model has no two-cluster reduction with a continuous fraction.
    #[error("no two-cluster reduction with a cluster fraction: {0}")]
    Reduction(String),
}

/// Sees each fraction's windows as they are found (from the worker threads), may hand out
/// those an earlier run found, and may stop the computation.
pub trait WindowsObserver: Sync {
    /// The windows of fraction number `index` as an earlier run found them (from its
    /// checkpoint), taken instead of computing them again; `None` (the default) computes.
    fn known(&self, index: usize) -> Option<FractionWindows> {
        let _ = index;
        None
    }

    /// Whether fraction number `index` is followed here at all (`false` leaves it out: in a
    /// distributed run another process follows it); the default follows every fraction.
    fn computes(&self, index: usize) -> bool {
        let _ = index;
        true
    }

    /// Fraction number `index`'s windows, computed or known.
    fn found(&self, index: usize, windows: &FractionWindows) {
        let _ = (index, windows);
    }

    /// Polled before each fraction; true leaves the fractions not yet started out.
    fn stop_requested(&self) -> bool {
        false
    }
}

/// An observer that takes everything and never stops.
impl WindowsObserver for () {}

/// The windows of every fraction in `fractions`, along parameter `parameter` (over
/// `options.bounds`) with the other parameters at `p`, from the synchronized state `sync` at
/// the lower bound. Fractions are followed in parallel; the result is in their order and does
/// not depend on the number of threads.
pub fn stability_windows(
    model: &dyn Model,
    parameter: usize,
    p: &[f64],
    sync: &ClusterState,
    fractions: &[Fraction],
    options: &Continuation,
) -> Result<Vec<FractionWindows>, WindowsError> {
    let found = observed_stability_windows(model, parameter, p, sync, fractions, options, &())?;
    Ok(found
        .into_iter()
        .map(|windows| windows.expect("nothing stops without an observer"))
        .collect())
}

/// [`stability_windows`] under `observer`: each fraction's windows are taken from it where it
/// knows them and reported to it as they are found; a fraction left out because it asked to
/// stop is `None`. A fraction's windows do not depend on the others', so any mix of known
/// and computed ones gives what computing all of them gives.
#[allow(clippy::too_many_arguments)]
pub fn observed_stability_windows(
    model: &dyn Model,
    parameter: usize,
    p: &[f64],
    sync: &ClusterState,
    fractions: &[Fraction],
    options: &Continuation,
    observer: &dyn WindowsObserver,
) -> Result<Vec<Option<FractionWindows>>, WindowsError> {
    let d = model.layout().unit_dimension;
    let units = model.layout().units;
    let (low, _) = options.bounds;
    let mut base = p.to_vec();
    base[parameter] = low;
    let field = ClusterField::new(model, sync.partition.clone())
        .map_err(|e| WindowsError::Reduction(e.to_string()))?;
    let mut problem = ClusterBranchProblem::new(field, parameter, base.clone(), &sync.clusters);
    let z = problem.pack(sync, low);
    let mut up = vec![0.0; z.len()];
    up[z.len() - 1] = 1.0;
    let synchronized = continue_branch(&mut problem, &z, &up, options);
    let transverse = synchronized
        .special
        .iter()
        .find(|s| matches!(s.kind, SpecialKind::Transverse { frequency, .. } if frequency == 0.0))
        .ok_or(WindowsError::NoTransversePoint)?;
    let mut at = base.clone();
    at[parameter] = transverse.parameter;
    let v = null_vector(model, &transverse.state, &at, 0).ok_or(WindowsError::NoTransversePoint)?;
    // Representative partitions of the model's own size: which clusters have integrity
    // exponents is all that the sizes decide once the weights come from eps.
    let representative = |single: bool| -> Result<ClusterField<'_>, WindowsError> {
        let smaller = if single { 1 } else { 2 };
        let partition = Partition::of(units, &[units.saturating_sub(smaller), smaller])
            .map_err(|e| WindowsError::Reduction(e.to_string()))?;
        ClusterField::new(model, partition)
            .and_then(|f| f.with_cluster_fraction())
            .map_err(|e| WindowsError::Reduction(e.to_string()))
    };
    if units < 4 {
        return Err(WindowsError::Reduction(format!(
            "the model has {units} units; the representative (n - 2, 2) state needs at least 4"
        )));
    }
    representative(true)?;
    let y = &transverse.state.clusters[..d];
    let compute = |fraction: Fraction| {
        let field = representative(fraction.single).expect("checked above");
        let eps = fraction.eps;
        let mut q = base.clone();
        q.push(1.0 - eps);
        // The two clusters leave sync's value apart along v, keeping their mean.
        let clusters: Vec<f64> = y.iter().chain(y).copied().collect();
        let state = ClusterState {
            partition: field.partition().clone(),
            clusters: clusters.clone(),
            frequency: transverse.state.frequency,
            residual: 0.0,
        };
        // A fresh problem per half: continuing moves the problem's phase reference.
        let fresh = || ClusterBranchProblem::new(field.clone(), parameter, q.clone(), &clusters);
        let z0 = fresh().pack(&state, transverse.parameter);
        let mut direction = vec![0.0; z0.len()];
        for c in 0..d {
            direction[c] = eps * v[c];
            direction[d + c] = -(1.0 - eps) * v[c];
        }
        let norm = direction.iter().map(|x| x * x).sum::<f64>().sqrt();
        direction.iter_mut().for_each(|x| *x /= norm);
        // At eps = 1/2 (a pitchfork) the second half is the first with the clusters swapped.
        let signs: &[f64] = if (eps - 0.5).abs() < 1e-12 {
            &[1.0]
        } else {
            &[1.0, -1.0]
        };
        let mut halves = Vec::new();
        for &sign in signs {
            let along: Vec<f64> = direction.iter().map(|x| sign * x).collect();
            let mut problem = fresh();
            if let Some(start) = step_onto_branch(&problem, &z0, &along, 1e-3, options) {
                problem.set_reference(&start);
                halves.push(continue_branch(&mut problem, &start, &along, options));
            }
        }
        let points = halves.iter().map(|b| b.points.len()).sum();
        let mut windows: Vec<StabilityWindow> = halves.iter().flat_map(windows_of).collect();
        windows.sort_by(|a, b| a.low.total_cmp(&b.low));
        FractionWindows {
            fraction,
            windows,
            points,
        }
    };
    Ok(fractions
        .par_iter()
        .enumerate()
        .map(|(index, &fraction)| {
            if !observer.computes(index) {
                return None;
            }
            let found = match observer.known(index) {
                Some(known) => known,
                None if observer.stop_requested() => return None,
                None => compute(fraction),
            };
            observer.found(index, &found);
            Some(found)
        })
        .collect())
}

/// The stable stretches of one branch, bounded by the special points where the unstable
/// count leaves or returns to zero (or by the branch's ends).
pub fn windows_of(branch: &Branch) -> Vec<StabilityWindow> {
    let mut windows = Vec::new();
    let Some(first) = branch.points.first() else {
        return windows;
    };
    let mut open: Option<(f64, &'static str)> =
        (first.unstable == 0).then_some((first.parameter, "end"));
    for special in &branch.special {
        match (special.unstable_before, special.unstable_after) {
            (0, after) if after > 0 => {
                if let Some((start, kind)) = open.take() {
                    windows.push(window(start, kind, special.parameter, special.kind.label()));
                }
            }
            (before, 0) if before > 0 => open = Some((special.parameter, special.kind.label())),
            _ => {}
        }
    }
    if let (Some((start, kind)), Some(last)) = (open, branch.points.last()) {
        if last.unstable == 0 {
            windows.push(window(start, kind, last.parameter, "end"));
        }
    }
    windows
}

/// A window between two parameter values in either order.
fn window(a: f64, a_kind: &'static str, b: f64, b_kind: &'static str) -> StabilityWindow {
    if a <= b {
        StabilityWindow {
            low: a,
            high: b,
            low_kind: a_kind,
            high_kind: b_kind,
        }
    } else {
        StabilityWindow {
            low: b,
            high: a,
            low_kind: b_kind,
            high_kind: a_kind,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::continuation::{BranchPoint, Refinement, SpecialPoint, StopReason};

    fn state() -> ClusterState {
        ClusterState {
            partition: Partition::of(4, &[2, 2]).unwrap(),
            clusters: vec![0.0; 4],
            frequency: None,
            residual: 0.0,
        }
    }

    fn point(parameter: f64, unstable: usize) -> BranchPoint {
        BranchPoint {
            parameter,
            state: state(),
            unstable_reduced: 0,
            unstable_integrity: unstable,
            unstable,
        }
    }

    fn special(kind: SpecialKind, parameter: f64, before: usize, after: usize) -> SpecialPoint {
        SpecialPoint {
            kind,
            parameter,
            state: state(),
            unstable_before: before,
            unstable_after: after,
            z: Vec::new(),
            tangent: Vec::new(),
            refinement: Refinement::Converged,
        }
    }

    fn branch(points: &[(f64, usize)], special: Vec<SpecialPoint>) -> Branch {
        Branch {
            points: points.iter().map(|&(p, u)| point(p, u)).collect(),
            special,
            stop: StopReason::ParameterBound,
        }
    }

    fn ends(windows: &[StabilityWindow]) -> Vec<(f64, f64, &'static str, &'static str)> {
        windows
            .iter()
            .map(|w| (w.low, w.high, w.low_kind, w.high_kind))
            .collect()
    }

    #[test]
    fn windows_open_and_close_where_the_unstable_count_leaves_and_returns_to_zero() {
        // Stable from the start to a fold (0 -> 1), unstable 1 -> 2 at a branch point (no
        // window), stable again after a transverse point (2 -> 0) to the end, which is stable.
        let stable_ends = branch(
            &[(0.0, 0), (1.0, 1), (2.0, 2), (3.0, 0), (4.0, 0)],
            vec![
                special(SpecialKind::Fold, 0.5, 0, 1),
                special(SpecialKind::BranchPoint, 1.5, 1, 2),
                special(
                    SpecialKind::Transverse {
                        frequency: 0.0,
                        cluster: 0,
                    },
                    2.5,
                    2,
                    0,
                ),
            ],
        );
        assert_eq!(
            ends(&windows_of(&stable_ends)),
            vec![(0.0, 0.5, "end", "LP"), (2.5, 4.0, "T", "end")]
        );
        // Unstable at both ends: the only window is between the two special points, read in
        // either direction of the parameter.
        let unstable_ends = branch(
            &[(4.0, 1), (3.0, 0), (2.0, 0), (1.0, 3)],
            vec![
                special(SpecialKind::BranchPoint, 3.5, 1, 0),
                special(SpecialKind::Fold, 1.5, 0, 3),
            ],
        );
        assert_eq!(
            ends(&windows_of(&unstable_ends)),
            vec![(1.5, 3.5, "LP", "BP")]
        );
        // A count that goes 0 -> 0 at a special point neither opens nor closes a window.
        let through = branch(
            &[(0.0, 0), (1.0, 0)],
            vec![special(SpecialKind::BranchPoint, 0.5, 0, 0)],
        );
        assert_eq!(ends(&windows_of(&through)), vec![(0.0, 1.0, "end", "end")]);
        assert!(windows_of(&branch(&[], Vec::new())).is_empty());
    }

    #[test]
    fn end_kinds_are_read_back_from_their_labels_only() {
        for kind in StabilityWindow::END_KINDS {
            assert_eq!(StabilityWindow::end_kind(kind), Some(kind));
        }
        assert_eq!(StabilityWindow::end_kind("PD"), None);
        assert_eq!(StabilityWindow::end_kind(""), None);
    }
}
