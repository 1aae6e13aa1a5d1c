//! Branches of periodic orbits: pseudo-arclength continuation of the collocation equations,
//! with the Floquet multipliers (and, for periodic cluster states, the integrity multipliers)
//! at every point and the bifurcations of cycles located between steps:
//!
//! - fold of cycles (LPC): d lambda / ds changes sign;
//! - period doubling (PD): a real multiplier passes through -1;
//! - branch point of cycles (BPC): a real multiplier passes through +1 while d lambda / ds
//!   keeps its sign (where it changes, the crossing is the fold's);
//! - Neimark-Sacker (NS): a complex pair of multipliers crosses the unit circle;
//! - transverse (T): an integrity multiplier of a cluster crosses the unit circle, and the
//!   time-dependent cluster may split.

use serde::Serialize;

use crate::continuation::arclength::{
    along_secant, locate, march, CurveEquations, CurveKind, Flow, Node,
};
use crate::continuation::step_control;
use crate::continuation::{Continuation, ContinuationError, Refinement};
use crate::exponents::integrity_matrix;
use crate::linalg::{Complex, DMatrix};
use crate::symmetry::phase_rotation;
use crate::tolerance::{REAL_EIGENVALUE, UNSTABLE_MULTIPLIER};

use super::floquet::{monodromy, Multipliers};
use super::mesh::CollocationMesh;
use super::problem::PeriodicOrbitProblem;
use super::OrbitError;

/// Options of a branch of periodic orbits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitOptions {
    /// Steps (in the L2 norm of the orbit plus period and parameter), bounds of the parameter,
    /// tolerances and the point limit.
    pub continuation: Continuation,
    /// The branch ends where the period exceeds this (an orbit approaching a homoclinic one
    /// grows its period without bound).
    pub max_period: f64,
    /// The branch ends where the orbit's amplitude (largest peak-to-peak range of a
    /// coordinate) falls below this: it has shrunk back onto an equilibrium, at a Hopf point.
    pub min_amplitude: f64,
    /// Adapt the mesh to the orbit every this many steps (0: keep the first mesh), as AUTO's
    /// IAD: orbits that sharpen along the branch (towards a homoclinic orbit, where the
    /// period grows without bound) keep their accuracy.
    pub adapt_every: usize,
}

impl OrbitOptions {
    /// Defaults for a parameter range: steps of 0.02 up to 0.1, periods up to 1e3.
    pub fn within(low: f64, high: f64) -> Self {
        let mut continuation = Continuation::within(low, high);
        continuation.step = 0.02;
        continuation.max_step = 0.1;
        continuation.max_points = 500;
        continuation.tolerance = 1e-10;
        continuation.location_tolerance = 1e-9;
        Self {
            continuation,
            max_period: 1e3,
            min_amplitude: 1e-6,
            adapt_every: 3,
        }
    }
}

/// One orbit of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitPoint {
    /// The parameter value.
    pub parameter: f64,
    /// The period T (in the co-rotating frame, the period of the orbit there).
    pub period: f64,
    /// The frame's frequency omega (co-rotating frame only).
    pub frequency: Option<f64>,
    /// The orbit's values at the mesh nodes, n per node.
    pub profile: Vec<f64>,
    /// The rescaled times tau in [0, 1) of the nodes (the mesh adapts along a branch).
    pub times: Vec<f64>,
    /// Largest value of each coordinate over the nodes.
    pub maximum: Vec<f64>,
    /// Smallest value of each coordinate over the nodes.
    pub minimum: Vec<f64>,
    /// The Floquet multipliers.
    pub multipliers: Multipliers,
    /// The integrity multipliers of each cluster (empty for a cluster of one unit or a model
    /// without S_N): the transverse stability of the time-dependent cluster.
    pub integrity: Vec<Vec<Complex<f64>>>,
    /// Unstable directions in the full system: non-trivial multipliers outside the unit
    /// circle, and integrity multipliers outside it counted n_c - 1 times for a cluster of
    /// n_c units.
    pub unstable: usize,
}

impl OrbitPoint {
    /// The largest peak-to-peak range of a coordinate over the orbit.
    pub fn amplitude(&self) -> f64 {
        self.maximum
            .iter()
            .zip(&self.minimum)
            .map(|(a, b)| a - b)
            .fold(0.0, f64::max)
    }
}

