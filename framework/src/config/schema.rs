//! The TOML schema: one struct per table, unknown keys rejected.
//!
//! Every key, its type and default is listed in `docs/config.md`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// `[model]`: which model, how many units, parameter values, plugin-specific options.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// A built-in model by name (`clusterfold models` lists them).
    pub plugin: Option<String>,
    /// A model plugin loaded from a shared library, relative to the config file.
    pub path: Option<PathBuf>,
    /// Number of units N of an ensemble.
    pub units: Option<usize>,
    /// Parameter values by name; parameters not given keep their defaults.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// Model-specific options, passed to the model unchanged.
    #[serde(default)]
    pub options: toml::Table,
}

/// `[output]`: where results go.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Output directory (relative to the working directory); `--out` overrides it.
    pub directory: Option<PathBuf>,
    /// Write plots (default true).
    pub plots: Option<bool>,
    /// The image format of the bifurcation diagrams of `continuation` and `atlas`: `png`
    /// (default), `svg` or `pdf`.
    pub diagram_format: Option<String>,
    /// What those diagrams plot against the parameter, as `clusterfold plot --coordinate`
    /// takes it (`norm`, `|W| (cluster 2)`, `x (cluster 1)`); default: |W| of cluster 1 for a
    /// complex component, else cluster 1's first component that varies.
    pub diagram_coordinate: Option<String>,
}

/// `[limits]`: how much memory and disk a run may plan to use. Every analysis estimates what
/// it would hold and write before it allocates, and is refused with the estimate when that
/// exceeds a limit.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSection {
    /// Memory in GB (10^9 bytes; default 8).
    pub memory_gb: Option<f64>,
    /// Disk in GB for the files an analysis writes (default 100).
    pub disk_gb: Option<f64>,
}

/// Integration methods by config name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Classical Runge-Kutta, fixed step `dt`.
    Rk4,
    /// Adaptive Dormand-Prince 5(4) with `rtol`, `atol`.
    DormandPrince,
    /// Adams-Bashforth-Moulton 4 (PECE), fixed step `dt`: the paper's method.
    AdamsBashforthMoulton,
    /// Rosenbrock ROS2 for stiff problems, fixed step `dt`.
    Rosenbrock,
    /// Exponential time differencing RK4 for semilinear (pseudo-spectral) fields, fixed `dt`.
    Etdrk4,
}

/// Kinds of initial state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitialKind {
    /// Every unit at the same `value`.
    Sync,
    /// Every component uniform in [-amplitude, amplitude], from `seed`.
    Random,
    /// Clusters of `sizes` units at `values`.
    Partition,
    /// Read from a `.npy` or `.csv` file at `path`.
    File,
}

/// `initial = { kind = ..., ... }` of a simulation. Which keys apply depends on `kind`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    /// Which kind of initial state.
    pub kind: InitialKind,
    /// `sync`: the state of one unit (default: 1 in the first coordinate, 0 elsewhere).
    pub value: Option<Vec<f64>>,
    /// `partition`: the number of units in each cluster, summing to N.
    pub sizes: Option<Vec<usize>>,
    /// `partition`: one unit state per cluster.
    pub values: Option<Vec<Vec<f64>>>,
    /// `random`: half-width of the uniform distribution (default 1).
    pub amplitude: Option<f64>,
    /// `sync`, `partition`: standard deviation of Gaussian noise added to every component
    /// (default 0).
    pub noise: Option<f64>,
    /// `random`, and `sync`/`partition` with noise: the seed (default 0).
    pub seed: Option<u64>,
    /// `file`: a `.npy` (1-D state, or 2-D whose last row is used) or `.csv` file, relative to
    /// the config file.
    pub path: Option<PathBuf>,
}

/// `[[analysis]]` with `kind = "simulate"`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SimulateSection {
    /// Always `"simulate"`.
    pub kind: String,
    /// Name of the output subdirectory (default `simulate`).
    pub name: Option<String>,
    /// Start time (default 0).
    #[serde(default)]
    pub t_start: f64,
    /// End time.
    pub t_end: f64,
    /// Integration method (default `adams-bashforth-moulton`).
    pub method: Option<Method>,
    /// Step of fixed-step methods (default 0.01).
    pub dt: Option<f64>,
    /// Relative tolerance of `dormand-prince` (default 1e-8).
    pub rtol: Option<f64>,
    /// Absolute tolerance of `dormand-prince` (default 1e-10).
    pub atol: Option<f64>,
    /// Number of equally spaced samples from t_start to t_end (default 1001).
    pub samples: Option<usize>,
    /// Most integration steps (default 10^8): an adaptive method stops with an error there, a
    /// fixed-step run that would need more is refused before it starts.
    pub max_steps: Option<u64>,
    /// Sample every k steps instead of at equally spaced times.
    pub sample_every: Option<usize>,
    /// The initial state.
    pub initial: InitialSection,
    /// Cluster detection over time (`clusters.csv`); on by default for fields on a grid.
    pub clusters: Option<ClustersSection>,
    /// Stream samples to `trajectory.npy` as they come instead of holding them in memory
    /// (default: when the trajectory would exceed 256 MiB).
    pub stream: Option<bool>,
    /// Times at which to draw the state in the complex plane (`snapshots.png`, the sample
    /// nearest each time); for units of one complex value.
    pub snapshots: Option<Vec<f64>>,
}

