//! Lyapunov exponents along a trajectory by the QR method (Benettin et al.).
//!
//! A [`TangentFlow`] carries the state and k tangent vectors; after every `interval` of
//! integration the tangent vectors are orthonormalised (modified Gram-Schmidt, V = Q R) and
//! replaced by Q, and ln R_ii accumulates. After a `transient` the estimates are
//!
//! ```text
//! lambda_i(t) = (sum of ln R_ii after the transient) / (t - transient),
//! ```
//!
//! the k largest exponents in decreasing order (for vectors started in general position).
//! The run is cut into `batches` equal parts; the standard error of each exponent is the
//! standard deviation of its per-batch averages over sqrt(batches), an honest measure for a
//! chaotic trajectory whose increments are correlated over less than a batch.

use std::ops::ControlFlow;

use super::tangent::TangentFlow;
use crate::integrate::{solve, IntegrationError, Integrator, Sampling};
use crate::random::Random;

/// Options of the QR method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lyapunov {
    /// Time between two orthonormalisations.
    pub interval: f64,
    /// Time integrated (and orthonormalised) before the averaging starts.
    pub transient: f64,
    /// Averaging time after the transient.
    pub duration: f64,
    /// Number of batches for the standard errors (at least 2).
    pub batches: usize,
    /// Seed of the random initial tangent vectors.
    pub seed: u64,
}

impl Default for Lyapunov {
    /// interval 1, transient 100, duration 1000, 10 batches, seed 0.
    fn default() -> Self {
        Self {
            interval: 1.0,
            transient: 100.0,
            duration: 1000.0,
            batches: 10,
            seed: 0,
        }
    }
}

/// The running estimate after one interval.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// The time reached.
    pub time: f64,
    /// The exponents averaged from the end of the transient to `time`.
    pub exponents: Vec<f64>,
}

/// The result of the QR method.
#[derive(Debug, Clone, PartialEq)]
pub struct LyapunovSpectrum {
    /// The exponents, largest first (the order the QR method produces them in).
    pub exponents: Vec<f64>,
    /// The standard error of each (batch means; `NaN` with fewer than two finished batches).
    pub standard_errors: Vec<f64>,
    /// The running estimates after each interval past the transient.
    pub history: Vec<Estimate>,
    /// The base state at the end.
    pub final_state: Vec<f64>,
    /// The time reached (less than transient + duration when stopped early).
    pub time: f64,
    /// True when stopped before the end.
    pub interrupted: bool,
}

/// Why the QR method could not run.
#[derive(Debug, thiserror::Error)]
pub enum LyapunovError {
    /// An option out of range.
    #[error("`{name}` = {value} {reason}")]
    Option {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// The start state does not fit the flow.
    #[error("the start state has {found} components, the flow's base state {expected}")]
    StartLength {
        /// The base dimension.
        expected: usize,
        /// The start's length.
        found: usize,
    },
    /// More tangent vectors than directions.
    #[error("{vectors} tangent vectors in {dimension} dimensions: at most one per direction")]
    TooManyVectors {
        /// Vectors asked for.
        vectors: usize,
        /// Tangent dimension.
        dimension: usize,
    },
    /// The integration failed.
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    /// The tangent vectors collapsed (a zero or non-finite norm at an orthonormalisation).
    #[error("tangent vector {vector} collapsed at t = {time} (norm {norm})")]
    Collapsed {
        /// Which vector.
        vector: usize,
        /// When.
        time: f64,
        /// Its norm.
        norm: f64,
    },
}

impl Lyapunov {
    /// Checks the options.
    pub fn validate(&self) -> Result<(), LyapunovError> {
        for (name, value) in [("interval", self.interval), ("duration", self.duration)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(LyapunovError::Option {
                    name,
                    value,
                    reason: "must be a positive finite number",
                });
            }
        }
        if !(self.transient.is_finite() && self.transient >= 0.0) {
            return Err(LyapunovError::Option {
                name: "transient",
                value: self.transient,
                reason: "must be a finite number >= 0",
            });
        }
        if self.batches < 2 {
            return Err(LyapunovError::Option {
                name: "batches",
                value: self.batches as f64,
                reason: "must be at least 2",
            });
        }
        if self.duration < self.batches as f64 * self.interval {
            return Err(LyapunovError::Option {
                name: "duration",
                value: self.duration,
                reason: "must hold at least one interval per batch",
            });
        }
        Ok(())
    }

