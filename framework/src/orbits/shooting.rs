//! Periodic orbits by multiple shooting: the same problem as [`PeriodicOrbitProblem`] (the
//! cluster reduction, the continued parameter, the rest or the co-rotating frame, the period
//! and the frame's frequency as unknowns), discretised by the flow instead of by collocation.
//!
//! With K segments of the rescaled period tau in [0, 1], the unknowns are the states x_k at
//! tau = k / K, the period T, [the frequency omega,] and the parameter lambda, and the
//! equations
//!
//! ```text
//! phi_(1/K)(x_k) - x_(k+1) = 0     k = 0..K-1, x_K = x_0    (the segments join up)
//! <x_0 - x_ref, g(x_ref)> = 0                             (which point is tau = 0)
//! <x_0 - x_ref, R x_ref> = 0                              (which phase; co-rotating only)
//! ```
//!
//! where phi_s is the flow over tau-time s of x' = T g(x), g(x) = f(x; lambda) - omega R x, and
//! x_ref a reference state (the previous point of a branch). The flow and its derivatives
//! (dphi/dx, dphi/dT, dphi/domega, dphi/dlambda) come from one fixed-step RK4 integration of
//! the variational equations along the segment:
//!
//! ```text
//! Phi' = T A Phi,   s_T' = T A s_T + g,   s_omega' = T A s_omega - T R x,
//! s_lambda' = T A s_lambda + T df/dlambda,   A = df/dx - omega R,
//! ```
//!
//! which is the exact derivative of the discrete RK4 map, so Newton's method converges
//! quadratically. The monodromy is the product of the segments' Phi; its eigenvalues are the
//! multipliers, as from collocation. Shooting needs no mesh and only n (n + 1 + q) values
//! per step; collocation resolves sharp or unstable orbits better (more segments help the
//! latter).

use std::sync::Mutex;

use crate::continuation::arclength::{march, CurveEquations, CurveKind, DenseCurve, Flow, Node};
use crate::continuation::{step_control, Continuation, ContinuationError};
use crate::equilibria::Newton;
use crate::integrate::{IntegrationError, Rk4Stages};
use crate::linalg::DMatrix;
use crate::model::{FieldError, Model, ParameterSpec, VectorField};
use crate::reduce::ClusterField;
use crate::symmetry::phase_rotation;

use super::branch::OrbitPoint;
use super::floquet::Multipliers;
use super::mesh::CollocationMesh;
use super::problem::{subtract_rotation, PeriodicOrbitProblem};
use super::OrbitError;

/// Periodic orbits of a cluster reduction by multiple shooting (see the module's equations).
#[derive(Clone)]
pub struct ShootingProblem<'a> {
    field: ClusterField<'a>,
    parameter: usize,
    base: Vec<f64>,
    rotating: bool,
    /// R as a matrix on the reduced state.
    generator: DMatrix<f64>,
    segments: usize,
    /// RK4 steps per segment.
    steps: usize,
    /// x_ref.
    reference: Vec<f64>,
    /// g(x_ref): the flow direction at the reference, normal to the section x_0 lies on.
    reference_slope: Vec<f64>,
    /// R x_ref.
    reference_rotated: Vec<f64>,
}

/// One orbit found by shooting.
#[derive(Debug, Clone, PartialEq)]
pub struct ShotOrbit {
    /// The unknowns (x_0, ..., x_(K-1), T, \[omega,\] lambda).
    pub z: Vec<f64>,
    /// The parameter lambda.
    pub parameter: f64,
    /// The period T.
    pub period: f64,
    /// The frame's frequency omega (co-rotating frame only).
    pub frequency: Option<f64>,
    /// The Floquet multipliers, the trivial ones set apart.
    pub multipliers: Multipliers,
}

impl<'a> ShootingProblem<'a> {
    /// The orbits of `field` in parameter number `parameter` (the others at `base`), in the
    /// co-rotating frame where `co_rotating` asks for it and the field has a phase rotation, on
    /// `segments` segments of `steps` RK4 steps each.
    pub fn new(
        field: ClusterField<'a>,
        parameter: usize,
        base: Vec<f64>,
        co_rotating: bool,
        segments: usize,
        steps: usize,
    ) -> Result<Self, OrbitError> {
        if segments == 0 || steps == 0 {
            return Err(OrbitError::Shooting(format!(
                "shooting needs at least one segment of at least one step (got {segments} \
                 segments of {steps} steps)"
            )));
        }
        let rotating = co_rotating && field.symmetry().has_phase_rotation();
        let n = field.dimension();
        let generator = phase_rotation::generator_matrix(field.layout());
        Ok(Self {
            field,
            parameter,
            base,
            rotating,
            generator,
            segments,
            steps,
            reference: vec![0.0; n],
            reference_slope: vec![0.0; n],
            reference_rotated: vec![0.0; n],
        })
    }