/// `clusters = { ... }` of a simulation: how clusters are detected in each sample.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ClustersSection {
    /// The resolution relative to the state's spread (default 0.03 on a field, 0.01 otherwise).
    pub tolerance: Option<f64>,
    /// Clusters with a smaller share of the units merge into the nearest one (default 0.05
    /// on a field, whose domain walls hold points between the plateaus, 0 otherwise).
    pub min_fraction: Option<f64>,
}

/// `start = { ... }`: which cluster state an analysis starts from.
///
/// Either `state`, a state the model knows by name (for Stuart-Landau `sync`, `anti-phase`,
/// `balanced`, `balanced-other`), or `partition` with `guess`, one unit state per cluster, or
/// `from` with `row` or `label`, a point an earlier run saved.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StartSection {
    /// A `special_points.csv` or `branches.csv` an earlier run wrote (relative to the config
    /// file): the state and the continued parameter's value are read from row `row`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub from: Option<String>,
    /// The row of `from` (1: the first under the header).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub row: Option<usize>,
    /// The row of `from` by its special point's kind (`HB`, `LP`, `BP`, `T`; AUTO's restart
    /// label): the only row of that kind, or, with `row`, a check that the row has it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// A named state.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub state: Option<String>,
    /// Cluster sizes, summing to the number of units.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub partition: Option<Vec<usize>>,
    /// One unit state per cluster.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub guess: Option<Vec<Vec<f64>>>,
    /// A guess of the rotation frequency (default: estimated from the guess).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequency: Option<f64>,
}

/// One axis of a parameter grid.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSection {
    /// The parameter varied along this axis.
    pub parameter: String,
    /// First and last value.
    pub range: [f64; 2],
    /// Number of grid points, both ends included (at least 2).
    pub points: usize,
}

/// `[[analysis]]` with `kind = "stability"`: one cluster state at one parameter point.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StabilitySection {
    /// Always `"stability"`.
    pub kind: String,
    /// Output name (default `stability`).
    pub name: Option<String>,
    /// Ensemble size for this analysis, replacing `[model] units`.
    pub units: Option<usize>,
    /// Parameter values for this analysis, on top of `[model] parameters`.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// The state.
    pub start: StartSection,
}

/// `[[analysis]]` with `kind = "scan"`: a cluster state followed over a 2D parameter grid.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScanSection {
    /// Always `"scan"`.
    pub kind: String,
    /// Output name (default `scan`).
    pub name: Option<String>,
    /// Ensemble size for this analysis, replacing `[model] units`.
    pub units: Option<usize>,
    /// Fixed parameter values for this analysis, on top of `[model] parameters`.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// The state followed.
    pub start: StartSection,
    /// Horizontal axis (varied within a row, carrying the solution along).
    pub x: AxisSection,
    /// Vertical axis (one row per value; rows run in parallel).
    pub y: AxisSection,
    /// Additional random starting guesses per grid point where carrying fails (default 0).
    pub multistart: Option<usize>,
    /// Seed of the multistart guesses (default 0).
    pub seed: Option<u64>,
    /// Closed-form conditions of the model to draw as curves (their zero sets).
    #[serde(default)]
    pub curves: Vec<String>,
}

