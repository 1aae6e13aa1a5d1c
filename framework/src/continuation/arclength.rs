//! The pseudo-arclength engine: tangent predictor, Newton corrector on the arclength
//! hyperplane, step-length control and the marching loop, shared by every kind of curve.
//!
//! A curve kind ([`CurveKind`]: a branch of cluster states, a curve of special points in two
//! parameters) supplies its equations G(z) = 0, what it records at each point, and what it
//! does with each accepted step (locating events between the two points, deciding to stop);
//! [`march`] does the rest, identically for all of them.

use super::detection::{bracketed_zero, ZeroSearch};
use super::ClusterBranchProblem;
use super::ContinuationError;
use crate::equilibria::Newton;
use crate::linalg::{DMatrix, LuFactorization};

/// m equations G(z) = 0 in m + 1 unknowns, whose solutions form a curve: a branch of cluster
/// states (z = (y, omega, lambda)), a curve of special points in two parameters, or a branch
/// of a large field's relative equilibria. The engine needs their tangent and corrector; how
/// the bordered systems of both are solved is the curve's choice (dense LU through
/// [`DenseCurve`], or Krylov for a field that never forms its Jacobian).
pub(crate) trait CurveEquations {
    /// The unit tangent at z on the side of `previous`, and the determinant of the bordered
    /// matrix [dG; previous^T] where the method computes it (NaN where it does not).
    fn tangent(&self, z: &[f64], previous: &[f64]) -> Result<(Vec<f64>, f64), ContinuationError>;
    /// The point of the curve on the hyperplane t . (w - predicted) = 0, from `predicted`, to
    /// `tolerance`, with the iterations it took; `chord` asks to keep the first Jacobian.
    fn correct(
        &self,
        predicted: &[f64],
        t: &[f64],
        tolerance: f64,
        chord: bool,
    ) -> Option<(Vec<f64>, usize)>;
}

/// A curve whose dG/dz is assembled as a matrix: its tangent and corrector are [`tangent`] and
/// [`correct`], dense LU of the bordered matrix.
pub(crate) trait DenseCurve {
    /// m, the number of equations.
    fn equations(&self) -> usize;
    /// G(z), m values.
    fn residual(&self, z: &[f64], g: &mut [f64]) -> Result<(), ContinuationError>;
    /// dG/dz, an m x (m + 1) matrix.
    fn jacobian(&self, z: &[f64], out: &mut DMatrix<f64>) -> Result<(), ContinuationError>;
}

impl<S: DenseCurve> CurveEquations for S {
    fn tangent(&self, z: &[f64], previous: &[f64]) -> Result<(Vec<f64>, f64), ContinuationError> {
        tangent(self, z, previous)
    }
    fn correct(
        &self,
        predicted: &[f64],
        t: &[f64],
        tolerance: f64,
        chord: bool,
    ) -> Option<(Vec<f64>, usize)> {
        correct(self, predicted, t, tolerance, chord)
    }
}

impl DenseCurve for ClusterBranchProblem<'_> {
    fn equations(&self) -> usize {
        self.unknowns()
    }
    fn residual(&self, z: &[f64], g: &mut [f64]) -> Result<(), ContinuationError> {
        Ok(ClusterBranchProblem::residual(self, z, g)?)
    }
    fn jacobian(&self, z: &[f64], out: &mut DMatrix<f64>) -> Result<(), ContinuationError> {
        Ok(ClusterBranchProblem::jacobian(self, z, out)?)
    }
}

/// The unit tangent t with [dG; previous^T] t = [0; 1] at z, and the determinant of that
/// bordered matrix.
pub(crate) fn tangent<S: DenseCurve + ?Sized>(
    system: &S,
    z: &[f64],
    previous: &[f64],
) -> Result<(Vec<f64>, f64), ContinuationError> {
    let m = system.equations();
    let mut jacobian = DMatrix::zeros(m, m + 1);
    system.jacobian(z, &mut jacobian)?;
    let mut lu = LuFactorization::new(m + 1);
    {
        let a = lu.matrix_mut();
        for j in 0..=m {
            for i in 0..m {
                a[(i, j)] = jacobian[(i, j)];
            }
            a[(m, j)] = previous[j];
        }
    }
    if lu.factor().is_err() {
        return Err(ContinuationError::Singular {
            matrix: "bordered Jacobian [dG; t^T]",
        });
    }
    let determinant = lu.determinant();
    let mut t = vec![0.0; m + 1];
    t[m] = 1.0;
    lu.solve_in_place(&mut t);
    Ok((unit_tangent(t, previous), determinant))
}

