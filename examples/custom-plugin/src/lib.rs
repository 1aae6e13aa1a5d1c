//! The custom-plugin kit: N mean-coupled FitzHugh-Nagumo units as a clusterfold model plugin,
//! built outside the clusterfold workspace into a shared library the host loads with
//! `[model] path = ".../libclusterfold_fitzhugh_nagumo.so"`.
//!
//! ```text
//! du_k/dt = u_k - u_k^3/3 - v_k + I + K (<u> - u_k)
//! dv_k/dt = eps (u_k + a - b v_k),                      k = 1..N,
//! <u> = (1/N) sum_l u_l.
//! ```
//!
//! **State layout.** `x = [u_1, v_1, u_2, v_2, ..., u_N, v_N]`, length 2N, with component
//! names `u` and `v` (`StateLayout::real_units(N, &["u", "v"])`).
//!
//! **Parameters** (in slice order): `eps` (time-scale separation, default 0.08), `a` (default
//! 0.7), `b` (default 0.8), `I` (applied current, default 0.5) and `K` (diffusive coupling
//! through the mean of u, default 0.1). At the defaults a single unit (or the synchronized
//! ensemble) has an unstable equilibrium and oscillates on a relaxation limit cycle: a, b and
//! eps are FitzHugh's classic values, and I = 0.5 lies inside the oscillatory window of the
//! current (roughly 0.33 < I < 1.42 for these a, b, eps).
//!
//! **Symmetry.** S_N alone: permuting the units. Unlike the Stuart-Landau ensemble there is no
//! phase rotation S^1 (the units are real and the cubic is not rotation invariant), so the
//! declared group is `SymmetryGroup::new(layout, vec![GroupFactor::SymmetricGroup])`.
//!
//! **Structure.** An analytic Jacobian, and [`MeanField`] with phi(u, v) = u (coupling
//! dimension 1), which gives weighted-unit evaluation of cluster states and the fused RK4
//! kernel for large ensembles. The parameter derivative keeps the finite-difference default.

#![warn(missing_docs)]

use clusterfold_framework::model::{
    FieldError, MeanField, Model, ModelError, ModelInfo, ParameterSpec, StateLayout, VectorField,
};
use clusterfold_framework::nalgebra::DMatrix;
use clusterfold_framework::plugin::{BuiltinModel, ModelSpec};
use clusterfold_framework::symmetry::{GroupFactor, SymmetryGroup};

/// What `clusterfold inspect` says about this model.
pub const DESCRIPTION: &str = "Mean-coupled FitzHugh-Nagumo units: \
     du_k/dt = u_k - u_k^3/3 - v_k + I + K(<u> - u_k), dv_k/dt = eps(u_k + a - b v_k). \
     State: (u_k, v_k) per unit; symmetry S_N; needs `units`.";

/// Index of `eps` in the parameter slice.
pub const EPS: usize = 0;
/// Index of `a` in the parameter slice.
pub const A: usize = 1;
/// Index of `b` in the parameter slice.
pub const B: usize = 2;
/// Index of the applied current `I` in the parameter slice.
pub const CURRENT: usize = 3;
/// Index of the coupling strength `K` in the parameter slice.
pub const COUPLING: usize = 4;

/// The declared parameters, in slice order (eps, a, b, I, K).
pub fn parameter_specs() -> Vec<ParameterSpec> {
    vec![
        ParameterSpec::new(
            "eps",
            0.08,
            "time-scale separation of the recovery variable v",
        ),
        ParameterSpec::new(
            "a",
            0.7,
            "offset a of the recovery nullcline u + a - b v = 0",
        ),
        ParameterSpec::new(
            "b",
            0.8,
            "slope b of the recovery nullcline u + a - b v = 0",
        ),
        ParameterSpec::new("I", 0.5, "applied current I"),
        ParameterSpec::new("K", 0.1, "coupling strength K of u_k to the mean <u>"),
    ]
}

/// An ensemble of N mean-coupled FitzHugh-Nagumo units.
#[derive(Debug, Clone)]
pub struct FitzHughNagumo {
    info: ModelInfo,
    parameters: Vec<ParameterSpec>,
    symmetry: SymmetryGroup,
}

impl FitzHughNagumo {
    /// The ensemble of `units` units (`units >= 1`).
    pub fn new(units: usize) -> Self {
        assert!(
            units >= 1,
            "a FitzHugh-Nagumo ensemble needs at least one unit"
        );
        Self {
            info: ModelInfo {
                name: "fitzhugh-nagumo".into(),
                version: env!("CARGO_PKG_VERSION").into(),
                description: DESCRIPTION.into(),
            },
            parameters: parameter_specs(),
            symmetry: SymmetryGroup::new(
                StateLayout::real_units(units, &["u", "v"]),
                vec![GroupFactor::SymmetricGroup],
            ),
        }
    }

    /// Number of units N.
    pub fn units(&self) -> usize {
        self.symmetry.layout().units
    }
}

/// sum_k u_k over the units of the block `x`.
#[inline]
fn sum_u(x: &[f64]) -> f64 {
    x.chunks_exact(2).map(|unit| unit[0]).sum()
}