    /// The exponents of `flow` from the base state `x0`, integrated with `integrator`.
    /// `on_interval` sees the time after every interval; `Break` stops early, keeping the
    /// estimates so far.
    pub fn spectrum(
        &self,
        flow: &dyn TangentFlow,
        p: &[f64],
        x0: &[f64],
        integrator: &dyn Integrator,
        on_interval: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<LyapunovSpectrum, LyapunovError> {
        self.validate()?;
        let (n, m, k) = (
            flow.base_dimension(),
            flow.tangent_dimension(),
            flow.vectors(),
        );
        if x0.len() != n {
            return Err(LyapunovError::StartLength {
                expected: n,
                found: x0.len(),
            });
        }
        if k > m {
            return Err(LyapunovError::TooManyVectors {
                vectors: k,
                dimension: m,
            });
        }
        // The state, then k random tangent vectors made orthonormal.
        let mut z = x0.to_vec();
        let mut random = Random::seeded(self.seed);
        z.extend((0..k * m).map(|_| random.normal()));
        let start = 0.0;
        orthonormalise(&mut z[n..], m, start)?;

        let intervals_in = |span: f64| (span / self.interval).round().max(1.0) as usize;
        let transient = if self.transient > 0.0 {
            intervals_in(self.transient)
        } else {
            0
        };
        let averaging = intervals_in(self.duration);
        let per_batch = averaging / self.batches;
        let mut sums = vec![0.0; k];
        let mut batch_sums = vec![0.0; k];
        let mut batch_means: Vec<Vec<f64>> = Vec::new();
        let mut history = Vec::new();
        let mut time = 0.0;
        let mut interrupted = false;
        let mut averaged = 0usize;
        for interval in 0..transient + averaging {
            let t0 = interval as f64 * self.interval;
            let t1 = (interval + 1) as f64 * self.interval;
            let solution = solve(flow, p, integrator, t0, t1, &z, &Sampling::Final, &mut ())?;
            z = solution.state;
            time = t1;
            let logs = orthonormalise(&mut z[n..], m, t1)?;
            if interval >= transient {
                averaged += 1;
                for i in 0..k {
                    sums[i] += logs[i];
                    batch_sums[i] += logs[i];
                }
                let span = averaged as f64 * self.interval;
                history.push(Estimate {
                    time,
                    exponents: sums.iter().map(|s| s / span).collect(),
                });
                if per_batch > 0 && averaged.is_multiple_of(per_batch) {
                    let batch_span = per_batch as f64 * self.interval;
                    batch_means.push(batch_sums.iter().map(|s| s / batch_span).collect());
                    batch_sums.fill(0.0);
                }
            }
            if on_interval(time).is_break() {
                interrupted = interval + 1 < transient + averaging;
                break;
            }
        }
        let span = averaged as f64 * self.interval;
        let exponents = if averaged > 0 {
            sums.iter().map(|s| s / span).collect()
        } else {
            vec![f64::NAN; k]
        };
        let standard_errors = (0..k)
            .map(|i| standard_error(batch_means.iter().map(|b| b[i])))
            .collect();
        Ok(LyapunovSpectrum {
            exponents,
            standard_errors,
            history,
            final_state: z[..n].to_vec(),
            time,
            interrupted,
        })
    }
}

/// The standard error of the mean of `values` (NaN for fewer than two).
fn standard_error(values: impl Iterator<Item = f64> + Clone) -> f64 {
    let count = values.clone().count();
    if count < 2 {
        return f64::NAN;
    }
    let mean = values.clone().sum::<f64>() / count as f64;
    let variance = values.map(|v| (v - mean).powi(2)).sum::<f64>() / (count - 1) as f64;
    (variance / count as f64).sqrt()
}

/// Modified Gram-Schmidt on the consecutive vectors of length `m` in `vectors`, in place;
/// returns ln R_ii of each.
fn orthonormalise(vectors: &mut [f64], m: usize, time: f64) -> Result<Vec<f64>, LyapunovError> {
    let k = vectors.len() / m;
    let mut logs = Vec::with_capacity(k);
    for i in 0..k {
        let (done, rest) = vectors.split_at_mut(i * m);
        let v = &mut rest[..m];
        for q in done.chunks_exact(m) {
            let projection: f64 = q.iter().zip(v.iter()).map(|(a, b)| a * b).sum();
            for (vi, qi) in v.iter_mut().zip(q) {
                *vi -= projection * qi;
            }
        }
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(LyapunovError::Collapsed {
                vector: i,
                time,
                norm,
            });
        }
        for vi in v.iter_mut() {
            *vi /= norm;
        }
        logs.push(norm.ln());
    }
    Ok(logs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gram_schmidt_gives_the_r_diagonal_and_orthonormal_vectors() {
        // Columns (3, 4) and (1, 0): R_11 = 5, then (1, 0) - 3/5 (3/5, 4/5) = (16/25, -12/25),
        // R_22 = 4/5.
        let mut v = vec![3.0, 4.0, 1.0, 0.0];
        let logs = orthonormalise(&mut v, 2, 0.0).unwrap();
        assert!((logs[0] - 5f64.ln()).abs() < 1e-15);
        assert!((logs[1] - 0.8f64.ln()).abs() < 1e-15);
        assert!((v[0] * v[2] + v[1] * v[3]).abs() < 1e-15);
        assert!((v[2] - 0.8).abs() < 1e-15 && (v[3] + 0.6).abs() < 1e-15);
        let mut parallel = vec![1.0, 2.0, 2.0, 4.0];
        assert!(matches!(
            orthonormalise(&mut parallel, 2, 3.0),
            Err(LyapunovError::Collapsed { vector: 1, .. })
        ));
    }

    #[test]
    fn the_standard_error_is_that_of_a_mean() {
        let values = [1.0, 2.0, 3.0, 4.0];
        // Sample variance 5/3, over 4 values.
        let se = standard_error(values.iter().copied());
        assert!((se - (5.0 / 3.0 / 4.0f64).sqrt()).abs() < 1e-15);
        assert!(standard_error([1.0].iter().copied()).is_nan());
        // Two values are enough: sample deviation sqrt 2, over sqrt 2.
        assert!((standard_error([1.0, 3.0].iter().copied()) - 1.0).abs() < 1e-15);
    }

    /// The Lorenz attractor's exponents (0.9056, 0, -14.5723 in the literature) to 1e-2,
    /// and their sum to the divergence -(sigma + 1 + beta), which holds at every instant.
    #[test]
    fn the_lorenz_spectrum_matches_the_literature() {
        use crate::exponents::FullTangent;
        use crate::integrate::Rk4;
        use crate::model::VectorField;
        use crate::testing::models::Lorenz;
        let lorenz = Lorenz::new();
        let p: Vec<f64> = lorenz.parameters().iter().map(|s| s.default).collect();
        let flow = FullTangent::new(&lorenz, 3);
        let options = Lyapunov {
            duration: 20000.0,
            ..Lyapunov::default()
        };
        let spectrum = options
            .spectrum(&flow, &p, &[1.0, 1.0, 20.0], &Rk4::new(0.005), &mut |_| {
                ControlFlow::Continue(())
            })
            .unwrap();
        let [first, second, third] = spectrum.exponents[..] else {
            panic!()
        };
        assert!((first - 0.9056).abs() < 1e-2, "{first}");
        assert!(second.abs() < 1e-2, "{second}");
        assert!((third + 14.5723).abs() < 1e-2, "{third}");
        // The sum is the time average of the trace, exactly, up to the integrator's error
        // (RK4 at dt = 0.005: 3e-6 here).
        let divergence = -(10.0 + 1.0 + 8.0 / 3.0);
        let sum = first + second + third;
        assert!((sum - divergence).abs() < 1e-5, "{sum}");
        // The batch standard errors are honest: the literature value lies within a few.
        assert!((first - 0.9056).abs() < 4.0 * spectrum.standard_errors[0]);
        assert_eq!(spectrum.history.len(), 20000);
        assert!(!spectrum.interrupted);
    }

    /// The run is counted in intervals: the transient's and the averaging time's, at any
    /// interval; no transient starts the averaging at once. At most one vector per direction.
    #[test]
    fn intervals_count_the_transient_and_the_averaging_time() {
        use crate::exponents::FullTangent;
        use crate::integrate::Rk4;
        use crate::model::VectorField;
        use crate::testing::models::Lorenz;
        let lorenz = Lorenz::new();
        let p: Vec<f64> = lorenz.parameters().iter().map(|s| s.default).collect();
        let x0 = [1.0, 1.0, 20.0];
        let run = |options: Lyapunov, vectors: usize| {
            options.spectrum(
                &FullTangent::new(&lorenz, vectors),
                &p,
                &x0,
                &Rk4::new(0.01),
                &mut |_| ControlFlow::Continue(()),
            )
        };
        let options = Lyapunov {
            interval: 0.5,
            transient: 10.0,
            duration: 20.0,
            batches: 4,
            seed: 0,
        };
        let spectrum = run(options, 2).unwrap();
        assert_eq!(spectrum.time, 30.0);
        assert_eq!(spectrum.history.len(), 40);
        assert_eq!(spectrum.history[0].time, 10.5);
        assert_eq!(spectrum.exponents.len(), 2);
        assert!(spectrum.standard_errors.iter().all(|e| e.is_finite()));
        // The running estimate at the end is the result.
        assert_eq!(
            spectrum.history.last().unwrap().exponents,
            spectrum.exponents
        );
        // The standard errors from the batch means, recomputed from the running sums: four
        // batches of ten intervals of 0.5.
        for i in 0..2 {
            let sum_at = |j: usize| spectrum.history[j].exponents[i] * (j + 1) as f64 * 0.5;
            let means: Vec<f64> = (0..4)
                .map(|b| {
                    let start = if b == 0 { 0.0 } else { sum_at(10 * b - 1) };
                    (sum_at(10 * b + 9) - start) / 5.0
                })
                .collect();
            let expected = standard_error(means.iter().copied());
            let got = spectrum.standard_errors[i];
            assert!(
                (got - expected).abs() < 1e-12 * expected.abs(),
                "{got} {expected}"
            );
        }
        let at_once = run(
            Lyapunov {
                transient: 0.0,
                ..options
            },
            1,
        )
        .unwrap();
        assert_eq!(at_once.time, 20.0);
        assert_eq!(at_once.history.len(), 40);
        assert_eq!(at_once.history[0].time, 0.5);
        assert!(matches!(
            run(options, 4),
            Err(LyapunovError::TooManyVectors {
                vectors: 4,
                dimension: 3
            })
        ));
        // A stop after 23 intervals (20 of transient, 3 averaged) keeps the estimates so far.
        let mut calls = 0;
        let stopped = options
            .spectrum(
                &FullTangent::new(&lorenz, 1),
                &p,
                &x0,
                &Rk4::new(0.01),
                &mut |_| {
                    calls += 1;
                    if calls == 23 {
                        ControlFlow::Break(())
                    } else {
                        ControlFlow::Continue(())
                    }
                },
            )
            .unwrap();
        assert!(stopped.interrupted);
        assert_eq!(stopped.time, 11.5);
        assert_eq!(stopped.history.len(), 3);
        // A stop asked for after the last interval ends nothing early.
        let mut calls = 0;
        let last = options
            .spectrum(
                &FullTangent::new(&lorenz, 1),
                &p,
                &x0,
                &Rk4::new(0.01),
                &mut |_| {
                    calls += 1;
                    if calls == 60 {
                        ControlFlow::Break(())
                    } else {
                        ControlFlow::Continue(())
                    }
                },
            )
            .unwrap();
        assert!(!last.interrupted);
        assert_eq!(last.time, 30.0);
    }

    #[test]
    fn options_are_checked() {
        let ok = Lyapunov::default();
        assert!(ok.validate().is_ok());
        let bad = |o: Lyapunov| o.validate().unwrap_err().to_string();
        assert!(bad(Lyapunov {
            interval: 0.0,
            ..ok
        })
        .contains("interval"));
        assert!(bad(Lyapunov {
            transient: -1.0,
            ..ok
        })
        .contains("transient"));
        assert!(bad(Lyapunov { batches: 1, ..ok }).contains("batches"));
        assert!(bad(Lyapunov {
            duration: 5.0,
            ..ok
        })
        .contains("one interval per batch"));
    }
}
