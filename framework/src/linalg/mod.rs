//! The one internal interface to dense linear algebra.
//!
//! Algorithms in the framework ask this module for factorizations; which library does the
//! work (nalgebra for small matrices, faer for large ones) is decided here, by size, and can
//! change without touching any caller.

mod bialternate;
mod eigen;
mod lu;
mod null_space;
mod quotient;
mod routh;
mod small_vector;

pub use bialternate::bialternate_sum;
pub use eigen::{eigenvalues, EigenvalueFailure};
pub use lu::{LuFactorization, SingularMatrix};
pub use nalgebra::{Complex, DMatrix};
pub use null_space::null_vectors;
pub use quotient::quotient_by_null_direction;
pub use routh::{unstable_count, unstable_count_without_null};
pub use small_vector::SmallVector;