/// The Newton iteration of every corrector: at most 12 iterations from the predicted point
/// (a step that needs more is too long: the step control halves it), the chord method with
/// `chord`.
pub(crate) fn corrector_newton(tolerance: f64, chord: bool) -> Newton {
    Newton {
        tolerance,
        max_iterations: 12,
        reuse_jacobian: chord,
        ..Newton::default()
    }
}

/// `t` scaled to unit length and turned to the side of `previous`.
pub(crate) fn unit_tangent(mut t: Vec<f64>, previous: &[f64]) -> Vec<f64> {
    let norm = t.iter().map(|v| v * v).sum::<f64>().sqrt();
    t.iter_mut().for_each(|v| *v /= norm);
    if t.iter().zip(previous).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
        t.iter_mut().for_each(|v| *v = -*v);
    }
    t
}

/// The arclength equation t . (w - predicted) of the corrector.
pub(crate) fn arclength_residual(t: &[f64], w: &[f64], predicted: &[f64]) -> f64 {
    t.iter()
        .zip(w)
        .zip(predicted)
        .map(|((a, b), c)| a * (b - c))
        .sum()
}

/// Newton on G(w) = 0, t . (w - predicted) = 0 from the predicted point, to `tolerance` (the
/// chord method with `chord`: from the tangent predictor the Jacobian hardly changes over the
/// correction, and each one costs 2 (m + 1) residuals).
pub(crate) fn correct<S: DenseCurve + ?Sized>(
    system: &S,
    predicted: &[f64],
    t: &[f64],
    tolerance: f64,
    chord: bool,
) -> Option<(Vec<f64>, usize)> {
    let m = system.equations();
    let mut jacobian = DMatrix::zeros(m, m + 1);
    let newton = corrector_newton(tolerance, chord);
    let solution = newton
        .solve(predicted, |w, g, full| {
            system.residual(w, &mut g[..m]).map_err(newton_view)?;
            g[m] = arclength_residual(t, w, predicted);
            if let Some(full) = full {
                system.jacobian(w, &mut jacobian).map_err(newton_view)?;
                for j in 0..=m {
                    for i in 0..m {
                        full[(i, j)] = jacobian[(i, j)];
                    }
                    full[(m, j)] = t[j];
                }
            }
            Ok(())
        })
        .ok()?;
    Some((solution.z, solution.iterations))
}

/// A failure inside the corrector as Newton sees it. Newton halves a step that lands where the
/// equations cannot be evaluated (outside the domain of the field); a point where a test
/// function's matrix is singular is treated the same way, so the corrector steps back from it.
fn newton_view(error: ContinuationError) -> crate::model::FieldError {
    match error {
        ContinuationError::Field(e) => e,
        other => crate::model::FieldError::Domain(other.to_string()),
    }
}

/// A point of a followed curve: z, the unit tangent there, and what the curve kind records
/// about it (`data`).
#[derive(Debug, Clone)]
pub(crate) struct Node<D> {
    pub z: Vec<f64>,
    pub t: Vec<f64>,
    pub data: D,
}

/// Step-length control of the marching loop: after a correction of at most `easy` iterations
/// the step grows by `grow` (up to `max_step`), after one of at least `hard` it shrinks by
/// `shrink` (down to `min_step`); a failed correction halves it, and below `min_step` the
/// curve ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepControl {
    pub step: f64,
    pub min_step: f64,
    pub max_step: f64,
    /// Newton tolerance of the corrector.
    pub tolerance: f64,
    /// The chord corrector (the Jacobian of the first iteration kept).
    pub chord: bool,
    pub easy: usize,
    pub grow: f64,
    pub hard: usize,
    pub shrink: f64,
}

impl StepControl {
    /// The step after a correction that took `iterations`.
    fn next(&self, ds: f64, iterations: usize) -> f64 {
        if iterations <= self.easy {
            (ds * self.grow).min(self.max_step)
        } else if iterations >= self.hard {
            (ds * self.shrink).max(self.min_step)
        } else {
            ds
        }
    }
}

/// Whether marching goes on after a step.
pub(crate) enum Flow<S> {
    Continue,
    Stop(S),
}