    /// The same problem as the collocation problem `collocation` (its field, parameter, base
    /// point and frame), by shooting.
    pub fn like(
        collocation: &PeriodicOrbitProblem<'a>,
        segments: usize,
        steps: usize,
    ) -> Result<Self, OrbitError> {
        Self::new(
            collocation.field().clone(),
            collocation.parameter(),
            collocation.base().to_vec(),
            collocation.is_co_rotating(),
            segments,
            steps,
        )
    }

    /// The unknowns of this problem for an orbit of a collocation branch, `point`, on a mesh
    /// of degree `degree` (its node times give the mesh): the orbit sampled at tau = k / K,
    /// its period, frequency and parameter. (For a collocation solution z of a problem,
    /// [`OrbitPoint::at`] gives the point.)
    pub fn from_orbit(&self, point: &OrbitPoint, degree: usize) -> Result<Vec<f64>, OrbitError> {
        let n = self.dimension();
        let mesh = CollocationMesh::from_node_times(&point.times, degree)?;
        let mut shot = vec![0.0; self.segments * n];
        for (k, state) in shot.chunks_exact_mut(n).enumerate() {
            mesh.interpolate(&point.profile, k as f64 / self.segments as f64, state);
        }
        shot.push(point.period);
        if self.rotating {
            shot.push(point.frequency.unwrap_or(0.0));
        }
        shot.push(point.parameter);
        Ok(shot)
    }

    /// n, the dimension of the orbit's state.
    pub fn dimension(&self) -> usize {
        self.field.dimension()
    }

    /// K, the segments.
    pub fn segments(&self) -> usize {
        self.segments
    }

    /// Whether the orbit is sought in the co-rotating frame.
    pub fn is_co_rotating(&self) -> bool {
        self.rotating
    }

    /// The number of equations, K n + 1 [+ 1 co-rotating]; z has one more unknown.
    pub fn equations(&self) -> usize {
        self.segments * self.dimension() + 1 + usize::from(self.rotating)
    }

    /// The period T at z.
    pub fn period(&self, z: &[f64]) -> f64 {
        z[self.segments * self.dimension()]
    }

    /// The frame's frequency omega at z (0 in the rest frame).
    pub fn frequency(&self, z: &[f64]) -> f64 {
        if self.rotating {
            z[self.segments * self.dimension() + 1]
        } else {
            0.0
        }
    }

    /// The parameter vector at z.
    pub fn parameters_at(&self, z: &[f64]) -> Vec<f64> {
        let mut p = self.base.clone();
        p[self.parameter] = z[z.len() - 1];
        p
    }

    /// Moves the phase conditions' reference to the orbit at z (its state at tau = 0).
    pub fn set_reference(&mut self, z: &[f64]) -> Result<(), FieldError> {
        let n = self.dimension();
        self.reference.copy_from_slice(&z[..n]);
        let (p, omega) = (self.parameters_at(z), self.frequency(z));
        let mut slope = vec![0.0; n];
        self.frame_field(&self.reference, &p, omega, &mut slope)?;
        self.reference_slope = slope;
        self.reference_rotated = self.rotated(&self.reference);
        Ok(())
    }

    /// R x.
    fn rotated(&self, x: &[f64]) -> Vec<f64> {
        (0..x.len())
            .map(|r| (0..x.len()).map(|c| self.generator[(r, c)] * x[c]).sum())
            .collect()
    }

    /// g(x) = f(x; p) - omega R x.
    fn frame_field(
        &self,
        x: &[f64],
        p: &[f64],
        omega: f64,
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        self.field.eval(x, p, out)?;
        if self.rotating {
            subtract_rotation(&self.generator, omega, x, out);
        }
        Ok(())
    }

