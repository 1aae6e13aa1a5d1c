//! Locating the cluster singularity: where the saddle node of the most unbalanced two-cluster
//! state, in the limit of a vanishing cluster fraction eps, meets the transverse bifurcation of
//! the synchronized state (the paper's Appendix B).
//!
//! Take the two-cluster reduction with weights (eps, 1 - eps) at eps = 0: the small cluster is
//! a single unit driven by the mean field of the large one, which does not feel it. Sync is a
//! solution z_s(a, b) for all parameters, and where the small cluster's integrity exponent
//! vanishes (the transverse bifurcation) the Jacobian A = dG/dz of the branch equations has a
//! simple zero singular value with right and left null vectors v and w. The unbalanced branch
//! leaves there transcritically: writing z = z_s + s v + O(s^2), b = b_T + mu,
//!
//! ```text
//! mu(s) = -s <w, G_zz(v, v)> / (2 <w, A_b v>) + O(s^2),
//! ```
//!
//! so its fold sits at the branch point exactly where the quadratic coefficient
//! q = <w, G_zz(v, v)> vanishes; away from there the fold lies at a distance of order q^2 from
//! the branch point (they meet tangentially, which is why following the fold itself cannot
//! locate the meeting precisely). The singularity is therefore the regular root of
//!
//! ```text
//! det A(z_s(a, b); a, b) = 0,   q(a, b) = 0,
//! ```
//!
//! solved by Newton's method in (a, b). G_zz(v, v) is the central second difference
//! (G(z + h v) + G(z - h v) - 2 G(z)) / h^2, exact up to rounding for fields that are cubic in
//! the state (Stuart-Landau) and O(h^2) otherwise.

use crate::equilibria::{ClusterState, Newton};
use crate::linalg::{null_vectors, DMatrix, LuFactorization};
use crate::model::Model;
use crate::reduce::ClusterField;
use crate::symmetry::Partition;

use super::{ClusterBranchProblem, SpecialCurve};

/// Relative step of the finite-difference Jacobian of the outer Newton iteration.
const PARAMETER_STEP: f64 = 1e-6;
/// The outer Newton iteration stops when its step is below this (relative). The conditions
/// carry finite-difference rounding of about 1e-10, so smaller steps are noise.
const STEP_TOLERANCE: f64 = 1e-10;
/// Most outer Newton iterations.
const MAX_ITERATIONS: usize = 40;

/// Why the singularity could not be located.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SingularityError {
    /// A step of the construction failed.
    #[error("cluster singularity: {0}")]
    Failed(String),
    /// Newton's method in the two parameters did not converge.
    #[error(
        "cluster singularity: no convergence after {iterations} iterations \
         (last point first = {first}, second = {second}, residual {residual:e})"
    )]
    NoConvergence {
        /// Iterations done.
        iterations: usize,
        /// Last value of the first parameter.
        first: f64,
        /// Last value of the second parameter.
        second: f64,
        /// Max norm of (det A, q) there.
        residual: f64,
    },
}

/// Where the singularity was found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterSingularity {
    /// Value of the second parameter.
    pub second: f64,
    /// Value of the first parameter.
    pub first: f64,
    /// det A at the returned point: the transverse condition.
    pub transverse_residual: f64,
    /// q = <w, G_zz(v, v)> at the returned point: the degeneracy condition.
    pub quadratic_coefficient: f64,
    /// Outer Newton iterations used.
    pub iterations: usize,
}

/// The two conditions at one parameter point, with what is carried to the next evaluation.
struct Conditions<'m> {
    model: &'m dyn Model,
    first: usize,
    second: usize,
    p: Vec<f64>,
    /// Sync's unit state and frequency, updated after every solve (warm start).
    sync: (Vec<f64>, Option<f64>),
    /// Orientation references for the null vectors (their signs are arbitrary).
    orientation: Option<(Vec<f64>, Vec<f64>)>,
}