/// Kinds of bifurcations of periodic orbits.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind")]
pub enum OrbitSpecialKind {
    /// Fold of cycles: the branch turns back in the parameter.
    #[serde(rename = "LPC")]
    FoldOfCycles,
    /// Period doubling: a multiplier passes through -1.
    #[serde(rename = "PD")]
    PeriodDoubling,
    /// Branch point of cycles: a non-trivial real multiplier passes through +1 where the
    /// branch does not turn (a pitchfork or transcritical bifurcation of orbits).
    #[serde(rename = "BPC")]
    BranchPoint,
    /// Neimark-Sacker (torus) bifurcation: a complex pair e^(+- i theta) crosses the unit
    /// circle.
    #[serde(rename = "NS")]
    NeimarkSacker {
        /// The angle theta of the crossing pair.
        angle: f64,
    },
    /// Transverse bifurcation of a periodic cluster state: an integrity multiplier of one
    /// cluster crosses the unit circle.
    #[serde(rename = "T")]
    Transverse {
        /// The cluster.
        cluster: usize,
        /// The argument of the crossing multiplier (0 real positive, pi real negative).
        angle: f64,
    },
}

impl OrbitSpecialKind {
    /// The short label of outputs: LPC, PD, BPC, NS, T.
    pub fn label(&self) -> &'static str {
        match self {
            Self::FoldOfCycles => "LPC",
            Self::PeriodDoubling => "PD",
            Self::BranchPoint => "BPC",
            Self::NeimarkSacker { .. } => "NS",
            Self::Transverse { .. } => "T",
        }
    }
}

/// A located bifurcation of cycles.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitSpecialPoint {
    /// What happens there.
    pub kind: OrbitSpecialKind,
    /// The orbit there.
    pub point: OrbitPoint,
    /// Unstable directions just before and just after it (in the direction of continuation).
    pub unstable: (usize, usize),
    /// z there (scaled profile, period, \[frequency,\] parameter), for restarts.
    pub z: Vec<f64>,
    /// The mesh z is on.
    pub mesh: CollocationMesh,
    /// Whether it was located to the tolerance.
    pub refinement: Refinement,
}

/// Why a branch of orbits ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum OrbitStop {
    /// The parameter reached its bound: the last point lies on it.
    ParameterBound,
    /// The period exceeded `max_period`.
    PeriodBound,
    /// The orbit shrank onto an equilibrium (a Hopf point).
    Collapsed,
    /// The step fell below the minimum.
    StepTooSmall,
    /// The point limit was reached.
    PointLimit,
    /// The caller asked to stop; the points found so far are kept.
    Interrupted,
    /// The branch could not be continued.
    Failure(OrbitError),
}

/// A computed branch of periodic orbits.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitBranch {
    /// Orbits in order of arclength.
    pub points: Vec<OrbitPoint>,
    /// Bifurcations located between them.
    pub special: Vec<OrbitSpecialPoint>,
    /// Why it ended.
    pub stop: OrbitStop,
}

/// What the detectors need at a point: the orbit and d lambda / ds.
#[derive(Debug, Clone)]
struct Probe {
    point: OrbitPoint,
    lambda_slope: f64,
}

impl OrbitPoint {
    /// The orbit of `problem` at z with its Floquet and integrity multipliers.
    pub fn at(problem: &PeriodicOrbitProblem<'_>, z: &[f64]) -> Result<Self, OrbitError> {
        orbit_point(problem, z)
    }
}