    /// Integrates segment `k` of z (from x_k over tau-time 1/K), with the variational
    /// equations when `derivatives`: the end state, then (if asked) Phi column by column and
    /// the sensitivities to T, [omega,] lambda.
    fn shoot(&self, z: &[f64], k: usize, derivatives: bool) -> Result<Vec<f64>, FieldError> {
        let n = self.dimension();
        let flow = SegmentFlow {
            problem: self,
            period: self.period(z),
            omega: self.frequency(z),
            p: self.parameters_at(z),
            derivatives,
            scratch: Mutex::new(FlowScratch {
                g: vec![0.0; n],
                by_parameter: vec![0.0; n],
                jacobian: DMatrix::zeros(n, n),
            }),
        };
        let dimension = flow.dimension();
        let mut y = vec![0.0; dimension];
        y[..n].copy_from_slice(&z[k * n..(k + 1) * n]);
        if derivatives {
            for c in 0..n {
                y[n + c * n + c] = 1.0;
            }
        }
        let h = 1.0 / (self.segments * self.steps) as f64;
        let mut stages = Rk4Stages::new(dimension);
        let (mut slope, mut next) = (vec![0.0; dimension], vec![0.0; dimension]);
        let unwrap = |e: IntegrationError| match e {
            IntegrationError::Field { source, .. } => source,
            other => FieldError::Domain(other.to_string()),
        };
        for step in 0..self.steps {
            let t = step as f64 * h;
            flow.eval(&y, &[], &mut slope)?;
            stages
                .step(&flow, &[], t, h, &y, &slope, &mut next)
                .map_err(unwrap)?;
            std::mem::swap(&mut y, &mut next);
        }
        if let Some((component, value)) = y.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(FieldError::Domain(format!(
                "shooting segment {k}: component {component} of the flow became {value}"
            )));
        }
        Ok(y)
    }

    /// G(z): K n joining conditions, then the phase conditions.
    pub fn residual(&self, z: &[f64], g: &mut [f64]) -> Result<(), FieldError> {
        let n = self.dimension();
        let big_k = self.segments;
        for k in 0..big_k {
            let end = self.shoot(z, k, false)?;
            let next = (k + 1) % big_k;
            for c in 0..n {
                g[k * n + c] = end[c] - z[next * n + c];
            }
        }
        self.phase_residuals(z, &mut g[big_k * n..]);
        Ok(())
    }

    fn phase_residuals(&self, z: &[f64], g: &mut [f64]) {
        let n = self.dimension();
        let offset = |v: &[f64]| {
            (0..n)
                .map(|c| (z[c] - self.reference[c]) * v[c])
                .sum::<f64>()
        };
        g[0] = offset(&self.reference_slope);
        if self.rotating {
            g[1] = offset(&self.reference_rotated);
        }
    }

    /// G(z) into `g` and dG/dz, an m x (m + 1) matrix, into `out`.
    pub fn residual_and_jacobian(
        &self,
        z: &[f64],
        g: &mut [f64],
        out: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let n = self.dimension();
        let big_k = self.segments;
        let scalars = z.len() - big_k * n;
        out.fill(0.0);
        for k in 0..big_k {
            let y = self.shoot(z, k, true)?;
            let next = (k + 1) % big_k;
            for r in 0..n {
                let row = k * n + r;
                g[row] = y[r] - z[next * n + r];
                for c in 0..n {
                    out[(row, k * n + c)] += y[n + c * n + r];
                }
                out[(row, next * n + r)] -= 1.0;
                for s in 0..scalars {
                    out[(row, big_k * n + s)] = y[n + n * n + s * n + r];
                }
            }
        }
        self.phase_residuals(z, &mut g[big_k * n..]);
        for c in 0..n {
            out[(big_k * n, c)] = self.reference_slope[c];
            if self.rotating {
                out[(big_k * n + 1, c)] = self.reference_rotated[c];
            }
        }
        Ok(())
    }

    /// The monodromy matrix at z: the product Phi_(K-1) ... Phi_0 of the segments' state
    /// transition matrices (in the frame of the problem).
    pub fn monodromy(&self, z: &[f64]) -> Result<DMatrix<f64>, FieldError> {
        let n = self.dimension();
        let mut product = DMatrix::<f64>::identity(n, n);
        for k in 0..self.segments {
            let y = self.shoot(z, k, true)?;
            let phi = DMatrix::from_column_slice(n, n, &y[n..n + n * n]);
            product = phi * product;
        }
        Ok(product)
    }

    /// The orbit at z with its multipliers.
    pub fn orbit(&self, z: &[f64]) -> Result<ShotOrbit, OrbitError> {
        let trivial = 1 + usize::from(self.rotating);
        Ok(ShotOrbit {
            z: z.to_vec(),
            parameter: z[z.len() - 1],
            period: self.period(z),
            frequency: self.rotating.then(|| self.frequency(z)),
            multipliers: Multipliers::of(&self.monodromy(z)?, trivial)?,
        })
    }

    /// The orbit near `guess` at the guess's parameter (held fixed), by Newton's method to
    /// `tolerance`, with the phase reference at the guess.
    pub fn solve(&mut self, guess: &[f64], tolerance: f64) -> Result<ShotOrbit, OrbitError> {
        self.set_reference(guess)?;
        let m = self.equations();
        let lambda = guess[m];
        let newton = Newton {
            tolerance,
            ..Newton::default()
        };
        let mut full = guess.to_vec();
        let mut jacobian = DMatrix::zeros(m, m + 1);
        let solution = newton
            .solve(&guess[..m], |w, g, square| {
                full[..m].copy_from_slice(w);
                match square {
                    None => self.residual(&full, g),
                    Some(square) => {
                        self.residual_and_jacobian(&full, g, &mut jacobian)?;
                        square.copy_from(&jacobian.columns(0, m));
                        Ok(())
                    }
                }
            })
            .map_err(|_| OrbitError::NotConverged { lambda })?;
        let mut z = solution.z;
        z.push(lambda);
        self.orbit(&z)
    }

    /// The branch of orbits through the solution `start`, leaving along the tangent closest to
    /// `direction`, by the framework's pseudo-arclength engine with the steps, bounds and
    /// point limit of `options` (the phase reference moves to each new orbit). Returns the
    /// orbits in order and why the branch ended.
    pub fn follow(
        &self,
        start: &[f64],
        direction: &[f64],
        options: &Continuation,
    ) -> Result<(Vec<ShotOrbit>, ShootingStop), OrbitError> {
        options.validate().map_err(ContinuationError::from)?;
        let mut problem = self.clone();
        problem.set_reference(start)?;
        let mut following = Following {
            problem,
            options,
            orbits: Vec::new(),
            error: None,
        };
        let stop = march(&mut following, start, direction, &step_control(options));
        // An orbit that failed where the engine could do without it (the point on a bound,
        // which then falls back to the step's end) leaves its error behind: only a branch
        // that ended on a failure is one.
        match (stop, following.error) {
            (ShootingStop::Failure(_), Some(e)) => Err(e),
            (stop, _) => Ok((following.orbits, stop)),
        }
    }
}