impl Conditions<'_> {
    fn fail(message: impl std::fmt::Display) -> SingularityError {
        SingularityError::Failed(message.to_string())
    }

    /// (det A, q) at (first, second) = (b, a).
    fn evaluate(&mut self, b: f64, a: f64) -> Result<[f64; 2], SingularityError> {
        let mut p = self.p.clone();
        p[self.first] = b;
        p[self.second] = a;
        let units = self.model.layout().units;
        let sync = ClusterState::solve(
            self.model,
            Partition::synchronized(units),
            &self.sync.0,
            self.sync.1,
            &p,
            &Newton::default(),
        )
        .map_err(|e| Self::fail(format!("sync at first = {b}, second = {a}: {e}")))?;
        self.sync = (sync.clusters.clone(), sync.frequency);
        // Two clusters of any sizes: the cluster fraction eps replaces their weights, so the
        // ensemble size does not enter (the singularity is that of the eps -> 0 limit).
        let partition = Partition::new(&[units.saturating_sub(1), 1]).map_err(|_| {
            Self::fail(format!(
                "the cluster singularity needs two clusters, so at least 2 units; the model has {units}"
            ))
        })?;
        let field = ClusterField::new(self.model, partition)
            .and_then(|f| f.with_cluster_fraction())
            .map_err(Self::fail)?;
        let mut base = p.clone();
        base.push(0.0);
        let clusters: Vec<f64> = sync
            .clusters
            .iter()
            .chain(&sync.clusters)
            .copied()
            .collect();
        let problem = ClusterBranchProblem::new(field, self.first, base, &clusters);
        let two = ClusterState {
            partition: problem.field().partition().clone(),
            clusters,
            frequency: sync.frequency,
            residual: 0.0,
        };
        let z = problem.pack(&two, b);
        let m = problem.unknowns();
        let mut jacobian = DMatrix::zeros(m, m + 1);
        problem.jacobian(&z, &mut jacobian).map_err(Self::fail)?;
        let a_matrix = jacobian.columns(0, m).into_owned();
        let mut lu = LuFactorization::new(m);
        lu.matrix_mut().copy_from(&a_matrix);
        let determinant = match lu.factor() {
            Ok(()) => lu.determinant(),
            Err(_) => 0.0,
        };
        let (mut v, mut w) =
            null_vectors(&a_matrix).ok_or_else(|| Self::fail("no singular value decomposition"))?;
        let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(a, b)| a * b).sum::<f64>();
        match &self.orientation {
            Some((v_ref, w_ref)) => {
                if dot(&v, v_ref) < 0.0 {
                    v.iter_mut().for_each(|x| *x = -*x);
                }
                if dot(&w, w_ref) < 0.0 {
                    w.iter_mut().for_each(|x| *x = -*x);
                }
            }
            None => self.orientation = Some((v.clone(), w.clone())),
        }
        let second_difference = problem.second_difference(&z, &v).map_err(Self::fail)?;
        Ok([determinant, dot(&w, &second_difference)])
    }
}

