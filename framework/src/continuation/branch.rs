//! Branches of cluster states: one-parameter continuation with the full stability at every
//! point, special points located between steps, and the stop where clusters merge.

use nalgebra::DMatrix;

use super::arclength::{
    along_secant, correct, locate as locate_special, march, CurveKind, Flow, Node, StepControl,
};
use super::detection::{events, Probe, Test};
use super::junction::junction_point;
use super::{
    Branch, BranchPoint, BranchStops, ClusterBranchProblem, Continuation, ContinuationError,
    Refinement, SpecialPoint, StopReason,
};
use crate::linalg::null_vectors;
use crate::tolerance::{JUNCTION, MERGED_ALONG_BRANCH as MERGED, UNREFINED_NEAR_JUNCTION};

/// True when some pair of the `k` clusters (of `d` coordinates each, first in a and b) swapped
/// sides between two points: the branch passed through a state in which they coincide (a
/// transcritical crossing of sync, say) within one step.
fn crossed_merger(a: &[f64], b: &[f64], d: usize, k: usize) -> bool {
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

/// A user stop g(z) - value as a function of z (`None` where g is undefined).
type StopCondition<'p> = Box<dyn Fn(&[f64]) -> Option<f64> + 'p>;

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
pub(crate) fn step_control(options: &Continuation) -> StepControl {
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
    stops: &'p BranchStops,
    /// The first point, and the farthest any point has been from it (for closed branches).
    first: Vec<f64>,
    farthest: f64,
    branch: Branch,
}

impl Following<'_, '_> {
    /// The user stop met in the step from `current` to `next`, if any: where along the
    /// step (theta), the point to end on (`None`: `next` itself) and why. The special points
    /// of the step, `found` (sorted by theta), are cut to those before it.
    fn user_stop(
        &self,
        (current, next): (&Step, &Step),
        ds: f64,
        found: &mut Vec<(f64, SpecialPoint)>,
    ) -> Option<(Option<BranchPoint>, StopReason)> {
        let mut earliest: Option<(f64, Option<BranchPoint>, StopReason)> = None;
        let mut consider = |theta: f64, end: Option<BranchPoint>, reason: StopReason| {
            if earliest.as_ref().is_none_or(|(at, _, _)| theta < *at) {
                earliest = Some((theta, end, reason));
            }
        };
        for &(label, count) in &self.stops.special_points {
            let before = self
                .branch
                .special
                .iter()
                .filter(|p| p.kind.label() == label)
                .count();
            let mut seen = before;
            for (theta, point) in found.iter() {
                if point.kind.label() == label {
                    seen += 1;
                    if seen == count {
                        consider(
                            *theta,
                            None,
                            StopReason::SpecialPointCount {
                                kind: label.to_string(),
                                count,
                            },
                        );
                        break;
                    }
                }
            }
        }
        // Each user condition g(z) = value, with the reason it gives.
        let coordinates = self.stops.coordinates.iter().map(|&(coordinate, value)| {
            let condition: StopCondition<'_> =
                Box::new(move |z: &[f64]| Some(z[coordinate] - value));
            (condition, StopReason::CoordinateValue { coordinate, value })
        });
        let observables = self.stops.observables.iter().map(|(name, value)| {
            let problem = &*self.problem;
            let condition: StopCondition<'_> =
                Box::new(move |z: &[f64]| problem.observable(name, z).map(|g| g - value));
            (
                condition,
                StopReason::ObservableValue {
                    observable: name.clone(),
                    value: *value,
                },
            )
        });
        for (condition, reason) in coordinates.chain(observables) {
            let (Some(a), Some(b)) = (condition(&current.z), condition(&next.z)) else {
                continue;
            };
            if a.signum() == b.signum() && b != 0.0 {
                continue;
            }
            let evaluate = |theta: f64| {
                along_secant(
                    &*self.problem,
                    (current, next),
                    (theta, ds),
                    (self.control.tolerance, self.control.chord),
                    // Only the point is needed: its probe is computed once, where it ends.
                    |_| Some(current.data.clone()),
                )
            };
            let tolerance = self.options.location_tolerance;
            let Some(crossing) = locate_special(
                ds,
                tolerance,
                |theta| evaluate(theta).map(|(z, _)| (z.clone(), z)),
                |z: &Vec<f64>| condition(z).unwrap_or(f64::NAN),
            ) else {
                continue;
            };
            let end = super::arclength::tangent(&*self.problem, &crossing.z, &current.t)
                .ok()
                .and_then(|(t, det)| probe(self.problem, &crossing.z, &t, det).ok())
                .map(|data| {
                    point(
                        self.problem,
                        &Node {
                            z: crossing.z.clone(),
                            t: current.t.clone(),
                            data,
                        },
                    )
                });
            consider(crossing.theta, end, reason);
        }
        let (theta, end, reason) = earliest?;
        found.retain(|(at, _)| *at <= theta);
        Some((end, reason))
    }

    /// Whether the step from `current` to `next` passes the branch's first point again,
    /// after the branch has been well away from it: the secant comes within a quarter step
    /// of it (the chord of a smooth curve strays by curvature ds^2 / 8).
    fn closes(&mut self, current: &Step, next: &Step, ds: f64) -> bool {
        let distance = |z: &[f64]| {
            z.iter()
                .zip(&self.first)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let away = self.farthest > 4.0 * ds;
        self.farthest = self.farthest.max(distance(&next.z));
        if !(self.stops.closed && away) {
            return false;
        }
        // The nearest point of the secant to the first point.
        let chord: Vec<f64> = next.z.iter().zip(&current.z).map(|(b, a)| b - a).collect();
        let length2: f64 = chord.iter().map(|v| v * v).sum();
        let along: f64 = self
            .first
            .iter()
            .zip(&current.z)
            .zip(&chord)
            .map(|((f, a), c)| (f - a) * c)
            .sum::<f64>()
            / length2;
        if !(0.0..=1.0).contains(&along) {
            return false;
        }
        let nearest: Vec<f64> = current
            .z
            .iter()
            .zip(&chord)
            .map(|(a, c)| a + along * c)
            .collect();
        distance(&nearest) < 0.25 * ds
    }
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
        let mut found = locate(
            problem,
            (current, next),
            ds,
            &self.control,
            (self.options.location_tolerance, self.options.bounds),
            !self.merged_at_start,
        );
        if let Some((end, reason)) = self.user_stop((current, next), ds, &mut found) {
            self.branch
                .special
                .extend(found.into_iter().map(|(_, p)| p));
            let end = end.unwrap_or_else(|| point(self.problem, next));
            self.branch.points.push(end);
            return Flow::Stop(reason);
        }
        self.branch
            .special
            .extend(found.into_iter().map(|(_, p)| p));
        let problem = &*self.problem;
        self.branch.points.push(point(problem, next));
        let separation = problem.state(&next.z).cluster_separation(d);
        if !self.merged_at_start
            && (separation < MERGED
                || crossed_merger(
                    &current.z,
                    &next.z,
                    d,
                    problem.field().partition().clusters(),
                ))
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
                    &closer.t,
                    current.data.unstable(),
                ));
            }
            return Flow::Stop(StopReason::ClustersMerged);
        }
        if self.closes(current, next, ds) {
            return Flow::Stop(StopReason::ClosedBranch);
        }
        if self.stops.interrupted() {
            return Flow::Stop(StopReason::Interrupted);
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

    fn bounds(&self, length: usize) -> Vec<(usize, (f64, f64))> {
        vec![(length - 1, self.options.bounds)]
    }

    fn parameter_bound(&mut self) -> StopReason {
        StopReason::ParameterBound
    }
}

