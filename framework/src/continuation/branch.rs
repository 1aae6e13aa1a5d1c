//! Branches of cluster states: one-parameter continuation with the full stability at every
//! point, special points located between steps, and the stop where clusters merge.

use super::arclength::{
    along_secant, correct, locate_zero, march, CurveKind, Flow, Node, StepControl,
};
use super::detection::{events, Probe, Test};
use super::junction::junction_point;
use super::{
    Branch, BranchPoint, ClusterBranchProblem, Continuation, ContinuationError, SpecialPoint,
    StopReason,
};
use crate::tolerance::{JUNCTION, MERGED_ALONG_BRANCH as MERGED};

/// True when some pair of clusters swapped sides between two points: the branch passed through
/// a state in which they coincide (a transcritical crossing of sync, say) within one step.
fn crossed_merger(a: &[f64], b: &[f64], d: usize, unknowns: usize) -> bool {
    let k = (unknowns - unknowns % d) / d;
    let cluster = |z: &[f64], i: usize| z[i * d..(i + 1) * d].to_vec();
    for i in 0..k {
        for j in i + 1..k {
            let (ai, aj, bi, bj) = (cluster(a, i), cluster(a, j), cluster(b, i), cluster(b, j));
            let dot: f64 = (0..d).map(|c| (aj[c] - ai[c]) * (bj[c] - bi[c])).sum();
            if dot < 0.0 {
                return true;
            }
        }
    }
    false
}

/// Everything known at one point of the branch: z, its tangent and the detectors' probe.
type Step = Node<Probe>;

fn probe(
    problem: &ClusterBranchProblem<'_>,
    z: &[f64],
    t: &[f64],
    determinant: f64,
) -> Result<Probe, ContinuationError> {
    let stability = problem.stability(z)?;
    Ok(Probe::new(t[t.len() - 1], determinant, &stability))
}

fn point(problem: &ClusterBranchProblem<'_>, step: &Step) -> BranchPoint {
    BranchPoint {
        parameter: step.z[step.z.len() - 1],
        state: problem.state(&step.z),
        unstable_reduced: step.data.unstable_reduced,
        unstable_integrity: step.data.unstable_integrity,
        unstable: step.data.unstable(),
    }
}

/// The step control of branches: the chord corrector, which converges linearly, so 4
/// iterations or fewer is an easy step and 9 or more a hard one.
pub(super) fn step_control(options: &Continuation) -> StepControl {
    StepControl {
        step: options.step,
        min_step: options.min_step,
        max_step: options.max_step,
        tolerance: options.tolerance,
        chord: true,
        easy: 4,
        grow: 1.4,
        hard: 9,
        shrink: 0.6,
    }
}

/// A branch as a curve kind of the arclength engine.
struct Following<'p, 'a> {
    problem: &'p mut ClusterBranchProblem<'a>,
    options: &'p Continuation,
    control: StepControl,
    unit_dimension: usize,
    merged_at_start: bool,
    branch: Branch,
}

impl CurveKind for Following<'_, '_> {
    type Data = Probe;
    type Stop = StopReason;

    fn equations(&self) -> &dyn super::arclength::CurveEquations {
        &*self.problem
    }

    fn data(&mut self, z: &[f64], t: &[f64], determinant: f64) -> Result<Probe, StopReason> {
        probe(self.problem, z, t, determinant).map_err(StopReason::Failure)
    }

    fn begin(&mut self, first: &Step) {
        self.branch.points.push(point(self.problem, first));
    }

    fn advance(&mut self, current: &Step, next: &Step, ds: f64) -> Flow<StopReason> {
        let (problem, d) = (&*self.problem, self.unit_dimension);
        locate(
            problem,
            (current, next),
            ds,
            &self.control,
            self.options.location_tolerance,
            !self.merged_at_start,
            &mut self.branch.special,
        );
        let lambda = next.z[next.z.len() - 1];
        self.branch.points.push(point(problem, next));
        if lambda < self.options.bounds.0 || lambda > self.options.bounds.1 {
            return Flow::Stop(StopReason::ParameterBound);
        }
        let separation = problem.state(&next.z).cluster_separation(d);
        if !self.merged_at_start
            && (separation < MERGED || crossed_merger(&current.z, &next.z, d, problem.unknowns()))
        {
            if self.options.record_junctions {
                // The last point before the merger, or this one if it is closer to it.
                let closer = if separation < problem.state(&current.z).cluster_separation(d) {
                    next
                } else {
                    current
                };
                self.branch.special.extend(junction_point(
                    problem,
                    &closer.z,
                    current.data.unstable(),
                ));
            }
            return Flow::Stop(StopReason::ClustersMerged);
        }
        self.problem.set_reference(&next.z);
        Flow::Continue
    }