fn orbit_point(problem: &PeriodicOrbitProblem<'_>, z: &[f64]) -> Result<OrbitPoint, OrbitError> {
    let n = problem.dimension();
    let profile = problem.profile(z);
    let mut maximum = vec![f64::NEG_INFINITY; n];
    let mut minimum = vec![f64::INFINITY; n];
    for node in profile.chunks_exact(n) {
        for (i, &x) in node.iter().enumerate() {
            maximum[i] = maximum[i].max(x);
            minimum[i] = minimum[i].min(x);
        }
    }
    let trivial = 1 + usize::from(problem.is_co_rotating());
    let mesh = problem.mesh();
    let multipliers = Multipliers::of(&problem.monodromy(z)?, trivial)?;
    let integrity = integrity_multipliers(problem, z)?;
    let sizes = problem.field().partition().sizes().to_vec();
    let outside = |values: &[Complex<f64>]| {
        values
            .iter()
            .filter(|mu| mu.norm() > 1.0 + UNSTABLE_MULTIPLIER)
            .count()
    };
    let unstable = multipliers.unstable(UNSTABLE_MULTIPLIER)
        + integrity
            .iter()
            .zip(&sizes)
            .map(|(values, &size)| outside(values) * size.saturating_sub(1))
            .sum::<usize>();
    Ok(OrbitPoint {
        parameter: z[z.len() - 1],
        period: problem.period(z),
        frequency: problem.is_co_rotating().then(|| problem.frequency(z)),
        profile,
        times: (0..mesh.nodes()).map(|node| mesh.node_time(node)).collect(),
        maximum,
        minimum,
        multipliers,
        integrity,
        unstable,
    })
}

/// The integrity multipliers of every cluster of two or more units: the monodromy of
/// d delta / dtau = T (A_c(x(tau)) - omega R) delta, A_c the cluster's integrity matrix.
fn integrity_multipliers(
    problem: &PeriodicOrbitProblem<'_>,
    z: &[f64],
) -> Result<Vec<Vec<Complex<f64>>>, OrbitError> {
    let field = problem.field();
    let model = field.model();
    let sizes = field.partition().sizes();
    if !model.symmetry().permutes_units() || sizes.iter().all(|&s| s < 2) {
        return Ok(vec![Vec::new(); sizes.len()]);
    }
    let p = problem.parameters_at(z);
    let (weights, q) = (field.weights(&p), field.model_parameters(&p));
    let n = problem.dimension();
    let values = problem.collocation_values(z);
    let (period, omega) = (problem.period(z), problem.frequency(z));
    let mut all = Vec::with_capacity(sizes.len());
    for (cluster, &size) in sizes.iter().enumerate() {
        if size < 2 {
            all.push(Vec::new());
            continue;
        }
        let mut matrices: Vec<DMatrix<f64>> = Vec::with_capacity(values.len() / n);
        for u in values.chunks_exact(n) {
            let (mut a, _) = integrity_matrix(model, field.partition(), &weights, u, q, cluster)?;
            if problem.is_co_rotating() {
                phase_rotation::co_rotate(model.layout(), omega, &mut a);
            }
            matrices.push(period * a);
        }
        let monodromy = monodromy(problem.mesh(), &matrices)?;
        all.push(Multipliers::of(&monodromy, 0)?.values);
    }
    Ok(all)
}

/// Counts the detectors compare between two points.
fn counts(point: &OrbitPoint) -> (usize, usize, Vec<usize>, usize) {
    let outside = |mu: &&Complex<f64>| mu.norm() > 1.0 + UNSTABLE_MULTIPLIER;
    let values = &point.multipliers.values;
    let flipped = values
        .iter()
        .filter(outside)
        .filter(|mu| is_real(mu) && mu.re < 0.0)
        .count();
    let rising = values
        .iter()
        .filter(outside)
        .filter(|mu| is_real(mu) && mu.re > 0.0)
        .count();
    let complex = values
        .iter()
        .filter(outside)
        .filter(|mu| !is_real(mu))
        .count();
    let transverse = point
        .integrity
        .iter()
        .map(|values| values.iter().filter(outside).count())
        .collect();
    (flipped, complex, transverse, rising)
}

/// |mu| - 1 of the multiplier among `values` selected by `keep` that lies nearest the unit
/// circle, with its argument; NaN where there is none.
fn nearest_circle(values: &[Complex<f64>], keep: impl Fn(&Complex<f64>) -> bool) -> (f64, f64) {
    values
        .iter()
        .filter(|mu| keep(mu))
        .min_by(|a, b| (a.norm() - 1.0).abs().total_cmp(&(b.norm() - 1.0).abs()))
        .map_or((f64::NAN, f64::NAN), |mu| (mu.norm() - 1.0, mu.arg()))
}

/// The test functions of the detectors, one per kind of event.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Test {
    Fold,
    PeriodDoubling,
    BranchPoint,
    NeimarkSacker,
    Transverse(usize),
}

/// Whether a multiplier counts as real.
fn is_real(mu: &Complex<f64>) -> bool {
    mu.im.abs() <= REAL_EIGENVALUE * mu.norm().max(1.0)
}

