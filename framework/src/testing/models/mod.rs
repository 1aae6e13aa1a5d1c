//! Models with known answers, shared by the framework's tests, the plugins' tests and the
//! benchmarks.

mod brusselator;
mod linear;
mod lorenz;
mod normal_forms;
mod ring;
mod rossler;

pub use brusselator::Brusselator;
pub use linear::CoupledLinear;
pub use lorenz::Lorenz;
pub use normal_forms::{NormalForm, NormalFormKind};
pub use ring::StuartLandauRing;
pub use rossler::Rossler;
