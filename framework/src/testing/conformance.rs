//! One conformance check for every model, built in or loaded: equivariance under random group
//! elements, derivatives against finite differences, and bit-identity between two builds.
//!
//! ```text
//! let report = Conformance::default().check(&model, &p)?;   // fails with the check's name
//! ```

use nalgebra::DMatrix;

use crate::linalg::{max_difference, max_norm};
use crate::model::{finite_difference, FieldError, Model, VectorField};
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
    /// The model could not be evaluated.
    #[error(transparent)]
    Field(#[from] FieldError),
}

impl Conformance {
    /// Runs every check on `model` at parameters `p`.
    pub fn check<M: Model + ?Sized>(
        &self,
        model: &M,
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
        Ok(ConformanceReport {
            equivariance,
            jacobian_vector_product,
            jacobian,
        })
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