/// One multiplier of each complex pair (the one above the real axis) and every real one.
fn one_per_pair(mu: &Complex<f64>) -> bool {
    is_real(mu) || mu.im > 0.0
}

impl Test {
    /// The test function, whose sign changes at the event: d lambda / ds for a fold;
    /// Re prod (mu + 1) = det(M + I) over the non-trivial multipliers for a period doubling (a
    /// complex pair contributes |mu + 1|^2 > 0, so only a real multiplier through -1 changes
    /// its sign); prod (mu - 1) over the real positive multipliers for a branch point;
    /// prod (|mu| - 1) over the complex pairs, one factor each, for Neimark-Sacker;
    /// prod (|mu| - 1) over a cluster's integrity multipliers, one factor per pair, for a
    /// transverse point.
    fn value(self, probe: &Probe) -> f64 {
        let values = &probe.point.multipliers.values;
        let outside = |mu: &Complex<f64>| mu.norm() - 1.0;
        match self {
            Self::Fold => probe.lambda_slope,
            Self::PeriodDoubling => {
                values
                    .iter()
                    .fold(Complex::new(1.0, 0.0), |product, mu| product * (mu + 1.0))
                    .re
            }
            Self::BranchPoint => values
                .iter()
                .filter(|mu| is_real(mu) && mu.re > 0.0)
                .map(outside)
                .product(),
            Self::NeimarkSacker => values
                .iter()
                .filter(|mu| !is_real(mu) && mu.im > 0.0)
                .map(outside)
                .product(),
            Self::Transverse(cluster) => probe.point.integrity[cluster]
                .iter()
                .filter(|mu| one_per_pair(mu))
                .map(outside)
                .product(),
        }
    }

    /// The argument of the multiplier that crosses: the one nearest the unit circle among
    /// those the test watches (0 for a fold).
    fn angle(self, probe: &Probe) -> f64 {
        let values = &probe.point.multipliers.values;
        match self {
            Self::Fold | Self::BranchPoint => 0.0,
            Self::PeriodDoubling => nearest_circle(values, |mu| is_real(mu) && mu.re < 0.0).1,
            Self::NeimarkSacker => nearest_circle(values, |mu| !is_real(mu)).1,
            Self::Transverse(cluster) => {
                nearest_circle(&probe.point.integrity[cluster], |_| true).1
            }
        }
    }

    /// The count whose change triggers the test (the fold is not counted).
    fn count(self, probe: &Probe) -> usize {
        let (flipped, complex, transverse, rising) = counts(&probe.point);
        match self {
            Self::Fold => usize::from(probe.lambda_slope > 0.0),
            Self::PeriodDoubling => flipped,
            Self::BranchPoint => rising,
            Self::NeimarkSacker => complex,
            Self::Transverse(cluster) => transverse[cluster],
        }
    }

    /// Distance from the unit circle of the multiplier nearest it among those the test
    /// watches (0 for a fold).
    fn distance(self, probe: &Probe) -> f64 {
        let values = &probe.point.multipliers.values;
        match self {
            Self::Fold => f64::INFINITY,
            Self::PeriodDoubling => nearest_circle(values, |mu| is_real(mu) && mu.re < 0.0).0,
            Self::BranchPoint => nearest_circle(values, |mu| is_real(mu) && mu.re > 0.0).0,
            Self::NeimarkSacker => nearest_circle(values, |mu| !is_real(mu)).0,
            Self::Transverse(cluster) => {
                nearest_circle(&probe.point.integrity[cluster], |_| true).0
            }
        }
        .abs()
    }

    fn kind(self, angle: f64) -> OrbitSpecialKind {
        match self {
            Self::Fold => OrbitSpecialKind::FoldOfCycles,
            Self::PeriodDoubling => OrbitSpecialKind::PeriodDoubling,
            Self::BranchPoint => OrbitSpecialKind::BranchPoint,
            Self::NeimarkSacker => OrbitSpecialKind::NeimarkSacker { angle: angle.abs() },
            Self::Transverse(cluster) => OrbitSpecialKind::Transverse {
                cluster,
                angle: angle.abs(),
            },
        }
    }
}

