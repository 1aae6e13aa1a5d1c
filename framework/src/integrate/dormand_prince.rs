//! Dormand-Prince 5(4): adaptive explicit Runge-Kutta with dense output.
//!
//! Seven stages (the last reused as the first of the next step, "first same as last"), a
//! fifth-order solution, an embedded fourth-order error estimate, and a fourth-order
//! continuous extension for output between steps (Hairer, Norsett and Wanner, Solving ODEs I,
//! Sec. II.5 and II.6). Step control: err = RMS_i(e_i / (atol + rtol max(|x_i|, |x_new,i|))),
//! accept when err <= 1, h_new = h min(5, max(0.2, 0.9 err^(-1/5))).

use super::{check_dimension, evaluate, Counters, IntegrationError, Integrator, Stepper};
use crate::model::VectorField;

/// Adaptive Dormand-Prince 5(4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DormandPrince {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Initial step; `None` chooses one from the problem (Hairer's heuristic).
    pub initial_step: Option<f64>,
    /// Largest allowed step; `None` for no limit.
    pub max_step: Option<f64>,
    /// Most steps (accepted and rejected) before the integration stops with
    /// [`IntegrationError::StepLimit`].
    pub max_steps: u64,
}

/// The default step limit of [`DormandPrince`]: far more than any run of the paper takes
/// (10^5 to 10^7 steps), few enough that a runaway run stops within minutes.
pub const DEFAULT_MAX_STEPS: u64 = 100_000_000;

/// Hairer's stiffness test: an accepted step with h |lambda| above this (the estimate of the
/// dominant eigenvalue times the step) lies at the edge of the method's stability region.
const STIFF_PRODUCT: f64 = 3.25;

/// Accepted steps in a row at the stability edge before the problem is called stiff.
const STIFF_STEPS: u32 = 15;

/// Steps off the edge that clear the count of steps on it.
const NON_STIFF_STEPS: u32 = 6;

impl DormandPrince {
    /// Tolerances `rtol`, `atol`; initial and largest step chosen automatically.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            initial_step: None,
            max_step: None,
            max_steps: DEFAULT_MAX_STEPS,
        }
    }
}

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fifth-order weights minus embedded fourth-order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// Coefficients of the continuous extension.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

struct DormandPrinceStepper {
    options: DormandPrince,
    t: f64,
    t_previous: f64,
    h: f64,
    x: Vec<f64>,
    x_previous: Vec<f64>,
    /// Stage derivatives; k[0] is f at the current point (first same as last).
    k: [Vec<f64>; 7],
    stage: Vec<f64>,
    candidate: Vec<f64>,
    /// Dense-output coefficients of the last accepted step.
    dense: [Vec<f64>; 4],
    counters: Counters,
    /// Accepted steps in a row at the edge of the stability region, and off it.
    stiff: u32,
    non_stiff: u32,
}

impl Integrator for DormandPrince {
    fn name(&self) -> &'static str {
        "dormand-prince"
    }

    fn stepper(
        &self,
        field: &dyn VectorField,
        p: &[f64],
        t0: f64,
        x0: &[f64],
    ) -> Result<Box<dyn Stepper>, IntegrationError> {
        Ok(Box::new(self.concrete_stepper(field, p, t0, x0)?))
    }
}

impl DormandPrince {
    /// The stepper itself (the trait hands it out boxed).
    fn concrete_stepper(
        &self,
        field: &dyn VectorField,
        p: &[f64],
        t0: f64,
        x0: &[f64],
    ) -> Result<DormandPrinceStepper, IntegrationError> {
        for (option, value) in [("rtol", self.rtol), ("atol", self.atol)] {
            if !(value.is_finite() && value > 0.0 && value < 1.0) {
                return Err(IntegrationError::InvalidOption {
                    option,
                    value,
                    reason: "tolerances must lie in (0, 1)",
                });
            }
        }
        for (option, value) in [
            ("initial_step", self.initial_step),
            ("max_step", self.max_step),
        ] {
            if let Some(value) = value {
                if !(value.is_finite() && value > 0.0) {
                    return Err(IntegrationError::InvalidOption {
                        option,
                        value,
                        reason: "a step size must be positive and finite",
                    });
                }
            }
        }
        check_dimension(field, x0)?;
        let n = x0.len();
        let zeros = || vec![0.0; n];
        let mut stepper = DormandPrinceStepper {
            options: *self,
            t: t0,
            t_previous: t0,
            h: 0.0,
            x: x0.to_vec(),
            x_previous: x0.to_vec(),
            k: [
                zeros(),
                zeros(),
                zeros(),
                zeros(),
                zeros(),
                zeros(),
                zeros(),
            ],
            stage: zeros(),
            candidate: zeros(),
            dense: [x0.to_vec(), zeros(), zeros(), zeros()],
            counters: Counters::default(),
            stiff: 0,
            non_stiff: 0,
        };
        evaluate(field, x0, p, t0, &mut stepper.k[0])?;
        stepper.counters.evaluations = 1;
        stepper.h = match self.initial_step {
            Some(h) => h,
            None => stepper.initial_step(field, p)?,
        };
        Ok(stepper)
    }
}

