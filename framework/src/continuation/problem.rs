//! The equations continued: cluster states of a reduction, as functions of one parameter.

use crate::equilibria::{ClusterStability, ClusterState, EquilibriumError, DEFAULT_TOLERANCE};
use crate::linalg::{DMatrix, SmallVector};
use crate::model::{FieldError, Model, VectorField};
use crate::reduce::ClusterField;
use crate::symmetry::phase_rotation;

/// Cluster states of `field` as zeros of G(z) = 0 with z = (y, omega, lambda):
///
/// ```text
/// f(y; p(lambda)) - omega T y = 0      (k d equations; omega only with the phase rotation)
/// <T y_ref, y - y_ref> = 0              (phase condition, with the phase rotation)
/// ```
///
/// where lambda is the value of the continued parameter. The phase condition pins the point
/// of the group orbit; its reference y_ref is moved to the last point of the branch.
#[derive(Clone)]
pub struct ClusterBranchProblem<'a> {
    field: ClusterField<'a>,
    parameter: usize,
    base: Vec<f64>,
    rotating: bool,
    reference: Vec<f64>,
    /// T y_ref, the phase condition's normal.
    reference_tangent: Vec<f64>,
}

/// Inline size of the temporaries of `residual` and `jacobian` (cluster reductions are small).
const INLINE: usize = 16;

impl<'a> ClusterBranchProblem<'a> {
    /// Continuation of `field`'s cluster states in parameter number `parameter`, the other
    /// parameters at `base`; `reference` is the first state.
    pub fn new(
        field: ClusterField<'a>,
        parameter: usize,
        base: Vec<f64>,
        reference: &[f64],
    ) -> Self {
        let rotating = field.symmetry().has_phase_rotation();
        let mut problem = Self {
            field,
            parameter,
            base,
            rotating,
            reference: reference.to_vec(),
            reference_tangent: vec![0.0; reference.len()],
        };
        problem.set_reference(reference);
        problem
    }

    /// The same problem with parameter number `index` of the base point set to `value`.
    pub fn with_parameter(&self, index: usize, value: f64) -> Self {
        let mut problem = self.clone();
        problem.base[index] = value;
        problem
    }

