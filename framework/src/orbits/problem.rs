//! The collocation equations of a periodic orbit of a cluster reduction, as functions of one
//! parameter.

use crate::linalg::DMatrix;
use crate::model::{FieldError, Model, VectorField};
use crate::reduce::ClusterField;
use crate::symmetry::phase_rotation;

use std::sync::{Arc, Mutex};

use super::condensation::{CollocationJacobian, CondensedBlocks};
use super::floquet::monodromy;
use super::mesh::CollocationMesh;
use super::OrbitError;

/// Periodic orbits y(t) = x(t / T) of `field` (a cluster reduction; the discrete partition for
/// the whole system) as zeros of G(z) = 0, with x on the rescaled period tau in [0, 1]:
///
/// ```text
/// x'(c) - T (f(x(c); p(lambda)) - omega R x(c)) = 0   at every collocation point c
/// integral_0^1 <x(tau), x_ref'(tau)> dtau = 0          (which point of the orbit is tau = 0)
/// integral_0^1 <x(tau), R x_ref(tau)> dtau = 0         (which phase, co-rotating frame only)
/// ```
///
/// In the frame co-rotating with the phase rotation (generator R, frequency omega an unknown)
/// these are relative periodic orbits: orbits periodic up to the rotation, such as the
/// time-dependent cluster states past the Hopf points of the Stuart-Landau ensemble. In the
/// rest frame (no omega, one phase condition) a relative equilibrium is itself a periodic
/// orbit of period 2 pi / omega.
///
/// The unknowns z = (s x_nodes, T, \[omega,\] lambda) carry the node values scaled by
/// s = 1 / sqrt(N m), so that the Euclidean norm of z's profile part is the L2 norm of the
/// orbit over its period: the continuation's step length means the same on any mesh.
#[derive(Clone)]
pub struct PeriodicOrbitProblem<'a> {
    field: ClusterField<'a>,
    parameter: usize,
    base: Vec<f64>,
    mesh: CollocationMesh,
    rotating: bool,
    /// R as a matrix on the reduced state.
    generator: DMatrix<f64>,
    /// x_ref' at the collocation points, n per point, interval by interval.
    reference_slope: Vec<f64>,
    /// R x_ref at the collocation points.
    reference_rotated: Vec<f64>,
    /// The phase conditions' rows of dG/dz, from the reference (linear in z: fixed until the
    /// reference moves).
    phase_rows: Vec<Vec<f64>>,
    /// The last tangent's factorization, whose blocks also give the multipliers there.
    last_factorization: LastFactorization,
}

/// The point z and the collocation blocks there, eliminated, that the last tangent computed:
/// the monodromy at z is a by-product of them. A clone starts empty.
#[derive(Default)]
struct LastFactorization(Mutex<Option<(Vec<f64>, Arc<CondensedBlocks>)>>);

impl Clone for LastFactorization {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl<'a> PeriodicOrbitProblem<'a> {
    /// Periodic orbits of `field` in parameter number `parameter` (the others at `base`) on
    /// `mesh`; `co_rotating` asks for the frame of the phase rotation, where the field has one.
    /// The phase conditions' reference is unset (zero) until [`set_reference`](Self::set_reference).
    pub fn new(
        field: ClusterField<'a>,
        parameter: usize,
        base: Vec<f64>,
        mesh: CollocationMesh,
        co_rotating: bool,
    ) -> Self {
        let rotating = co_rotating && field.symmetry().has_phase_rotation();
        let n = field.dimension();
        let generator = phase_rotation::generator_matrix(field.layout());
        let points = mesh.intervals() * mesh.degree() * n;
        let mut problem = Self {
            field,
            parameter,
            base,
            mesh,
            rotating,
            generator,
            reference_slope: vec![0.0; points],
            reference_rotated: vec![0.0; points],
            phase_rows: Vec::new(),
            last_factorization: LastFactorization::default(),
        };
        problem.phase_rows = problem.compute_phase_rows();
        problem
    }

    /// The same problem on another mesh (the phase conditions' reference unset).
    pub fn with_mesh(&self, mesh: CollocationMesh) -> Self {
        Self::new(
            self.field.clone(),
            self.parameter,
            self.base.clone(),
            mesh,
            self.rotating,
        )
    }

    /// z of this problem carried to `other` (the same problem on another mesh): the profile
    /// interpolated onto its nodes, period, frequency and parameter kept. Applied to a tangent
    /// it carries the tangent.
    pub fn transfer(&self, z: &[f64], other: &Self) -> Vec<f64> {
        let profile = self
            .mesh
            .transfer(&self.profile(z), self.dimension(), &other.mesh);
        let s = other.profile_scale();
        let mut carried: Vec<f64> = profile.iter().map(|x| s * x).collect();
        carried.extend_from_slice(&z[self.profile_length()..]);
        carried
    }

