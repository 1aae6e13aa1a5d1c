//! The mean-coupled Brusselator ensemble: a chemical oscillator whose synchronized state loses
//! its cluster integrity in an oscillatory (equivariant Hopf) bifurcation.
//!
//! ```text
//! x_k' = a - (b + 1) x_k + x_k^2 y_k + kx (<x> - x_k)
//! y_k' = b x_k - x_k^2 y_k + ky (<y> - y_k),            k = 1..N,
//! ```
//!
//! with `<.>` the ensemble mean. Its synchronized equilibrium (x, y) = (a, b / a) has the
//! Jacobian J = [[b - 1, a^2], [-b, -a^2]] along the synchronous direction and J - diag(kx, ky)
//! across it, so in closed form:
//!
//! - the synchronized state has its Hopf point at b = 1 + a^2, with frequency a (the period of
//!   the orbit born there is 2 pi / a at onset);
//! - its integrity exponents, of multiplicity N - 1, cross the imaginary axis as a complex pair
//!   at b = 1 + a^2 + kx + ky, with frequency sqrt(det(J - diag(kx, ky))) there, provided that
//!   determinant is positive (see [`Brusselator::transverse_hopf`]).
//!
//! With repulsive coupling in x (kx < 0, the defaults kx = -0.5, ky = 0) the oscillatory
//! transverse point comes first as b grows: the synchronized state loses its integrity while
//! still stable as a single oscillator, and periodic cluster states are born there.
//!
//! Parameters `a` (default 1), `b` (default 1.5), `kx`, `ky`; symmetry S_N (no phase rotation);
//! analytic Jacobian and mean-field structure phi(x, y) = (x, y).

use nalgebra::DMatrix;

use crate::model::{
    ClusterGuess, FieldError, MeanField, Model, ModelError, ModelInfo, ParameterSpec, StateLayout,
    VectorField,
};
use crate::symmetry::{GroupFactor, Partition, SymmetryGroup};

/// Index of `a` in the parameter slice.
const A: usize = 0;
/// Index of `b`.
const B: usize = 1;
/// Index of `kx`.
const KX: usize = 2;
/// Index of `ky`.
const KY: usize = 3;

/// The mean-coupled Brusselator ensemble of N units (see the module documentation).
#[derive(Debug, Clone)]
pub struct Brusselator {
    parameters: Vec<ParameterSpec>,
    info: ModelInfo,
    symmetry: SymmetryGroup,
}

impl Brusselator {
    /// The ensemble of `units` units (at least one).
    pub fn new(units: usize) -> Self {
        assert!(units >= 1, "a Brusselator ensemble needs at least one unit");
        Self {
            parameters: vec![
                ParameterSpec::new("a", 1.0, "feed a of the activator x"),
                ParameterSpec::new("b", 1.5, "conversion rate b of x into y"),
                ParameterSpec::new("kx", -0.5, "coupling of x_k to the mean <x>"),
                ParameterSpec::new("ky", 0.0, "coupling of y_k to the mean <y>"),
            ],
            info: ModelInfo {
                name: "brusselator".into(),
                version: env!("CARGO_PKG_VERSION").into(),
                description: "the mean-coupled Brusselator ensemble (a test model)".into(),
            },
            symmetry: SymmetryGroup::new(
                StateLayout::real_units(units, &["x", "y"]),
                vec![GroupFactor::SymmetricGroup],
            ),
        }
    }

    /// Number of units N.
    pub fn units(&self) -> usize {
        self.symmetry.layout().units
    }

    /// The synchronized equilibrium (a, b / a) of one unit.
    pub fn equilibrium(p: &[f64]) -> [f64; 2] {
        [p[A], p[B] / p[A]]
    }

    /// The Hopf point of the synchronized state, b = 1 + a^2, and its frequency a.
    pub fn sync_hopf(p: &[f64]) -> (f64, f64) {
        (1.0 + p[A] * p[A], p[A])
    }

