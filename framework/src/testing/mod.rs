//! Test support that ships with the framework: the conformance check every model passes
//! ([`Conformance`]), and models with exact answers ([`models::StuartLandauRing`]) used alike
//! by tests and benchmarks.

mod conformance;
pub mod models;

pub use conformance::{Conformance, ConformanceFailure, ConformanceReport};