/// (du_k, dv_k) for every unit of the block `x`, given the mean <u>.
#[inline]
fn update(x: &[f64], p: &[f64], mean: f64, dx: &mut [f64]) {
    let (eps, a, b, current, coupling) = (p[EPS], p[A], p[B], p[CURRENT], p[COUPLING]);
    for (unit, d) in x.chunks_exact(2).zip(dx.chunks_exact_mut(2)) {
        let (u, v) = (unit[0], unit[1]);
        d[0] = u - u * u * u / 3.0 - v + current + coupling * (mean - u);
        d[1] = eps * (u + a - b * v);
    }
}

impl VectorField for FitzHughNagumo {
    fn dimension(&self) -> usize {
        2 * self.units()
    }

    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }

    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        let mean = sum_u(x) / self.units() as f64;
        update(x, p, mean, dx);
        Ok(())
    }

    /// The u-rows couple to every u through K/N; otherwise J is block diagonal with blocks
    /// `[[1 - u_k^2 - K, -1], [eps, -eps b]]`.
    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jacobian: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let n = self.units();
        let (eps, b, coupling) = (p[EPS], p[B], p[COUPLING]);
        let share = coupling / n as f64;
        jacobian.fill(0.0);
        for k in 0..n {
            for l in 0..n {
                jacobian[(2 * k, 2 * l)] = share;
            }
            let u = x[2 * k];
            jacobian[(2 * k, 2 * k)] += 1.0 - u * u - coupling;
            jacobian[(2 * k, 2 * k + 1)] = -1.0;
            jacobian[(2 * k + 1, 2 * k)] = eps;
            jacobian[(2 * k + 1, 2 * k + 1)] = -eps * b;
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

/// phi(u, v) = u: the units couple through the mean <u> alone.
impl MeanField for FitzHughNagumo {
    fn unit_dimension(&self) -> usize {
        2
    }

    fn coupling_dimension(&self) -> usize {
        1
    }

    fn add_coupling(&self, x: &[f64], sum: &mut [f64]) -> Result<(), FieldError> {
        sum[0] += sum_u(x);
        Ok(())
    }

    fn eval_units(
        &self,
        x: &[f64],
        mean: &[f64],
        p: &[f64],
        dx: &mut [f64],
    ) -> Result<(), FieldError> {
        update(x, p, mean[0], dx);
        Ok(())
    }
}

impl Model for FitzHughNagumo {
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

/// `[model] units = N`, no options: the model the config asks for.
fn create(spec: &ModelSpec) -> Result<Box<dyn Model>, ModelError> {
    spec.reject_options_except(&[])?;
    Ok(Box::new(FitzHughNagumo::new(spec.required_units()?)))
}

/// The plugin's factory: name `fitzhugh-nagumo`, this crate's version, the parameters and the
/// constructor. `export_plugin!` below turns it into the library's C ABI table.
pub fn factory() -> BuiltinModel {
    BuiltinModel {
        name: "fitzhugh-nagumo",
        version: env!("CARGO_PKG_VERSION"),
        description: DESCRIPTION,
        parameters: parameter_specs,
        create,
    }
}

clusterfold_framework::export_plugin!(factory());

#[cfg(test)]
mod tests {
    use super::*;
    use clusterfold_framework::model::finite_difference::jacobian_mismatch;
    use clusterfold_framework::model::Parameters;
    use clusterfold_framework::random::Random;
    use clusterfold_framework::symmetry::check_equivariance;

    fn random_state(n: usize, scale: f64, rng: &mut Random) -> Vec<f64> {
        (0..n).map(|_| rng.uniform_in(-scale, scale)).collect()
    }

    /// The defaults, and a point away from them with every parameter moved.
    fn parameter_points(model: &FitzHughNagumo) -> Vec<Parameters> {
        let defaults = Parameters::defaults(model.parameters());
        let moved = defaults
            .clone()
            .with("eps", 0.2)
            .and_then(|p| p.with("a", -0.3))
            .and_then(|p| p.with("b", 1.7))
            .and_then(|p| p.with("I", -0.4))
            .and_then(|p| p.with("K", 2.5))
            .unwrap();
        vec![defaults, moved]
    }

    #[test]
    fn analytic_jacobian_matches_finite_differences() {
        let model = FitzHughNagumo::new(6);
        let mut rng = Random::seeded(11);
        for p in parameter_points(&model) {
            for _ in 0..20 {
                let x = random_state(12, 2.5, &mut rng);
                let mismatch = jacobian_mismatch(&model, &x, p.values()).unwrap();
                assert!(mismatch < 1e-8, "mismatch {mismatch:e} at {x:?}");
            }
        }
    }

    #[test]
    fn jacobian_overwrites_every_entry() {
        let model = FitzHughNagumo::new(4);
        let p = Parameters::defaults(model.parameters());
        let x = random_state(8, 1.5, &mut Random::seeded(2));
        let mut clean = DMatrix::zeros(8, 8);
        let mut dirty = DMatrix::from_element(8, 8, f64::NAN);
        model.jacobian(&x, p.values(), &mut clean).unwrap();
        model.jacobian(&x, p.values(), &mut dirty).unwrap();
        assert_eq!(clean, dirty);
    }

    #[test]
    fn equivariant_under_permutations_of_the_units() {
        let model = FitzHughNagumo::new(9);
        assert_eq!(model.symmetry().factors(), &[GroupFactor::SymmetricGroup]);
        assert!(!model.symmetry().has_phase_rotation());
        let mut rng = Random::seeded(5);
        for p in parameter_points(&model) {
            let worst = check_equivariance(&model, p.values(), 64, 2.0, &mut rng).unwrap();
            assert!(worst.relative_error < 1e-13, "{worst:?}");
        }
    }

    #[test]
    fn eval_equals_the_mean_field_evaluation_bit_for_bit() {
        let model = FitzHughNagumo::new(10);
        let p = Parameters::defaults(model.parameters());
        let x = random_state(20, 2.0, &mut Random::seeded(8));
        let mut full = vec![0.0; 20];
        model.eval(&x, p.values(), &mut full).unwrap();
        let mut sum = [0.0];
        model.add_coupling(&x[..8], &mut sum).unwrap();
        model.add_coupling(&x[8..], &mut sum).unwrap();
        let mean = [sum[0] / 10.0];
        let mut blocks = vec![0.0; 20];
        model
            .eval_units(&x[..8], &mean, p.values(), &mut blocks[..8])
            .unwrap();
        model
            .eval_units(&x[8..], &mean, p.values(), &mut blocks[8..])
            .unwrap();
        for (a, b) in full.iter().zip(&blocks) {
            assert!(
                (a - b).abs() <= 1e-15 * a.abs().max(1.0),
                "{full:?} {blocks:?}"
            );
        }
    }

    #[test]
    fn weighted_units_reproduce_a_cluster_state() {
        let sizes = [4, 2, 1];
        let units: usize = sizes.iter().sum();
        let model = FitzHughNagumo::new(units);
        let mut rng = Random::seeded(21);
        for p in parameter_points(&model) {
            let clusters: Vec<[f64; 2]> = sizes
                .iter()
                .map(|_| [rng.uniform_in(-2.0, 2.0), rng.uniform_in(-1.0, 1.0)])
                .collect();
            let full: Vec<f64> = sizes
                .iter()
                .zip(&clusters)
                .flat_map(|(&n, y)| std::iter::repeat_n(*y, n).flatten())
                .collect();
            let mut field = vec![0.0; 2 * units];
            model.eval(&full, p.values(), &mut field).unwrap();

            let weights: Vec<f64> = sizes.iter().map(|&n| n as f64 / units as f64).collect();
            let reduced: Vec<f64> = clusters.iter().flatten().copied().collect();
            let mut dy = vec![0.0; reduced.len()];
            model
                .eval_weighted(&weights, &reduced, p.values(), &mut dy)
                .unwrap();

            let mut first = 0;
            for (j, &n) in sizes.iter().enumerate() {
                for c in 0..2 {
                    let (a, b) = (dy[2 * j + c], field[2 * first + c]);
                    assert!((a - b).abs() < 1e-14, "cluster {j}: {a} vs {b}");
                }
                first += n;
            }
        }
    }

    #[test]
    fn a_single_unit_is_the_classic_fitzhugh_nagumo_oscillator() {
        let model = FitzHughNagumo::new(1);
        let p = Parameters::defaults(model.parameters());
        let mut dx = [0.0; 2];
        model.eval(&[1.5, -0.25], p.values(), &mut dx).unwrap();
        // The coupling vanishes for one unit: <u> = u.
        let expected = [
            1.5 - 1.5_f64.powi(3) / 3.0 + 0.25 + 0.5,
            0.08 * (1.5 + 0.7 + 0.8 * 0.25),
        ];
        for (a, b) in dx.iter().zip(expected) {
            assert!((a - b).abs() < 1e-15, "{dx:?} vs {expected:?}");
        }
    }

    #[test]
    fn the_factory_needs_units_and_takes_no_options() {
        let plugin = factory();
        let three = ModelSpec {
            units: Some(3),
            ..ModelSpec::default()
        };
        let model = (plugin.create)(&three).unwrap();
        assert_eq!(model.dimension(), 6);
        assert_eq!(model.info().name, "fitzhugh-nagumo");
        assert!(model.has_analytic_jacobian());
        assert_eq!(model.mean_field().map(|m| m.coupling_dimension()), Some(1));

        let missing = (plugin.create)(&ModelSpec::default()).err().unwrap();
        assert!(
            matches!(&missing, ModelError::InvalidOption { key, .. } if key == "units"),
            "{missing}"
        );
        let mut with_option = three.clone();
        with_option.options = "coupling = 1.0".parse().unwrap();
        let unknown = (plugin.create)(&with_option).err().unwrap();
        assert_eq!(
            unknown.to_string(),
            "model option `options.coupling`: this model takes no options"
        );
    }
}