    /// The oscillatory transverse point of the synchronized state: b = 1 + a^2 + kx + ky (the
    /// trace of J - diag(kx, ky) vanishes) and the frequency sqrt(det) there; `None` where the
    /// determinant is not positive (the crossing is then not a complex pair).
    pub fn transverse_hopf(p: &[f64]) -> Option<(f64, f64)> {
        let (a, kx, ky) = (p[A], p[KX], p[KY]);
        let b = 1.0 + a * a + kx + ky;
        let determinant = -(b - 1.0 - kx) * (a * a + ky) + b * a * a;
        (determinant > 0.0).then(|| (b, determinant.sqrt()))
    }
}

/// (x_k', y_k') of every unit of the block `x` against the means `mean`.
fn update(x: &[f64], mean: &[f64], p: &[f64], dx: &mut [f64]) {
    let (a, b, kx, ky) = (p[A], p[B], p[KX], p[KY]);
    for (unit, d) in x.chunks_exact(2).zip(dx.chunks_exact_mut(2)) {
        let (u, v) = (unit[0], unit[1]);
        let reaction = u * u * v;
        d[0] = a - (b + 1.0) * u + reaction + kx * (mean[0] - u);
        d[1] = b * u - reaction + ky * (mean[1] - v);
    }
}

/// The derivative of the reaction terms of one unit at (u, v), row-major.
fn reaction_jacobian(u: f64, v: f64, b: f64) -> [[f64; 2]; 2] {
    [[-(b + 1.0) + 2.0 * u * v, u * u], [b - 2.0 * u * v, -u * u]]
}

