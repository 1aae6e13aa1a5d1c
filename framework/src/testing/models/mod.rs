//! Models with known answers, shared by the framework's tests, the plugins' tests and the
//! benchmarks.

mod linear;
mod lorenz;
mod ring;

pub use linear::CoupledLinear;
pub use lorenz::Lorenz;
pub use ring::StuartLandauRing;
