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
//!
//! At a branch point of any branch, [`switch_at_branch_point`] starts the crossing branch from
//! the algebraic branching equation, and [`continue_through_branch_points`] follows every
//! branch met that way to a chosen depth.
//!
//! Large fields (a pseudo-spectral PDE) have no cluster reduction to continue in; their
//! relative equilibria are followed matrix-free by [`RelativeEquilibriumContinuation`] in
//! `relative_equilibria.rs`, on the same pseudo-arclength engine with Krylov solves.

pub(crate) mod arclength;
mod atlas;
mod branch;
mod branching_equation;
mod curve;
mod detection;
mod error;
mod junction;
mod lyapunov;
mod problem;
mod relative_equilibria;
mod singularity;
pub mod switching;
mod windows;

pub use arclength::Unevaluable;
pub use atlas::{atlas, observed_atlas, Atlas, AtlasBranch, AtlasEnd, AtlasObserver, AtlasOptions};
pub(crate) use branch::step_control;
pub use branch::{continue_branch, continue_branch_until, step_onto_branch, tangent_through};
pub use branching_equation::{
    branches_through_branch_point, branching_direction, continue_through_branch_points,
    switch_at_branch_point, BranchSwitchError, SwitchedBranch,
};
pub use curve::{special_curve, CurveMeeting, MeetingKind, SpecialCurve};
pub use error::{ContinuationError, ContinuationOptionsError};
pub use problem::ClusterBranchProblem;
pub use relative_equilibria::{
    RelativeEquilibriumBranch, RelativeEquilibriumContinuation, RelativeEquilibriumEvent,
    RelativeEquilibriumPoint,
};
pub use singularity::{
    cluster_singularities_on, cluster_singularity, ClusterSingularity, SingularityError,
};
pub use windows::{
    observed_stability_windows, stability_windows, windows_of, Fraction, FractionWindows,
    StabilityWindow, WindowsError, WindowsObserver,
};

use serde::{Deserialize, Serialize};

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

    /// Checks that the options describe a continuation that can run: positive finite steps
    /// with min_step <= step <= max_step, positive tolerances, finite bounds with
    /// low <= high, and room for at least one point. [`continue_branch`] checks this first.
    pub fn validate(&self) -> Result<(), ContinuationOptionsError> {
        for (name, value) in [
            ("step", self.step),
            ("min_step", self.min_step),
            ("max_step", self.max_step),
            ("tolerance", self.tolerance),
            ("location_tolerance", self.location_tolerance),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ContinuationOptionsError::NotPositive { name, value });
            }
        }
        if !(self.min_step <= self.step && self.step <= self.max_step) {
            return Err(ContinuationOptionsError::StepOrder {
                min_step: self.min_step,
                step: self.step,
                max_step: self.max_step,
            });
        }
        let (low, high) = self.bounds;
        if !(low.is_finite() && high.is_finite() && low <= high) {
            return Err(ContinuationOptionsError::Bounds { low, high });
        }
        if self.max_points == 0 {
            return Err(ContinuationOptionsError::NoPoints);
        }
        Ok(())
    }
}

/// Where a branch should end before its bounds or point limit: user stops.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BranchStops {
    /// (coordinate, value): stop where state coordinate `coordinate` (cluster c, component i:
    /// c d + i) crosses `value`, at the located crossing.
    pub coordinates: Vec<(usize, f64)>,
    /// (name, value): stop where the model's observable `name` (of the full state) crosses
    /// `value`, at the located crossing.
    pub observables: Vec<(String, f64)>,
    /// (label, k): stop at the step holding the k-th special point labelled `label` (LP, BP,
    /// HB, T); later special points of that step are dropped.
    pub special_points: Vec<(&'static str, usize)>,
    /// Stop when the branch returns to its first point (a closed branch is traced once). On
    /// by default in [`BranchStops::closed_branches`].
    pub closed: bool,
    /// Stop after the point at which this flag is found set ([`StopReason::Interrupted`]),
    /// keeping the points found so far: Ctrl-C in the CLI.
    pub interrupt: Option<crate::interrupt::Interrupt>,
}

impl BranchStops {
    /// No user stops, but a closed branch ends when it has been traced once.
    pub fn closed_branches() -> Self {
        Self {
            closed: true,
            ..Self::default()
        }
    }

    /// True once the [`BranchStops::interrupt`] flag is set.
    pub fn interrupted(&self) -> bool {
        self.interrupt.as_ref().is_some_and(|i| i.is_requested())
    }
}

/// Kinds of special points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
        /// The cluster whose integrity exponent crosses zero (written counting from 1, as
        /// every output numbers clusters).
        #[serde(with = "crate::symmetry::cluster_number")]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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

