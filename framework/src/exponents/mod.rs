//! Cluster integrity exponents: stability transverse to a cluster subspace.
//!
//! At a state in Fix(S_n1 x ... x S_nk) of an S_N-equivariant field, the Jacobian commutes
//! with every permutation inside a cluster. Perturbations that move the units of cluster j
//! apart while keeping its mean (v on cluster j with sum_a v_a = 0) therefore form an invariant
//! subspace of dimension (n_j - 1) d, on which J acts as n_j - 1 copies of one d x d matrix,
//!
//! ```text
//! A_j = J_aa - J_ab      (a != b two units of cluster j),
//! ```
//!
//! whose eigenvalues are the cluster's integrity exponents, each of multiplicity n_j - 1. The
//! remaining k d eigenvalues of J are those of the reduced field on Fix(Sigma) (the
//! system-orbit exponents). Nothing here is model-specific: A_j comes from the declared
//! symmetry and the Jacobian, by whichever of three routes the model allows.

//!
//! A model that is not S_N-symmetric but whose group is transitive on the units (a lattice)
//! has only its synchronized subspace to reduce to; its transverse exponents are those of
//! the full Jacobian on the perturbations of zero mean ([`synchronized_transverse_matrix`]).

//!
//! Along trajectories (a chaotic attractor, a cluster state that oscillates in its co-rotating
//! frame) the exponents are time averages: the QR method on the tangent flow of the full
//! system, or on the integrity tangent flow of one cluster of a cluster state (`lyapunov.rs`,
//! `tangent.rs`).

mod integrity;
mod lyapunov;
mod tangent;
mod transverse;

pub use integrity::{integrity_matrix, IntegrityRoute};
pub use lyapunov::{Estimate, Lyapunov, LyapunovError, LyapunovSpectrum};
pub use tangent::{FullTangent, IntegrityTangent, TangentFlow};
pub use transverse::{synchronized_transverse_matrix, TransverseError, MAX_TRANSVERSE_DIMENSION};