/// Where `count` changes within a step of length `ds` (it differs at the two ends), by
/// bisection in the arclength to `tolerance`: the first evaluated point past the change.
/// `None` where a point in between cannot be evaluated.
fn bisect_count<D, E>(
    ds: f64,
    tolerance: f64,
    evaluate: &E,
    count: impl Fn(&D) -> usize,
) -> Option<(Vec<f64>, D)>
where
    E: Fn(f64) -> Result<(Vec<f64>, D), crate::continuation::Unevaluable>,
{
    let (_, first) = evaluate(0.0).ok()?;
    let before = count(&first);
    let (mut low, mut high) = (0.0, ds);
    let mut past = evaluate(ds).ok()?;
    while high - low > tolerance {
        let middle = 0.5 * (low + high);
        let point = evaluate(middle).ok()?;
        if count(&point.1) == before {
            low = middle;
        } else {
            high = middle;
            past = point;
        }
    }
    Some(past)
}

/// A branch of orbits as a curve kind of the arclength engine.
struct Following<'o, 'a, F> {
    problem: PeriodicOrbitProblem<'a>,
    options: &'o OrbitOptions,
    branch: OrbitBranch,
    on_point: F,
    /// Steps since the mesh was last adapted.
    since_adapted: usize,
    /// The last point (z, tangent, step) when marching paused for a new mesh.
    paused: Option<(Vec<f64>, Vec<f64>, f64)>,
    /// Marching resumes on a new mesh: its first point is the branch's last one again.
    resuming: bool,
}

/// Why marching ended: the branch's end, or a pause to adapt the mesh.
enum Ended {
    Branch(OrbitStop),
    Remesh,
}

impl<F: FnMut(&OrbitPoint) -> bool> Following<'_, '_, F> {
    fn probe(&self, z: &[f64], t: &[f64]) -> Result<Probe, OrbitError> {
        Ok(Probe {
            point: orbit_point(&self.problem, z)?,
            lambda_slope: t[t.len() - 1],
        })
    }

    /// Locates the events between `current` and `next` and records them in order.
    fn locate_events(&mut self, current: &Node<Probe>, next: &Node<Probe>, ds: f64) {
        let (a, b) = (counts(&current.data.point), counts(&next.data.point));
        let mut tests = Vec::new();
        let turns = current.data.lambda_slope * next.data.lambda_slope < 0.0;
        if turns {
            tests.push(Test::Fold);
        }
        if a.0 != b.0 {
            tests.push(Test::PeriodDoubling);
        }
        // At a fold of cycles a real multiplier passes +1 too: that is the fold.
        if a.3 != b.3 && !turns {
            tests.push(Test::BranchPoint);
        }
        if a.1 != b.1 {
            tests.push(Test::NeimarkSacker);
        }
        for (cluster, (before, after)) in a.2.iter().zip(&b.2).enumerate() {
            if before != after {
                tests.push(Test::Transverse(cluster));
            }
        }
        let control = (
            self.options.continuation.location_tolerance,
            self.options.continuation.tolerance,
        );
        let mut found = Vec::new();
        for test in tests {
            let evaluate = |theta: f64| {
                along_secant(
                    &self.problem as &dyn CurveEquations,
                    (current, next),
                    (theta, ds),
                    (control.1, true),
                    |z| {
                        let (t, _) = self.problem.tangent(z, &current.t).ok()?;
                        self.probe(z, &t).ok()
                    },
                )
            };
            // A branch born on the unit circle (at a Hopf point, where the critical pair's
            // multipliers start at 1, or an equivariant one, where integrity multipliers do)
            // leaves it in its first step: that is the birth, not an event.
            let first_step = self.branch.points.len() == 1;
            if first_step && test.distance(&current.data) < UNSTABLE_MULTIPLIER {
                continue;
            }
            let ends = (test.value(&current.data), test.value(&next.data));
            let located = if ends.0 * ends.1 < 0.0 {
                locate(ds, control.0, evaluate, |probe| test.value(probe))
            } else {
                None
            };
            let (z, probe, refinement) = match located {
                Some(located) => (located.z, located.data, located.refinement),
                // The count changed but the test function did not change sign: an even number
                // of factors changed sign in the step (two real multipliers leaving the circle
                // at once, or a real pair meeting into a complex one as it crosses). Bisect on
                // the count instead; where that cannot be evaluated, the step's end stands for
                // the event.
                None => match bisect_count(ds, control.0, &evaluate, |probe| test.count(probe)) {
                    Some((z, probe)) => (z, probe, Refinement::Converged),
                    None => (
                        next.z.clone(),
                        next.data.clone(),
                        Refinement::Unrefined {
                            bracket: ds,
                            reason: crate::continuation::Unevaluable::TestFunctions,
                        },
                    ),
                },
            };
            let angle = test.angle(&probe);
            let theta: f64 = z
                .iter()
                .zip(&current.z)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            found.push((
                theta,
                OrbitSpecialPoint {
                    kind: test.kind(angle),
                    point: probe.point,
                    unstable: (current.data.point.unstable, next.data.point.unstable),
                    z,
                    mesh: self.problem.mesh().clone(),
                    refinement,
                },
            ));
        }
        found.sort_by(|x, y| x.0.total_cmp(&y.0));
        self.branch
            .special
            .extend(found.into_iter().map(|(_, point)| point));
    }
}