/// Follows the branch through the solution `start` of `problem`, in the direction of the
/// tangent closest to `direction` (for example (0, ..., 0, 1): increasing parameter).
///
/// Options that fail [`Continuation::validate`] give an empty branch whose stop reason names
/// the bad option. A closed branch ends when it has been traced once
/// ([`BranchStops::closed_branches`]); [`continue_branch_until`] takes other stops.
///
/// The synchronized state of 16 Stuart-Landau oscillators followed in beta: its transverse
/// points T are where the closed form of the paper's sync boundary vanishes.
///
/// ```
/// use clusterfold_framework::continuation::{
///     continue_branch, ClusterBranchProblem, Continuation, SpecialKind,
/// };
/// use clusterfold_framework::equilibria::{ClusterState, Newton};
/// use clusterfold_framework::reduce::ClusterField;
/// use clusterfold_stuart_landau::{analytic, StuartLandau};
///
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let system = StuartLandau::ensemble(16)
///     .with("c2", 2.0)?
///     .with("alpha", 1.12)?
///     .with("beta", -4.0)?;
/// let p = system.parameters.values().to_vec();
/// let beta = system.parameters.index_of("beta")?;
/// let sync = ClusterState::solve_named(&system.model, "sync", &p, &Newton::default())?;
///
/// // Unknowns z = (y, omega, beta); start at beta = -4 and go up to -0.8.
/// let field = ClusterField::new(&system.model, sync.partition.clone())?;
/// let mut problem = ClusterBranchProblem::new(field, beta, p.clone(), &sync.clusters);
/// let start = problem.pack(&sync, -4.0);
/// let mut up = vec![0.0; start.len()];
/// *up.last_mut().unwrap() = 1.0;
/// let branch = continue_branch(&mut problem, &start, &up, &Continuation::within(-4.0, -0.8));
///
/// let transverse: Vec<f64> = branch
///     .special
///     .iter()
///     .filter(|s| matches!(s.kind, SpecialKind::Transverse { .. }))
///     .map(|s| s.parameter)
///     .collect();
/// assert_eq!(transverse.len(), 2); // beta_1 ~ -2.71 and beta_2 ~ -1.29
/// for beta in transverse {
///     assert!(analytic::sync_transverse(2.0, 1.12, beta).abs() < 1e-8);
/// }
/// // Stable (no unstable direction) below beta_1, unstable between the two.
/// assert_eq!(branch.points[0].unstable, 0);
/// # Ok(()) }
/// ```
pub fn continue_branch(
    problem: &mut ClusterBranchProblem<'_>,
    start: &[f64],
    direction: &[f64],
    options: &Continuation,
) -> Branch {
    continue_branch_until(
        problem,
        start,
        direction,
        options,
        &BranchStops::closed_branches(),
    )
}

