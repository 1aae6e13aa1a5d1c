//! A stiff, globally coupled linear ensemble with known spectrum and exact solution.

use nalgebra::DMatrix;

use crate::model::{
    FieldError, MeanField, Model, ModelInfo, ParameterSpec, StateLayout, VectorField,
};
use crate::symmetry::{GroupFactor, SymmetryGroup};

/// N scalar units coupled through their mean,
///
/// ```text
/// x_k' = a x_k + b <x>,   <x> = (1/N) sum_l x_l,
/// ```
///
/// with parameters `a` (default -1000, the stiff transverse rate) and `b` (default 999).
/// Its Jacobian has the eigenvalue a on the N - 1 dimensional subspace sum_k v_k = 0 (the
/// integrity exponent of every cluster) and a + b on the synchronous direction (default -1),
/// and the exact solution is x(t) = e^{a t} (x0 - `<x0>`) + e^{(a + b) t} `<x0>`. Symmetric under
/// S_N, with the mean-field structure g(y, m) = a y + b m, phi(y) = y.
#[derive(Debug, Clone)]
pub struct CoupledLinear {
    info: ModelInfo,
    layout: StateLayout,
    symmetry: SymmetryGroup,
    parameters: Vec<ParameterSpec>,
    /// Added to every component of the weighted (cluster) evaluation, not to the full one: zero
    /// for the true model; non-zero it makes a model whose two evaluations disagree, for
    /// showing that [`Conformance`](crate::testing::Conformance) catches that.
    pub weighted_error: f64,
}

impl CoupledLinear {
    /// The ensemble of `units` units.
    pub fn new(units: usize) -> Self {
        let layout = StateLayout::real_units(units, &["x"]);
        Self {
            info: ModelInfo {
                name: "coupled-linear".into(),
                version: env!("CARGO_PKG_VERSION").into(),
                description: "x_k' = a x_k + b <x>: a stiff linear mean-coupled ensemble \
                              (a test model)"
                    .into(),
            },
            symmetry: SymmetryGroup::new(layout.clone(), vec![GroupFactor::SymmetricGroup]),
            layout,
            parameters: vec![
                ParameterSpec::new("a", -1000.0, "rate of every unit on its own"),
                ParameterSpec::new("b", 999.0, "coupling to the mean"),
            ],
            weighted_error: 0.0,
        }
    }

    /// The exact solution at time t from x0.
    pub fn solution(&self, x0: &[f64], p: &[f64], t: f64) -> Vec<f64> {
        let mean = x0.iter().sum::<f64>() / x0.len() as f64;
        let (fast, slow) = ((p[0] * t).exp(), ((p[0] + p[1]) * t).exp());
        x0.iter().map(|x| fast * (x - mean) + slow * mean).collect()
    }
}

impl VectorField for CoupledLinear {
    fn dimension(&self) -> usize {
        self.layout.dimension()
    }
    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }
    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        for (d, v) in dx.iter_mut().zip(x) {
            *d = p[0] * v + p[1] * mean;
        }
        Ok(())
    }
    fn jacobian(&self, _x: &[f64], p: &[f64], j: &mut DMatrix<f64>) -> Result<(), FieldError> {
        let n = self.dimension();
        j.fill(p[1] / n as f64);
        for k in 0..n {
            j[(k, k)] += p[0];
        }
        Ok(())
    }
    fn has_analytic_jacobian(&self) -> bool {
        true
    }
    fn mean_field(&self) -> Option<&dyn MeanField> {
        Some(self)
    }
}

impl MeanField for CoupledLinear {
    fn unit_dimension(&self) -> usize {
        1
    }
    fn coupling_dimension(&self) -> usize {
        1
    }
    fn add_coupling(&self, x: &[f64], sum: &mut [f64]) -> Result<(), FieldError> {
        sum[0] += x.iter().sum::<f64>();
        Ok(())
    }
    fn eval_units(
        &self,
        x: &[f64],
        mean: &[f64],
        p: &[f64],
        dx: &mut [f64],
    ) -> Result<(), FieldError> {
        for (d, v) in dx.iter_mut().zip(x) {
            *d = p[0] * v + p[1] * mean[0] + self.weighted_error;
        }
        Ok(())
    }
}

impl Model for CoupledLinear {
    fn info(&self) -> &ModelInfo {
        &self.info
    }
    fn layout(&self) -> &StateLayout {
        &self.layout
    }
    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }
}