impl<F: FnMut(&OrbitPoint) -> bool> CurveKind for Following<'_, '_, F> {
    type Data = Probe;
    type Stop = Ended;

    fn equations(&self) -> &dyn CurveEquations {
        &self.problem
    }

    fn data(&mut self, z: &[f64], t: &[f64], _determinant: f64) -> Result<Probe, Ended> {
        self.probe(z, t)
            .map_err(|e| Ended::Branch(OrbitStop::Failure(e)))
    }

    fn begin(&mut self, first: &Node<Probe>) {
        if std::mem::take(&mut self.resuming) {
            return;
        }
        (self.on_point)(&first.data.point);
        self.branch.points.push(first.data.point.clone());
    }

    fn advance(&mut self, current: &Node<Probe>, next: &Node<Probe>, ds: f64) -> Flow<Ended> {
        match self.step(current, next, ds) {
            Some(stop) => Flow::Stop(Ended::Branch(stop)),
            None if self.options.adapt_every > 0 => {
                self.since_adapted += 1;
                if self.since_adapted < self.options.adapt_every {
                    return Flow::Continue;
                }
                self.since_adapted = 0;
                self.paused = Some((next.z.clone(), next.t.clone(), ds));
                Flow::Stop(Ended::Remesh)
            }
            None => Flow::Continue,
        }
    }

    fn full(&self) -> bool {
        self.branch.points.len() >= self.options.continuation.max_points
    }

    fn no_tangent(&mut self, error: ContinuationError) -> Ended {
        Ended::Branch(OrbitStop::Failure(error.into()))
    }

    fn step_too_small(&mut self) -> Ended {
        Ended::Branch(OrbitStop::StepTooSmall)
    }

    fn point_limit(&mut self) -> Ended {
        Ended::Branch(OrbitStop::PointLimit)
    }

    fn bounds(&self, length: usize) -> Vec<(usize, (f64, f64))> {
        vec![(length - 1, self.options.continuation.bounds)]
    }

    fn parameter_bound(&mut self) -> Ended {
        Ended::Branch(OrbitStop::ParameterBound)
    }
}

impl<F: FnMut(&OrbitPoint) -> bool> Following<'_, '_, F> {
    /// Records the step to `next` with its events; why the branch ends there, if it does.
    fn step(&mut self, current: &Node<Probe>, next: &Node<Probe>, ds: f64) -> Option<OrbitStop> {
        self.locate_events(current, next, ds);
        let point = &next.data.point;
        let go_on = (self.on_point)(point);
        self.branch.points.push(point.clone());
        self.problem.set_reference(&next.z);
        if point.period > self.options.max_period {
            return Some(OrbitStop::PeriodBound);
        }
        if point.amplitude() < self.options.min_amplitude {
            return Some(OrbitStop::Collapsed);
        }
        if !go_on {
            return Some(OrbitStop::Interrupted);
        }
        None
    }
}

