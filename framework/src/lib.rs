//! clusterfold-framework: dynamical systems with symmetry.
//!
//! Data flows top to bottom through these modules (the map with every module is
//! `docs/architecture.md` in the repository):
//!
//! - [`model`]: vector fields with named parameters, their layout and symmetry;
//! - [`symmetry`]: the groups a model declares and their action on states;
//! - [`integrate`]: integrators behind one trait and one solve loop;
//! - [`linalg`]: the one interface to linear algebra, dense and matrix-free (Krylov);
//! - [`spectral`]: periodic grids and their FFTs for pseudo-spectral fields;
//! - [`equilibria`], [`exponents`], [`continuation`]: (relative) equilibria, their stability,
//!   and their branches;
//! - [`clusters`]: cluster detection in simulated states, domain walls of fields;
//! - [`sweep`]: persistence sweeps, a simulated state carried along a parameter path;
//! - [`testing`]: models with exact answers shared by tests and benchmarks;
//! - [`config`]: the TOML schema and its validation;
//! - [`interrupt`]: the cooperative stop flag long computations poll (Ctrl-C);
//! - [`analysis`]: the runner turning each `[[analysis]]` into calls of the modules above;
//! - [`output`]: writers (NPY, CSV, JSON) and plots.
//!
//! Numerics never import `config`, `analysis` or `output`.
#![warn(missing_docs)]
// Numerical kernels index several arrays in lockstep; index loops read as the equations do.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod clusters;
pub mod config;
pub mod continuation;
pub mod equilibria;
pub mod exponents;
pub mod integrate;
pub mod interrupt;
pub mod linalg;
pub mod model;
pub mod orbits;
pub mod output;
pub mod plugin;
pub mod random;
pub mod reduce;
pub mod spectral;
pub mod sweep;
pub mod symmetry;
pub mod testing;
pub mod tolerance;

pub use nalgebra;
