//! One conformance check for every model, built in or loaded: equivariance under random group
//! elements, derivatives against finite differences, the weighted (cluster) evaluation of a
//! mean-field model against its full evaluation, its named states solving, and bit-identity
//! between two builds.
//!
//! ```text
//! let report = Conformance::default().check(&model, &p)?;   // fails with the check's name
//! ```

use nalgebra::DMatrix;

use crate::equilibria::{ClusterState, EquilibriumError, Newton};
use crate::linalg::{max_difference, max_norm};
use crate::model::{finite_difference, FieldError, Model, ModelError, VectorField};
use crate::random::Random;
use crate::symmetry::check_equivariance;

/// Options of the conformance check, with tolerances that a correct model meets by orders of
/// magnitude and an error of the model (a wrong sign, a missing term) misses by as many.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conformance {
    /// Random states (and group elements) per check.
    pub samples: usize,
    /// States have components uniform in [-scale, scale].
    pub scale: f64,
    /// The seed of the random states.
    pub seed: u64,
    /// Largest |f(g x) - g f(x)| / max(1, |f(x)|).
    pub equivariance_tolerance: f64,
    /// Largest relative mismatch of an analytic derivative against central differences
    /// (their truncation error is about eps^(2/3) ~ 4e-11 times the third derivative).
    pub derivative_tolerance: f64,
    /// Dense Jacobians are compared only up to this dimension.
    pub dense_limit: usize,
}

impl Default for Conformance {
    /// 20 samples of scale 1, seed 1; tolerances 1e-12 and 1e-6; dense check up to n = 400.
    fn default() -> Self {
        Self {
            samples: 20,
            scale: 1.0,
            seed: 1,
            equivariance_tolerance: 1e-12,
            derivative_tolerance: 1e-6,
            dense_limit: 400,
        }
    }
}

/// What the checks measured.
#[derive(Debug, Clone, PartialEq)]
pub struct ConformanceReport {
    /// The worst equivariance error.
    pub equivariance: f64,
    /// The worst relative error of J(x)v (analytic or the default) against central differences.
    pub jacobian_vector_product: f64,
    /// The worst relative error of the analytic dense Jacobian, when the model has one and its
    /// dimension is within the dense limit.
    pub jacobian: Option<f64>,
    /// For a mean-field model, the worst relative difference between its weighted evaluation
    /// with every unit its own cluster of weight 1/N and the full field, and between the
    /// weighted Jacobian and the full one (within the dense limit).
    pub mean_field: Option<(f64, Option<f64>)>,
    /// For a semilinear field, the worst relative difference between f(x) and its split
    /// F^-1 Lambda F x + N(x), of the round trip F^-1 F x against x, and of the field's
    /// nonlinear transform against F N(F^-1 c) taken step by step.
    pub semilinear: Option<f64>,
    /// The named states that exist at the parameters and solved from the model's guess.
    pub named_states_solved: Vec<String>,
}