/// `[[analysis]]` with `kind = "continuation"`: one branch of cluster states in one parameter.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContinuationSection {
    /// Always `"continuation"`.
    pub kind: String,
    /// Output name (default `continuation`).
    pub name: Option<String>,
    /// Ensemble size for this analysis, replacing `[model] units`.
    pub units: Option<usize>,
    /// Parameter values for this analysis, on top of `[model] parameters`.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// The continued parameter.
    pub parameter: String,
    /// Its bounds; the branch starts at the value in `parameters` (or `[model]`).
    pub range: [f64; 2],
    /// The starting state (solved at the start value).
    pub start: StartSection,
    /// `both` (default), `up` or `down` from the start.
    pub direction: Option<String>,
    /// First step (default 0.01).
    pub step: Option<f64>,
    /// Largest step (default 0.05).
    pub max_step: Option<f64>,
    /// Most points per direction (default 5000).
    pub max_points: Option<usize>,
    /// A second parameter: continue every fold and real transverse point of the branch in the
    /// plane of `parameter` and this one (writes `curves.csv`, `curves.png`).
    pub second_parameter: Option<String>,
    /// Bounds of the second parameter (required with `second_parameter`).
    pub second_range: Option<[f64; 2]>,
    /// At every branch point found, follow the crossing branch (both halves), and so on to
    /// this many switches (default 0: none).
    pub switch_depth: Option<usize>,
    /// End a branch where a state coordinate or a model observable reaches a value:
    /// `[{ coordinate = "x", value = -0.25 }]` (a component name, of cluster 1, or
    /// `"x (cluster 2)"` as in `branches.csv`), `[{ observable = "radius", value = 0.5 }]`.
    #[serde(default)]
    pub stop_at: Vec<StopAtSection>,
    /// End a branch at the k-th special point of a kind: `{ LP = 3 }` (LP, BP, HB, T).
    #[serde(default)]
    pub stop_after: BTreeMap<String, usize>,
    /// Follow the periodic orbits born at every Hopf point of the branch (writes
    /// `orbits.csv`, `orbit_special_points.csv`, `orbits.npy` and draws them in the diagram).
    pub orbits: Option<OrbitsSection>,
}

/// `[analysis.orbits]` of a continuation: the branches of periodic orbits (relative periodic
/// orbits in the co-rotating frame of a model with the phase rotation) born at its Hopf points,
/// by orthogonal collocation, within the continuation's `range`.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitsSection {
    /// Mesh intervals over one period (default 40).
    pub intervals: Option<usize>,
    /// Collocation degree, 1 to 7 (default 4).
    pub degree: Option<usize>,
    /// L2 amplitude of the first orbit off the Hopf point (default 1e-3).
    pub amplitude: Option<f64>,
    /// First step (default 0.02, in the L2 norm of the orbit and the period and parameter).
    pub step: Option<f64>,
    /// Largest step (default 0.1).
    pub max_step: Option<f64>,
    /// Most orbits per branch (default 500).
    pub max_points: Option<usize>,
    /// A branch ends where the period exceeds this (default 1000).
    pub max_period: Option<f64>,
    /// At every period doubling found, follow the branch of twice the period, and on those
    /// again, to this many doublings (default 0: none).
    pub doublings: Option<usize>,
}

/// One `stop_at` condition of a continuation: a coordinate or an observable (one of the two)
/// and its value.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StopAtSection {
    /// The coordinate: a component name (of cluster 1) or `"name (cluster c)"`.
    pub coordinate: Option<String>,
    /// Or the name of one of the model's observables (functions of the full state).
    pub observable: Option<String>,
    /// The value at which the branch ends.
    pub value: f64,
}

/// `[[analysis]]` with `kind = "atlas"`: every cluster branch born at the synchronized state.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AtlasSection {
    /// Always `"atlas"`.
    pub kind: String,
    /// Output name (default `atlas`).
    pub name: Option<String>,
    /// Ensemble size for this analysis, replacing `[model] units`.
    pub units: Option<usize>,
    /// Parameter values for this analysis, on top of `[model] parameters`.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// The continued parameter.
    pub parameter: String,
    /// The parameter path; the synchronized state is continued from its first value.
    pub range: [f64; 2],
    /// The synchronized state (default `{ state = "sync" }`).
    pub start: Option<StartSection>,
    /// 2: two-cluster branches (default); 3: also the three-cluster branches born on them.
    pub clusters: Option<usize>,
    /// First step (default 0.01).
    pub step: Option<f64>,
    /// Largest step (default 0.05).
    pub max_step: Option<f64>,
    /// Follow the periodic orbits born at every Hopf and oscillatory transverse point of the
    /// branches (as in a continuation).
    pub orbits: Option<OrbitsSection>,
}