    /// The reduction.
    pub fn field(&self) -> &ClusterField<'a> {
        &self.field
    }

    /// The mesh.
    pub fn mesh(&self) -> &CollocationMesh {
        &self.mesh
    }

    /// The parameter values held (the continued one's entry is replaced by lambda).
    pub fn base(&self) -> &[f64] {
        &self.base
    }

    /// Index of the continued parameter.
    pub fn parameter(&self) -> usize {
        self.parameter
    }

    /// Whether the orbit is sought in the co-rotating frame (omega is an unknown).
    pub fn is_co_rotating(&self) -> bool {
        self.rotating
    }

    /// n, the dimension of the orbit's state.
    pub fn dimension(&self) -> usize {
        self.field.dimension()
    }

    /// Number of equations m of G (z has m + 1 unknowns).
    pub fn equations(&self) -> usize {
        self.profile_length() + 1 + usize::from(self.rotating)
    }

    /// n N m, the length of the node profile.
    pub fn profile_length(&self) -> usize {
        self.mesh.nodes() * self.dimension()
    }

    /// The scale s = 1 / sqrt(N m) of the profile in z.
    pub fn profile_scale(&self) -> f64 {
        1.0 / (self.mesh.nodes() as f64).sqrt()
    }

    /// z from node values, period, frequency (ignored in the rest frame) and parameter.
    pub fn pack(&self, profile: &[f64], period: f64, frequency: f64, lambda: f64) -> Vec<f64> {
        let s = self.profile_scale();
        let mut z: Vec<f64> = profile.iter().map(|x| s * x).collect();
        z.push(period);
        if self.rotating {
            z.push(frequency);
        }
        z.push(lambda);
        z
    }

    /// The node values of the orbit at z (n per node).
    pub fn profile(&self, z: &[f64]) -> Vec<f64> {
        let s = self.profile_scale();
        z[..self.profile_length()].iter().map(|v| v / s).collect()
    }

    /// The period T at z.
    pub fn period(&self, z: &[f64]) -> f64 {
        z[self.profile_length()]
    }