impl DormandPrinceStepper {
    fn scale(&self, a: f64, b: f64) -> f64 {
        self.options.atol + self.options.rtol * a.abs().max(b.abs())
    }

    /// Hairer's starting step: h0 from |x| / |f|, refined by a trial Euler step.
    fn initial_step(
        &mut self,
        field: &dyn VectorField,
        p: &[f64],
    ) -> Result<f64, IntegrationError> {
        let n = self.x.len() as f64;
        let rms = |v: &dyn Fn(usize) -> f64| {
            ((0..self.x.len()).map(|i| v(i).powi(2)).sum::<f64>() / n).sqrt()
        };
        let d0 = rms(&|i| self.x[i] / self.scale(self.x[i], self.x[i]));
        let d1 = rms(&|i| self.k[0][i] / self.scale(self.x[i], self.x[i]));
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        for i in 0..self.x.len() {
            self.stage[i] = self.x[i] + h0 * self.k[0][i];
        }
        let (first, rest) = self.k.split_at_mut(1);
        evaluate(field, &self.stage, p, self.t + h0, &mut rest[0])?;
        self.counters.evaluations += 1;
        let (atol, rtol) = (self.options.atol, self.options.rtol);
        let d2 = ((0..self.x.len())
            .map(|i| ((rest[0][i] - first[0][i]) / (atol + rtol * self.x[i].abs())).powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
            / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(0.2)
        };
        let mut h = (100.0 * h0).min(h1);
        if let Some(max) = self.options.max_step {
            h = h.min(max);
        }
        Ok(h)
    }

    /// Computes stages 2..7 for step h; the candidate solution goes to `candidate`.
    fn attempt(
        &mut self,
        field: &dyn VectorField,
        p: &[f64],
        h: f64,
    ) -> Result<f64, IntegrationError> {
        let n = self.x.len();
        for s in 1..7 {
            for i in 0..n {
                let mut sum = 0.0;
                for (j, a) in A[s][..s].iter().enumerate() {
                    sum += a * self.k[j][i];
                }
                self.stage[i] = self.x[i] + h * sum;
            }
            let (_, todo) = self.k.split_at_mut(s);
            evaluate(field, &self.stage, p, self.t + C[s] * h, &mut todo[0])?;
        }
        self.counters.evaluations += 6;
        // Stage 7 was evaluated at the fifth-order solution, which `stage` still holds.
        self.candidate.copy_from_slice(&self.stage);
        let mut sum = 0.0;
        for i in 0..n {
            let mut e = 0.0;
            for (j, coefficient) in E.iter().enumerate() {
                e += coefficient * self.k[j][i];
            }
            let ratio = h * e / self.scale(self.x[i], self.candidate[i]);
            sum += ratio * ratio;
        }
        Ok((sum / n as f64).sqrt())
    }
}

impl Stepper for DormandPrinceStepper {
    fn step(
        &mut self,
        field: &dyn VectorField,
        p: &[f64],
        t_max: f64,
    ) -> Result<(), IntegrationError> {
        loop {
            let taken = self.counters.steps + self.counters.rejected;
            if taken >= self.options.max_steps {
                return Err(IntegrationError::StepLimit {
                    time: self.t,
                    steps: taken,
                });
            }
            let mut h = self.h;
            if let Some(max) = self.options.max_step {
                h = h.min(max);
            }
            let remaining = t_max - self.t;
            let last = h >= remaining;
            if last {
                h = remaining;
            }
            if h.abs() <= 16.0 * f64::EPSILON * self.t.abs().max(1.0) {
                return Err(IntegrationError::StepSizeTooSmall {
                    time: self.t,
                    step: h,
                });
            }
            let error = self.attempt(field, p, h)?;
            let factor = if error == 0.0 {
                5.0
            } else {
                (0.9 * error.powf(-0.2)).clamp(0.2, 5.0)
            };
            if error <= 1.0 {
                let n = self.x.len();
                for i in 0..n {
                    let difference = self.candidate[i] - self.x[i];
                    let bspl = h * self.k[0][i] - difference;
                    self.dense[0][i] = self.x[i];
                    self.dense[1][i] = difference;
                    self.dense[2][i] = bspl;
                    self.dense[3][i] = difference - h * self.k[6][i] - bspl;
                }
                // The fifth dense coefficient is formed on demand from k in `interpolate`;
                // keep the stages of this step by rotating k[6] into k[0] only afterwards.
                std::mem::swap(&mut self.x, &mut self.x_previous);
                self.x.copy_from_slice(&self.candidate);
                self.t_previous = self.t;
                self.t = if last { t_max } else { self.t + h };
                self.counters.steps += 1;
                self.finish_dense(h);
                let stiff = self.stiffness(h);
                self.k.swap(0, 6);
                self.h = if last { self.h.max(h) } else { h * factor };
                return stiff;
            }
            self.counters.rejected += 1;
            self.h = h * factor.min(1.0);
        }
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn state(&self) -> &[f64] {
        &self.x
    }

    fn previous_time(&self) -> f64 {
        self.t_previous
    }

    fn interpolate(
        &self,
        _field: &dyn VectorField,
        _p: &[f64],
        t: f64,
        out: &mut [f64],
    ) -> Result<(), IntegrationError> {
        let h = self.t - self.t_previous;
        if h == 0.0 {
            out.copy_from_slice(&self.x);
            return Ok(());
        }
        let s = (t - self.t_previous) / h;
        let s1 = 1.0 - s;
        let [r1, r2, r3, r4] = &self.dense;
        let r5 = &self.stage;
        for i in 0..out.len() {
            out[i] = r1[i] + s * (r2[i] + s1 * (r3[i] + s * (r4[i] + s1 * r5[i])));
        }
        Ok(())
    }

    fn counters(&self) -> Counters {
        self.counters
    }
}

impl DormandPrinceStepper {
    /// Hairer's stiffness test after an accepted step of size `h`, every 1000th step and at
    /// every step while the last ones were at the edge: h |lambda| is estimated by
    /// h |k7 - k6| / |x_(n+1) - x_stage6| (stages 6 and 7 share t + h). At the edge of the
    /// stability region for [`STIFF_STEPS`] steps in a row the problem is stiff: an explicit
    /// method would only creep on.
    fn stiffness(&mut self, h: f64) -> Result<(), IntegrationError> {
        if !self.counters.steps.is_multiple_of(1000) && self.stiff == 0 {
            return Ok(());
        }
        // Called after acceptance: `x_previous` is the step's start, `x` its end, and k still
        // holds its stages.
        let Some(product) = stiffness_product(h, &self.x_previous, &self.x, &self.k) else {
            return Ok(());
        };
        if product > STIFF_PRODUCT {
            self.non_stiff = 0;
            self.stiff += 1;
            if self.stiff == STIFF_STEPS {
                return Err(IntegrationError::Stiff {
                    time: self.t,
                    step: h,
                });
            }
        } else {
            self.non_stiff += 1;
            if self.non_stiff == NON_STIFF_STEPS {
                self.stiff = 0;
            }
        }
        Ok(())
    }

