//! Matrix-free Krylov methods: linear solves (GMRES) and leading eigenvalues (Krylov-Schur).
//!
//! Both see the operator only through [`LinearOperator::apply`](super::LinearOperator), so
//! their memory is a few dozen vectors of length n whatever the structure of the problem.

mod gmres;
mod krylov_schur;
mod transform;

pub use gmres::{Gmres, GmresSolution};
pub use krylov_schur::{Eigenpairs, KrylovSchur, Target};
pub use transform::{Deflated, ShiftInvert};

use crate::model::FieldError;

/// Why a Krylov method stopped without an answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KrylovError {
    /// An option out of its range, named with the value given.
    #[error("Krylov option `{option}` = {value}: {requirement}")]
    InvalidOption {
        /// The option's name.
        option: &'static str,
        /// The value given.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// GMRES reached its iteration limit.
    #[error(
        "GMRES did not converge in {iterations} iterations: relative residual {residual:e}, \
         target {target:e}"
    )]
    NotConverged {
        /// Iterations done.
        iterations: usize,
        /// |b - A x| / |b| at the end.
        residual: f64,
        /// The relative tolerance asked for.
        target: f64,
    },
    /// The eigensolver reached its restart limit with fewer converged eigenvalues than asked.
    #[error(
        "Krylov-Schur found {converged} of {wanted} eigenvalues in {restarts} restarts \
         (largest unconverged residual {residual:e})"
    )]
    EigenvaluesNotConverged {
        /// Eigenvalues converged.
        converged: usize,
        /// Eigenvalues asked for.
        wanted: usize,
        /// Restarts done.
        restarts: usize,
        /// The largest relative residual among the wanted Ritz pairs.
        residual: f64,
    },
    /// The small projected eigenproblem failed (its QR iteration did not converge).
    #[error("the projected {dimension} x {dimension} eigenproblem did not converge")]
    ProjectedProblem {
        /// Size of the projected matrix.
        dimension: usize,
    },
    /// An inner solve of a spectral transform failed.
    #[error("inner solve of the spectral transform: {0}")]
    InnerSolve(Box<KrylovError>),
    /// The operator could not be applied.
    #[error(transparent)]
    Field(#[from] FieldError),
}

/// A relative tolerance must lie in (0, 1).
pub(crate) fn check_tolerance(option: &'static str, value: f64) -> Result<(), KrylovError> {
    check_option(
        option,
        value,
        value > 0.0 && value < 1.0,
        "must lie in (0, 1)",
    )
}

/// A count (iterations, restarts, vectors) must be at least 1.
pub(crate) fn check_count(option: &'static str, value: usize) -> Result<(), KrylovError> {
    check_option(option, value as f64, value >= 1, "must be at least 1")
}

/// `Ok` when `valid`, else the error naming `option`, its `value` and the `requirement`.
pub(crate) fn check_option(
    option: &'static str,
    value: f64,
    valid: bool,
    requirement: &'static str,
) -> Result<(), KrylovError> {
    if valid {
        Ok(())
    } else {
        Err(KrylovError::InvalidOption {
            option,
            value,
            requirement,
        })
    }
}