/// One kind of curve followed by [`march`].
pub(crate) trait CurveKind {
    /// What is recorded at each point.
    type Data;
    /// Why marching ended.
    type Stop;
    /// The equations G(z) = 0 of the curve.
    fn equations(&self) -> &dyn CurveEquations;
    /// The data at a new point z with tangent t and bordered determinant `determinant`, or why
    /// marching cannot go on there.
    fn data(&mut self, z: &[f64], t: &[f64], determinant: f64) -> Result<Self::Data, Self::Stop>;
    /// The first point, before any step.
    fn begin(&mut self, first: &Node<Self::Data>);
    /// An accepted step of length `ds` from `current` to `next`: record it, locate what lies
    /// between, decide whether to go on.
    fn advance(
        &mut self,
        current: &Node<Self::Data>,
        next: &Node<Self::Data>,
        ds: f64,
    ) -> Flow<Self::Stop>;
    /// Whether the curve has all the points it may have.
    fn full(&self) -> bool;
    /// Marching ends: no tangent at a point.
    fn no_tangent(&mut self, error: ContinuationError) -> Self::Stop;
    /// Marching ends: the step fell below the smallest one.
    fn step_too_small(&mut self) -> Self::Stop;
    /// Marching ends: the curve is full.
    fn point_limit(&mut self) -> Self::Stop;
    /// The coordinates of z (of `length` entries) held within bounds, each with its
    /// (low, high): the continuation parameter, and both parameters of a two-parameter
    /// curve. A step that leaves them is cut at the bound (see [`march`]).
    fn bounds(&self, length: usize) -> Vec<(usize, (f64, f64))>;
    /// Marching ends: the curve reached a bound, on which its last point lies.
    fn parameter_bound(&mut self) -> Self::Stop;
}

/// Where the step from `a` to `b` leaves `bounds`: the coordinate and the bound b lies
/// beyond (the first one along the secant where b is beyond two), and whether `a` lies on
/// that bound itself; `None` while b is inside.
fn first_crossing(
    bounds: &[(usize, (f64, f64))],
    a: &[f64],
    b: &[f64],
) -> Option<(usize, f64, bool)> {
    let mut first: Option<(usize, f64, f64)> = None;
    for &(coordinate, (low, high)) in bounds {
        let bound = if b[coordinate] < low {
            low
        } else if b[coordinate] > high {
            high
        } else {
            continue;
        };
        let s = (bound - a[coordinate]) / (b[coordinate] - a[coordinate]);
        if first.is_none_or(|(_, _, earlier)| s < earlier) {
            first = Some((coordinate, bound, s));
        }
    }
    first.map(|(coordinate, bound, _)| (coordinate, bound, a[coordinate] == bound))
}

/// The point of the curve with z[coordinate] = bound exactly, on the step of length `ds`
/// from `a` to `b` (which lies beyond the bound), with its tangent, data and its arclength
/// theta from `a` along the step: the crossing is located along the secant as events are
/// (the step may pass a fold before it crosses), then corrected onto the bound's hyperplane.
/// `None` where either fails (a fold lying on the bound itself).
fn on_bound<K: CurveKind>(
    kind: &mut K,
    (a, b): (&Node<K::Data>, &Node<K::Data>),
    ds: f64,
    (coordinate, bound): (usize, f64),
    control: &StepControl,
) -> Option<(Node<K::Data>, f64)> {
    let equations = kind.equations();
    // The point at theta along the secant, corrected on its hyperplane as the step's end was.
    let along = |theta: f64| -> Option<Vec<f64>> {
        if theta == 0.0 || theta == ds {
            return Some(if theta == 0.0 { &a.z } else { &b.z }.clone());
        }
        let predicted: Vec<f64> = a.z.iter().zip(&a.t).map(|(z, t)| z + theta * t).collect();
        equations
            .correct(&predicted, &a.t, control.tolerance, control.chord)
            .map(|(z, _)| z)
    };
    let theta = match bracketed_zero(ds, 1e-6 * ds, |theta| {
        along(theta).map(|z| z[coordinate] - bound)
    })? {
        ZeroSearch::Found(theta) => theta,
        ZeroSearch::Stopped { nearest, .. } => nearest,
    };
    let mut predicted = along(theta)?;
    predicted[coordinate] = bound;
    let mut normal = vec![0.0; predicted.len()];
    normal[coordinate] = 1.0;
    let (mut z, _) = equations.correct(&predicted, &normal, control.tolerance, false)?;
    // Newton keeps the hyperplane to rounding; the bound is meant exactly.
    z[coordinate] = bound;
    let (t, determinant) = equations.tangent(&z, &a.t).ok()?;
    let data = kind.data(&z, &t, determinant).ok()?;
    Some((Node { z, t, data }, theta))
}