/// `[[analysis]]` with `kind = "singularity"`: the cluster singularity of a mean-coupled model
/// in the plane of two parameters (where the eps -> 0 saddle node of the most unbalanced
/// two-cluster state meets the transverse bifurcation of sync).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SingularitySection {
    /// Always `"singularity"`.
    pub kind: String,
    /// Output name (default `singularity`).
    pub name: Option<String>,
    /// Ensemble size for this analysis, replacing `[model] units`.
    pub units: Option<usize>,
    /// Parameter values for this analysis, on top of `[model] parameters`.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// The first parameter (the one along which sync meets its transverse bifurcation).
    pub first: String,
    /// The second parameter.
    pub second: String,
    /// Where Newton's method starts, as [first, second].
    pub guess: [f64; 2],
    /// The synchronized state (default `{ state = "sync" }`), solved at the guess.
    pub start: Option<StartSection>,
}

/// `[[analysis]]` with `kind = "relative-equilibrium"`: a state of a large field (a simulated
/// spatial cluster state, say) refined as a relative equilibrium by Newton-Krylov, with the
/// continuous symmetries that move it frozen; its leading eigenvalues; and optionally its
/// branch in one parameter.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RelativeEquilibriumSection {
    /// Always `"relative-equilibrium"`.
    pub kind: String,
    /// Output name (default `relative-equilibrium`).
    pub name: Option<String>,
    /// Parameter values for this analysis, on top of `[model] parameters`.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// Start from the final state of this earlier `simulate` analysis of the same file (taken
    /// when that analysis has run, never from an older output).
    pub from: Option<String>,
    /// Or start from a state described as a simulation's `initial`.
    pub initial: Option<InitialSection>,
    /// Newton tolerance on max |G| (default 1e-10).
    pub tolerance: Option<f64>,
    /// How many leading eigenvalues (default 6; 0 skips the spectrum).
    pub eigenvalues: Option<usize>,
    /// The real shift sigma of the shift-invert eigensolver, right of the eigenvalues wanted
    /// (default 0.5).
    pub shift: Option<f64>,
    /// Follow the state in one parameter.
    pub continuation: Option<BranchSection>,
}

/// `continuation = { ... }` of a `relative-equilibrium` analysis.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BranchSection {
    /// The continued parameter.
    pub parameter: String,
    /// Its bounds; the branch starts at the analysis' value.
    pub range: [f64; 2],
    /// `both` (default), `up` or `down` from the start.
    pub direction: Option<String>,
    /// First step (default 0.01), in the norm |dz|^2 = |dx|^2 / N + |d omega|^2 + d lambda^2.
    pub step: Option<f64>,
    /// Largest step (default 0.05).
    pub max_step: Option<f64>,
    /// Most points per direction (default 200).
    pub max_points: Option<usize>,
}

/// `[[analysis]]` with `kind = "sweep"`: a simulated state carried along a path through
/// parameter space, with noise and settling at each point (a persistence sweep).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    /// Always `"sweep"`.
    pub kind: String,
    /// Output name (default `sweep`).
    pub name: Option<String>,
    /// Ensemble size for this analysis, replacing `[model] units`.
    pub units: Option<usize>,
    /// Fixed parameter values for this analysis, on top of `[model] parameters`.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// The parameter moved (a one-parameter path over `range`).
    pub parameter: Option<String>,
    /// Its range [a, b].
    pub range: Option<[f64; 2]>,
    /// Or a polyline in the plane of two parameters.
    pub path: Option<SweepPathSection>,
    /// Distance between consecutive points (adjusted to divide the range or each segment).
    pub step: f64,
    /// One parameter: `up` (default), `down`, `up-down`, `down-up`; a polyline: `forward`
    /// (default) or `forward-back`.
    pub direction: Option<String>,
    /// Simulated time per point (in the adaptive mode, the cap's default is 20 times this).
    pub settle: f64,
    /// `fixed` (default) or `adaptive`.
    pub mode: Option<String>,
    /// Fixed mode: end a point once the state is stationary (default false).
    pub early_stop: Option<bool>,
    /// Adaptive mode: the longest simulation of one point (default 20 x settle).
    pub cap: Option<f64>,
    /// When a state counts as stationary.
    pub stationary: Option<StationarySection>,
    /// Standard deviation of the noise added to every component at each point (default 1e-5).
    pub noise: Option<f64>,
    /// Seed of the noise (default 0).
    pub seed: Option<u64>,
    /// Integration method (default `adams-bashforth-moulton`).
    pub method: Option<Method>,
    /// Step of fixed-step methods (default 0.01).
    pub dt: Option<f64>,
    /// Relative tolerance of `dormand-prince` (default 1e-8).
    pub rtol: Option<f64>,
    /// Absolute tolerance of `dormand-prince` (default 1e-10).
    pub atol: Option<f64>,
    /// The state at the first point, described as a simulation's `initial`.
    pub initial: Option<InitialSection>,
    /// Or the final state of this earlier `simulate` or `sweep` analysis of the same file.
    pub from: Option<String>,
    /// Or a cluster state (a named state, or a partition with a guess), solved at the first
    /// point of the path: the full state with its clusters exactly in place.
    pub start: Option<StartSection>,
    /// Run independent copies of the path, one per value of a parameter the path keeps
    /// fixed, in parallel.
    pub across: Option<AcrossSection>,
    /// How clusters are detected (default tolerance 0.01).
    pub clusters: Option<ClustersSection>,
}

