//! Tangent dynamics as vector fields: a state together with k tangent vectors, so that any
//! integrator carries both.

use std::borrow::Cow;

use crate::exponents::integrity_matrix;
use crate::model::{FieldError, ParameterSpec, VectorField};
use crate::reduce::ClusterField;

/// A flow on (base state, k tangent vectors) whose tangent vectors evolve by the
/// linearisation along the base trajectory: what the QR method integrates.
pub trait TangentFlow: VectorField {
    /// Length of the base state.
    fn base_dimension(&self) -> usize;
    /// Length of one tangent vector.
    fn tangent_dimension(&self) -> usize;
    /// Number of tangent vectors carried.
    fn vectors(&self) -> usize;
}

/// The full system's tangent flow: z = (x, v_1, ..., v_k) with
///
/// ```text
/// x' = f(x),   v_i' = J(x) v_i,
/// ```
///
/// the products J(x) v_i by the field's Jacobian-vector product (analytic where the model
/// has it), so nothing of size n x n is formed.
pub struct FullTangent<'a> {
    field: &'a dyn VectorField,
    vectors: usize,
}

impl<'a> FullTangent<'a> {
    /// The tangent flow of `field` carrying `vectors` tangent vectors.
    pub fn new(field: &'a dyn VectorField, vectors: usize) -> Self {
        Self { field, vectors }
    }
}

impl VectorField for FullTangent<'_> {
    fn dimension(&self) -> usize {
        self.field.dimension() * (1 + self.vectors)
    }

    fn parameters(&self) -> &[ParameterSpec] {
        self.field.parameters()
    }

    fn eval(&self, z: &[f64], p: &[f64], dz: &mut [f64]) -> Result<(), FieldError> {
        let n = self.field.dimension();
        let (x, tangents) = z.split_at(n);
        let (dx, dtangents) = dz.split_at_mut(n);
        self.field.eval(x, p, dx)?;
        for (v, dv) in tangents.chunks_exact(n).zip(dtangents.chunks_exact_mut(n)) {
            self.field.jacobian_vector_product(x, p, v, dv)?;
        }
        Ok(())
    }
}

impl TangentFlow for FullTangent<'_> {
    fn base_dimension(&self) -> usize {
        self.field.dimension()
    }

    fn tangent_dimension(&self) -> usize {
        self.field.dimension()
    }

    fn vectors(&self) -> usize {
        self.vectors
    }
}

/// The integrity (transverse) tangent flow of one cluster along a trajectory of a cluster
/// state: the reduced state y on Fix(Sigma) and d vectors w_i of one unit,
///
/// ```text
/// y' = f_Sigma(y),   w_i' = A_j(y) w_i,
/// ```
///
/// with A_j the cluster's integrity matrix at y (the action of the Jacobian on the
/// perturbations that move cluster j's units apart keeping its mean). Its exponents are the
/// time-averaged integrity exponents of cluster j, each of multiplicity n_j - 1 in the full
/// system.
pub struct IntegrityTangent<'a> {
    field: &'a ClusterField<'a>,
    cluster: usize,
}

impl<'a> IntegrityTangent<'a> {
    /// The flow of cluster `cluster` (of size >= 2) of the reduction `field`.
    pub fn new(field: &'a ClusterField<'a>, cluster: usize) -> Self {
        Self { field, cluster }
    }

    fn unit_dimension(&self) -> usize {
        self.field.model().layout().unit_dimension
    }
}

impl VectorField for IntegrityTangent<'_> {
    fn dimension(&self) -> usize {
        let d = self.unit_dimension();
        self.field.dimension() + d * d
    }

    fn parameters(&self) -> &[ParameterSpec] {
        self.field.parameters()
    }

    fn eval(&self, z: &[f64], p: &[f64], dz: &mut [f64]) -> Result<(), FieldError> {
        let k = self.field.dimension();
        let d = self.unit_dimension();
        let (y, tangents) = z.split_at(k);
        let (dy, dtangents) = dz.split_at_mut(k);
        self.field.eval(y, p, dy)?;
        let weights: Cow<'_, [f64]> = self.field.weights(p);
        let (a, _) = integrity_matrix(
            self.field.model(),
            self.field.partition(),
            &weights,
            y,
            self.field.model_parameters(p),
            self.cluster,
        )?;
        for (w, dw) in tangents.chunks_exact(d).zip(dtangents.chunks_exact_mut(d)) {
            for (r, out) in dw.iter_mut().enumerate() {
                *out = (0..d).map(|c| a[(r, c)] * w[c]).sum();
            }
        }
        Ok(())
    }
}

impl TangentFlow for IntegrityTangent<'_> {
    fn base_dimension(&self) -> usize {
        self.field.dimension()
    }

    fn tangent_dimension(&self) -> usize {
        self.unit_dimension()
    }

    fn vectors(&self) -> usize {
        self.unit_dimension()
    }
}
