//! The classification tolerances of the framework, in one place.
//!
//! Every analysis turns floating-point results into discrete statements: an eigenvalue is real
//! or complex, stable or unstable; two clusters have merged or are apart; two states are
//! related by a symmetry. The thresholds for those statements live here, each with the reason
//! for its value, so that two analyses never mean different things by the same word. Step
//! sizes and convergence tolerances of a single algorithm stay with that algorithm.
//!
//! Two mergers are distinguished on purpose: a *solved state* whose clusters coincide to
//! Newton's accuracy has merged ([`MERGED_STATE`]); a *branch* followed with finite steps is
//! stopped as it approaches a merger, well before Newton's accuracy ([`MERGED_ALONG_BRANCH`]),
//! because close to the merger the reduced Jacobian becomes singular and steps stall.

/// Real parts above this count as unstable, and within it of zero as neutral candidates
/// (`equilibria::DEFAULT_TOLERANCE`, the default of every stability count). Newton solves to
/// about 1e-10, and the eigenvalues of a Jacobian with entries of order one carry errors of
/// order 1e-12 to 1e-10; 1e-8 keeps a neutral eigenvalue from being counted as unstable.
pub const STABILITY: f64 = 1e-8;

/// Imaginary parts at or below this count as real eigenvalues: along branches, on curves of
/// special points and in the special-point test functions alike. A real pair splitting into a
/// complex one near a Bogdanov-Takens point passes through imaginary parts of this size.
pub const REAL_EIGENVALUE: f64 = 1e-6;

/// Clusters of a solved state closer than this (Euclidean distance of their unit states) have
/// merged: the state lies in a fixed subspace of larger isotropy, and `ClusterState::solve`
/// refuses it as the cluster state asked for. With the phase rotation, a state within this of
/// the origin (largest coordinate) is refused too: the rotation fixes it. Newton's accuracy
/// (1e-10) is far below.
pub const MERGED_STATE: f64 = 1e-6;

/// Clusters closer than this along a branch have merged: continuation stops there, at a state
/// of larger isotropy (see the module documentation).
pub const MERGED_ALONG_BRANCH: f64 = 1e-4;

/// Clusters closer than this (relative to 1 + max |y|) meet at a junction with a more symmetric
/// branch. A branch point is located to 1e-8 in the parameter; on the asymmetric branch of a
/// pitchfork the state there is still ~1e-4 from the symmetric one.
pub const JUNCTION: f64 = 1e-3;

/// A special point that could not be located to the tolerance (the corrector failed inside
/// its bracket) with clusters closer than this is taken for the approach to a junction, not
/// an event of its own: next to the merger the branch crosses the more symmetric one (a
/// branch point of the reduction), the corrector slides onto that one, and the test
/// functions change sign on the way (the branches of the paper's atlases show LP, BP and T
/// within 1e-6 of their junctions, at separations of about 1e-3, all unrefined). Converged
/// points are kept at any separation above [`JUNCTION`].
pub const UNREFINED_NEAR_JUNCTION: f64 = 0.05;

/// Clusters closer than this at a transverse point make it a merger, not a splitting (the atlas
/// of two-parameter curves).
pub const DEGENERATE_TRANSVERSE: f64 = 1e-3;

/// Two clusters count as related by a symmetry (one maps onto the other under a group element)
/// when they agree to this.
pub const RELATED: f64 = 1e-6;

/// A solution carried from a neighbouring grid point may move at most this far, relative to its
/// size, in one grid step; further means Newton jumped to another branch.
pub const LARGEST_JUMP: f64 = 0.25;

/// Largest |test function| accepted at a located codimension-two point on a curve.
pub const MEETING_RESIDUAL: f64 = 1e-6;

/// Floquet multipliers farther than this outside the unit circle count as unstable. The
/// monodromy of a collocated orbit is accurate to the collocation error (1e-10 to 1e-8 on the
/// default meshes: the trivial multiplier's distance from 1 measures it), so a neutral
/// multiplier within 1e-6 of the circle is not counted.
pub const UNSTABLE_MULTIPLIER: f64 = 1e-6;
