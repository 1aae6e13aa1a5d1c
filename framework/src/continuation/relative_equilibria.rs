//! Branches of relative equilibria of large fields, matrix-free.
//!
//! Unknowns z = (x, omega_1, ..., omega_k, lambda); equations
//!
//! ```text
//! G(z) = ( f(x; lambda) - sum_j omega_j T_j x ,  <T_j x_0, x - x_0> for j = 1..k ),
//! ```
//!
//! the relative-equilibrium system of [`NewtonKrylov`] with one parameter free; x_0 is the
//! start state, whose phase conditions hold along the whole branch. The pseudo-arclength
//! engine follows it with Krylov linear algebra only (no n x n matrix is formed):
//!
//! - the tangent solves [G'(z); (W t_prev)^T] t = (0, ..., 0, 1) by GMRES;
//! - the corrector is Newton-Krylov on (G(w), (W t)^T (w - w_predicted)) = 0;
//!
//! both right-preconditioned by the model's approximation of (J - shift)^-1. Arclength is
//! measured in the weighted norm |dz|_W^2 = |dx|^2 / N + |d omega|^2 + d lambda^2 (N the
//! number of units): the state's part is its root-mean-square change per unit, so a step means
//! the same on a grid of 64 points and on one of 4096.
//!
//! At every point the leading eigenvalues of the co-moving Jacobian J - sum_j omega_j T_j
//! ([`LeadingSpectrum`], the neutral modes T_j x deflated) give the number of unstable
//! directions among those found. Events between two points are located along the secant by a
//! bracketed zero search: a fold ([`SpecialKind::Fold`], d lambda / ds changes sign), and
//! where the leading eigenvalues cross the imaginary axis without a fold, a Hopf point
//! ([`SpecialKind::Hopf`], a complex pair) or a branch point ([`SpecialKind::BranchPoint`], a
//! real eigenvalue: a symmetry-breaking bifurcation such as the onset of drift).
//!
//! A branch born in a symmetry-breaking bifurcation of a more symmetric state (a two-wall
//! pattern from the k = 2 pi / L mode of the uniform field) returns to it: the tangent T_j x of
//! a frozen generator shrinks to 0 there, and the parameter turns (the tip of the pitchfork).
//! Such a turning point is reported as a [`SpecialKind::BranchPoint`] and the branch ends
//! there ([`StopReason::ClustersMerged`]): beyond it lies the same family moved along the
//! group orbit.

use nalgebra::Complex;

use super::arclength::{
    along_secant, locate_zero, march, CurveEquations, CurveKind, Flow, Node, StepControl,
};
use super::{Continuation, ContinuationError, SpecialKind, StopReason};
use crate::equilibria::{
    bordered_solve, frame_shift, relative_equilibrium_residual, tangents, Bordered, KrylovSystem,
    LeadingSpectrum, NewtonKrylov, RelativeEquilibriumSolution,
};
use crate::linalg::{Gmres, KrylovError};
use crate::model::{FieldError, Model};
use crate::symmetry::Generator;
use crate::tolerance::{REAL_EIGENVALUE, STABILITY};

/// A generator whose tangent |T_j x| falls below this fraction of |x| at a turning point
/// nearly fixes the state: the branch has reached the more symmetric state it was born from
/// (at a genuine fold the pattern is fully formed and the fraction is of order 1; at the tip
/// of a pitchfork it vanishes like the square root of the located distance).
const JUNCTION_TANGENT: f64 = 1e-3;

/// One point of a branch of relative equilibria.
#[derive(Debug, Clone, PartialEq)]
pub struct RelativeEquilibriumPoint {
    /// The parameter value.
    pub parameter: f64,
    /// The state x.
    pub state: Vec<f64>,
    /// omega_j per frozen generator.
    pub frequencies: Vec<f64>,
    /// The leading eigenvalues found, by decreasing real part (empty without a spectrum).
    pub leading: Vec<Complex<f64>>,
    /// How many of them have a real part above the stability threshold.
    pub unstable: usize,
    /// |T_j x| / |x| per frozen generator: how far the state is from being fixed by it.
    pub orbit_tangents: Vec<f64>,
}

/// A located event of a branch of relative equilibria.
#[derive(Debug, Clone, PartialEq)]
pub struct RelativeEquilibriumEvent {
    /// Fold, Hopf or branch point.
    pub kind: SpecialKind,
    /// The point there.
    pub point: RelativeEquilibriumPoint,
    /// Unstable directions found just before (in the direction of continuation).
    pub unstable_before: usize,
    /// Unstable directions found just after.
    pub unstable_after: usize,
}