/// `across = { ... }` of a sweep: one independent copy of the path per value.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AcrossSection {
    /// The parameter, fixed along each copy.
    pub parameter: String,
    /// Its value on each copy; copy k's noise is seeded with `seed + k`.
    pub values: Vec<f64>,
}

/// `path = { ... }` of a sweep: a polyline in two parameters.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepPathSection {
    /// The two parameters, as [first, second].
    pub parameters: [String; 2],
    /// The vertices, each [first, second].
    pub vertices: Vec<[f64; 2]>,
    /// Return to the first vertex (a closed loop; default false).
    pub closed: Option<bool>,
}

/// `stationary = { ... }` of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StationarySection {
    /// Time between two looks at the state (default 10).
    pub window: Option<f64>,
    /// Largest relative speed off the group orbit, |f(x) - omega T x| / |x| (default 1e-7).
    pub tolerance: Option<f64>,
}

/// `[[analysis]]` with `kind = "exponents"`: Lyapunov exponents along a trajectory by the QR
/// method, and the time-averaged integrity exponents of a cluster state's clusters.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ExponentsSection {
    /// Always `"exponents"`.
    pub kind: String,
    /// Output name (default `exponents`).
    pub name: Option<String>,
    /// Ensemble size for this analysis, replacing `[model] units`.
    pub units: Option<usize>,
    /// Parameter values for this analysis, on top of `[model] parameters`.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// The start, as a simulation's `initial`.
    pub initial: Option<InitialSection>,
    /// Or the final state of an earlier `simulate` or `sweep`.
    pub from: Option<String>,
    /// Or a cluster state, solved by Newton first.
    pub start: Option<StartSection>,
    /// How many exponents (default: all for a state of at most 64 components, else 8).
    pub count: Option<usize>,
    /// The time-averaged integrity exponents of every cluster of at least two units (needs
    /// `start` or an `initial` of kind `partition`; default true when one is given).
    pub integrity: Option<bool>,
    /// Time between two orthonormalisations (default 1).
    pub interval: Option<f64>,
    /// Time before the averaging starts (default 100).
    pub transient: Option<f64>,
    /// Averaging time (default 1000).
    pub duration: Option<f64>,
    /// Batches for the standard errors (default 10).
    pub batches: Option<usize>,
    /// Seed of the initial tangent vectors (default 0).
    pub seed: Option<u64>,
    /// Integration method (default `rk4`).
    pub method: Option<Method>,
    /// Step of fixed-step methods (default 0.01).
    pub dt: Option<f64>,
    /// Relative tolerance of `dormand-prince` (default 1e-8).
    pub rtol: Option<f64>,
    /// Absolute tolerance of `dormand-prince` (default 1e-10).
    pub atol: Option<f64>,
}

/// `[[analysis]]` with `kind = "windows"`: the stability windows of every two-cluster state
/// (N - x, x) along a parameter, for a list of ensemble sizes N, from the reduction with the
/// cluster fraction eps = x / N.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WindowsSection {
    /// Always `"windows"`.
    pub kind: String,
    /// Output name (default `windows`).
    pub name: Option<String>,
    /// Parameter values for this analysis, on top of `[model] parameters`.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// The parameter along which the windows lie.
    pub parameter: String,
    /// Its range; the synchronized state is continued from its first value.
    pub range: [f64; 2],
    /// The ensemble sizes N.
    pub ensembles: Vec<usize>,
    /// The synchronized state (default `{ state = "sync" }`).
    pub start: Option<StartSection>,
    /// First step (default 0.01).
    pub step: Option<f64>,
    /// Largest step (default 0.05).
    pub max_step: Option<f64>,
    /// Closed-form conditions of the model whose zeros along the range are marked.
    #[serde(default)]
    pub curves: Vec<String>,
}

/// The analysis kinds this version knows.
pub const ANALYSIS_KINDS: &[&str] = &[
    "simulate",
    "stability",
    "scan",
    "continuation",
    "atlas",
    "singularity",
    "relative-equilibrium",
    "sweep",
    "exponents",
    "windows",
];
