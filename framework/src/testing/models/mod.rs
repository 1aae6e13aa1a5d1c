//! Models with known answers, shared by the framework's tests, the plugins' tests and the
//! benchmarks.

mod ring;

pub use ring::StuartLandauRing;
