//! The Rössler system: the standard period-doubling cascade of periodic orbits.

use nalgebra::DMatrix;

use crate::model::{FieldError, Model, ModelInfo, ParameterSpec, StateLayout, VectorField};
use crate::symmetry::SymmetryGroup;

/// x' = -y - z, y' = x + a y, z' = b + z (x - c), with parameters `a`, `b` (default 0.2 each)
/// and `c` (default 5.7, the chaotic attractor). Its equilibria have x = a z, y = -z with
/// a z^2 - c z + b = 0: they are born together in a fold at c = 2 sqrt(a b) (0.4 for
/// a = b = 0.2), where the Jacobian also has a pair +-i omega (a fold-Hopf point); the orbit born
/// there period-doubles as c grows, at the start of the cascade to chaos (Rössler 1976; c = 2.83
/// is the value usually quoted for the first doubling at a = b = 0.2). One unit of three real
/// coordinates, the trivial group, analytic Jacobian.
#[derive(Debug, Clone)]
pub struct Rossler {
    parameters: Vec<ParameterSpec>,
    info: ModelInfo,
    symmetry: SymmetryGroup,
}

impl Rossler {
    /// The system with a = b = 0.2, c = 5.7 as defaults.
    pub fn new() -> Self {
        Self {
            parameters: vec![
                ParameterSpec::new("a", 0.2, "growth of the y oscillation"),
                ParameterSpec::new("b", 0.2, "constant feed of z"),
                ParameterSpec::new("c", 5.7, "threshold of the z spike"),
            ],
            info: ModelInfo {
                name: "rossler".into(),
                version: env!("CARGO_PKG_VERSION").into(),
                description: "the Rössler system (a test model)".into(),
            },
            symmetry: SymmetryGroup::trivial(StateLayout::real_units(1, &["x", "y", "z"])),
        }
    }

    /// The equilibrium of smaller z at parameters `p`, (a z, -z, z), where it exists.
    pub fn inner_equilibrium(p: &[f64]) -> Option<[f64; 3]> {
        let (a, b, c) = (p[0], p[1], p[2]);
        let discriminant = c * c - 4.0 * a * b;
        (discriminant >= 0.0 && a != 0.0).then(|| {
            let z = (c - discriminant.sqrt()) / (2.0 * a);
            [a * z, -z, z]
        })
    }
}

impl Default for Rossler {
    fn default() -> Self {
        Self::new()
    }
}

impl Model for Rossler {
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

impl VectorField for Rossler {
    fn dimension(&self) -> usize {
        3
    }

    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }

    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        let (a, b, c) = (p[0], p[1], p[2]);
        dx[0] = -x[1] - x[2];
        dx[1] = x[0] + a * x[1];
        dx[2] = b + x[2] * (x[0] - c);
        Ok(())
    }

    fn jacobian(&self, x: &[f64], p: &[f64], out: &mut DMatrix<f64>) -> Result<(), FieldError> {
        let (a, c) = (p[0], p[2]);
        out.fill(0.0);
        out[(0, 1)] = -1.0;
        out[(0, 2)] = -1.0;
        out[(1, 0)] = 1.0;
        out[(1, 1)] = a;
        out[(2, 0)] = x[2];
        out[(2, 2)] = x[0] - c;
        Ok(())
    }

    fn has_analytic_jacobian(&self) -> bool {
        true
    }
}
