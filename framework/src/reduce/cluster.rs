//! The field on Fix(S_n1 x ... x S_nk): one unit per cluster.

use std::borrow::Cow;

use super::ReductionError;
use crate::linalg::DMatrix;
use crate::model::{
    finite_difference, FieldError, MeanField, Model, ModelInfo, ParameterSpec, StateLayout,
    VectorField,
};
use crate::symmetry::{FixedSubspace, GroupFactor, Partition, SymmetryGroup};

/// Name of the extra parameter of a two-cluster reduction with a continuous cluster fraction.
pub const CLUSTER_FRACTION: &str = "eps";

/// Which derivative the reduced field's Jacobian is, as a run records it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReducedDerivative {
    /// The weighted Jacobian of the model's analytic mean-field unit law.
    MeanField,
    /// The model's own Jacobian (the reduction is the whole space).
    ModelJacobian,
    /// The model's analytic J(x)v, one product per reduced coordinate: P J(E y) E e_j.
    ModelJacobianVectorProduct,
    /// Central differences of the reduced field.
    CentralDifferences,
}

impl ReducedDerivative {
    /// A short description for records: `mean-field`, `model-jacobian`,
    /// `model-jacobian-vector-product`, `central-differences`.
    pub fn label(&self) -> &'static str {
        match self {
            Self::MeanField => "mean-field",
            Self::ModelJacobian => "model-jacobian",
            Self::ModelJacobianVectorProduct => "model-jacobian-vector-product",
            Self::CentralDifferences => "central-differences",
        }
    }

    /// Whether the derivative is exact (not a difference quotient of the reduced field).
    pub fn is_analytic(&self) -> bool {
        *self != Self::CentralDifferences
    }
}

/// How the reduced field is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Path {
    /// Through the model's weighted-unit evaluation: O(k).
    Weighted,
    /// Embed into the full space, evaluate, read one unit per cluster: O(N).
    Embedded,
}

/// An S_N-equivariant model restricted to the fixed subspace of a partition's isotropy
/// subgroup, as a field of its own on k units (one per cluster).
///
/// Because f(Fix(Sigma)) lies in Fix(Sigma), y' = P f(E y) is exactly the dynamics of cluster
/// states; for mean-coupled models it is y_j' = g(y_j, sum_i w_i phi(y_i)) with w_i = n_i/N.
/// With [`with_cluster_fraction`](Self::with_cluster_fraction) a two-cluster reduction takes
/// the weights (eps, 1 - eps) from an extra parameter `eps`, so the cluster fraction can be
/// varied continuously.
#[derive(Clone)]
pub struct ClusterField<'a> {
    model: &'a dyn Model,
    fixed: FixedSubspace,
    weights: Vec<f64>,
    path: Path,
    fraction: bool,
    parameters: Vec<ParameterSpec>,
    info: ModelInfo,
    symmetry: SymmetryGroup,
}

impl<'a> ClusterField<'a> {
    /// The reduction of `model` to the cluster states of `partition`.
    pub fn new(model: &'a dyn Model, partition: Partition) -> Result<Self, ReductionError> {
        let layout = model.layout();
        let partition = Partition::of(layout.units, partition.sizes())?;
        // Every partition's subspace is invariant under S_N; under a group transitive on the
        // units (a lattice's translations) the synchronized one is, as the fixed space of
        // the whole group; and the discrete partition (every unit its own cluster) is the
        // whole space, invariant under any field: a model with the trivial group (a one-unit
        // model, the Lorenz system) reduces to itself.
        let symmetry = model.symmetry();
        let synchronized = partition.clusters() == 1 && symmetry.is_transitive_on_units();
        let discrete = partition.clusters() == layout.units;
        if !(symmetry.permutes_units() || synchronized || discrete) {
            return Err(ReductionError::NotPermutationSymmetric {
                model: model.info().name.clone(),
            });
        }
        let path = if model.mean_field().is_some() {
            Path::Weighted
        } else {
            Path::Embedded
        };
        let k = partition.clusters();
        let reduced_layout = StateLayout {
            units: k,
            unit_dimension: layout.unit_dimension,
            complex_offsets: layout.complex_offsets.clone(),
            component_names: layout.component_names.clone(),
        };
        let factors = if model.symmetry().has_phase_rotation() {
            vec![GroupFactor::PhaseRotation]
        } else {
            Vec::new()
        };
        let info = ModelInfo {
            name: format!("{} on Fix({})", model.info().name, partition.label()),
            version: model.info().version.clone(),
            description: format!(
                "cluster reduction of {} to the partition {}",
                model.info().name,
                partition.label()
            ),
        };
        Ok(Self {
            model,
            weights: partition.weights(),
            fixed: FixedSubspace::new(partition, layout.unit_dimension),
            path,
            fraction: false,
            parameters: model.parameters().to_vec(),
            info,
            symmetry: SymmetryGroup::new(reduced_layout, factors),
        })
    }

    /// Adds the parameter `eps`, the fraction of units in the first of two clusters
    /// (default n_1 / N); the weights become (eps, 1 - eps).
    pub fn with_cluster_fraction(mut self) -> Result<Self, ReductionError> {
        if self.path != Path::Weighted || self.partition().clusters() != 2 {
            return Err(ReductionError::NoClusterFraction);
        }
        self.fraction = true;
        self.parameters.push(ParameterSpec::new(
            CLUSTER_FRACTION,
            self.weights[0],
            "fraction of units in the first cluster, eps = N1/N",
        ));
        Ok(self)
    }

    /// Whether the weights come from the parameter `eps` (see
    /// [`with_cluster_fraction`](Self::with_cluster_fraction)).
    pub fn has_cluster_fraction(&self) -> bool {
        self.fraction
    }