/// The cluster singularity of `model` in the plane of parameters number `first` and `second`,
/// by Newton's method from `guess` = (first, second). `sync` is the synchronized state (its
/// unit state and frequency, used as the first guess of sync at every point) and `p` the other
/// parameters. See the module documentation for the equations solved.
pub fn cluster_singularity(
    model: &dyn Model,
    first: usize,
    second: usize,
    p: &[f64],
    sync: &ClusterState,
    guess: (f64, f64),
) -> Result<ClusterSingularity, SingularityError> {
    let mut conditions = Conditions {
        model,
        first,
        second,
        p: p.to_vec(),
        sync: (sync.clusters.clone(), sync.frequency),
        orientation: None,
    };
    let (mut b, mut a) = guess;
    let mut value = conditions.evaluate(b, a)?;
    for iteration in 0..MAX_ITERATIONS {
        let hb = PARAMETER_STEP * b.abs().max(1.0);
        let ha = PARAMETER_STEP * a.abs().max(1.0);
        let column = |conditions: &mut Conditions<'_>, db: f64, da: f64, h: f64| {
            let plus = conditions.evaluate(b + db, a + da)?;
            let minus = conditions.evaluate(b - db, a - da)?;
            Ok::<_, SingularityError>([
                (plus[0] - minus[0]) / (2.0 * h),
                (plus[1] - minus[1]) / (2.0 * h),
            ])
        };
        let by_b = column(&mut conditions, hb, 0.0, hb)?;
        let by_a = column(&mut conditions, 0.0, ha, ha)?;
        let det = by_b[0] * by_a[1] - by_a[0] * by_b[1];
        if det == 0.0 || !det.is_finite() {
            return Err(SingularityError::Failed(format!(
                "singular Newton matrix at first = {b}, second = {a}: the two conditions are \
                 not independent there"
            )));
        }
        let step_b = (value[0] * by_a[1] - by_a[0] * value[1]) / det;
        let step_a = (by_b[0] * value[1] - value[0] * by_b[1]) / det;
        b -= step_b;
        a -= step_a;
        value = conditions.evaluate(b, a)?;
        if step_b.abs().max(step_a.abs()) < STEP_TOLERANCE * b.abs().max(a.abs()).max(1.0) {
            return Ok(ClusterSingularity {
                second: a,
                first: b,
                transverse_residual: value[0],
                quadratic_coefficient: value[1],
                iterations: iteration + 1,
            });
        }
    }
    Err(SingularityError::NoConvergence {
        iterations: MAX_ITERATIONS,
        first: b,
        second: a,
        residual: value[0].abs().max(value[1].abs()),
    })
}

/// How many points of a curve seed the search in [`cluster_singularities_on`].
const SEEDS_PER_CURVE: usize = 6;

/// The cluster singularities on curves of special points in the plane of parameters number
/// `first` and `second` (at the other parameters `p`). On a curve along which the state is
/// synchronized (sync's transverse points, or the junctions of a cluster state with sync) the
/// first condition, det A = 0, holds everywhere, and the singularity is where q changes sign
/// along it. Newton's method of [`cluster_singularity`] is started from six points spread
/// along each such curve; a root is kept, once, when it lies on the curve it was started from
/// (within 1e-3 relative to 1 + |coordinate|, the tolerance [`SpecialCurve::passes_through`]
/// takes for a polyline's chords; the curve stays within its ranges, so the root does too).
/// Curves on which the state is not synchronized (within 1e-6 of its first cluster) are
/// passed over; a model with no two-cluster reduction has none.
pub fn cluster_singularities_on(
    model: &dyn Model,
    (first, second): (usize, usize),
    p: &[f64],
    curves: &[SpecialCurve],
) -> Vec<ClusterSingularity> {
    let d = model.layout().unit_dimension;
    let synchronized = |state: &ClusterState| {
        let unit = &state.clusters[..d.min(state.clusters.len())];
        state.clusters.chunks(d).all(|cluster| {
            cluster
                .iter()
                .zip(unit)
                .all(|(a, b)| (a - b).abs() <= 1e-6 * (1.0 + b.abs()))
        })
    };
    let mut found: Vec<ClusterSingularity> = Vec::new();
    for curve in curves {
        let Some(last) = curve.points.len().checked_sub(1) else {
            continue;
        };
        if !curve.states.iter().all(synchronized) {
            continue;
        }
        for k in 0..SEEDS_PER_CURVE {
            let index = k * last / (SEEDS_PER_CURVE - 1);
            let (a, b) = curve.points[index];
            let state = &curve.states[index];
            let mut q = p.to_vec();
            q[first] = a;
            q[second] = b;
            let Ok(sync) = ClusterState::solve(
                model,
                Partition::synchronized(model.layout().units),
                &state.clusters[..d],
                state.frequency,
                &q,
                &Newton::default(),
            ) else {
                continue;
            };
            let Ok(point) = cluster_singularity(model, first, second, &q, &sync, (a, b)) else {
                continue;
            };
            let at = (point.first, point.second);
            let seen = found.iter().any(|f| {
                (f.first - at.0).abs() <= 1e-6 * (1.0 + at.0.abs())
                    && (f.second - at.1).abs() <= 1e-6 * (1.0 + at.1.abs())
            });
            if !seen && curve.passes_through(at, 1e-3) {
                found.push(point);
            }
        }
    }
    found
}