/// A computed branch of relative equilibria.
#[derive(Debug, Clone, PartialEq)]
pub struct RelativeEquilibriumBranch {
    /// Points in order of arclength, the start first.
    pub points: Vec<RelativeEquilibriumPoint>,
    /// Events located between them.
    pub events: Vec<RelativeEquilibriumEvent>,
    /// Why it ended.
    pub stop: StopReason,
}

/// What follows a branch of relative equilibria: the arclength options, the corrector and the
/// spectrum computed at each point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeEquilibriumContinuation {
    /// Steps, bounds, point limit, corrector and location tolerances.
    pub continuation: Continuation,
    /// The corrector's inner GMRES (its tolerance follows the residual).
    pub solver: NewtonKrylov,
    /// The leading eigenvalues at each point; `None` follows the branch without stability.
    pub spectrum: Option<LeadingSpectrum>,
}

/// The curve's equations with their Krylov tangent and corrector.
struct FieldCurve<'a, M: Model + ?Sized> {
    model: &'a M,
    parameters: Vec<f64>,
    parameter: usize,
    generators: &'a [Generator],
    conditions: Vec<Vec<f64>>,
    anchor: Vec<f64>,
    solver: NewtonKrylov,
    /// Weight of a state component in the arclength norm, 1 / N.
    state_weight: f64,
}

impl<M: Model + ?Sized> FieldCurve<'_, M> {
    fn state_dimension(&self) -> usize {
        self.model.dimension()
    }

    /// The parameter vector at lambda.
    fn parameters_at(&self, lambda: f64) -> Vec<f64> {
        let mut p = self.parameters.clone();
        p[self.parameter] = lambda;
        p
    }

    /// G(z), n + k values.
    fn residual(&self, z: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let last = z.len() - 1;
        let p = self.parameters_at(z[last]);
        relative_equilibrium_residual(
            self.model,
            &p,
            self.generators,
            &self.conditions,
            &self.anchor,
            &z[..last],
            out,
        )
    }

    /// W v: the weights of the arclength norm applied to v.
    fn weighted(&self, v: &[f64]) -> Vec<f64> {
        let n = self.state_dimension();
        v.iter()
            .enumerate()
            .map(|(i, v)| if i < n { self.state_weight * v } else { *v })
            .collect()
    }

    fn weighted_norm(&self, v: &[f64]) -> f64 {
        v.iter()
            .zip(self.weighted(v))
            .map(|(a, b)| a * b)
            .sum::<f64>()
            .sqrt()
    }

    /// Solves [G'(z); border^T] y = rhs.
    fn solve_bordered(
        &self,
        z: &[f64],
        border: &[f64],
        rhs: &[f64],
        gmres: &Gmres,
        out: &mut [f64],
    ) -> Result<usize, KrylovError> {
        let n = self.state_dimension();
        let k = self.generators.len();
        let (x, omega) = (&z[..n], &z[n..n + k]);
        let p = self.parameters_at(z[n + k]);
        let mut derivative = vec![0.0; n];
        self.model
            .parameter_derivative(x, &p, self.parameter, &mut derivative)?;
        let operator = Bordered::new(self.model, x, &p, self.generators, omega, &self.conditions)?
            .with_parameter(derivative, border);
        let shift = frame_shift(self.generators, omega, 0.0);
        bordered_solve(self.model, x, &p, shift, &operator, gmres, rhs, out)
    }

    /// The relative equilibrium at z, for the spectrum.
    fn solution(&self, z: &[f64]) -> RelativeEquilibriumSolution {
        let n = self.state_dimension();
        RelativeEquilibriumSolution {
            state: z[..n].to_vec(),
            frequencies: z[n..z.len() - 1].to_vec(),
            residual: 0.0,
            iterations: 0,
            products: 0,
        }
    }
}

/// The corrector's square system: G(w) = 0 on the hyperplane (W t)^T (w - predicted) = 0.
struct Corrector<'c, 'a, M: Model + ?Sized> {
    curve: &'c FieldCurve<'a, M>,
    predicted: &'c [f64],
    border: Vec<f64>,
}

impl<M: Model + ?Sized> KrylovSystem for Corrector<'_, '_, M> {
    fn size(&self) -> usize {
        self.predicted.len()
    }

    fn residual(&self, z: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let last = z.len() - 1;
        self.curve.residual(z, &mut out[..last])?;
        out[last] = self
            .border
            .iter()
            .zip(z.iter().zip(self.predicted))
            .map(|(b, (w, p))| b * (w - p))
            .sum();
        Ok(())
    }

    fn solve_linear(
        &self,
        z: &[f64],
        rhs: &[f64],
        gmres: &Gmres,
        out: &mut [f64],
    ) -> Result<usize, KrylovError> {
        self.curve.solve_bordered(z, &self.border, rhs, gmres, out)
    }
}

/// Newton iterations of one correction: from the tangent predictor a converging correction
/// takes a few; more means the step was too long.
const CORRECTOR_ITERATIONS: usize = 12;

