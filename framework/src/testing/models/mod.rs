//! Models with known answers, shared by the framework's tests, the plugins' tests and the
//! benchmarks.

mod brusselator;
mod linear;
mod lorenz;
mod merger;
mod normal_forms;
mod ring;
mod rossler;

pub use brusselator::Brusselator;
pub use linear::CoupledLinear;
pub use lorenz::Lorenz;
pub use merger::StraightMerger;
pub use normal_forms::{NormalForm, NormalFormKind, HOLE};
pub use ring::StuartLandauRing;
pub use rossler::Rossler;