/// [`continue_branch`] with user stops: a state coordinate reaching a value, the k-th special
/// point of a kind, a closed branch (see [`BranchStops`]).
pub fn continue_branch_until(
    problem: &mut ClusterBranchProblem<'_>,
    start: &[f64],
    direction: &[f64],
    options: &Continuation,
    stops: &BranchStops,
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
        stops,
        first: start.to_vec(),
        farthest: 0.0,
        branch: empty,
    };
    let stop = march(&mut following, start, direction, &control);
    Branch {
        stop,
        ..following.branch
    }
}

/// The unit tangent of the branch of `problem` through z, a regular point or a fold (where a
/// tangent bordered by the parameter direction is singular): the null vector of dG/dz, the
/// m x (m + 1) matrix padded square with a zero row, its sign chosen so that its parameter
/// component is not negative.
pub fn tangent_through(
    problem: &ClusterBranchProblem<'_>,
    z: &[f64],
) -> Result<Vec<f64>, ContinuationError> {
    let m = problem.unknowns();
    let mut padded = DMatrix::zeros(m + 1, m + 1);
    let mut jacobian = DMatrix::zeros(m, m + 1);
    problem.jacobian(z, &mut jacobian)?;
    padded.rows_mut(0, m).copy_from(&jacobian);
    let (mut t, _) = null_vectors(&padded).ok_or(ContinuationError::Singular {
        matrix: "dG/dz (its SVD did not converge)",
    })?;
    if t[m] < 0.0 {
        t.iter_mut().for_each(|v| *v = -*v);
    }
    Ok(t)
}

