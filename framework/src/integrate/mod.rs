//! Time integration: one [`Integrator`] trait, one [`solve`] loop, observers.
//!
//! An integrator is a value holding its options ([`Rk4`], [`DormandPrince`],
//! [`AdamsBashforthMoulton`], [`Rosenbrock`], and [`Etdrk4`] for semilinear fields). It creates a [`Stepper`], which owns every
//! buffer it needs, so stepping never allocates. [`solve`] drives a stepper from t_start to
//! t_end, hands samples to an [`Observer`] (at given times, through each method's dense
//! output, or every k steps), and stops with an error naming the time and component when the
//! state stops being finite.

mod adams;
mod dormand_prince;
mod etdrk4;
mod hermite;
mod rk4;
mod rosenbrock;
mod solve;
mod step_check;

pub use adams::AdamsBashforthMoulton;
pub use dormand_prince::{DormandPrince, DEFAULT_MAX_STEPS};
pub use etdrk4::{Coefficients as Etdrk4Coefficients, Etdrk4, CONTOUR_POINTS};
pub use rk4::Rk4;
pub(crate) use rk4::Rk4Stages;
pub use rosenbrock::{Rosenbrock, MAX_DIMENSION as ROSENBROCK_MAX_DIMENSION};
pub use solve::{solve, Observer, Sampling, Solution, Status, Trajectory};
pub use step_check::{step_doubling_defect, DEFECT_WARNING};

use crate::model::{FieldError, VectorField};

/// Work done by a stepper.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Counters {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive methods).
    pub rejected: u64,
    /// Evaluations of f.
    pub evaluations: u64,
    /// Evaluations of the Jacobian (implicit methods).
    pub jacobians: u64,
}

/// An integration method with its options; creates steppers.
pub trait Integrator: std::fmt::Debug + Send + Sync {
    /// Name for records and messages, e.g. `"rk4"`.
    fn name(&self) -> &'static str;

    /// A stepper at (t0, x0), with every buffer allocated.
    fn stepper(
        &self,
        field: &dyn VectorField,
        p: &[f64],
        t0: f64,
        x0: &[f64],
    ) -> Result<Box<dyn Stepper>, IntegrationError>;
}

/// The state of one integration in progress.
pub trait Stepper: Send {
    /// Takes one step, ending no later than `t_max` (single-step methods shorten the last step
    /// to land on it; multistep methods keep their step and may pass it).
    fn step(
        &mut self,
        field: &dyn VectorField,
        p: &[f64],
        t_max: f64,
    ) -> Result<(), IntegrationError>;

    /// Current time.
    fn time(&self) -> f64;

    /// Current state.
    fn state(&self) -> &[f64];

    /// Time at the start of the last step.
    fn previous_time(&self) -> f64;

    /// Dense output: the state at `t` within the last step, written into `out`. Some methods
    /// evaluate the field to interpolate, so it is passed again.
    fn interpolate(
        &self,
        field: &dyn VectorField,
        p: &[f64],
        t: f64,
        out: &mut [f64],
    ) -> Result<(), IntegrationError>;

    /// Work done so far.
    fn counters(&self) -> Counters;

    /// True when the stepper itself verified that the last step left every component finite,
    /// so the solve loop can skip its own scan of the state.
    fn known_finite(&self) -> bool {
        false
    }

    /// Called by the solve loop when the last step left a non-finite value behind: a stepper
    /// that evaluated the field unchecked ([`VectorField::eval_unchecked`]) replays the step
    /// with checked evaluations and returns the error of the call that produced it. `Ok` when
    /// every call was finite (the state itself overflowed, say).
    fn attribute_failure(
        &self,
        _field: &dyn VectorField,
        _p: &[f64],
    ) -> Result<(), IntegrationError> {
        Ok(())
    }
}