impl DenseCurve for ShootingProblem<'_> {
    fn equations(&self) -> usize {
        ShootingProblem::equations(self)
    }
    fn residual(&self, z: &[f64], g: &mut [f64]) -> Result<(), ContinuationError> {
        Ok(ShootingProblem::residual(self, z, g)?)
    }
    fn jacobian(&self, z: &[f64], out: &mut DMatrix<f64>) -> Result<(), ContinuationError> {
        let mut g = vec![0.0; self.equations()];
        Ok(self.residual_and_jacobian(z, &mut g, out)?)
    }
}

/// Why a branch followed by shooting ended.
#[derive(Debug, Clone, PartialEq)]
pub enum ShootingStop {
    /// The parameter reached its bound: the last point lies on it.
    ParameterBound,
    /// The branch has its most points.
    PointLimit,
    /// The step fell below the smallest one.
    StepTooSmall,
    /// No tangent at a point, or no multipliers.
    Failure(String),
}

struct Following<'p, 'a> {
    problem: ShootingProblem<'a>,
    options: &'p Continuation,
    orbits: Vec<ShotOrbit>,
    error: Option<OrbitError>,
}

impl CurveKind for Following<'_, '_> {
    type Data = ShotOrbit;
    type Stop = ShootingStop;

    fn equations(&self) -> &dyn CurveEquations {
        &self.problem
    }

