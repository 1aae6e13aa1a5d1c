//! Pseudo-spectral discretisation on periodic domains: the grid, its FFTs, buffer pools.
//!
//! A spatially extended model (the Ginzburg-Landau equation) stores its field on the points
//! of a [`PeriodicGrid`] and evaluates derivatives in Fourier space, where the Laplacian is
//! the diagonal -|k|^2. The grid's plans are made once; its transforms borrow scratch space
//! from a [`BufferPool`], so repeated evaluations do not allocate. A complex field lives in a
//! real state vector as (re, im) pairs ([`load_pairs`], [`store_pairs`]).

mod grid;
mod pairs;
mod pool;

pub use grid::{GridError, PeriodicGrid};
pub use pairs::{load_pairs, store_pairs};
pub use pool::{Buffer, BufferPool};