/// Follows the branch of orbits of `problem` through its solution `start` (from
/// [`orbit_from_hopf`](super::orbit_from_hopf) or an earlier branch), leaving along the tangent
/// closest to `direction`. `on_point` sees every orbit as it is found (for progress);
/// returning false ends the branch there ([`OrbitStop::Interrupted`]). Options that fail
/// [`Continuation::validate`] give an empty branch whose stop names the bad option.
pub fn continue_orbits(
    problem: &PeriodicOrbitProblem<'_>,
    start: &[f64],
    direction: &[f64],
    options: &OrbitOptions,
    on_point: impl FnMut(&OrbitPoint) -> bool,
) -> OrbitBranch {
    let empty = OrbitBranch {
        points: Vec::new(),
        special: Vec::new(),
        stop: OrbitStop::PointLimit,
    };
    if let Err(e) = options.continuation.validate() {
        return OrbitBranch {
            stop: OrbitStop::Failure(ContinuationError::from(e).into()),
            ..empty
        };
    }
    let mut problem = problem.clone();
    problem.set_reference(start);
    let control = step_control(&options.continuation);
    let mut following = Following {
        problem,
        options,
        branch: empty,
        on_point,
        since_adapted: 0,
        paused: None,
        resuming: false,
    };
    let (mut start, mut hint) = (start.to_vec(), direction.to_vec());
    let mut control = control;
    let stop = loop {
        match march(&mut following, &start, &hint, &control) {
            Ended::Branch(stop) => break stop,
            Ended::Remesh => {
                let (z, t, ds) = following.paused.take().expect("paused at a point");
                (start, hint) = following.remesh(&z, &t);
                control.step = ds.clamp(control.min_step, control.max_step);
                following.resuming = true;
            }
        }
    };
    OrbitBranch {
        stop,
        ..following.branch
    }
}