    /// The frequency omega of the frame at z (0 in the rest frame).
    pub fn frequency(&self, z: &[f64]) -> f64 {
        if self.rotating {
            z[self.profile_length() + 1]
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

    /// Moves the phase conditions' reference to the orbit at z.
    pub fn set_reference(&mut self, z: &[f64]) {
        let profile = self.profile(z);
        self.set_reference_profile(&profile);
    }

    /// Moves the phase conditions' reference to the orbit with node values `profile`.
    pub fn set_reference_profile(&mut self, profile: &[f64]) {
        let n = self.dimension();
        let mut value = vec![0.0; n];
        for j in 0..self.mesh.intervals() {
            for i in 0..self.mesh.degree() {
                let at = (j * self.mesh.degree() + i) * n;
                let slope = &mut self.reference_slope[at..at + n];
                self.mesh.derivative_at_point(profile, j, i, slope);
                self.mesh.value_at_point(profile, j, i, &mut value);
                let rotated = &mut self.reference_rotated[at..at + n];
                for (r, row) in rotated.iter_mut().zip(self.generator.row_iter()) {
                    *r = row.iter().zip(&value).map(|(a, b)| a * b).sum();
                }
            }
        }
        self.phase_rows = self.compute_phase_rows();
    }

    /// The co-rotating field f(u) - omega R u at u, into `out`.
    fn co_rotating_field(
        &self,
        u: &[f64],
        p: &[f64],
        omega: f64,
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        self.field.eval(u, p, out)?;
        if self.rotating {
            subtract_rotation(&self.generator, omega, u, out);
        }
        Ok(())
    }

    /// G(z), m values.
    pub fn residual(&self, z: &[f64], g: &mut [f64]) -> Result<(), FieldError> {
        let n = self.dimension();
        let profile = self.profile(z);
        let (period, omega, p) = (self.period(z), self.frequency(z), self.parameters_at(z));
        let (mut u, mut slope, mut field) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let m = self.mesh.degree();
        let (mut time_phase, mut rotation_phase) = (0.0, 0.0);
        for j in 0..self.mesh.intervals() {
            let h = self.mesh.width(j);
            for i in 0..m {
                let at = (j * m + i) * n;
                self.mesh.value_at_point(&profile, j, i, &mut u);
                self.mesh.derivative_at_point(&profile, j, i, &mut slope);
                self.co_rotating_field(&u, &p, omega, &mut field)?;
                for c in 0..n {
                    g[at + c] = slope[c] - period * field[c];
                }
                let w = h * self.mesh.weights()[i];
                time_phase += w * dot(&u, &self.reference_slope[at..at + n]);
                rotation_phase += w * dot(&u, &self.reference_rotated[at..at + n]);
            }
        }
        let rows = self.profile_length();
        g[rows] = time_phase;
        if self.rotating {
            g[rows + 1] = rotation_phase;
        }
        Ok(())
    }

    /// dG/dz, an m x (m + 1) matrix: the field's Jacobian (analytic where the reduction's is)
    /// at every collocation point, f itself in T, R u in omega, and the parameter derivative
    /// in lambda.
    pub fn jacobian(&self, z: &[f64], out: &mut DMatrix<f64>) -> Result<(), FieldError> {
        self.jacobian_blocks(z)?.to_dense(out);
        Ok(())
    }

    /// dG/dz in its block form: each interval's collocation rows against its own nodes and
    /// the scalar unknowns, and the dense phase-condition rows.
    pub(crate) fn jacobian_blocks(&self, z: &[f64]) -> Result<CollocationJacobian, FieldError> {
        let n = self.dimension();
        let profile = self.profile(z);
        let p = self.parameters_at(z);
        let scalars = z.len() - self.profile_length();
        let mut blocks = CollocationJacobian::zeros(
            self.mesh.intervals(),
            self.mesh.degree(),
            n,
            scalars,
            1 + usize::from(self.rotating),
        );
        blocks.border.clone_from_slice(&self.phase_rows);
        // (In parallel over the intervals this was slower: a call is too short, about 0.1 ms
        // for 80 intervals, for the threads' wake-up.)
        let mut scratch = IntervalScratch::new(n);
        for (j, block) in blocks.blocks.iter_mut().enumerate() {
            self.interval_block(z, &profile, &p, j, block, &mut scratch)?;
        }
        Ok(blocks)
    }

    /// Interval j's rows of dG/dz into `block` (zero on entry): per collocation point c_i, the
    /// n rows d/dx_(j,k) = ((l_k'(c_i) / h_j) I - T l_k(c_i) (df/dx - omega R)) / s, then
    /// dG/dT = -(f - omega R x), dG/domega = T R x and dG/dlambda = -T df/dlambda.
    fn interval_block(
        &self,
        z: &[f64],
        profile: &[f64],
        p: &[f64],
        j: usize,
        block: &mut DMatrix<f64>,
        scratch: &mut IntervalScratch,
    ) -> Result<(), FieldError> {
        let (n, m, s) = (self.dimension(), self.mesh.degree(), self.profile_scale());
        let (period, omega) = (self.period(z), self.frequency(z));
        let scalars = z.len() - self.profile_length();
        let (period_column, lambda_column) = ((m + 1) * n, (m + 1) * n + scalars - 1);
        let IntervalScratch {
            u,
            field,
            by_parameter,
            jacobian,
        } = scratch;
        let h = self.mesh.width(j);
        let height = m * n;
        // Column-major: entry (row, column) at column height + row.
        let a = block.as_mut_slice();
        for i in 0..m {
            self.mesh.value_at_point(profile, j, i, u);
            self.co_rotating_field(u, p, omega, field)?;
            self.field.jacobian(u, p, jacobian)?;
            if self.rotating {
                jacobian.zip_apply(&self.generator, |entry, g| *entry -= omega * g);
            }
            self.field
                .parameter_derivative(u, p, self.parameter, by_parameter)?;
            // Column-major like the block: D f's column c is jacobian[c n .. (c + 1) n].
            let derivative = jacobian.as_slice();
            for k in 0..=m {
                let (basis, slope) = (self.mesh.basis(i, k), self.mesh.slope(i, k) / h);
                let weight = period * basis;
                for c in 0..n {
                    let column = &mut a[(k * n + c) * height + i * n..][..n];
                    let source = &derivative[c * n..(c + 1) * n];
                    for (r, (entry, d)) in column.iter_mut().zip(source).enumerate() {
                        let identity = if r == c { slope } else { 0.0 };
                        *entry += (identity - weight * d) / s;
                    }
                }
            }
            for r in 0..n {
                a[period_column * height + i * n + r] = -field[r];
                a[lambda_column * height + i * n + r] = -period * by_parameter[r];
            }
            if self.rotating {
                for r in 0..n {
                    let rotated: f64 = (0..n).map(|c| self.generator[(r, c)] * u[c]).sum();
                    a[(period_column + 1) * height + i * n + r] = period * rotated;
                }
            }
        }
        Ok(())
    }

    /// The phase conditions' rows of dG/dz over all of z (they are linear: the same at every
    /// z): integral_0^1 <x, x_ref'> and, co-rotating, integral_0^1 <x, R x_ref>, by the
    /// collocation quadrature.
    fn compute_phase_rows(&self) -> Vec<Vec<f64>> {
        let n = self.dimension();
        let s = self.profile_scale();
        let m = self.mesh.degree();
        let length = self.profile_length() + 2 + usize::from(self.rotating);
        let mut rows = vec![vec![0.0; length]; 1 + usize::from(self.rotating)];
        for j in 0..self.mesh.intervals() {
            let h = self.mesh.width(j);
            for i in 0..m {
                let at = (j * m + i) * n;
                let w = h * self.mesh.weights()[i];
                for k in 0..=m {
                    let node = self.mesh.node(j, k);
                    let basis = self.mesh.basis(i, k);
                    for r in 0..n {
                        rows[0][node * n + r] += w * basis * self.reference_slope[at + r] / s;
                        if self.rotating {
                            rows[1][node * n + r] += w * basis * self.reference_rotated[at + r] / s;
                        }
                    }
                }
            }
        }
        rows
    }

    /// Keeps `blocks`, eliminated at z, for [`monodromy`](Self::monodromy) there.
    pub(crate) fn remember(&self, z: &[f64], blocks: Arc<CondensedBlocks>) {
        if let Ok(mut last) = self.last_factorization.0.lock() {
            *last = Some((z.to_vec(), blocks));
        }
    }

    /// The monodromy of the orbit at z: from the factorization the tangent at z computed
    /// where there is one, else from the variational matrices.
    pub fn monodromy(&self, z: &[f64]) -> Result<DMatrix<f64>, OrbitError> {
        // the blocks only, under the lock: z is compared in place, not copied out
        let kept = self.last_factorization.0.lock().ok().and_then(|last| {
            last.as_ref()
                .filter(|(at, _)| at.as_slice() == z)
                .map(|(_, blocks)| Arc::clone(blocks))
        });
        if let Some(blocks) = kept {
            if let Ok(product) = blocks.monodromy() {
                return Ok(product);
            }
        }
        let matrices = self.variational_matrices(z)?;
        Ok(monodromy(&self.mesh, &matrices)?)
    }

    /// The matrices T (D f(x(c)) - omega R) of the variational equation at every collocation
    /// point of the orbit at z, interval by interval: the monodromy's integrand.
    pub fn variational_matrices(&self, z: &[f64]) -> Result<Vec<DMatrix<f64>>, FieldError> {
        let n = self.dimension();
        let profile = self.profile(z);
        let (period, omega, p) = (self.period(z), self.frequency(z), self.parameters_at(z));
        let mut u = vec![0.0; n];
        let mut matrices = Vec::with_capacity(self.mesh.intervals() * self.mesh.degree());
        for j in 0..self.mesh.intervals() {
            for i in 0..self.mesh.degree() {
                self.mesh.value_at_point(&profile, j, i, &mut u);
                let mut jacobian = DMatrix::zeros(n, n);
                self.field.jacobian(&u, &p, &mut jacobian)?;
                if self.rotating {
                    jacobian -= omega * &self.generator;
                }
                matrices.push(period * jacobian);
            }
        }
        Ok(matrices)
    }

    /// The orbit's values at the collocation points of z, n per point, interval by interval.
    pub fn collocation_values(&self, z: &[f64]) -> Vec<f64> {
        let n = self.dimension();
        let profile = self.profile(z);
        let mut values = vec![0.0; self.profile_length()];
        for j in 0..self.mesh.intervals() {
            for i in 0..self.mesh.degree() {
                let at = (j * self.mesh.degree() + i) * n;
                self.mesh
                    .value_at_point(&profile, j, i, &mut values[at..at + n]);
            }
        }
        values
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// out -= omega R u: a field value taken into the frame rotating with frequency omega
/// (generator R), for collocation and shooting alike.
pub(super) fn subtract_rotation(generator: &DMatrix<f64>, omega: f64, u: &[f64], out: &mut [f64]) {
    for (o, row) in out.iter_mut().zip(generator.row_iter()) {
        *o -= omega * row.iter().zip(u).map(|(a, b)| a * b).sum::<f64>();
    }
}

/// One worker's buffers for [`PeriodicOrbitProblem::interval_block`].
struct IntervalScratch {
    u: Vec<f64>,
    field: Vec<f64>,
    by_parameter: Vec<f64>,
    jacobian: DMatrix<f64>,
}

impl IntervalScratch {
    fn new(n: usize) -> Self {
        Self {
            u: vec![0.0; n],
            field: vec![0.0; n],
            by_parameter: vec![0.0; n],
            jacobian: DMatrix::zeros(n, n),
        }
    }
}