/// A check the model failed, with the number measured.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConformanceFailure {
    /// f(g x) != g f(x).
    #[error("model `{model}` is not equivariant under its declared group: error {error:e} (tolerance {tolerance:e})")]
    Equivariance {
        /// The model's name.
        model: String,
        /// The worst relative error.
        error: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// An analytic derivative disagrees with finite differences.
    #[error("model `{model}`: {derivative} differs from finite differences by {error:e} (tolerance {tolerance:e})")]
    Derivative {
        /// The model's name.
        model: String,
        /// `"J(x)v"` or `"the Jacobian"`.
        derivative: &'static str,
        /// The worst relative error.
        error: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// The semilinear split does not add up to the field.
    #[error("model `{model}`: {what} differs by {error:e} (tolerance {tolerance:e})")]
    Semilinear {
        /// The model's name.
        model: String,
        /// Which identity failed.
        what: &'static str,
        /// The worst relative difference.
        error: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// Two builds of one model gave different bits.
    #[error(
        "the two builds differ at sample {sample}, component {component}: {first} vs {second}"
    )]
    NotBitIdentical {
        /// The sample.
        sample: usize,
        /// The component.
        component: usize,
        /// The first build's value.
        first: f64,
        /// The second build's value.
        second: f64,
    },
    /// The weighted evaluation of a mean-field model disagrees with the full one.
    #[error("model `{model}`: the weighted {what} with one cluster per unit differs from the full one by {error:e} (tolerance {tolerance:e})")]
    MeanField {
        /// The model's name.
        model: String,
        /// `"field"` or `"Jacobian"`.
        what: &'static str,
        /// The worst relative difference.
        error: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// A named state's guess does not lead Newton to a solution, or the model cannot give it.
    #[error("model `{model}`: named state `{name}`: {source}")]
    NamedState {
        /// The model's name.
        model: String,
        /// The state's name.
        name: String,
        /// What failed.
        source: Box<EquilibriumError>,
    },
    /// The model could not be evaluated.
    #[error(transparent)]
    Field(#[from] FieldError),
}

impl Conformance {
    /// Runs every check on `model` at parameters `p`. Named states that do not exist at `p`
    /// are left out (the report lists those that were solved).
    pub fn check(
        &self,
        model: &dyn Model,
        p: &[f64],
    ) -> Result<ConformanceReport, ConformanceFailure> {
        let name = || model.info().name.clone();
        let mut rng = Random::seeded(self.seed);
        let equivariance =
            check_equivariance(model, p, self.samples, self.scale, &mut rng)?.relative_error;
        if equivariance.is_nan() || equivariance > self.equivariance_tolerance {
            return Err(ConformanceFailure::Equivariance {
                model: name(),
                error: equivariance,
                tolerance: self.equivariance_tolerance,
            });
        }
        let n = model.dimension();
        let mut jacobian_vector_product: f64 = 0.0;
        let (mut product, mut reference) = (vec![0.0; n], vec![0.0; n]);
        for _ in 0..self.samples {
            let x = self.random_state(n, &mut rng);
            let v = self.random_state(n, &mut rng);
            model.jacobian_vector_product(&x, p, &v, &mut product)?;
            finite_difference::jacobian_vector_product(model, &x, p, &v, &mut reference)?;
            let error = max_difference(&product, &reference) / max_norm(&reference).max(1.0);
            // NaN stays NaN (f64::max would drop it) and fails the check below.
            jacobian_vector_product = if error.is_nan() {
                f64::NAN
            } else {
                jacobian_vector_product.max(error)
            };
        }
        if jacobian_vector_product.is_nan() || jacobian_vector_product > self.derivative_tolerance {
            return Err(ConformanceFailure::Derivative {
                model: name(),
                derivative: "J(x)v",
                error: jacobian_vector_product,
                tolerance: self.derivative_tolerance,
            });
        }
        let jacobian = if model.has_analytic_jacobian() && n <= self.dense_limit {
            let mut worst: f64 = 0.0;
            for _ in 0..self.samples.min(5) {
                let x = self.random_state(n, &mut rng);
                worst = worst.max(finite_difference::jacobian_mismatch(model, &x, p)?);
            }
            if worst.is_nan() || worst > self.derivative_tolerance {
                return Err(ConformanceFailure::Derivative {
                    model: name(),
                    derivative: "the Jacobian",
                    error: worst,
                    tolerance: self.derivative_tolerance,
                });
            }
            Some(worst)
        } else {
            None
        };
        let mean_field = self.check_mean_field(model, p, &mut rng)?;
        let semilinear = self.check_semilinear(model, p, &mut rng)?;
        let named_states_solved = Self::check_named_states(model, p)?;
        Ok(ConformanceReport {
            equivariance,
            jacobian_vector_product,
            jacobian,
            mean_field,
            semilinear,
            named_states_solved,
        })
    }

    /// The weighted evaluation with N clusters of one unit, weight 1/N each, is the full field
    /// (and its weighted Jacobian the full Jacobian).
    fn check_mean_field(
        &self,
        model: &dyn Model,
        p: &[f64],
        rng: &mut Random,
    ) -> Result<Option<(f64, Option<f64>)>, ConformanceFailure> {
        let Some(mean_field) = model.mean_field() else {
            return Ok(None);
        };
        let name = || model.info().name.clone();
        let n = model.dimension();
        let units = model.layout().units;
        let weights = vec![1.0 / units as f64; units];
        let (mut weighted, mut full) = (vec![0.0; n], vec![0.0; n]);
        let mut field_error: f64 = 0.0;
        let mut jacobian_error: Option<f64> = None;
        for sample in 0..self.samples {
            let x = self.random_state(n, rng);
            mean_field.eval_weighted(&weights, &x, p, &mut weighted)?;
            model.eval(&x, p, &mut full)?;
            let error = max_difference(&weighted, &full) / max_norm(&full).max(1.0);
            field_error = if error.is_nan() {
                f64::NAN
            } else {
                field_error.max(error)
            };
            if n <= self.dense_limit && sample < 5 {
                let (mut a, mut b) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
                mean_field.jacobian_weighted(&weights, &x, p, &mut a)?;
                model.jacobian(&x, p, &mut b)?;
                let error =
                    max_difference(a.as_slice(), b.as_slice()) / max_norm(b.as_slice()).max(1.0);
                let worst = jacobian_error.unwrap_or(0.0);
                jacobian_error = Some(if error.is_nan() {
                    f64::NAN
                } else {
                    worst.max(error)
                });
            }
        }
        // The weighted sum of the coupling and the plain mean round differently: a few ulps.
        if field_error.is_nan() || field_error > self.equivariance_tolerance {
            return Err(ConformanceFailure::MeanField {
                model: name(),
                what: "field",
                error: field_error,
                tolerance: self.equivariance_tolerance,
            });
        }
        // Either Jacobian may come from finite differences.
        if let Some(error) = jacobian_error.filter(|e| e.is_nan() || *e > self.derivative_tolerance)
        {
            return Err(ConformanceFailure::MeanField {
                model: name(),
                what: "Jacobian",
                error,
                tolerance: self.derivative_tolerance,
            });
        }
        Ok(Some((field_error, jacobian_error)))
    }

    /// A semilinear field's split adds up to the field, f(x) = F^-1 Lambda F x + N(x), its
    /// transforms invert each other, and its nonlinear transform (which a field may fuse) is
    /// F N(F^-1 c).
    fn check_semilinear(
        &self,
        model: &dyn Model,
        p: &[f64],
        rng: &mut Random,
    ) -> Result<Option<f64>, ConformanceFailure> {
        let Some(split) = model.semilinear() else {
            return Ok(None);
        };
        let n = model.dimension();
        let m = split.spectral_size();
        if 2 * m != n {
            return Err(ConformanceFailure::Semilinear {
                model: model.info().name.clone(),
                what: "twice the spectral size and the dimension",
                error: (2 * m) as f64 - n as f64,
                tolerance: 0.0,
            });
        }
        let zero = nalgebra::Complex::new(0.0, 0.0);
        let (mut lambda, mut spectrum) = (vec![zero; m], vec![zero; m]);
        split.linear_diagonal(p, &mut lambda)?;
        let (mut full, mut linear, mut nonlinear) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut split_error, mut round_trip, mut fused): (f64, f64, f64) = (0.0, 0.0, 0.0);
        let (mut grid, mut values) = (vec![0.0; n], vec![0.0; n]);
        let (mut scratch, mut kept) = (vec![0.0; n], vec![0.0; n]);
        let (mut coefficients, mut stepwise) = (vec![zero; m], vec![zero; m]);
        let mut fused_out = vec![zero; m];
        for _ in 0..self.samples {
            let x = self.random_state(n, rng);
            model.eval(&x, p, &mut full)?;
            split.forward_transform(&x, &mut spectrum)?;
            split.inverse_transform(&mut spectrum.clone(), &mut linear)?;
            round_trip = round_trip.max(max_difference(&linear, &x) / max_norm(&x).max(1.0));
            for (c, l) in spectrum.iter_mut().zip(&lambda) {
                *c *= l;
            }
            split.inverse_transform(&mut spectrum, &mut linear)?;
            split.nonlinear(&x, p, &mut nonlinear)?;
            // The exponential integrator's F N(F^-1 c), however the field computes it (and the
            // state F^-1 c it keeps on the way), against the steps taken one by one.
            split.forward_transform(&x, &mut coefficients)?;
            split.inverse_transform(&mut coefficients.clone(), &mut grid)?;
            split.nonlinear(&grid, p, &mut values)?;
            split.forward_transform(&values, &mut stepwise)?;
            split.nonlinear_transform(
                &coefficients,
                p,
                &mut fused_out,
                &mut scratch,
                &mut values,
            )?;
            let reference = interleaved(&stepwise);
            let relative = |out: &[nalgebra::Complex<f64>]| {
                max_difference(&interleaved(out), &reference) / max_norm(&reference).max(1.0)
            };
            let mut error = relative(&fused_out);
            split.nonlinear_transform_keeping_state(
                &coefficients,
                p,
                &mut fused_out,
                &mut kept,
                &mut values,
            )?;
            for e in [
                relative(&fused_out),
                max_difference(&kept, &grid) / max_norm(&grid).max(1.0),
            ] {
                error = if e.is_nan() { e } else { error.max(e) };
            }
            fused = if error.is_nan() || fused.is_nan() {
                f64::NAN
            } else {
                fused.max(error)
            };
            for (l, q) in linear.iter_mut().zip(&nonlinear) {
                *l += q;
            }
            let error = max_difference(&linear, &full) / max_norm(&full).max(1.0);
            split_error = if error.is_nan() {
                f64::NAN
            } else {
                split_error.max(error)
            };
        }
        for (what, error) in [
            ("the split F^-1 Lambda F x + N(x) from f(x)", split_error),
            ("the round trip F^-1 F x from x", round_trip),
            (
                "the nonlinear transform F N(F^-1 c), or the state it keeps, from the steps one by one",
                fused,
            ),
        ] {
            if error.is_nan() || error > self.equivariance_tolerance {
                return Err(ConformanceFailure::Semilinear {
                    model: model.info().name.clone(),
                    what,
                    error,
                    tolerance: self.equivariance_tolerance,
                });
            }
        }
        Ok(Some(split_error.max(round_trip).max(fused)))
    }

    /// Every named state that exists at `p` solves by Newton from the model's guess.
    fn check_named_states(model: &dyn Model, p: &[f64]) -> Result<Vec<String>, ConformanceFailure> {
        let mut solved = Vec::new();
        for (name, _) in model.named_states() {
            let failure = |source: EquilibriumError| ConformanceFailure::NamedState {
                model: model.info().name.clone(),
                name: name.clone(),
                source: Box::new(source),
            };
            let guess = match model.named_state(&name, p) {
                Ok(guess) => guess,
                Err(ModelError::StateDoesNotExist { .. }) => continue,
                Err(e) => return Err(failure(e.into())),
            };
            ClusterState::solve(
                model,
                guess.partition,
                &guess.clusters,
                guess.frequency,
                p,
                &Newton::default(),
            )
            .map_err(failure)?;
            solved.push(name);
        }
        Ok(solved)
    }

    /// Checks that two builds of one field (statically linked and loaded from a library, say)
    /// give bit-identical values, Jacobian-vector products and (up to the dense limit)
    /// Jacobians at random states.
    pub fn check_bit_identical<A, B>(
        &self,
        first: &A,
        second: &B,
        p: &[f64],
    ) -> Result<(), ConformanceFailure>
    where
        A: VectorField + ?Sized,
        B: VectorField + ?Sized,
    {
        let n = first.dimension();
        let mut rng = Random::seeded(self.seed);
        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
        let compare = |sample: usize, a: &[f64], b: &[f64]| -> Result<(), ConformanceFailure> {
            match a
                .iter()
                .zip(b)
                .position(|(x, y)| x.to_bits() != y.to_bits())
            {
                Some(component) => Err(ConformanceFailure::NotBitIdentical {
                    sample,
                    component,
                    first: a[component],
                    second: b[component],
                }),
                None => Ok(()),
            }
        };
        for sample in 0..self.samples {
            let x = self.random_state(n, &mut rng);
            let v = self.random_state(n, &mut rng);
            first.eval(&x, p, &mut a)?;
            second.eval(&x, p, &mut b)?;
            compare(sample, &a, &b)?;
            first.jacobian_vector_product(&x, p, &v, &mut a)?;
            second.jacobian_vector_product(&x, p, &v, &mut b)?;
            compare(sample, &a, &b)?;
            if n <= self.dense_limit {
                let (mut ja, mut jb) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
                first.jacobian(&x, p, &mut ja)?;
                second.jacobian(&x, p, &mut jb)?;
                compare(sample, ja.as_slice(), jb.as_slice())?;
            }
        }
        Ok(())
    }

    fn random_state(&self, n: usize, rng: &mut Random) -> Vec<f64> {
        (0..n)
            .map(|_| rng.uniform_in(-self.scale, self.scale))
            .collect()
    }
}

/// (re, im) of every value, in order.
fn interleaved(values: &[nalgebra::Complex<f64>]) -> Vec<f64> {
    values.iter().flat_map(|z| [z.re, z.im]).collect()
}