/// Follows the curve of `kind` through its solution `start`, leaving along the tangent closest
/// to `hint`, with steps controlled by `control`.
pub(crate) fn march<K: CurveKind>(
    kind: &mut K,
    start: &[f64],
    hint: &[f64],
    control: &StepControl,
) -> K::Stop {
    let (t, determinant) = match kind.equations().tangent(start, hint) {
        Ok(tangent) => tangent,
        Err(e) => return kind.no_tangent(e),
    };
    let data = match kind.data(start, &t, determinant) {
        Ok(data) => data,
        Err(stop) => return stop,
    };
    let mut current = Node {
        z: start.to_vec(),
        t,
        data,
    };
    kind.begin(&current);
    let mut ds = control.step;
    while !kind.full() {
        let predicted: Vec<f64> = current
            .z
            .iter()
            .zip(&current.t)
            .map(|(z, t)| z + ds * t)
            .collect();
        let Some((z, iterations)) =
            kind.equations()
                .correct(&predicted, &current.t, control.tolerance, control.chord)
        else {
            ds *= 0.5;
            if ds < control.min_step {
                return kind.step_too_small();
            }
            continue;
        };
        let (t, determinant) = match kind.equations().tangent(&z, &current.t) {
            Ok(tangent) => tangent,
            Err(e) => return kind.no_tangent(e),
        };
        let data = match kind.data(&z, &t, determinant) {
            Ok(data) => data,
            Err(stop) => return stop,
        };
        let next = Node { z, t, data };
        if let Some((coordinate, bound, on_it)) =
            first_crossing(&kind.bounds(current.z.len()), &current.z, &next.z)
        {
            // A curve that starts on its bound and leaves it at once has nothing to add.
            if on_it {
                return kind.parameter_bound();
            }
            // The step is cut at the bound: the curve ends there, with what lies before it.
            // Where the point on the bound cannot be found, the step's own end stands.
            let (end, ds) = on_bound(kind, (&current, &next), ds, (coordinate, bound), control)
                .unwrap_or((next, ds));
            if let Flow::Stop(stop) = kind.advance(&current, &end, ds) {
                return stop;
            }
            return kind.parameter_bound();
        }
        if let Flow::Stop(stop) = kind.advance(&current, &next, ds) {
            return stop;
        }
        current = next;
        ds = control.next(ds, iterations);
    }
    kind.point_limit()
}

/// Why a point along a step could not be evaluated while a special point was located.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Unevaluable {
    /// The corrector did not converge onto the curve there (next to a branch point, the
    /// crossing branch pulls it away).
    Corrector,
    /// The point was found but its test functions could not be computed (a singular
    /// matrix, a failed stability computation).
    TestFunctions,
    /// The last bracket's two ends lie on different branches (next to a branch point the
    /// corrector reached the crossing one): the event is only known to lie in its step, and
    /// the step's end nearer to it is reported.
    OtherBranch,
}

/// The point at arclength `theta` along the secant from `a` (0 <= theta <= ds, the step that
/// led from `a` to `b`), corrected onto the curve, with its data: `a` and `b` themselves at
/// the ends (the corrector from the same prediction on the same hyperplane gave `b`).
/// Special points are located between two steps by a zero search over theta.
pub(crate) fn along_secant<S, D, F>(
    equations: &S,
    (a, b): (&Node<D>, &Node<D>),
    (theta, ds): (f64, f64),
    (tolerance, chord): (f64, bool),
    data: F,
) -> Result<(Vec<f64>, D), Unevaluable>
where
    S: CurveEquations + ?Sized,
    D: Clone,
    F: Fn(&[f64]) -> Option<D>,
{
    if theta == 0.0 {
        return Ok((a.z.clone(), a.data.clone()));
    }
    if theta == ds {
        return Ok((b.z.clone(), b.data.clone()));
    }
    let predicted: Vec<f64> = a.z.iter().zip(&a.t).map(|(z, t)| z + theta * t).collect();
    let (z, _) = equations
        .correct(&predicted, &a.t, tolerance, chord)
        .ok_or(Unevaluable::Corrector)?;
    let data = data(&z).ok_or(Unevaluable::TestFunctions)?;
    Ok((z, data))
}

/// A special point located along a step.
pub(crate) struct Located<D> {
    /// Its arclength from the step's first point.
    pub theta: f64,
    pub z: Vec<f64>,
    pub data: D,
    /// Whether it is the zero to the tolerance, or the nearest point to it that could be
    /// evaluated.
    pub refinement: super::Refinement,
}