impl<F> Following<'_, '_, F> {
    /// Moves the branch at (z, t) onto a mesh adapted to its orbit: the point there and its
    /// tangent direction. Where the carried orbit does not converge on the new mesh, the old
    /// mesh is kept and marching resumes from (z, t).
    fn remesh(&mut self, z: &[f64], t: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = self.problem.dimension();
        let mesh = self.problem.mesh().adapted(&self.problem.profile(z), n);
        let mut adapted = self.problem.with_mesh(mesh);
        let carried = self.problem.transfer(z, &adapted);
        let mut direction = self.problem.transfer(t, &adapted);
        let norm = direction.iter().map(|v| v * v).sum::<f64>().sqrt();
        direction.iter_mut().for_each(|v| *v /= norm);
        adapted.set_reference(&carried);
        let tolerance = self.options.continuation.tolerance;
        match adapted.correct(&carried, &direction, tolerance, false) {
            Some((corrected, _)) => {
                adapted.set_reference(&corrected);
                self.problem = adapted;
                (corrected, direction)
            }
            None => (z.to_vec(), t.to_vec()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> Complex<f64> {
        Complex::new(re, im)
    }

    /// A probe with these multipliers and integrity multipliers (the rest is unused).
    fn probe(values: Vec<Complex<f64>>, integrity: Vec<Vec<Complex<f64>>>) -> Probe {
        Probe {
            point: OrbitPoint {
                parameter: 0.0,
                period: 1.0,
                frequency: None,
                profile: vec![0.0],
                times: vec![0.0],
                maximum: vec![0.0],
                minimum: vec![0.0],
                multipliers: Multipliers {
                    values,
                    trivial: vec![c(1.0, 0.0)],
                },
                integrity,
                unstable: 0,
            },
            lambda_slope: -0.25,
        }
    }

    /// The test functions by hand: det(M + I) = (0.5)(3)(|1.3 + 0.4i|^2 = 1.85) for PD, the one
    /// complex pair's |mu| - 1 for NS, one factor per pair of the integrity multipliers for T.
    #[test]
    fn test_functions_are_the_products_their_documentation_states() {
        let p = probe(
            vec![
                c(2.0, 0.0),
                c(0.6, 0.9),
                c(0.6, -0.9),
                c(-0.5, 0.0),
                c(0.3, 0.4),
                c(0.3, -0.4),
            ],
            vec![
                vec![c(0.5, 0.0), c(-2.0, 0.0), c(0.3, 0.4), c(0.3, -0.4)],
                vec![],
            ],
        );
        let pd = Test::PeriodDoubling.value(&p);
        let pair = |re: f64, im: f64| (re + 1.0) * (re + 1.0) + im * im;
        let expected = 3.0 * pair(0.6, 0.9) * 0.5 * pair(0.3, 0.4);
        assert!((pd - expected).abs() < 1e-12, "{pd} vs {expected}");
        let ns = Test::NeimarkSacker.value(&p);
        let expected = (0.6f64.hypot(0.9) - 1.0) * (0.5 - 1.0);
        assert!((ns - expected).abs() < 1e-12, "{ns} vs {expected}");
        let t = Test::Transverse(0).value(&p);
        let expected = (0.5 - 1.0) * (2.0 - 1.0) * (0.5 - 1.0);
        assert!((t - expected).abs() < 1e-12, "{t} vs {expected}");
        assert_eq!(
            Test::Transverse(1).value(&p),
            1.0,
            "no multipliers: the empty product"
        );
        assert_eq!(Test::Fold.value(&p), -0.25);
        // the counts: outside the circle, real negative (-2 is in the integrity set, not here)
        let (flipped, complex, transverse, rising) = counts(&p.point);
        assert_eq!(
            (flipped, complex, transverse, rising),
            (0, 2, vec![1, 0], 1)
        );
        // BPC: the real positive multipliers' mu - 1, here 2 - 1 alone
        assert_eq!(Test::BranchPoint.value(&p), 1.0);
        assert_eq!(Test::BranchPoint.count(&p), 1);
        assert_eq!(Test::BranchPoint.angle(&p), 0.0);
        let q = probe(
            vec![
                c(-1.5, 0.0),
                c(1.0 + 2e-6, 0.0),
                c(1.0 + 5e-7, 0.0),
                c(-1.0 - 5e-7, 0.0),
            ],
            vec![],
        );
        assert_eq!(
            counts(&q.point),
            (1, 0, vec![], 1),
            "5e-7 outside is within the margin"
        );
        let bp = Test::BranchPoint.value(&q);
        assert!((bp - 2e-6 * 5e-7).abs() < 1e-20, "{bp}");
        assert!((Test::BranchPoint.distance(&q) - 5e-7).abs() < 1e-15);
        assert_eq!(Test::PeriodDoubling.count(&q), 1);
        assert_eq!(Test::NeimarkSacker.count(&p), 2);
        assert_eq!(Test::Transverse(0).count(&p), 1);
        assert_eq!(Test::Fold.count(&p), 0);
        let mut rising = p.clone();
        rising.lambda_slope = 0.5;
        assert_eq!(Test::Fold.count(&rising), 1);
        assert!((Test::PeriodDoubling.angle(&q) - std::f64::consts::PI).abs() < 1e-15);
        assert!((Test::PeriodDoubling.distance(&q) - 5e-7).abs() < 1e-15);
        assert!((Test::NeimarkSacker.angle(&p) - 0.9f64.atan2(0.6)).abs() < 1e-15);
    }

    #[test]
    fn real_multipliers_and_one_of_each_pair() {
        assert!(is_real(&c(3.0, 2e-6)), "relative to the modulus 3");
        assert!(!is_real(&c(3.0, 4e-6)));
        assert!(
            is_real(&c(0.1, 9e-7)) && !is_real(&c(0.1, 1.1e-6)),
            "absolute below 1"
        );
        assert!(one_per_pair(&c(0.2, 0.5)) && !one_per_pair(&c(0.2, -0.5)));
        assert!(one_per_pair(&c(-0.7, 0.0)) && one_per_pair(&c(-0.7, -1e-9)));
    }

    /// Bisection on a count that changes at theta = 0.3 of a step of 1 finds it to the
    /// tolerance, returning the first point past the change.
    #[test]
    fn bisection_finds_where_a_count_changes() {
        let evaluate = |theta: f64| -> Result<(Vec<f64>, f64), crate::continuation::Unevaluable> {
            Ok((vec![theta], theta))
        };
        let count = |theta: &f64| usize::from(*theta > 0.3) + 1;
        let (z, theta) = bisect_count(1.0, 1e-9, &evaluate, count).unwrap();
        assert!(theta > 0.3 && theta - 0.3 < 1e-9, "{theta}");
        assert_eq!(z, vec![theta]);
        let failing = |theta: f64| -> Result<(Vec<f64>, f64), crate::continuation::Unevaluable> {
            if theta > 0.0 && theta < 1.0 {
                Err(crate::continuation::Unevaluable::Corrector)
            } else {
                Ok((vec![theta], theta))
            }
        };
        assert!(bisect_count(1.0, 1e-9, &failing, count).is_none());
    }
}