/// How precisely a special point was located.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "refinement", rename_all = "kebab-case")]
pub enum Refinement {
    /// To the location tolerance in arclength.
    Converged,
    /// The zero search met a point it could not evaluate (as at a branch point, where the
    /// corrector can fail): the point reported is the nearest evaluated one, within
    /// `bracket` (in arclength) of the zero.
    Unrefined {
        /// Arclength of the bracket that still holds the zero.
        bracket: f64,
        /// What could not be evaluated.
        reason: Unevaluable,
    },
}

/// A located special point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// The branch's unit direction there in z (the secant of the step that held the point),
    /// which tells the branch already followed from the other one at a branch point.
    pub tangent: Vec<f64>,
    /// Whether it was located to the tolerance.
    pub refinement: Refinement,
}

/// Why a branch ended. Read back from JSON except for a [`StopReason::Failure`], whose error
/// JSON cannot give back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// The parameter reached its bound: the last point lies on it.
    ParameterBound,
    /// The step fell below the minimum (the corrector kept failing).
    StepTooSmall,
    /// The point limit was reached.
    PointLimit,
    /// Two clusters merged: the branch reached a state of larger isotropy (for example sync).
    ClustersMerged,
    /// The caller asked to stop (an interrupt); the points found so far are kept.
    Interrupted,
    /// A state coordinate reached the value of a [`BranchStops`] condition; the branch ends
    /// at the located point.
    CoordinateValue {
        /// Index of the coordinate in the cluster state (cluster c, component i: c d + i).
        coordinate: usize,
        /// The value it reached.
        value: f64,
    },
    /// A model observable reached the value of a [`BranchStops`] condition; the branch ends
    /// at the located point.
    ObservableValue {
        /// The observable's name.
        observable: String,
        /// The value it reached.
        value: f64,
    },
    /// The k-th special point of a kind was found (AUTO's STOP = LP3); the branch ends at the
    /// step that holds it.
    SpecialPointCount {
        /// The kind's label (LP, BP, HB, T).
        kind: String,
        /// How many of them.
        count: usize,
    },
    /// The branch came back to its first point: a closed branch, traced once.
    ClosedBranch,
    /// The branch could not be continued: a state left the domain, a tangent did not exist,
    /// or the stability could not be computed.
    #[serde(skip_deserializing)]
    Failure(ContinuationError),
}

/// A computed branch. As JSON (serde) it reads back equal, bit for bit, when every number in
/// it is finite and it did not end in a [`StopReason::Failure`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// Points in order of arclength.
    pub points: Vec<BranchPoint>,
    /// Special points found between them.
    pub special: Vec<SpecialPoint>,
    /// Why it ended.
    pub stop: StopReason,
}

#[cfg(test)]
mod tests {
    use super::{Continuation, ContinuationOptionsError};

    #[test]
    fn options_name_what_is_unusable() {
        let defaults = Continuation::within(1.0, -2.0);
        assert_eq!(defaults.bounds, (-2.0, 1.0));
        assert_eq!(defaults.validate(), Ok(()));
        let with = |change: fn(&mut Continuation)| {
            let mut options = defaults;
            change(&mut options);
            options.validate()
        };
        assert_eq!(
            with(|o| o.step = 0.0),
            Err(ContinuationOptionsError::NotPositive {
                name: "step",
                value: 0.0
            })
        );
        assert!(matches!(
            with(|o| o.tolerance = f64::NAN),
            Err(ContinuationOptionsError::NotPositive {
                name: "tolerance",
                ..
            })
        ));
        assert_eq!(
            with(|o| o.location_tolerance = -1.0),
            Err(ContinuationOptionsError::NotPositive {
                name: "location_tolerance",
                value: -1.0
            })
        );
        assert!(matches!(
            with(|o| o.step = 0.1),
            Err(ContinuationOptionsError::StepOrder { step, .. }) if step == 0.1
        ));
        assert!(matches!(
            with(|o| o.min_step = 0.02),
            Err(ContinuationOptionsError::StepOrder { .. })
        ));
        // The limits themselves are allowed.
        assert_eq!(with(|o| o.step = o.max_step), Ok(()));
        assert_eq!(with(|o| o.min_step = o.step), Ok(()));
        assert_eq!(
            with(|o| o.bounds = (0.5, 0.0)),
            Err(ContinuationOptionsError::Bounds {
                low: 0.5,
                high: 0.0
            })
        );
        assert!(matches!(
            with(|o| o.bounds.1 = f64::INFINITY),
            Err(ContinuationOptionsError::Bounds { .. })
        ));
        assert_eq!(with(|o| o.bounds = (0.5, 0.5)), Ok(()));
        assert_eq!(
            with(|o| o.max_points = 0),
            Err(ContinuationOptionsError::NoPoints)
        );
        assert_eq!(
            with(|o| o.step = -1.0).unwrap_err().to_string(),
            "`step` must be a positive finite number, got -1"
        );
    }
}