/// The zero, within the step `ds`, of a test function `value` of the data along the secant
/// (see [`along_secant`]), located to `tolerance` in theta, with the point there; where the
/// search meets a point it cannot evaluate, the nearest evaluated point, marked
/// [`Refinement::Unrefined`](super::Refinement::Unrefined) with the reason. `None` only when
/// the test function cannot be evaluated at the step's own ends.
pub(crate) fn locate<D>(
    ds: f64,
    tolerance: f64,
    evaluate: impl Fn(f64) -> Result<(Vec<f64>, D), Unevaluable>,
    value: impl Fn(&D) -> f64,
) -> Option<Located<D>> {
    let failure = std::cell::Cell::new(None);
    let search = bracketed_zero(ds, tolerance, |theta| match evaluate(theta) {
        Ok((_, data)) => Some(value(&data)).filter(|v| v.is_finite()),
        Err(reason) => {
            failure.set(Some(reason));
            None
        }
    })?;
    let (theta, (z, data), refinement) = match (search, failure.get()) {
        (ZeroSearch::Found(theta), _) => {
            (theta, evaluate(theta).ok()?, super::Refinement::Converged)
        }
        (
            ZeroSearch::Stopped {
                nearest,
                other,
                bracket,
            },
            reason,
        ) => {
            let (near, far) = (evaluate(nearest).ok()?, evaluate(other).ok()?);
            // Along one branch points theta apart are about theta apart in z; ends far apart
            // for their bracket straddle a jump onto another branch.
            let apart: f64 = near
                .0
                .iter()
                .zip(&far.0)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            if apart > 10.0 * bracket + 1e-8 {
                let (f_start, f_end) = (
                    value(&evaluate(0.0).ok()?.1).abs(),
                    value(&evaluate(ds).ok()?.1).abs(),
                );
                let end = if f_start <= f_end { 0.0 } else { ds };
                (
                    end,
                    evaluate(end).ok()?,
                    super::Refinement::Unrefined {
                        bracket: ds,
                        reason: Unevaluable::OtherBranch,
                    },
                )
            } else {
                (
                    nearest,
                    near,
                    super::Refinement::Unrefined {
                        bracket,
                        reason: reason.unwrap_or(Unevaluable::TestFunctions),
                    },
                )
            }
        }
    };
    Some(Located {
        theta,
        z,
        data,
        refinement,
    })
}

/// [`locate`] for curves that keep only points located to the tolerance.
pub(crate) fn locate_zero<D>(
    ds: f64,
    tolerance: f64,
    evaluate: impl Fn(f64) -> Result<(Vec<f64>, D), Unevaluable>,
    value: impl Fn(&D) -> f64,
) -> Option<(f64, Vec<f64>, D)> {
    locate(ds, tolerance, evaluate, value)
        .filter(|located| located.refinement == super::Refinement::Converged)
        .map(|located| (located.theta, located.z, located.data))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step beyond two bounds is cut at the one its secant crosses first; a step whose
    /// start lies on the bound it leaves says so; a step inside, or one landing on a bound,
    /// is not cut.
    #[test]
    fn a_step_is_cut_at_the_first_bound_its_secant_crosses() {
        let bounds = [(0, (0.0, 1.0)), (2, (-1.0, 1.0))];
        let a = [0.5, 7.0, 0.5];
        // x reaches 1 at s = 1/2, y at s = 5/7.
        assert_eq!(
            first_crossing(&bounds, &a, &[1.5, 0.0, 1.2]),
            Some((0, 1.0, false))
        );
        // y reaches 1 at s = 5/14, x at s = 5/7 (`/` as `*` or `%` would choose x).
        assert_eq!(
            first_crossing(&bounds, &a, &[1.2, 0.0, 1.9]),
            Some((2, 1.0, false))
        );
        // The lower bounds: y at s = 5/6 before x at 10/11, then x at 5/11 before y.
        assert_eq!(
            first_crossing(&bounds, &a, &[-0.05, 0.0, -1.3]),
            Some((2, -1.0, false))
        );
        assert_eq!(
            first_crossing(&bounds, &a, &[-0.6, 0.0, -1.3]),
            Some((0, 0.0, false))
        );
        assert_eq!(
            first_crossing(&bounds, &[1.0, 0.0, 0.0], &[1.3, 0.0, 0.2]),
            Some((0, 1.0, true))
        );
        // Coordinate 1 is not bounded; ending on a bound is inside.
        assert_eq!(first_crossing(&bounds, &a, &[1.0, 99.0, -1.0]), None);
        assert_eq!(first_crossing(&[], &a, &[5.0, 5.0, 5.0]), None);
    }
}
