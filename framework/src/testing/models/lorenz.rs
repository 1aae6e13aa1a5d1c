//! The Lorenz system: the standard chaotic test of Lyapunov exponents.

use crate::model::{FieldError, Model, ModelInfo, ParameterSpec, StateLayout, VectorField};
use crate::symmetry::SymmetryGroup;

/// x' = sigma (y - x), y' = x (rho - z) - y, z' = x y - beta z, with parameters `sigma`
/// (default 10), `rho` (28) and `beta` (8/3), the values of the classical chaotic attractor,
/// whose Lyapunov exponents are about 0.9056, 0 and -14.5723 (Sprott, *Chaos and Time-Series
/// Analysis*, 2003); their sum is the constant divergence -(sigma + 1 + beta).
///
/// As a [`Model`] it is one unit of three real coordinates with the trivial group (its
/// (x, y, z) -> (-x, -y, z) symmetry is not declared): the origin loses stability in a
/// pitchfork at rho = 1, where the pair C+- = (+-sqrt(beta (rho - 1)), +-sqrt(beta (rho - 1)),
/// rho - 1) is born, and C+- lose stability in a subcritical Hopf bifurcation at
/// rho = sigma (sigma + beta + 3) / (sigma - beta - 1) (470/19 for sigma = 10, beta = 8/3),
/// with frequency omega^2 = beta (sigma + rho) there (1760/19) (Sparrow, *The Lorenz
/// Equations*, 1982).
#[derive(Debug, Clone)]
pub struct Lorenz {
    parameters: Vec<ParameterSpec>,
    info: ModelInfo,
    symmetry: SymmetryGroup,
}

impl Lorenz {
    /// The system with its classical parameters as defaults.
    pub fn new() -> Self {
        Self {
            parameters: vec![
                ParameterSpec::new("sigma", 10.0, "Prandtl number"),
                ParameterSpec::new("rho", 28.0, "Rayleigh number"),
                ParameterSpec::new("beta", 8.0 / 3.0, "geometric factor"),
            ],
            info: ModelInfo {
                name: "lorenz".into(),
                version: env!("CARGO_PKG_VERSION").into(),
                description: "the Lorenz system (a test model)".into(),
            },
            symmetry: SymmetryGroup::trivial(StateLayout::real_units(1, &["x", "y", "z"])),
        }
    }
}

impl Model for Lorenz {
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

impl Default for Lorenz {
    fn default() -> Self {
        Self::new()
    }
}

impl VectorField for Lorenz {
    fn dimension(&self) -> usize {
        3
    }

    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }

    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        let (sigma, rho, beta) = (p[0], p[1], p[2]);
        dx[0] = sigma * (x[1] - x[0]);
        dx[1] = x[0] * (rho - x[2]) - x[1];
        dx[2] = x[0] * x[1] - beta * x[2];
        Ok(())
    }

    fn jacobian_vector_product(
        &self,
        x: &[f64],
        p: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        let (sigma, rho, beta) = (p[0], p[1], p[2]);
        out[0] = sigma * (v[1] - v[0]);
        out[1] = (rho - x[2]) * v[0] - v[1] - x[0] * v[2];
        out[2] = x[1] * v[0] + x[0] * v[1] - beta * v[2];
        Ok(())
    }

    fn has_analytic_jacobian_vector_product(&self) -> bool {
        true
    }
}
