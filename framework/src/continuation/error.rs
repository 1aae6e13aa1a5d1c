//! Why continuation could not go on, and why a set of continuation options is unusable.

use serde::Serialize;

use crate::equilibria::EquilibriumError;
use crate::model::FieldError;

/// A failure while following a branch or a curve of special points.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContinuationError {
    /// The options do not describe a continuation that can run.
    #[error(transparent)]
    Options(#[from] ContinuationOptionsError),
    /// The field could not be evaluated along the way.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// A matrix the method must factor is singular there: the bordered Jacobian [dG; t^T]
    /// of the tangent, or the bordered matrix of a fold test.
    #[error("singular {matrix}")]
    Singular {
        /// Which matrix.
        matrix: &'static str,
    },
    /// The stability of a point could not be computed.
    #[error(transparent)]
    Stability(#[from] EquilibriumError),
    /// A Krylov solve (GMRES of a tangent or corrector, the eigensolver of a leading spectrum)
    /// failed.
    #[error(transparent)]
    Krylov(#[from] crate::linalg::KrylovError),
}

/// Outputs write the failure as its message.
impl Serialize for ContinuationError {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

/// An unusable value in [`Continuation`](super::Continuation) options.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContinuationOptionsError {
    /// A step length or tolerance that is not a positive finite number.
    #[error("`{name}` must be a positive finite number, got {value}")]
    NotPositive {
        /// The option's name.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// Step lengths out of order: min_step <= step <= max_step is needed.
    #[error(
        "the steps must satisfy min_step <= step <= max_step, got {min_step}, {step}, {max_step}"
    )]
    StepOrder {
        /// Smallest step.
        min_step: f64,
        /// First step.
        step: f64,
        /// Largest step.
        max_step: f64,
    },
    /// Parameter bounds that are not a finite interval low <= high.
    #[error("the parameter bounds must be finite with low <= high, got ({low}, {high})")]
    Bounds {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// A branch needs at least its start point.
    #[error("`max_points` must be at least 1")]
    NoPoints,
}
