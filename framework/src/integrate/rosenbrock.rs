//! ROS2: a two-stage, second-order, L-stable Rosenbrock method for stiff problems.
//!
//! With gamma = 1 + 1/sqrt(2) and J = df/dx at x_n (Verwer, Spee, Blom and Hundsdorfer,
//! SIAM J. Sci. Comput. 20, 1999):
//!
//! ```text
//! (I - gamma h J) k1 = f(x_n)
//! (I - gamma h J) k2 = f(x_n + h k1) - 2 k1
//! x_{n+1} = x_n + 3/2 h k1 + 1/2 h k2
//! ```
//!
//! One Jacobian, one LU factorization and two solves per step; no Newton iteration, so the
//! step never fails to converge. Dense linear algebra limits it to moderate dimensions.

use super::hermite::HermiteTrack;
use super::{
    check_dimension, check_step, evaluate, Counters, IntegrationError, Integrator, Stepper,
};
use crate::linalg::{DMatrix, LuFactorization};
use crate::model::VectorField;

/// Largest dimension the dense Rosenbrock method accepts (its Jacobian needs n^2 storage).
pub const MAX_DIMENSION: usize = 4096;

/// Fixed-step ROS2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rosenbrock {
    /// Step size.
    pub dt: f64,
}

impl Rosenbrock {
    /// ROS2 with step `dt`.
    pub fn new(dt: f64) -> Self {
        Self { dt }
    }
}

const GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

struct RosenbrockStepper {
    track: HermiteTrack,
    k1: Vec<f64>,
    k2: Vec<f64>,
    stage: Vec<f64>,
    jacobian: DMatrix<f64>,
    lu: LuFactorization,
    counters: Counters,
}

impl Integrator for Rosenbrock {
    fn name(&self) -> &'static str {
        "rosenbrock"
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
        if n > MAX_DIMENSION {
            return Err(IntegrationError::InvalidOption {
                option: "method",
                value: n as f64,
                reason: "the dense Rosenbrock method is limited to 4096 dimensions; use an explicit method",
            });
        }
        let mut f = vec![0.0; n];
        evaluate(field, x0, p, t0, &mut f)?;
        Ok(Box::new(RosenbrockStepper {
            track: HermiteTrack::new(self.dt, t0, x0, f),
            k1: vec![0.0; n],
            k2: vec![0.0; n],
            stage: vec![0.0; n],
            jacobian: DMatrix::zeros(n, n),
            lu: LuFactorization::new(n),
            counters: Counters {
                evaluations: 1,
                ..Counters::default()
            },
        }))
    }
}

impl Stepper for RosenbrockStepper {
    fn step(
        &mut self,
        field: &dyn VectorField,
        p: &[f64],
        t_max: f64,
    ) -> Result<(), IntegrationError> {
        let track = &mut self.track;
        let t_next = track.begin_step(t_max);
        let (t, h) = (track.t, t_next - track.t);
        let n = track.x.len();
        field
            .jacobian(&track.x_previous, p, &mut self.jacobian)
            .map_err(|source| IntegrationError::Field { time: t, source })?;
        let matrix = self.lu.matrix_mut();
        for j in 0..n {
            for i in 0..n {
                matrix[(i, j)] = -GAMMA * h * self.jacobian[(i, j)];
            }
            matrix[(j, j)] += 1.0;
        }
        self.lu
            .factor()
            .map_err(|source| IntegrationError::Singular { time: t, source })?;
        self.k1.copy_from_slice(&track.f_previous);
        self.lu.solve_in_place(&mut self.k1);
        for i in 0..n {
            self.stage[i] = track.x_previous[i] + h * self.k1[i];
        }
        evaluate(field, &self.stage, p, t_next, &mut self.k2)?;
        for i in 0..n {
            self.k2[i] -= 2.0 * self.k1[i];
        }
        self.lu.solve_in_place(&mut self.k2);
        for i in 0..n {
            track.x[i] = track.x_previous[i] + h * (1.5 * self.k1[i] + 0.5 * self.k2[i]);
        }
        evaluate(field, &track.x, p, t_next, &mut track.f)?;
        track.finish_step(t_next);
        self.counters.steps += 1;
        self.counters.evaluations += 2;
        self.counters.jacobians += 1;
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
}
