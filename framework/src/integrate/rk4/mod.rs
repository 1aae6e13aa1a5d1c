//! The classical fourth-order Runge-Kutta method with a fixed step.
//!
//! k1 = f(x), k2 = f(x + h/2 k1), k3 = f(x + h/2 k2), k4 = f(x + h k3),
//! x_{n+1} = x_n + h/6 (k1 + 2 k2 + 2 k3 + k4). Global error O(h^4).

mod fused;

use super::hermite::HermiteTrack;
use super::{
    check_dimension, check_step, evaluate, evaluate_unchecked, Counters, IntegrationError,
    Integrator, Stepper,
};
use crate::model::VectorField;

/// Fixed-step RK4.
///
/// For large mean-coupled fields (those offering [`MeanField`](crate::model::MeanField), with
/// at least 8192 units) the steps run through a fused, cache-blocked kernel: the same method
/// with far less memory traffic. `fused = false` forces the generic path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    /// Step size.
    pub dt: f64,
    /// Use the fused kernel when the field is mean-coupled (default true).
    pub fused: bool,
}

impl Rk4 {
    /// RK4 with step `dt`.
    pub fn new(dt: f64) -> Self {
        Self { dt, fused: true }
    }

    /// The generic RK4 path, whatever the field's structure.
    pub fn generic(dt: f64) -> Self {
        Self { dt, fused: false }
    }
}

/// The four stage buffers of one RK4 step, reusable by other methods (Adams start-up).
#[derive(Debug, Clone)]
pub(crate) struct Rk4Stages {
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
    /// Evaluate the stages with `eval_unchecked` (the caller scans the new state).
    unchecked: bool,
}

impl Rk4Stages {
    /// Stage buffers for n components, evaluating through `eval`.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            k2: vec![0.0; n],
            k3: vec![0.0; n],
            k4: vec![0.0; n],
            stage: vec![0.0; n],
            unchecked: false,
        }
    }

    /// The same, evaluating through `eval_unchecked`: the caller must scan the state written by
    /// [`step`](Self::step) and replay the step checked when it is not finite.
    pub(crate) fn unchecked(n: usize) -> Self {
        Self {
            unchecked: true,
            ..Self::new(n)
        }
    }

    /// One RK4 step of size h from (t, x) with k1 = f(x) given; writes x_{n+1} into `out`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn step(
        &mut self,
        field: &dyn VectorField,
        p: &[f64],
        t: f64,
        h: f64,
        x: &[f64],
        k1: &[f64],
        out: &mut [f64],
    ) -> Result<(), IntegrationError> {
        let half = 0.5 * h;
        for i in 0..x.len() {
            self.stage[i] = x[i] + half * k1[i];
        }
        let evaluate = if self.unchecked {
            evaluate_unchecked
        } else {
            evaluate
        };
        evaluate(field, &self.stage, p, t + half, &mut self.k2)?;
        for i in 0..x.len() {
            self.stage[i] = x[i] + half * self.k2[i];
        }
        evaluate(field, &self.stage, p, t + half, &mut self.k3)?;
        for i in 0..x.len() {
            self.stage[i] = x[i] + h * self.k3[i];
        }
        evaluate(field, &self.stage, p, t + h, &mut self.k4)?;
        let sixth = h / 6.0;
        for i in 0..x.len() {
            out[i] = x[i] + sixth * (k1[i] + 2.0 * (self.k2[i] + self.k3[i]) + self.k4[i]);
        }
        Ok(())
    }
}

/// The number of units of a mean-coupled field, from its dimension and coupling: a field
/// whose units cannot be told apart this way takes the generic path.
fn units_of(field: &dyn VectorField, mean_field: &dyn crate::model::MeanField) -> Option<usize> {
    let (n, d) = (field.dimension(), mean_field.unit_dimension());
    (d > 0 && n % d == 0).then_some(n / d)
}

struct Rk4Stepper {
    track: HermiteTrack,
    stages: Rk4Stages,
    counters: Counters,
}

impl Integrator for Rk4 {
    fn name(&self) -> &'static str {
        "rk4"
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
        if let (true, Some(mean_field)) = (self.fused, field.mean_field()) {
            if let Some(units) = units_of(field, mean_field).filter(|&u| u >= fused::MIN_UNITS) {
                let stepper = fused::FusedRk4Stepper::new(self.dt, mean_field, units, t0, x0)
                    .map_err(|source| IntegrationError::Field { time: t0, source })?;
                return Ok(Box::new(stepper));
            }
        }
        let n = x0.len();
        let mut f = vec![0.0; n];
        evaluate(field, x0, p, t0, &mut f)?;
        Ok(Box::new(Rk4Stepper {
            track: HermiteTrack::new(self.dt, t0, x0, f),
            stages: Rk4Stages::unchecked(n),
            counters: Counters {
                evaluations: 1,
                ..Counters::default()
            },
        }))
    }
}

impl Stepper for Rk4Stepper {
    fn step(
        &mut self,
        field: &dyn VectorField,
        p: &[f64],
        t_max: f64,
    ) -> Result<(), IntegrationError> {
        let track = &mut self.track;
        let t_next = track.begin_step(t_max);
        let h = t_next - track.t;
        self.stages.step(
            field,
            p,
            track.t,
            h,
            &track.x_previous,
            &track.f_previous,
            &mut track.x,
        )?;
        // f(x_{n+1}) is the next step's k1: its finiteness shows in the next state, and the
        // solve loop scans interpolated samples (which use it) too.
        evaluate_unchecked(field, &track.x, p, t_next, &mut track.f)?;
        track.finish_step(t_next);
        self.counters.steps += 1;
        self.counters.evaluations += 4;
        Ok(())
    }

    fn time(&self) -> f64 {
        self.track.t
    }

    fn state(&self) -> &[f64] {
        &self.track.x
    }

    fn previous_time(&self) -> f64 {
        self.track.t_previous
    }

    fn interpolate(
        &self,
        _field: &dyn VectorField,
        _p: &[f64],
        t: f64,
        out: &mut [f64],
    ) -> Result<(), IntegrationError> {
        self.track.interpolate_at(t, out);
        Ok(())
    }

    fn counters(&self) -> Counters {
        self.counters
    }

    fn attribute_failure(
        &self,
        field: &dyn VectorField,
        p: &[f64],
    ) -> Result<(), IntegrationError> {
        // Replays the last step from its start with checked evaluations: k1 = f(x_n) (evaluated
        // unchecked at the end of the previous step), the three stages, and f(x_{n+1}).
        let track = &self.track;
        let n = track.x.len();
        let mut k1 = vec![0.0; n];
        evaluate(field, &track.x_previous, p, track.t_previous, &mut k1)?;
        let mut out = vec![0.0; n];
        Rk4Stages::new(n).step(
            field,
            p,
            track.t_previous,
            track.t - track.t_previous,
            &track.x_previous,
            &k1,
            &mut out,
        )?;
        if out.iter().all(|v| v.is_finite()) {
            let mut f = vec![0.0; n];
            evaluate(field, &out, p, track.t, &mut f)?;
        }
        Ok(())
    }
}
