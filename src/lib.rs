//! clusterfold: dynamical systems with symmetry, for cluster states of coupled oscillators.
//!
//! This crate is a thin facade: it re-exports the framework ([`framework`]) and the built-in
//! model plugins, and provides the registry the CLI uses.
//!
//! ```
//! use clusterfold::prelude::*;
//! use clusterfold::stuart_landau::StuartLandau;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let system = StuartLandau::ensemble(16).with("c2", 2.0)?.with("alpha", 1.12)?;
//! let x0: Vec<f64> = (0..16).flat_map(|k| [1.0 + 0.01 * k as f64, 0.0]).collect();
//! let solution = solve(
//!     &system.model,
//!     system.parameters.values(),
//!     &AdamsBashforthMoulton::new(0.01),
//!     0.0,
//!     10.0,
//!     &x0,
//!     &Sampling::Final,
//!     &mut Trajectory::default(),
//! )?;
//! assert_eq!(solution.state.len(), 32);
//! # Ok(()) }
//! ```

pub use clusterfold_framework as framework;
pub use clusterfold_ginzburg_landau as ginzburg_landau;
pub use clusterfold_stuart_landau as stuart_landau;

/// The names most programs need: models and their parameters, integrators, cluster states and
/// their stability, continuation and the atlas.
pub mod prelude {
    pub use clusterfold_framework::continuation::{
        atlas, continue_branch, Atlas, AtlasOptions, Branch, BranchPoint, ClusterBranchProblem,
        Continuation, SpecialKind, SpecialPoint, StopReason,
    };
    pub use clusterfold_framework::equilibria::{ClusterStability, ClusterState, Newton};
    pub use clusterfold_framework::integrate::{
        solve, AdamsBashforthMoulton, DormandPrince, Etdrk4, Integrator, Observer, Rk4, Rosenbrock,
        Sampling, Solution, Trajectory,
    };
    pub use clusterfold_framework::model::{
        Model, ParameterSpec, Parameters, StateLayout, System, VectorField,
    };
    pub use clusterfold_framework::reduce::ClusterField;
    pub use clusterfold_framework::symmetry::{
        GroupElement, GroupFactor, Partition, SymmetryGroup,
    };
}

/// The Rust example of README.md, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExample;

/// The built-in config run by `clusterfold` with no arguments: 16 Stuart-Landau oscillators at
/// the paper's parameters (c2 = 2, alpha = 1.12, beta = -2), from a seeded random state.
pub const DEFAULT_CONFIG: &str = include_str!("../examples/quickstart.toml");

/// A registry holding every built-in model.
pub fn builtin_registry() -> clusterfold_framework::plugin::Registry {
    let mut registry = clusterfold_framework::plugin::Registry::new();
    registry.register(clusterfold_stuart_landau::factory());
    registry.register(clusterfold_ginzburg_landau::factory());
    registry
}
