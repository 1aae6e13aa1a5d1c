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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symmetry::Partition;
    use crate::testing::models::CoupledLinear;

    /// a = -2, b = 0.5 in x_k' = a x_k + b <x>, so J v = a v + b <v>.
    const P: [f64; 2] = [-2.0, 0.5];

    fn names(specs: &[ParameterSpec]) -> Vec<&str> {
        specs.iter().map(|s| s.name.as_str()).collect()
    }

    #[test]
    fn the_full_flow_moves_the_state_by_the_field_and_each_vector_by_its_jacobian() {
        let model = CoupledLinear::new(3);
        let flow = FullTangent::new(&model, 2);
        assert_eq!(flow.dimension(), 9);
        let shape = (
            flow.base_dimension(),
            flow.tangent_dimension(),
            flow.vectors(),
        );
        assert_eq!(shape, (3, 3, 2));
        assert_eq!(names(flow.parameters()), ["a", "b"]);
        let z = [1.0, 2.0, 3.0, 1.0, 0.0, 0.0, 0.0, 1.0, -1.0];
        let mut dz = [f64::NAN; 9];
        flow.eval(&z, &P, &mut dz).unwrap();
        // <x> = 2; <v_1> = 1/3; <v_2> = 0.
        let sixth = 0.5 / 3.0;
        let expected = [-1.0, -3.0, -5.0, -2.0 + sixth, sixth, sixth, 0.0, -2.0, 2.0];
        for (k, (got, want)) in dz.iter().zip(expected).enumerate() {
            assert!(
                (got - want).abs() < 1e-6,
                "component {k}: {got} against {want}"
            );
        }
    }

    #[test]
    fn the_integrity_flow_moves_a_units_perturbation_at_the_integrity_rate() {
        // Two clusters of sizes 2 and 1 of scalar units; cluster 1's perturbations, which keep
        // its mean, see only x_k' = a x_k: the rate a.
        let model = CoupledLinear::new(3);
        let field = ClusterField::new(&model, Partition::new(&[2, 1]).unwrap()).unwrap();
        let flow = IntegrityTangent::new(&field, 0);
        assert_eq!(flow.dimension(), 3);
        let shape = (
            flow.base_dimension(),
            flow.tangent_dimension(),
            flow.vectors(),
        );
        assert_eq!(shape, (2, 1, 1));
        assert_eq!(names(flow.parameters()), names(field.parameters()));
        let z = [1.0, 4.0, 0.5];
        let mut dz = [f64::NAN; 3];
        flow.eval(&z, &P, &mut dz).unwrap();
        // <x> = (2 * 1 + 4) / 3 = 2.
        let expected = [-1.0, -7.0, -1.0];
        for (k, (got, want)) in dz.iter().zip(expected).enumerate() {
            assert!(
                (got - want).abs() < 1e-6,
                "component {k}: {got} against {want}"
            );
        }
    }
}