    fn data(
        &mut self,
        z: &[f64],
        _t: &[f64],
        _determinant: f64,
    ) -> Result<ShotOrbit, ShootingStop> {
        self.problem.orbit(z).map_err(|e| {
            let message = e.to_string();
            self.error = Some(e);
            ShootingStop::Failure(message)
        })
    }

    fn begin(&mut self, first: &Node<ShotOrbit>) {
        self.orbits.push(first.data.clone());
    }

    fn advance(
        &mut self,
        _current: &Node<ShotOrbit>,
        next: &Node<ShotOrbit>,
        _ds: f64,
    ) -> Flow<ShootingStop> {
        self.orbits.push(next.data.clone());
        if let Err(e) = self.problem.set_reference(&next.z) {
            return Flow::Stop(ShootingStop::Failure(e.to_string()));
        }
        Flow::Continue
    }

    fn full(&self) -> bool {
        self.orbits.len() >= self.options.max_points
    }

    fn no_tangent(&mut self, error: ContinuationError) -> ShootingStop {
        ShootingStop::Failure(error.to_string())
    }

    fn step_too_small(&mut self) -> ShootingStop {
        ShootingStop::StepTooSmall
    }

    fn point_limit(&mut self) -> ShootingStop {
        ShootingStop::PointLimit
    }

    fn bounds(&self, length: usize) -> Vec<(usize, (f64, f64))> {
        vec![(length - 1, self.options.bounds)]
    }

    fn parameter_bound(&mut self) -> ShootingStop {
        ShootingStop::ParameterBound
    }
}

/// The segment's flow with its variational equations, as a field for the RK4 stages: state
/// (x, Phi by columns, s_T, [s_omega,] s_lambda), or x alone without `derivatives`.
struct SegmentFlow<'p, 'a> {
    problem: &'p ShootingProblem<'a>,
    period: f64,
    omega: f64,
    p: Vec<f64>,
    derivatives: bool,
    /// Buffers of the evaluations (one integration runs on one thread: never contended).
    scratch: Mutex<FlowScratch>,
}

struct FlowScratch {
    g: Vec<f64>,
    by_parameter: Vec<f64>,
    jacobian: DMatrix<f64>,
}

impl VectorField for SegmentFlow<'_, '_> {
    fn dimension(&self) -> usize {
        let n = self.problem.dimension();
        let scalars = 2 + usize::from(self.problem.rotating);
        if self.derivatives {
            n + n * n + scalars * n
        } else {
            n
        }
    }

    fn parameters(&self) -> &[ParameterSpec] {
        &[]
    }

    fn eval(&self, y: &[f64], _p: &[f64], dy: &mut [f64]) -> Result<(), FieldError> {
        let problem = self.problem;
        let n = problem.dimension();
        let (x, rest) = y.split_at(n);
        let (dx, d_rest) = dy.split_at_mut(n);
        let mut scratch = self
            .scratch
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let FlowScratch {
            g,
            by_parameter,
            jacobian: a,
        } = &mut *scratch;
        problem.frame_field(x, &self.p, self.omega, g)?;
        for (d, v) in dx.iter_mut().zip(g.iter()) {
            *d = self.period * v;
        }
        if !self.derivatives {
            return Ok(());
        }
        problem.field.jacobian(x, &self.p, a)?;
        if problem.rotating {
            a.zip_apply(&problem.generator, |entry, r| *entry -= self.omega * r);
        }
        // T A v for every carried vector (the columns of Phi and the sensitivities)
        for (v, dv) in rest.chunks_exact(n).zip(d_rest.chunks_exact_mut(n)) {
            for (r, d) in dv.iter_mut().enumerate() {
                *d = self.period * (0..n).map(|c| a[(r, c)] * v[c]).sum::<f64>();
            }
        }
        let sensitivities = n + n * n;
        let mut column = sensitivities;
        // d/dT: + g
        for r in 0..n {
            dy[column + r] += g[r];
        }
        column += n;
        if problem.rotating {
            // d/domega: - T R x
            for (r, rx) in problem.rotated(x).into_iter().enumerate() {
                dy[column + r] -= self.period * rx;
            }
            column += n;
        }
        // d/dlambda: + T df/dlambda
        problem
            .field
            .parameter_derivative(x, &self.p, problem.parameter, by_parameter)?;
        for r in 0..n {
            dy[column + r] += self.period * by_parameter[r];
        }
        Ok(())
    }
}