/// Why an integration failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    /// A component of the state became NaN or infinite.
    #[error("state became non-finite at t = {time}: component {component} = {value}")]
    NonFinite {
        /// Time at the end of the step that produced it.
        time: f64,
        /// Index into the state vector.
        component: usize,
        /// The value found.
        value: f64,
    },
    /// The adaptive step size fell below what the time resolution allows.
    #[error("step size {step:e} too small at t = {time} (the problem may be stiff or singular)")]
    StepSizeTooSmall {
        /// Time reached.
        time: f64,
        /// The step size that was too small.
        step: f64,
    },
    /// The step limit was reached before the end time.
    #[error("stopped at t = {time} after {steps} steps, the step limit (`max_steps`): shorten the run, or raise the limit")]
    StepLimit {
        /// Time reached.
        time: f64,
        /// Steps taken, accepted and rejected.
        steps: u64,
    },
    /// An explicit method found the problem stiff: its steps sit at the edge of its stability
    /// region, so it would only creep on.
    #[error("the problem is stiff at t = {time} (Dormand-Prince's estimate of h |lambda| stayed above 3.25 for 15 steps, the last of size {step:e}): use `method = \"rosenbrock\"`")]
    Stiff {
        /// Time reached.
        time: f64,
        /// The last step size.
        step: f64,
    },
    /// The field could not be evaluated.
    #[error("evaluating the field at t = {time}: {source}")]
    Field {
        /// Time of the failed evaluation.
        time: f64,
        /// What the field reported.
        source: FieldError,
    },
    /// The Newton matrix I - gamma h J of an implicit method was singular.
    #[error("implicit step at t = {time}: {source}")]
    Singular {
        /// Time of the failed step.
        time: f64,
        /// The factorization failure.
        source: crate::linalg::SingularMatrix,
    },
    /// Options that cannot work (non-positive step, tolerances out of range, ...).
    #[error("invalid integrator option `{option}` = {value}: {reason}")]
    InvalidOption {
        /// Option name.
        option: &'static str,
        /// Its value.
        value: f64,
        /// Why it is invalid.
        reason: &'static str,
    },
    /// The method does not apply to this field.
    #[error("{method} cannot integrate this field: {reason}")]
    Unsupported {
        /// The method's name.
        method: &'static str,
        /// Why not.
        reason: &'static str,
    },
    /// The initial state has the wrong length.
    #[error("initial state has {found} components, the field has dimension {expected}")]
    DimensionMismatch {
        /// The field's dimension.
        expected: usize,
        /// The given length.
        found: usize,
    },
}

/// Evaluates f, attaching the time to an error.
#[inline]
pub(crate) fn evaluate(
    field: &dyn VectorField,
    x: &[f64],
    p: &[f64],
    t: f64,
    dx: &mut [f64],
) -> Result<(), IntegrationError> {
    field
        .eval(x, p, dx)
        .map_err(|source| IntegrationError::Field { time: t, source })
}

/// [`evaluate`] through [`VectorField::eval_unchecked`]: for stages whose finiteness the solve
/// loop verifies in the state, with [`Stepper::attribute_failure`] naming the call if not.
#[inline]
pub(crate) fn evaluate_unchecked(
    field: &dyn VectorField,
    x: &[f64],
    p: &[f64],
    t: f64,
    dx: &mut [f64],
) -> Result<(), IntegrationError> {
    field
        .eval_unchecked(x, p, dx)
        .map_err(|source| IntegrationError::Field { time: t, source })
}

/// Checks a fixed step size option.
pub(crate) fn check_step(dt: f64) -> Result<(), IntegrationError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(IntegrationError::InvalidOption {
            option: "dt",
            value: dt,
            reason: "the step must be positive and finite",
        })
    }
}

/// Checks the initial state's length.
pub(crate) fn check_dimension(field: &dyn VectorField, x0: &[f64]) -> Result<(), IntegrationError> {
    if x0.len() == field.dimension() {
        Ok(())
    } else {
        Err(IntegrationError::DimensionMismatch {
            expected: field.dimension(),
            found: x0.len(),
        })
    }
}

/// Time of the n-th step of a fixed-step method, t0 + n dt, computed without accumulating
/// rounding errors.
#[inline]
pub(crate) fn fixed_time(t0: f64, n: u64, dt: f64) -> f64 {
    t0 + n as f64 * dt
}