/// Relative tolerance of the tangent's GMRES solve.
const TANGENT_TOLERANCE: f64 = 1e-10;

impl<M: Model + ?Sized> CurveEquations for FieldCurve<'_, M> {
    fn tangent(&self, z: &[f64], previous: &[f64]) -> Result<(Vec<f64>, f64), ContinuationError> {
        let border = self.weighted(previous);
        let mut rhs = vec![0.0; z.len()];
        rhs[z.len() - 1] = 1.0;
        let gmres = self.solver.linear.with_tolerance(TANGENT_TOLERANCE)?;
        let mut t = vec![0.0; z.len()];
        self.solve_bordered(z, &border, &rhs, &gmres, &mut t)?;
        let norm = self.weighted_norm(&t);
        if !(norm.is_finite() && norm > 0.0) {
            return Err(ContinuationError::Singular {
                matrix: "bordered Jacobian [dG; t^T]",
            });
        }
        // The border row makes (W t_prev) . t = 1 > 0: t already points the way of t_prev.
        t.iter_mut().for_each(|v| *v /= norm);
        Ok((t, f64::NAN))
    }

    fn correct(
        &self,
        predicted: &[f64],
        t: &[f64],
        tolerance: f64,
        _chord: bool,
    ) -> Option<(Vec<f64>, usize)> {
        let mut solver = self.solver;
        solver.newton.tolerance = tolerance;
        solver.newton.max_iterations = CORRECTOR_ITERATIONS;
        let system = Corrector {
            curve: self,
            predicted,
            border: self.weighted(t),
        };
        let end = solver.solve_system(&system, predicted.to_vec()).ok()?;
        Some((end.z, end.iterations))
    }
}

/// What is known at a point: d lambda / ds and the leading eigenvalues.
#[derive(Debug, Clone)]
struct Probe {
    lambda_rate: f64,
    leading: Vec<Complex<f64>>,
    unstable: usize,
}

/// Unstable among the leading eigenvalues: real part above [`STABILITY`].
fn unstable_count(leading: &[Complex<f64>]) -> usize {
    leading.iter().filter(|z| z.re > STABILITY).count()
}

struct Following<'c, 'a, M: Model + ?Sized> {
    curve: &'c FieldCurve<'a, M>,
    options: &'c RelativeEquilibriumContinuation,
    control: StepControl,
    branch: RelativeEquilibriumBranch,
    on_point: &'c mut dyn FnMut(&RelativeEquilibriumPoint) -> bool,
}

impl<M: Model + ?Sized> Following<'_, '_, M> {
    fn probe(&self, z: &[f64], t: &[f64]) -> Result<Probe, ContinuationError> {
        let leading = match &self.options.spectrum {
            Some(spectrum) => {
                let p = self.curve.parameters_at(z[z.len() - 1]);
                spectrum
                    .compute(
                        self.curve.model,
                        &p,
                        self.curve.generators,
                        &self.curve.solution(z),
                    )?
                    .values
            }
            None => Vec::new(),
        };
        Ok(Probe {
            lambda_rate: t[t.len() - 1],
            unstable: unstable_count(&leading),
            leading,
        })
    }

    fn point(&self, z: &[f64], probe: &Probe) -> RelativeEquilibriumPoint {
        let n = self.curve.state_dimension();
        let x = &z[..n];
        let size = crate::linalg::norm(x);
        RelativeEquilibriumPoint {
            parameter: z[z.len() - 1],
            state: x.to_vec(),
            frequencies: z[n..z.len() - 1].to_vec(),
            leading: probe.leading.clone(),
            unstable: probe.unstable,
            orbit_tangents: tangents(self.curve.model, self.curve.generators, x)
                .iter()
                .map(|t| crate::linalg::norm(t) / size)
                .collect(),
        }
    }

