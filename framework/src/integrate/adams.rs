//! The fourth-order Adams-Bashforth-Moulton predictor-corrector with a fixed step (PECE).
//!
//! Predict with Adams-Bashforth 4, evaluate, correct with Adams-Moulton 4, evaluate:
//!
//! ```text
//! p       = x_n + h/24 (55 f_n - 59 f_{n-1} + 37 f_{n-2} - 9 f_{n-3})
//! x_{n+1} = x_n + h/24 ( 9 f(p) + 19 f_n  -  5 f_{n-1} +    f_{n-2})
//! ```
//!
//! Two evaluations per step, global error O(h^4). The first three steps are RK4 steps, which
//! keeps the start-up error at the same order. This is the implicit Adams family the paper
//! integrates with, at dt = 0.01, in its predictor-corrector form.

use super::rk4::Rk4Stages;
use super::{
    check_dimension, check_step, evaluate, fixed_time, hermite, Counters, IntegrationError,
    Integrator, Stepper,
};
use crate::model::VectorField;

/// Fixed-step Adams-Bashforth-Moulton of order 4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamsBashforthMoulton {
    /// Step size.
    pub dt: f64,
}

impl AdamsBashforthMoulton {
    /// ABM4 with step `dt`.
    pub fn new(dt: f64) -> Self {
        Self { dt }
    }
}

struct AdamsStepper {
    dt: f64,
    t0: f64,
    step_index: u64,
    x: Vec<f64>,
    x_previous: Vec<f64>,
    predicted: Vec<f64>,
    f_predicted: Vec<f64>,
    /// f at the last four points; `history[(newest + 4 - j) % 4]` is f_{n-j}.
    history: [Vec<f64>; 4],
    newest: usize,
    start_up: Rk4Stages,
    counters: Counters,
}

impl Integrator for AdamsBashforthMoulton {
    fn name(&self) -> &'static str {
        "adams-bashforth-moulton"
    }

    fn stepper(
        &self,
        field: &dyn VectorField,
        p: &[f64],
        t0: f64,
        x0: &[f64],
    ) -> Result<Box<dyn Stepper>, IntegrationError> {
        check_step(self.dt)?;
        check_dimension(field, x0)?;
        let n = x0.len();
        let mut history = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        evaluate(field, x0, p, t0, &mut history[0])?;
        Ok(Box::new(AdamsStepper {
            dt: self.dt,
            t0,
            step_index: 0,
            x: x0.to_vec(),
            x_previous: x0.to_vec(),
            predicted: vec![0.0; n],
            f_predicted: vec![0.0; n],
            history,
            newest: 0,
            start_up: Rk4Stages::new(n),
            counters: Counters {
                evaluations: 1,
                ..Counters::default()
            },
        }))
    }
}

impl AdamsStepper {
    fn f(&self, back: usize) -> &[f64] {
        history_entry(&self.history, self.newest, back)
    }
}

/// f_{n-back} from the ring buffer whose newest entry is at `newest`.
fn history_entry(history: &[Vec<f64>; 4], newest: usize, back: usize) -> &[f64] {
    &history[(newest + 4 - back) % 4]
}

impl Stepper for AdamsStepper {
    fn step(
        &mut self,
        field: &dyn VectorField,
        p: &[f64],
        _t_max: f64,
    ) -> Result<(), IntegrationError> {
        let h = self.dt;
        let t = fixed_time(self.t0, self.step_index, h);
        let t_next = fixed_time(self.t0, self.step_index + 1, h);
        std::mem::swap(&mut self.x, &mut self.x_previous);
        if self.step_index < 3 {
            let k1 = &self.history[self.newest];
            self.start_up
                .step(field, p, t, h, &self.x_previous, k1, &mut self.x)?;
            self.counters.evaluations += 3;
        } else {
            let c = h / 24.0;
            let n = self.x.len();
            {
                let f = |back| history_entry(&self.history, self.newest, back);
                let (f0, f1, f2, f3) = (f(0), f(1), f(2), f(3));
                for i in 0..n {
                    self.predicted[i] = self.x_previous[i]
                        + c * (55.0 * f0[i] - 59.0 * f1[i] + 37.0 * f2[i] - 9.0 * f3[i]);
                }
            }
            evaluate(field, &self.predicted, p, t_next, &mut self.f_predicted)?;
            let f = |back| history_entry(&self.history, self.newest, back);
            let (f0, f1, f2) = (f(0), f(1), f(2));
            for i in 0..n {
                self.x[i] = self.x_previous[i]
                    + c * (9.0 * self.f_predicted[i] + 19.0 * f0[i] - 5.0 * f1[i] + f2[i]);
            }
            self.counters.evaluations += 1;
        }
        // f at the new point becomes the newest history entry, replacing f_{n-3}.
        self.newest = (self.newest + 1) % 4;
        let slot = self.newest;
        evaluate(field, &self.x, p, t_next, &mut self.history[slot])?;
        self.counters.evaluations += 1;
        self.counters.steps += 1;
        self.step_index += 1;
        Ok(())
    }

    fn time(&self) -> f64 {
        fixed_time(self.t0, self.step_index, self.dt)
    }

    fn state(&self) -> &[f64] {
        &self.x
    }

    fn previous_time(&self) -> f64 {
        fixed_time(self.t0, self.step_index.saturating_sub(1), self.dt)
    }

    fn interpolate(
        &self,
        _field: &dyn VectorField,
        _p: &[f64],
        t: f64,
        out: &mut [f64],
    ) -> Result<(), IntegrationError> {
        hermite::interpolate(
            self.previous_time(),
            &self.x_previous,
            self.f(1),
            self.time(),
            &self.x,
            self.f(0),
            t,
            out,
        );
        Ok(())
    }

    fn counters(&self) -> Counters {
        self.counters
    }
}
