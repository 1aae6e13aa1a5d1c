//! A mean-coupled ensemble whose two-cluster branch runs straight into its synchronized state:
//! a junction of known place, reached by steps of known length.
//!
//! ```text
//! x_k' = alpha u_k + u_k^2 - 2 alpha^2 - m + c u_k m,   u_k = x_k - m,  m = <x>,
//! alpha = lambda - a,                                     k = 1..N.
//! ```
//!
//! In closed form, for the partition (2, 1) of three units:
//!
//! - the two-cluster branch is the straight line (y_1, y_2) = (alpha, -2 alpha) (mean m = 0,
//!   where the c term vanishes); its clusters merge at alpha = 0 and change order there;
//! - the synchronized branch is x = m = -2 alpha^2, and its integrity exponent
//!   alpha + c m = alpha (1 - 2 c alpha) vanishes at the junction alpha = 0 and again at
//!   alpha = 1 / (2 c), a second transverse point that a Newton search for the junction
//!   started too far from alpha = 0 (beyond alpha = 1 / (4 c)) runs to instead;
//! - on the two-cluster branch, det dG/dy = alpha (1 - 4 c alpha): a branch point at
//!   alpha = 1 / (4 c).
//!
//! Parameters `lambda` (default 0), `a` (default 0) and `c` (default 20); symmetry S_N;
//! analytic derivatives and mean-field structure phi(x) = x.

use nalgebra::DMatrix;

use crate::model::{
    ClusterGuess, FieldError, MeanField, Model, ModelError, ModelInfo, ParameterSpec, StateLayout,
    VectorField,
};
use crate::symmetry::{GroupFactor, Partition, SymmetryGroup};

/// The ensemble x_k' = alpha u_k + u_k^2 - 2 alpha^2 - m + c u_k m of the module documentation.
#[derive(Debug, Clone)]
pub struct StraightMerger {
    parameters: Vec<ParameterSpec>,
    info: ModelInfo,
    symmetry: SymmetryGroup,
}

impl StraightMerger {
    /// The ensemble of `units` units (at least one).
    pub fn new(units: usize) -> Self {
        assert!(units >= 1, "the ensemble needs at least one unit");
        Self {
            parameters: vec![
                ParameterSpec::new("lambda", 0.0, "the continued parameter"),
                ParameterSpec::new("a", 0.0, "the junction's parameter value"),
                ParameterSpec::new("c", 20.0, "the coupling c of u_k and the mean"),
            ],
            info: ModelInfo {
                name: "straight-merger".into(),
                version: env!("CARGO_PKG_VERSION").into(),
                description: "a two-cluster branch running straight into sync (a test model)"
                    .into(),
            },
            symmetry: SymmetryGroup::new(
                StateLayout::real_units(units, &["x"]),
                vec![GroupFactor::SymmetricGroup],
            ),
        }
    }

    /// Number of units N.
    pub fn units(&self) -> usize {
        self.symmetry.layout().units
    }
}

/// g(x, m) and its partial derivatives (d/dx, d/dm) at alpha and c.
fn unit_law(x: f64, m: f64, alpha: f64, c: f64) -> (f64, f64, f64) {
    let u = x - m;
    let value = alpha * u + u * u - 2.0 * alpha * alpha - m + c * u * m;
    let by_state = alpha + 2.0 * u + c * m;
    let by_mean = -alpha - 2.0 * u - 1.0 + c * (u - m);
    (value, by_state, by_mean)
}

fn alpha_and_c(p: &[f64]) -> (f64, f64) {
    (p[0] - p[1], p[2])
}

impl VectorField for StraightMerger {
    fn dimension(&self) -> usize {
        self.units()
    }

    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }

    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        self.eval_units(x, &[mean], p, dx)
    }

    /// d x_k' / d x_l = delta_kl g_x(x_k, m) + g_m(x_k, m) / N.
    fn jacobian(&self, x: &[f64], p: &[f64], out: &mut DMatrix<f64>) -> Result<(), FieldError> {
        let (alpha, c) = alpha_and_c(p);
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n as f64;
        for k in 0..n {
            let (_, by_state, by_mean) = unit_law(x[k], mean, alpha, c);
            for l in 0..n {
                out[(k, l)] = by_mean / n as f64;
            }
            out[(k, k)] += by_state;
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

/// phi(x) = x.
impl MeanField for StraightMerger {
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
        let (alpha, c) = alpha_and_c(p);
        for (x, dx) in x.iter().zip(dx.iter_mut()) {
            *dx = unit_law(*x, mean[0], alpha, c).0;
        }
        Ok(())
    }

    fn has_analytic_unit_derivatives(&self) -> bool {
        true
    }

    fn unit_derivatives(
        &self,
        y: &[f64],
        mean: &[f64],
        p: &[f64],
        by_state: &mut [f64],
        by_mean: &mut [f64],
    ) -> Result<(), FieldError> {
        let (alpha, c) = alpha_and_c(p);
        let (_, x, m) = unit_law(y[0], mean[0], alpha, c);
        by_state[0] = x;
        by_mean[0] = m;
        Ok(())
    }

    fn coupling_derivative(&self, _y: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        out[0] = 1.0;
        Ok(())
    }
}

impl Model for StraightMerger {
    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn layout(&self) -> &StateLayout {
        self.symmetry.layout()
    }

    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }

    fn named_states(&self) -> Vec<(String, String)> {
        vec![
            ("sync".into(), "every unit at x = -2 alpha^2".into()),
            (
                "two-one".into(),
                "N - 1 units at alpha, one at -(N - 1) alpha (mean 0)".into(),
            ),
        ]
    }

    fn named_state(&self, name: &str, p: &[f64]) -> Result<ClusterGuess, ModelError> {
        let (alpha, _) = alpha_and_c(p);
        let n = self.units();
        match name {
            "sync" => Ok(ClusterGuess {
                partition: Partition::synchronized(n),
                clusters: vec![-2.0 * alpha * alpha],
                frequency: None,
            }),
            "two-one" if n >= 2 => Ok(ClusterGuess {
                partition: Partition::new(&[n - 1, 1]).expect("two non-empty clusters"),
                clusters: vec![alpha, -((n - 1) as f64) * alpha],
                frequency: None,
            }),
            _ => Err(ModelError::UnknownState {
                name: name.to_string(),
                known: vec!["sync".into(), "two-one".into()],
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::Conformance;

    #[test]
    fn passes_the_conformance_check() {
        let model = StraightMerger::new(3);
        for p in [[0.05, 0.0, 20.0], [-0.3, 0.1, 2.0]] {
            let report = Conformance::default().check(&model, &p).unwrap();
            assert!(report.jacobian.is_some() && report.mean_field.is_some());
        }
    }

    #[test]
    fn the_closed_forms_solve_the_field() {
        let model = StraightMerger::new(3);
        for alpha in [-0.2, 0.013, 0.5] {
            let p = [alpha + 0.1, 0.1, 20.0];
            let mut dx = [0.0; 3];
            model
                .eval(&[alpha, alpha, -2.0 * alpha], &p, &mut dx)
                .unwrap();
            let sync = -2.0 * alpha * alpha;
            let mut ds = [0.0; 3];
            model.eval(&[sync; 3], &p, &mut ds).unwrap();
            for v in dx.iter().chain(&ds) {
                assert!(v.abs() < 1e-14, "alpha {alpha}: {dx:?} {ds:?}");
            }
        }
    }
}
