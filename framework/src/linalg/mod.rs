//! The one interface to linear algebra.
//!
//! Algorithms in the framework ask this module for factorizations, solves and spectra; which
//! method does the work is decided here and can change without touching any caller:
//! nalgebra for small matrices (static sizes up to 8), faer for large dense ones
//! (`dense_eigenvalues`, `DenseLu`; cargo feature `faer`, which the `clusterfold` package
//! enables), and matrix-free Krylov methods
//! ([`Gmres`], [`KrylovSchur`] with the [`ShiftInvert`] transform and [`Deflated`] neutral
//! modes) for operators too large to form, which see a Jacobian only as v -> J v
//! ([`JacobianOperator`]).

mod bialternate;
#[cfg(feature = "faer")]
mod dense;
mod eigen;
mod krylov;
mod lu;
mod null_space;
mod operator;
mod quotient;
mod routh;
mod small_vector;
mod vector;

pub use bialternate::bialternate_sum;
#[cfg(feature = "faer")]
pub use dense::{dense_eigenvalues, DenseLu};
pub use eigen::{eigenvalues, EigenvalueFailure, FAER_FROM};
pub use krylov::{
    Deflated, Eigenpairs, Gmres, GmresSolution, KrylovError, KrylovSchur, ShiftInvert, Target,
};
pub use lu::{LuFactorization, SingularMatrix};
pub use nalgebra::{Complex, DMatrix};
pub use null_space::{corank_one_kernel, null_vectors};
pub use operator::{Identity, JacobianOperator, LinearOperator, Preconditioner, TangentMap};
pub use quotient::quotient_by_null_direction;
pub use routh::{unstable_count, unstable_count_without_null};
pub use small_vector::SmallVector;
pub use vector::{axpy, dot, max_difference, max_norm, norm};
