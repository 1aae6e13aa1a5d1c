//! Numerical continuation of cluster states, with detection of their bifurcations.
//!
//! A [`ClusterBranchProblem`] writes the cluster states of a reduction as zeros of
//! G(y, omega, lambda); [`continue_branch`] follows them by pseudo-arclength continuation with
//! adaptive steps, computing the full stability (system-orbit and integrity exponents) at every
//! point, so a branch computed in a reduction still knows whether it is stable in the full
//! ensemble. Changes of the unstable counts between two points are classified and located by
//! a bracketed zero search (Illinois false position) along the branch:
//!
//! - [`SpecialKind::Fold`] (LP): the parameter turns, d lambda / ds changes sign;
//! - [`SpecialKind::BranchPoint`] (BP): the bordered Jacobian's determinant changes sign while
//!   d lambda / ds does not;
//! - [`SpecialKind::Hopf`] (HB): a complex pair of system-orbit exponents crosses the
//!   imaginary axis (a real double zero is not reported as Hopf);
//! - [`SpecialKind::Transverse`] (T): an integrity exponent of a cluster crosses zero, the
//!   cluster may split; [`switching`] starts the branches of the finer partitions born there.

mod arclength;
mod atlas;
mod curve;
mod detection;
mod junction;
mod lyapunov;
mod problem;
mod singularity;
pub mod switching;

pub use arclength::{continue_branch, step_onto_branch};
pub use atlas::{atlas, Atlas, AtlasBranch, AtlasOptions};
pub use curve::{special_curve, CurveMeeting, MeetingKind, SpecialCurve};
pub use problem::ClusterBranchProblem;
pub use singularity::{cluster_singularity, ClusterSingularity, SingularityError};

use serde::Serialize;

use crate::equilibria::ClusterState;

/// Options of pseudo-arclength continuation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Continuation {
    /// First step length (in the Euclidean norm of (y, omega, lambda)).
    pub step: f64,
    /// Smallest step before giving up.
    pub min_step: f64,
    /// Largest step.
    pub max_step: f64,
    /// Most points on one branch.
    pub max_points: usize,
    /// The continued parameter stays in [low, high].
    pub bounds: (f64, f64),
    /// Newton tolerance of the corrector.
    pub tolerance: f64,
    /// Locate special points to this precision in the arclength.
    pub location_tolerance: f64,
    /// Where the branch ends because two clusters merge, locate that junction (as the
    /// transverse point of the merged cluster in the coarser reduction) and record it as a
    /// branch point of the branch. Off for atlases, whose branches all end at the symmetric
    /// state's own branch points.
    pub record_junctions: bool,
}

impl Continuation {
    /// Defaults for a parameter range.
    pub fn within(low: f64, high: f64) -> Self {
        Self {
            step: 0.01,
            min_step: 1e-7,
            max_step: 0.05,
            max_points: 5000,
            bounds: (low.min(high), low.max(high)),
            tolerance: 1e-11,
            location_tolerance: 1e-11,
            record_junctions: false,
        }
    }
}

/// Kinds of special points.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind")]
pub enum SpecialKind {
    /// Limit point (saddle node): the branch turns back in the parameter.
    #[serde(rename = "LP")]
    Fold,
    /// Branch point: another branch crosses.
    #[serde(rename = "BP")]
    BranchPoint,
    /// Hopf point of the system orbit, with the frequency of the crossing pair.
    #[serde(rename = "HB")]
    Hopf {
        /// Imaginary part of the crossing eigenvalues.
        frequency: f64,
    },
    /// Transverse (integrity) bifurcation of one cluster.
    #[serde(rename = "T")]
    Transverse {
        /// The cluster whose integrity exponent crosses zero.
        cluster: usize,
        /// Imaginary part of the crossing exponent (0 for a real crossing).
        frequency: f64,
    },
}

impl SpecialKind {
    /// The short label used in outputs: LP, BP, HB, T.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Fold => "LP",
            Self::BranchPoint => "BP",
            Self::Hopf { .. } => "HB",
            Self::Transverse { .. } => "T",
        }
    }
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint {
    /// The parameter value.
    pub parameter: f64,
    /// The cluster state.
    pub state: ClusterState,
    /// Unstable system-orbit directions.
    pub unstable_reduced: usize,
    /// Unstable transverse directions (with multiplicity).
    pub unstable_integrity: usize,
    /// All unstable directions in the full ensemble.
    pub unstable: usize,
}

/// A located special point.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecialPoint {
    /// What happens there.
    pub kind: SpecialKind,
    /// The parameter value.
    pub parameter: f64,
    /// The state there.
    pub state: ClusterState,
    /// Unstable directions just before (in the direction of continuation).
    pub unstable_before: usize,
    /// Unstable directions just after.
    pub unstable_after: usize,
    /// The vector z = (y, omega, lambda) there, for branch switching.
    pub z: Vec<f64>,
}

/// Why a branch ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// The parameter left its bounds.
    ParameterBound,
    /// The step fell below the minimum (the corrector kept failing).
    StepTooSmall,
    /// The point limit was reached.
    PointLimit,
    /// Two clusters merged: the branch reached a state of larger isotropy (for example sync).
    ClustersMerged,
    /// A state left the domain or the stability could not be computed.
    Failure(String),
}

/// A computed branch.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// Points in order of arclength.
    pub points: Vec<BranchPoint>,
    /// Special points found between them.
    pub special: Vec<SpecialPoint>,
    /// Why it ended.
    pub stop: StopReason,
}