    /// The fifth dense-output coefficient h sum_j d_j k_j, stored in `stage` (free after an
    /// accepted step, and overwritten only by the next attempt).
    fn finish_dense(&mut self, h: f64) {
        for i in 0..self.x.len() {
            let mut sum = 0.0;
            for (j, d) in D.iter().enumerate() {
                sum += d * self.k[j][i];
            }
            self.stage[i] = h * sum;
        }
    }
}

/// h |lambda| as Hairer estimates it for the step of size `h` from `start` to `end` with
/// stages `k`: h |k7 - k6| / |end - x6|, where x6 = start + h sum_j A[5][j] k_j is the sixth
/// stage's state (rebuilt, it is not kept); stages 6 and 7 both sit at t + h, so for a linear
/// field the ratio is the gain of the Jacobian on end - x6. `None` when end = x6.
fn stiffness_product(h: f64, start: &[f64], end: &[f64], k: &[Vec<f64>; 7]) -> Option<f64> {
    let (mut change, mut gap) = (0.0, 0.0);
    for i in 0..start.len() {
        let mut sum = 0.0;
        for (j, a) in A[5][..5].iter().enumerate() {
            sum += a * k[j][i];
        }
        let sixth = start[i] + h * sum;
        gap += (end[i] - sixth) * (end[i] - sixth);
        change += (k[6][i] - k[5][i]) * (k[6][i] - k[5][i]);
    }
    (gap > 0.0).then(|| h * (change / gap).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{FieldError, ParameterSpec};

    /// x' = lambda x, one coordinate.
    struct Decay(f64);

    impl VectorField for Decay {
        fn dimension(&self) -> usize {
            1
        }
        fn parameters(&self) -> &[ParameterSpec] {
            &[]
        }
        fn eval(&self, x: &[f64], _p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
            dx[0] = self.0 * x[0];
            Ok(())
        }
    }

    #[test]
    fn the_stiffness_estimate_of_a_linear_field_is_h_times_its_rate() {
        for (rate, h) in [(-50.0, 0.01), (-3.0, 0.7), (-1e4, 3.3e-4)] {
            let field = Decay(rate);
            let mut stepper = DormandPrince::new(1e-6, 1e-8)
                .concrete_stepper(&field, &[], 0.0, &[1.3])
                .unwrap();
            stepper.attempt(&field, &[], h).unwrap();
            let product = stiffness_product(h, &stepper.x, &stepper.candidate, &stepper.k).unwrap();
            let exact = h * rate.abs();
            assert!(
                (product - exact).abs() < 1e-9 * exact,
                "rate {rate}, h {h}: {product} against {exact}"
            );
        }
    }
}