impl VectorField for Brusselator {
    fn dimension(&self) -> usize {
        2 * self.units()
    }

    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }

    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        let mut mean = [0.0; 2];
        self.add_coupling(x, &mut mean)?;
        let n = self.units() as f64;
        update(x, &[mean[0] / n, mean[1] / n], p, dx);
        Ok(())
    }

    /// Block (k, l) = delta_kl (R(x_k, y_k) - K) + K / N, with R the reaction Jacobian and
    /// K = diag(kx, ky).
    fn jacobian(&self, x: &[f64], p: &[f64], out: &mut DMatrix<f64>) -> Result<(), FieldError> {
        let n = self.units();
        let (kx, ky) = (p[KX], p[KY]);
        out.fill(0.0);
        for k in 0..n {
            for l in 0..n {
                out[(2 * k, 2 * l)] = kx / n as f64;
                out[(2 * k + 1, 2 * l + 1)] = ky / n as f64;
            }
            let reaction = reaction_jacobian(x[2 * k], x[2 * k + 1], p[B]);
            for (i, row) in reaction.iter().enumerate() {
                for (j, entry) in row.iter().enumerate() {
                    out[(2 * k + i, 2 * k + j)] += entry;
                }
            }
            out[(2 * k, 2 * k)] -= kx;
            out[(2 * k + 1, 2 * k + 1)] -= ky;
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

/// phi(x, y) = (x, y): each coordinate couples to its own mean.
impl MeanField for Brusselator {
    fn unit_dimension(&self) -> usize {
        2
    }

    fn coupling_dimension(&self) -> usize {
        2
    }

    fn add_coupling(&self, x: &[f64], sum: &mut [f64]) -> Result<(), FieldError> {
        for unit in x.chunks_exact(2) {
            sum[0] += unit[0];
            sum[1] += unit[1];
        }
        Ok(())
    }

    fn eval_units(
        &self,
        x: &[f64],
        mean: &[f64],
        p: &[f64],
        dx: &mut [f64],
    ) -> Result<(), FieldError> {
        update(x, mean, p, dx);
        Ok(())
    }

    fn has_analytic_unit_derivatives(&self) -> bool {
        true
    }

    /// D_y g = R - K and D_m g = K = diag(kx, ky), column-major.
    fn unit_derivatives(
        &self,
        y: &[f64],
        _mean: &[f64],
        p: &[f64],
        by_state: &mut [f64],
        by_mean: &mut [f64],
    ) -> Result<(), FieldError> {
        let coupling = [p[KX], p[KY]];
        let reaction = reaction_jacobian(y[0], y[1], p[B]);
        for row in 0..2 {
            for col in 0..2 {
                let diagonal = if row == col { coupling[row] } else { 0.0 };
                by_state[col * 2 + row] = reaction[row][col] - diagonal;
                by_mean[col * 2 + row] = diagonal;
            }
        }
        Ok(())
    }

    fn coupling_derivative(&self, _y: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        out.copy_from_slice(&[1.0, 0.0, 0.0, 1.0]);
        Ok(())
    }
}

impl Model for Brusselator {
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
        vec![(
            "sync".into(),
            "every unit at the equilibrium (a, b / a)".into(),
        )]
    }

    fn named_state(&self, name: &str, p: &[f64]) -> Result<ClusterGuess, ModelError> {
        match name {
            "sync" => Ok(ClusterGuess {
                partition: Partition::synchronized(self.units()),
                clusters: Self::equilibrium(p).to_vec(),
                frequency: None,
            }),
            _ => Err(ModelError::UnknownState {
                name: name.to_string(),
                known: vec!["sync".into()],
            }),
        }
    }

    fn analytic_conditions(&self) -> Vec<(String, String)> {
        vec![
            ("sync-hopf".into(), "b - 1 - a^2 = 0".into()),
            (
                "sync-transverse-hopf".into(),
                "b - 1 - a^2 - kx - ky = 0 (oscillatory where the determinant is positive)".into(),
            ),
        ]
    }

    fn analytic_condition(&self, name: &str, p: &[f64]) -> Option<f64> {
        let (a, b) = (p[A], p[B]);
        match name {
            "sync-hopf" => Some(b - 1.0 - a * a),
            "sync-transverse-hopf" => Some(b - 1.0 - a * a - p[KX] - p[KY]),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::eigenvalues;
    use crate::model::Parameters;
    use crate::testing::Conformance;

    fn parameters(b: f64, kx: f64, ky: f64) -> Vec<f64> {
        vec![1.3, b, kx, ky]
    }

    #[test]
    fn passes_the_conformance_check() {
        let model = Brusselator::new(5);
        for p in [
            Parameters::defaults(model.parameters()).values().to_vec(),
            parameters(2.1, 0.4, -0.7),
        ] {
            let report = Conformance::default().check(&model, &p).unwrap();
            assert!(report.jacobian.is_some() && report.mean_field.is_some());
            assert_eq!(report.named_states_solved, ["sync"]);
        }
    }

    #[test]
    fn the_closed_forms_are_where_the_full_jacobian_has_imaginary_eigenvalues() {
        let model = Brusselator::new(3);
        for (kx, ky) in [(-0.5, 0.0), (0.3, -0.6)] {
            let p = parameters(0.0, kx, ky);
            let (b_hopf, omega) = Brusselator::sync_hopf(&p);
            let (b_transverse, omega_transverse) = Brusselator::transverse_hopf(&p).unwrap();
            for (b, omega, multiplicity) in
                [(b_hopf, omega, 1), (b_transverse, omega_transverse, 2)]
            {
                let p = parameters(b, kx, ky);
                let sync: Vec<f64> = Brusselator::equilibrium(&p).repeat(3);
                let mut jacobian = DMatrix::zeros(6, 6);
                model.jacobian(&sync, &p, &mut jacobian).unwrap();
                let on_axis = eigenvalues(&jacobian)
                    .unwrap()
                    .iter()
                    .filter(|l| l.re.abs() < 1e-9 && (l.im.abs() - omega).abs() < 1e-9)
                    .count();
                assert_eq!(on_axis, 2 * multiplicity, "kx {kx}, ky {ky}, b {b}");
            }
        }
    }
}