    /// The partition.
    pub fn partition(&self) -> &Partition {
        self.fixed.partition()
    }

    /// The fixed subspace, with its embedding and projection.
    pub fn fixed_subspace(&self) -> &FixedSubspace {
        &self.fixed
    }

    /// The full model.
    pub fn model(&self) -> &'a dyn Model {
        self.model
    }

    /// The full state E y of a cluster state y.
    pub fn embed(&self, y: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; self.fixed.ambient_dimension()];
        self.fixed.embed(y, &mut x);
        x
    }

    /// The model's own parameter values from this field's (dropping `eps`).
    pub fn model_parameters<'p>(&self, p: &'p [f64]) -> &'p [f64] {
        &p[..self.model.parameters().len()]
    }

    /// Weights of the clusters at parameters p.
    pub fn weights(&self, p: &[f64]) -> Cow<'_, [f64]> {
        if self.fraction {
            let eps = p[self.parameters.len() - 1];
            Cow::Owned(vec![eps, 1.0 - eps])
        } else {
            Cow::Borrowed(&self.weights)
        }
    }
}

impl ClusterField<'_> {
    /// The model's mean-field structure, when the reduction evaluates through it and the
    /// model differentiates its unit law analytically.
    fn analytic_mean_field(&self) -> Option<&dyn MeanField> {
        self.model
            .mean_field()
            .filter(|m| self.path == Path::Weighted && m.has_analytic_unit_derivatives())
    }

    /// The derivative [`jacobian`](VectorField::jacobian) computes: the analytic mean-field
    /// one where the model has it; otherwise, on the embedded path, the model's own analytic
    /// Jacobian when the reduction is the whole space, or its analytic J(x)v; central
    /// differences of the reduced field when the model gives neither.
    pub fn derivative(&self) -> ReducedDerivative {
        if self.analytic_mean_field().is_some() {
            return ReducedDerivative::MeanField;
        }
        if self.path == Path::Weighted {
            return ReducedDerivative::CentralDifferences;
        }
        let whole_space = self.partition().clusters() == self.model.layout().units;
        if whole_space && self.model.has_analytic_jacobian() {
            ReducedDerivative::ModelJacobian
        } else if self.model.has_analytic_jacobian_vector_product() {
            ReducedDerivative::ModelJacobianVectorProduct
        } else {
            ReducedDerivative::CentralDifferences
        }
    }

    /// P J(E y) E, column by column from the model's J(x)v: column (j, c) is the model's
    /// derivative along every unit of cluster j moving in component c, read at the cluster's
    /// first unit.
    fn jacobian_from_products(
        &self,
        y: &[f64],
        q: &[f64],
        jacobian: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let x = self.embed(y);
        let n = y.len();
        let d = self.model.layout().unit_dimension;
        let first = self.partition().first_units();
        let (mut unit, mut direction, mut product) =
            (vec![0.0; n], vec![0.0; x.len()], vec![0.0; x.len()]);
        for column in 0..n {
            unit.iter_mut().for_each(|v| *v = 0.0);
            unit[column] = 1.0;
            self.fixed.embed(&unit, &mut direction);
            self.model
                .jacobian_vector_product(&x, q, &direction, &mut product)?;
            for (j, &u) in first.iter().enumerate() {
                for c in 0..d {
                    jacobian[(j * d + c, column)] = product[u * d + c];
                }
            }
        }
        Ok(())
    }
}

impl VectorField for ClusterField<'_> {
    fn dimension(&self) -> usize {
        self.fixed.dimension()
    }

    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }

    fn eval(&self, y: &[f64], p: &[f64], dy: &mut [f64]) -> Result<(), FieldError> {
        let q = self.model_parameters(p);
        match self.path {
            Path::Weighted => {
                let mean_field = self
                    .model
                    .mean_field()
                    .expect("weighted path chosen for mean-coupled models");
                mean_field.eval_weighted(&self.weights(p), y, q, dy)
            }
            Path::Embedded => {
                let x = self.embed(y);
                let mut dx = vec![0.0; x.len()];
                self.model.eval(&x, q, &mut dx)?;
                // f(E y) lies in Fix(Sigma): any unit of a cluster carries the cluster's value.
                let d = self.model.layout().unit_dimension;
                for (j, first) in self.partition().first_units().into_iter().enumerate() {
                    dy[j * d..(j + 1) * d].copy_from_slice(&dx[first * d..(first + 1) * d]);
                }
                Ok(())
            }
        }
    }

    /// The derivative named by [`derivative`](ClusterField::derivative): the weighted
    /// Jacobian of [`MeanField::jacobian_weighted`], the model's own Jacobian or J(x)v, or
    /// central differences of the reduced field.
    fn jacobian(
        &self,
        y: &[f64],
        p: &[f64],
        jacobian: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let q = self.model_parameters(p);
        match self.derivative() {
            ReducedDerivative::MeanField => self
                .analytic_mean_field()
                .expect("the mean-field derivative is chosen only with one")
                .jacobian_weighted(&self.weights(p), y, q, jacobian),
            ReducedDerivative::ModelJacobian => self.model.jacobian(y, q, jacobian),
            ReducedDerivative::ModelJacobianVectorProduct => {
                self.jacobian_from_products(y, q, jacobian)
            }
            ReducedDerivative::CentralDifferences => {
                finite_difference::jacobian(self, y, p, jacobian)
            }
        }
    }

    fn has_analytic_jacobian(&self) -> bool {
        self.derivative().is_analytic()
    }
}

impl Model for ClusterField<'_> {
    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn layout(&self) -> &StateLayout {
        self.symmetry.layout()
    }

    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }
}