    /// Locates the fold or the stability change between two points; true when the located
    /// point is the junction with a more symmetric state (the branch ends there).
    fn locate(&mut self, a: &Node<Probe>, b: &Node<Probe>, ds: f64) -> bool {
        let fold = a.data.lambda_rate * b.data.lambda_rate < 0.0;
        let changed = a.data.unstable != b.data.unstable;
        if !fold && !changed {
            return false;
        }
        let control = self.control;
        let evaluate = |theta: f64| {
            along_secant(
                self.curve,
                (a, b),
                (theta, ds),
                (control.tolerance, false),
                |z| {
                    let (t, _) = self.curve.tangent(z, &a.t).ok()?;
                    self.probe(z, &t).ok()
                },
            )
        };
        let tolerance = self.options.continuation.location_tolerance;
        let located = if fold {
            locate_zero(ds, tolerance, evaluate, |probe| probe.lambda_rate)
                .map(|(_, z, probe)| (SpecialKind::Fold, z, probe))
        } else {
            // The eigenvalue that crossed: the first one (by decreasing real part) that is
            // unstable on one side and not on the other.
            let index = a.data.unstable.min(b.data.unstable);
            locate_zero(ds, tolerance, evaluate, |probe| {
                probe.leading.get(index).map_or(f64::NAN, |z| z.re)
            })
            .map(|(_, z, probe)| {
                let frequency = probe.leading.get(index).map_or(0.0, |z| z.im.abs());
                let kind = if frequency > REAL_EIGENVALUE {
                    SpecialKind::Hopf { frequency }
                } else {
                    SpecialKind::BranchPoint
                };
                (kind, z, probe)
            })
        };
        let Some((kind, z, probe)) = located else {
            return false;
        };
        let point = self.point(&z, &probe);
        let junction =
            kind == SpecialKind::Fold && point.orbit_tangents.iter().any(|&t| t < JUNCTION_TANGENT);
        self.branch.events.push(RelativeEquilibriumEvent {
            kind: if junction {
                SpecialKind::BranchPoint
            } else {
                kind
            },
            point,
            unstable_before: a.data.unstable,
            unstable_after: b.data.unstable,
        });
        junction
    }
}

impl<M: Model + ?Sized> CurveKind for Following<'_, '_, M> {
    type Data = Probe;
    type Stop = StopReason;

    fn equations(&self) -> &dyn CurveEquations {
        self.curve
    }

    fn data(&mut self, z: &[f64], t: &[f64], _determinant: f64) -> Result<Probe, StopReason> {
        self.probe(z, t).map_err(StopReason::Failure)
    }

    fn begin(&mut self, first: &Node<Probe>) {
        let point = self.point(&first.z, &first.data);
        (self.on_point)(&point);
        self.branch.points.push(point);
    }

    fn advance(&mut self, current: &Node<Probe>, next: &Node<Probe>, ds: f64) -> Flow<StopReason> {
        if self.locate(current, next, ds) {
            return Flow::Stop(StopReason::ClustersMerged);
        }
        let point = self.point(&next.z, &next.data);
        let go_on = (self.on_point)(&point);
        self.branch.points.push(point);
        if !go_on {
            return Flow::Stop(StopReason::Interrupted);
        }
        Flow::Continue
    }

    fn full(&self) -> bool {
        self.branch.points.len() >= self.options.continuation.max_points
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
        vec![(length - 1, self.options.continuation.bounds)]
    }

    fn parameter_bound(&mut self) -> StopReason {
        StopReason::ParameterBound
    }
}

impl RelativeEquilibriumContinuation {
    /// Follows the branch of relative equilibria through `start` (solved at `p` for the frozen
    /// `generators`) in parameter `parameter`, leaving towards increasing values for
    /// `direction` > 0 and decreasing ones otherwise. `on_point` sees each point as it is
    /// found (for progress); returning false stops the branch there
    /// ([`StopReason::Interrupted`]).
    ///
    /// Options that fail [`Continuation::validate`] give an empty branch whose stop reason
    /// names the bad option.
    #[allow(clippy::too_many_arguments)]
    pub fn follow<M: Model + ?Sized>(
        &self,
        model: &M,
        p: &[f64],
        parameter: usize,
        generators: &[Generator],
        start: &RelativeEquilibriumSolution,
        direction: f64,
        on_point: &mut dyn FnMut(&RelativeEquilibriumPoint) -> bool,
    ) -> RelativeEquilibriumBranch {
        let empty = RelativeEquilibriumBranch {
            points: Vec::new(),
            events: Vec::new(),
            stop: StopReason::PointLimit,
        };
        if let Err(e) = self.continuation.validate() {
            return RelativeEquilibriumBranch {
                stop: StopReason::Failure(e.into()),
                ..empty
            };
        }
        let curve = FieldCurve {
            model,
            parameters: p.to_vec(),
            parameter,
            generators,
            conditions: tangents(model, generators, &start.state),
            anchor: start.state.clone(),
            solver: self.solver,
            state_weight: 1.0 / model.layout().units.max(1) as f64,
        };
        let z: Vec<f64> = start
            .state
            .iter()
            .chain(&start.frequencies)
            .copied()
            .chain([p[parameter]])
            .collect();
        let mut hint = vec![0.0; z.len()];
        hint[z.len() - 1] = if direction > 0.0 { 1.0 } else { -1.0 };
        let control = super::branch::step_control(&self.continuation);
        let mut following = Following {
            curve: &curve,
            options: self,
            control,
            branch: empty,
            on_point,
        };
        let stop = march(&mut following, &z, &hint, &control);
        RelativeEquilibriumBranch {
            stop,
            ..following.branch
        }
    }
}