/// Locates every event between two consecutive points by a bracketed zero search along the
/// secant arclength from the first, with its arclength from the first, in the order met. An event located outside the parameter
/// bounds is dropped (the branch ends at the bound); one whose search met a point it could
/// not evaluate is kept at the nearest evaluated point, marked unrefined.
fn locate(
    problem: &ClusterBranchProblem<'_>,
    (a, b): (&Step, &Step),
    ds: f64,
    control: &StepControl,
    (location_tolerance, bounds): (f64, (f64, f64)),
    skip_junctions: bool,
) -> Vec<(f64, SpecialPoint)> {
    let mut located = Vec::new();
    // The secant's direction: the tangent where the bordered matrix is exactly singular (at a
    // branch point hit on the nose, as on a branch known in closed form).
    let secant: Vec<f64> = {
        let chord: Vec<f64> = b.z.iter().zip(&a.z).map(|(b, a)| b - a).collect();
        let norm = chord.iter().map(|v| v * v).sum::<f64>().sqrt();
        chord.iter().map(|v| v / norm).collect()
    };
    let data = |z: &[f64]| match super::arclength::tangent(problem, z, &a.t) {
        Ok((t, det)) => probe(problem, z, &t, det).ok(),
        // A singular bordered matrix: its determinant, the branch-point test, is zero.
        Err(ContinuationError::Singular { .. }) => probe(problem, z, &secant, 0.0).ok(),
        Err(_) => None,
    };
    let evaluate = |theta: f64| {
        let at = |chord| {
            along_secant(
                problem,
                (a, b),
                (theta, ds),
                (control.tolerance, chord),
                data,
            )
        };
        // The chord corrector keeps the first Jacobian; next to a branch point, where it
        // changes fast, Newton with a fresh Jacobian at every iteration may still converge.
        match at(control.chord) {
            Err(super::arclength::Unevaluable::Corrector) if control.chord => at(false),
            other => other,
        }
    };
    for test in events(&a.data, &b.data, false) {
        let Some(point) =
            locate_special(ds, location_tolerance, evaluate, |probe| test.value(probe))
        else {
            continue;
        };
        let Some(kind) = test.kind(&point.data) else {
            continue;
        };
        let z = point.z;
        let lambda = z[z.len() - 1];
        if lambda < bounds.0 || lambda > bounds.1 {
            continue;
        }
        // Where two clusters coincide the branch joins a state of larger isotropy: that junction
        // is the other branch's transverse point, not a bifurcation of this one.
        let d = problem.model().layout().unit_dimension;
        let separation = problem.state(&z).cluster_separation(d);
        if skip_junctions && separation < JUNCTION {
            continue;
        }
        // Next to a junction the chord corrector fails (the crossing branch pulls it away):
        // a point reached only by full Newton, or not at all, is that approach.
        if separation < UNREFINED_NEAR_JUNCTION
            && (point.refinement != Refinement::Converged
                || (control.chord
                    && along_secant(
                        problem,
                        (a, b),
                        (point.theta, ds),
                        (control.tolerance, true),
                        |_| Some(a.data.clone()),
                    )
                    .is_err()))
        {
            continue;
        }
        if let (Test::Hopf(_), crate::continuation::SpecialKind::Hopf { frequency }) = (test, &kind)
        {
            if *frequency <= crate::tolerance::REAL_EIGENVALUE {
                continue;
            }
        }
        located.push((
            point.theta,
            SpecialPoint {
                kind,
                parameter: lambda,
                state: problem.state(&z),
                unstable_before: a.data.unstable(),
                unstable_after: b.data.unstable(),
                z,
                tangent: secant.clone(),
                refinement: point.refinement,
            },
        ));
    }
    located.sort_by(|x, y| x.0.total_cmp(&y.0));
    located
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