    fn full(&self) -> bool {
        self.branch.points.len() >= self.options.max_points
    }

    fn no_tangent(&mut self, error: ContinuationError) -> StopReason {
        StopReason::Failure(error)
    }

    fn step_too_small(&mut self) -> StopReason {
        StopReason::StepTooSmall
    }

    fn point_limit(&mut self) -> StopReason {
        StopReason::PointLimit
    }
}

/// Follows the branch through the solution `start` of `problem`, in the direction of the
/// tangent closest to `direction` (for example (0, ..., 0, 1): increasing parameter).
///
/// Options that fail [`Continuation::validate`] give an empty branch whose stop reason names
/// the bad option.
pub fn continue_branch(
    problem: &mut ClusterBranchProblem<'_>,
    start: &[f64],
    direction: &[f64],
    options: &Continuation,
) -> Branch {
    let empty = Branch {
        points: Vec::new(),
        special: Vec::new(),
        stop: StopReason::PointLimit,
    };
    if let Err(e) = options.validate() {
        return Branch {
            stop: StopReason::Failure(e.into()),
            ..empty
        };
    }
    let unit_dimension = problem.model().layout().unit_dimension;
    let merged_at_start = problem.state(start).cluster_separation(unit_dimension) < MERGED;
    let control = step_control(options);
    let mut following = Following {
        problem,
        options,
        control,
        unit_dimension,
        merged_at_start,
        branch: empty,
    };
    let stop = march(&mut following, start, direction, &control);
    Branch {
        stop,
        ..following.branch
    }
}

/// Locates every event between two consecutive points by a bracketed zero search along the
/// secant arclength from the first.
fn locate(
    problem: &ClusterBranchProblem<'_>,
    (a, b): (&Step, &Step),
    ds: f64,
    control: &StepControl,
    location_tolerance: f64,
    skip_junctions: bool,
    found: &mut Vec<SpecialPoint>,
) {
    let mut located = Vec::new();
    let evaluate = |theta: f64| {
        along_secant(
            problem,
            (a, b),
            (theta, ds),
            (control.tolerance, control.chord),
            |z| {
                let (t, det) = super::arclength::tangent(problem, z, &a.t).ok()?;
                probe(problem, z, &t, det).ok()
            },
        )
    };
    for test in events(&a.data, &b.data, false) {
        let Some((theta, z, probe)) =
            locate_zero(ds, location_tolerance, evaluate, |probe| test.value(probe))
        else {
            continue;
        };
        let Some(kind) = test.kind(&probe) else {
            continue;
        };
        // Where two clusters coincide the branch joins a state of larger isotropy: that junction
        // is the other branch's transverse point, not a bifurcation of this one.
        let d = problem.model().layout().unit_dimension;
        if skip_junctions && problem.state(&z).cluster_separation(d) < JUNCTION {
            continue;
        }
        if let (Test::Hopf(_), crate::continuation::SpecialKind::Hopf { frequency }) = (test, &kind)
        {
            if *frequency <= crate::tolerance::REAL_EIGENVALUE {
                continue;
            }
        }
        located.push((
            theta,
            SpecialPoint {
                kind,
                parameter: z[z.len() - 1],
                state: problem.state(&z),
                unstable_before: a.data.unstable(),
                unstable_after: b.data.unstable(),
                z,
            },
        ));
    }
    located.sort_by(|x, y| x.0.total_cmp(&y.0));
    found.extend(located.into_iter().map(|(_, p)| p));
}

/// A point on the branch through `z0` that leaves along `direction` (a unit vector in z):
/// Newton from z0 + h direction on the hyperplane orthogonal to `direction`.
pub fn step_onto_branch(
    problem: &ClusterBranchProblem<'_>,
    z0: &[f64],
    direction: &[f64],
    h: f64,
    options: &Continuation,
) -> Option<Vec<f64>> {
    let predicted: Vec<f64> = z0.iter().zip(direction).map(|(z, t)| z + h * t).collect();
    correct(problem, &predicted, direction, options.tolerance, false).map(|(z, _)| z)
}
