//! Test support that ships with the framework: models with exact answers
//! ([`models::StuartLandauRing`]), used alike by tests and benchmarks.

pub mod models;