    /// The reduction.
    pub fn field(&self) -> &ClusterField<'a> {
        &self.field
    }

    /// Index of the continued parameter.
    pub fn parameter(&self) -> usize {
        self.parameter
    }

    /// Number of unknowns m of G (without lambda).
    pub fn unknowns(&self) -> usize {
        self.field.dimension() + usize::from(self.rotating)
    }

    /// z = (y, omega, lambda) from a cluster state and a parameter value.
    pub fn pack(&self, state: &ClusterState, lambda: f64) -> Vec<f64> {
        let mut z = state.clusters.clone();
        if self.rotating {
            z.push(state.frequency.unwrap_or(0.0));
        }
        z.push(lambda);
        z
    }

    /// The parameter vector at z.
    pub fn parameters_at(&self, z: &[f64]) -> Vec<f64> {
        let mut p = self.base.clone();
        p[self.parameter] = z[z.len() - 1];
        p
    }

    /// The cluster state at z.
    pub fn state(&self, z: &[f64]) -> ClusterState {
        let n = self.field.dimension();
        ClusterState {
            partition: self.field.partition().clone(),
            clusters: z[..n].to_vec(),
            frequency: self.rotating.then(|| z[n]),
            residual: 0.0,
        }
    }

    /// Moves the phase-condition reference to the state part of z.
    pub fn set_reference(&mut self, z: &[f64]) {
        let n = self.field.dimension();
        self.reference.copy_from_slice(&z[..n]);
        phase_rotation::generator(
            self.field.layout(),
            &self.reference,
            &mut self.reference_tangent,
        );
    }

    /// G(z), m values.
    pub fn residual(&self, z: &[f64], g: &mut [f64]) -> Result<(), FieldError> {
        let n = self.field.dimension();
        let mut p = SmallVector::<INLINE>::from_slice(&self.base);
        p[self.parameter] = z[z.len() - 1];
        self.field.eval(&z[..n], &p, &mut g[..n])?;
        if self.rotating {
            let omega = z[n];
            let mut tangent = SmallVector::<INLINE>::zeros(n);
            phase_rotation::generator(self.field.layout(), &z[..n], &mut tangent);
            for i in 0..n {
                g[i] -= omega * tangent[i];
            }
            g[n] = self
                .reference_tangent
                .iter()
                .zip(&z[..n])
                .zip(&self.reference)
                .map(|((t, a), b)| t * (a - b))
                .sum();
        }
        Ok(())
    }

    /// dG/dz, an m x (m + 1) matrix: analytic in omega; in y analytic when the reduction's
    /// Jacobian is (D_y f - omega T, and the phase condition's normal), central differences
    /// otherwise; central differences in lambda.
    pub fn jacobian(&self, z: &[f64], out: &mut DMatrix<f64>) -> Result<(), FieldError> {
        let m = self.unknowns();
        let n = self.field.dimension();
        let mut shifted = SmallVector::<INLINE>::from_slice(z);
        let mut plus = SmallVector::<INLINE>::zeros(m);
        let mut minus = SmallVector::<INLINE>::zeros(m);
        let analytic = self.field.has_analytic_jacobian();
        if analytic {
            let mut p = SmallVector::<INLINE>::from_slice(&self.base);
            p[self.parameter] = z[z.len() - 1];
            let mut jacobian = DMatrix::zeros(n, n);
            self.field.jacobian(&z[..n], &p, &mut jacobian)?;
            if self.rotating {
                phase_rotation::co_rotate(self.field.layout(), z[n], &mut jacobian);
            }
            for j in 0..n {
                for i in 0..n {
                    out[(i, j)] = jacobian[(i, j)];
                }
                if self.rotating {
                    out[(n, j)] = self.reference_tangent[j];
                }
            }
        }
        for j in 0..=m {
            if analytic && j < n {
                continue;
            }
            if self.rotating && j == n {
                // dG/d omega = -T y; the phase condition does not depend on omega.
                let mut tangent = SmallVector::<INLINE>::zeros(n);
                phase_rotation::generator(self.field.layout(), &z[..n], &mut tangent);
                for i in 0..n {
                    out[(i, j)] = -tangent[i];
                }
                out[(n, j)] = 0.0;
                continue;
            }
            let h = 6.055_454_452_393_339_5e-6 * z[j].abs().max(1.0);
            shifted[j] = z[j] + h;
            self.residual(&shifted, &mut plus)?;
            shifted[j] = z[j] - h;
            self.residual(&shifted, &mut minus)?;
            shifted[j] = z[j];
            for i in 0..m {
                out[(i, j)] = (plus[i] - minus[i]) / (2.0 * h);
            }
        }
        Ok(())
    }

    /// The quadratic term G_zz(v, v) at z along v (over (y, omega); lambda is not moved), by
    /// the central second difference (G(z + h v) + G(z - h v) - 2 G(z)) / h^2 with
    /// h = 1e-3 (v of order one): exact up to rounding for fields cubic in the state
    /// (Stuart-Landau), O(h^2) otherwise, with a rounding error of about eps / h^2 = 2e-10.
    pub fn second_difference(&self, z: &[f64], v: &[f64]) -> Result<Vec<f64>, FieldError> {
        let h = 1e-3;
        let m = self.unknowns();
        let mut shifted = z.to_vec();
        let (mut plus, mut minus, mut centre) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        for (s, out) in [(h, &mut plus), (-h, &mut minus)] {
            for i in 0..m {
                shifted[i] = z[i] + s * v[i];
            }
            self.residual(&shifted, out)?;
        }
        self.residual(z, &mut centre)?;
        Ok((0..m)
            .map(|i| (plus[i] + minus[i] - 2.0 * centre[i]) / (h * h))
            .collect())
    }

    /// Full stability of the state at z.
    pub fn stability(&self, z: &[f64]) -> Result<ClusterStability, EquilibriumError> {
        self.state(z)
            .stability(&self.field, &self.parameters_at(z), DEFAULT_TOLERANCE)
    }

    /// The model's observable `name` at z: of the full state the cluster state stands for
    /// (for a relative equilibrium, the representative the phase condition fixes), at the
    /// parameters of z. `None` where the model has no such observable or it is undefined.
    pub fn observable(&self, name: &str, z: &[f64]) -> Option<f64> {
        let model = self.model();
        let x = self.state(z).full_state(model.layout().unit_dimension);
        model.observable(name, &x, &self.parameters_at(z))
    }

    /// The model.
    pub fn model(&self) -> &'a dyn Model {
        self.field.model()
    }
}
