//! The periodic orbits of a `continuation` with `[analysis.orbits]`: the branch born at each
//! Hopf point of the computed branches, and at each oscillatory transverse point (an
//! equivariant Hopf point: a complex pair of integrity exponents crosses, and the orbits born
//! there split the cluster, in every partition with that cluster in two pieces), followed
//! within the continuation's range, and its outputs: `orbits.csv` (one row per orbit), `orbit_special_points.csv` (LPC, PD, BPC, NS, T),
//! `orbits.npy` (the profiles), `orbit_times.npy` (their node times) and the orbits' largest
//! and smallest values in the diagram. With `doublings`, the branches born at the period
//! doublings of these are followed too.

use serde_json::{json, Value};

use super::progress::RangeProgress;
use super::record::RecordBuilder;
use super::replot::{self, WrittenOrbits};
use super::saved_point::SavedOrbit;
use super::{AnalysisError, Context};
use crate::config::OrbitsSection;
use crate::continuation::arclength::CurveEquations;
use crate::continuation::switching::split_partitions;
use crate::continuation::{Branch, Refinement, SpecialKind};
use crate::model::Model;
use crate::orbits::{
    continue_orbits, orbit_from_hopf, orbit_from_period_doubling, CollocationMesh, OrbitBranch,
    OrbitOptions, OrbitPoint, OrbitSpecialKind, OrbitSpecialPoint, PeriodicOrbitProblem,
};
use crate::output::csv::{self, Cell};
use crate::output::npy;
use crate::reduce::ClusterField;
use crate::symmetry::Partition;
use crate::tolerance::REAL_EIGENVALUE;

/// A branch of orbits and the point it was born at.
pub(super) struct BornOrbits {
    /// Index of the equilibrium branch (of the orbit branch, for PD) and of the point among its
    /// special points.
    pub born_at: (usize, usize),
    /// HB, T for an oscillatory transverse point, PD for a period doubling.
    pub origin: &'static str,
    /// The parameter of that point.
    pub parameter: f64,
    /// The partition the orbits live in (finer than the branch's when born at T).
    pub partition: Partition,
    /// The orbits.
    pub branch: OrbitBranch,
}

/// Where a branch of orbits starts: an equilibrium of `partition` at a Hopf point of its
/// reduction.
struct Start {
    born_at: (usize, usize),
    origin: &'static str,
    partition: Partition,
    clusters: Vec<f64>,
    frequency: f64,
    parameter: f64,
}

/// The starts at the special points of `branches`: every Hopf point, and every oscillatory
/// transverse point in each of its split partitions; each point once (both directions of a
/// continuation may reach the same one).
fn starts(model: &dyn Model, branches: &[&Branch]) -> Vec<Start> {
    let d = model.layout().unit_dimension;
    let mut starts: Vec<Start> = Vec::new();
    for (b, branch) in branches.iter().enumerate() {
        for (s, special) in branch.special.iter().enumerate() {
            let seen = |starts: &[Start], origin: &str| {
                starts
                    .iter()
                    .any(|o| o.origin == origin && (o.parameter - special.parameter).abs() < 1e-8)
            };
            let frequency = special.state.frequency.unwrap_or(0.0);
            match special.kind {
                SpecialKind::Hopf { .. } if !seen(&starts, "HB") => starts.push(Start {
                    born_at: (b, s),
                    origin: "HB",
                    partition: special.state.partition.clone(),
                    clusters: special.state.clusters.clone(),
                    frequency,
                    parameter: special.parameter,
                }),
                SpecialKind::Transverse {
                    cluster,
                    frequency: crossing,
                } if crossing.abs() > REAL_EIGENVALUE && !seen(&starts, "T") => {
                    for split in split_partitions(&special.state, cluster, d) {
                        starts.push(Start {
                            born_at: (b, s),
                            origin: "T",
                            partition: split.partition,
                            clusters: split.clusters,
                            frequency,
                            parameter: special.parameter,
                        });
                    }
                }
                _ => {}
            }
        }
    }
    starts
}

/// What [`follow`] computed: the branches, and the Hopf points where none could be started.
pub(super) struct PeriodicBranches {
    pub born: Vec<BornOrbits>,
    pub failures: Vec<(f64, String)>,
}

impl PeriodicBranches {
    /// The most mesh nodes of an orbit (a doubled orbit has twice its parent's).
    fn nodes(&self) -> usize {
        self.born
            .iter()
            .flat_map(|o| o.branch.points.iter())
            .map(|p| p.times.len())
            .max()
            .unwrap_or(0)
    }
}

/// The options of a section, within the continuation's parameter bounds.
fn options(section: &OrbitsSection, bounds: (f64, f64)) -> OrbitOptions {
    let mut options = OrbitOptions::within(bounds.0, bounds.1);
    let c = &mut options.continuation;
    if let Some(step) = section.step {
        c.step = step;
    }
    if let Some(max) = section.max_step {
        c.max_step = max;
    }
    c.step = c.step.min(c.max_step);
    if let Some(points) = section.max_points {
        c.max_points = points;
    }
    if let Some(period) = section.max_period {
        options.max_period = period;
    }
    options
}

/// What every branch of orbits of one analysis shares: its options and its progress bar.
struct Follower<'c, 'a> {
    section: &'c OrbitsSection,
    context: &'c Context<'a>,
    options: OrbitOptions,
    amplitude: f64,
    progress: RangeProgress,
}

impl Follower<'_, '_> {
    fn new<'c, 'a>(
        section: &'c OrbitsSection,
        context: &'c Context<'a>,
        bounds: (f64, f64),
    ) -> Follower<'c, 'a> {
        Follower {
            section,
            context,
            options: options(section, bounds),
            amplitude: section.amplitude.unwrap_or(1e-3),
            progress: RangeProgress::new(
                context.options.show_progress,
                "orbits",
                bounds.0,
                bounds.1,
            ),
        }
    }

    /// The branch of `problem` from its orbit z along t (`origin` at `parameter`, born at
    /// `born_at`), then the branches born at its period doublings, and at theirs, to the
    /// section's depth; each appended to `computed`.
    #[allow(clippy::too_many_arguments)]
    fn branch_and_doublings(
        &self,
        computed: &mut PeriodicBranches,
        problem: PeriodicOrbitProblem<'_>,
        z: &[f64],
        t: &[f64],
        origin: &'static str,
        born_at: (usize, usize),
        parameter: f64,
        partition: &Partition,
    ) {
        let follow_one = |problem: &PeriodicOrbitProblem<'_>, z: &[f64], t: &[f64]| {
            let label = format!("{partition} orbits from {origin} at {parameter:.6}");
            continue_orbits(problem, z, t, &self.options, |point| {
                self.progress.update(point.parameter, || {
                    format!("{label}: T = {:.4}", point.period)
                });
                !self.context.interrupt.is_requested()
            })
        };
        let born = &mut computed.born;
        let first = born.len();
        born.push(BornOrbits {
            born_at,
            origin,
            parameter,
            partition: partition.clone(),
            branch: follow_one(&problem, z, t),
        });
        // The period doublings of this branch, and of the doubled ones, to the chosen depth:
        // (index of the branch, its problem, depth of the doublings that led to it).
        let mut queue = vec![(first, problem, 0)];
        while let Some((parent, problem, depth)) = queue.pop() {
            if depth >= self.section.doublings.unwrap_or(0) || self.context.interrupt.is_requested()
            {
                continue;
            }
            let doublings: Vec<(usize, OrbitSpecialPoint)> = born[parent]
                .branch
                .special
                .iter()
                .enumerate()
                .filter(|(_, s)| s.kind == OrbitSpecialKind::PeriodDoubling)
                .map(|(k, s)| (k, s.clone()))
                .collect();
            for (k, point) in doublings {
                let lambda = point.point.parameter;
                match orbit_from_period_doubling(
                    &problem,
                    &point,
                    self.amplitude,
                    self.options.continuation.tolerance,
                ) {
                    Ok((doubled, z, t)) => {
                        let branch = follow_one(&doubled, &z, &t);
                        born.push(BornOrbits {
                            born_at: (parent, k),
                            origin: "PD",
                            parameter: lambda,
                            partition: partition.clone(),
                            branch,
                        });
                        queue.push((born.len() - 1, doubled, depth + 1));
                    }
                    Err(e) => computed.failures.push((lambda, e.to_string())),
                }
            }
        }
    }
}

/// Follows the orbits born at every Hopf point and oscillatory transverse point of
/// `branches`, in the co-rotating frame when the model has the phase rotation. A point where
/// no orbit starts is noted, not fatal.
pub(super) fn follow(
    section: &OrbitsSection,
    context: &Context<'_>,
    parameter: usize,
    branches: &[&Branch],
    bounds: (f64, f64),
) -> Result<PeriodicBranches, AnalysisError> {
    let mesh =
        CollocationMesh::uniform(section.intervals.unwrap_or(40), section.degree.unwrap_or(4))
            .map_err(|e| context.failure(e.to_string()))?;
    let follower = Follower::new(section, context, bounds);
    let p = context.parameters.values();
    let model = context.model;
    let mut computed = PeriodicBranches {
        born: Vec::new(),
        failures: Vec::new(),
    };
    for start in starts(model, branches) {
        if context.interrupt.is_requested() {
            break;
        }
        let field = ClusterField::new(model, start.partition.clone())
            .map_err(|e| context.failure(e.to_string()))?;
        let mut problem =
            PeriodicOrbitProblem::new(field, parameter, p.to_vec(), mesh.clone(), true);
        let first = orbit_from_hopf(
            &mut problem,
            &start.clusters,
            start.frequency,
            start.parameter,
            follower.amplitude,
            follower.options.continuation.tolerance,
        );
        let (z, tangent) = match first {
            Ok(first) => first,
            Err(e) => {
                computed.failures.push((start.parameter, e.to_string()));
                continue;
            }
        };
        follower.branch_and_doublings(
            &mut computed,
            problem,
            &z,
            &tangent,
            start.origin,
            start.born_at,
            start.parameter,
            &start.partition,
        );
    }
    follower
        .progress
        .finish(&format!("{} branches of orbits", computed.born.len()));
    Ok(computed)
}

/// Follows the branch of orbits through a saved orbit, in continued parameter number
/// `parameter` (the context's parameters hold the saved one's value): on the saved mesh (its
/// node times, with the section's degree), corrected onto the collocation equations at the
/// start value, then along the branch in each of `directions` (+1: the parameter rising at
/// the start). From a saved period doubling (`PD`) the branch of twice the period is followed
/// instead, along the Floquet mode of its multiplier -1. Period doublings met on the way are
/// followed to the section's `doublings` depth, as for orbits born at Hopf points.
pub(super) fn follow_saved(
    section: &OrbitsSection,
    context: &Context<'_>,
    parameter: usize,
    saved: &SavedOrbit,
    bounds: (f64, f64),
    directions: &[f64],
) -> Result<PeriodicBranches, AnalysisError> {
    let degree = section.degree.unwrap_or(4);
    let mesh = CollocationMesh::from_node_times(&saved.times, degree).map_err(|e| {
        context.failure(format!(
            "the saved orbit's {} nodes are not a mesh of degree {degree} (set `degree` as in \
             the run that saved it): {e}",
            saved.times.len()
        ))
    })?;
    let follower = Follower::new(section, context, bounds);
    let p = context.parameters.values();
    let model = context.model;
    let field = ClusterField::new(model, saved.partition.clone())
        .map_err(|e| context.failure(e.to_string()))?;
    let mut problem = PeriodicOrbitProblem::new(field, parameter, p.to_vec(), mesh, true);
    if problem.is_co_rotating() != saved.frequency.is_some() {
        return Err(context.failure(
            "the saved orbit has no frame frequency, but this model's orbits are sought in \
             the co-rotating frame (or the other way round): it was saved by another model"
                .into(),
        ));
    }
    let lambda = p[parameter];
    let guess = problem.pack(
        &saved.profile,
        saved.period,
        saved.frequency.unwrap_or(0.0),
        lambda,
    );
    problem.set_reference(&guess);
    let tolerance = follower.options.continuation.tolerance;
    let axis = |k: usize| {
        let mut axis = vec![0.0; guess.len()];
        axis[k] = 1.0;
        axis
    };
    let lambda_axis = axis(guess.len() - 1);
    let (z, _) = problem
        .correct(&guess, &lambda_axis, tolerance, false)
        .ok_or_else(|| {
            context.failure(format!(
                "the saved orbit does not solve the collocation equations at {} = {lambda} \
                 (Newton did not converge from it)",
                saved.parameter.0
            ))
        })?;
    problem.set_reference(&z);
    let mut computed = PeriodicBranches {
        born: Vec::new(),
        failures: Vec::new(),
    };
    let partition = &saved.partition;
    if saved.kind.as_deref() == Some("PD") {
        let point = OrbitSpecialPoint {
            kind: OrbitSpecialKind::PeriodDoubling,
            point: OrbitPoint::at(&problem, &z).map_err(|e| context.failure(e.to_string()))?,
            unstable: (0, 0),
            z: z.clone(),
            mesh: problem.mesh().clone(),
            refinement: Refinement::Converged,
        };
        let (doubled, z2, t2) =
            orbit_from_period_doubling(&problem, &point, follower.amplitude, tolerance)
                .map_err(|e| context.failure(format!("at the saved period doubling: {e}")))?;
        follower.branch_and_doublings(
            &mut computed,
            doubled,
            &z2,
            &t2,
            "PD",
            (0, 0),
            lambda,
            partition,
        );
    } else {
        // The tangent at the point; at a fold of cycles, where the parameter axis is normal
        // to the branch, the bordered matrix with it is singular and the period axis serves.
        let tangent = problem
            .tangent(&z, &lambda_axis)
            .or_else(|_| problem.tangent(&z, &axis(problem.profile_length())))
            .map_err(|e| context.failure(format!("no tangent at the saved orbit: {e}")))?
            .0;
        let rising = if tangent[tangent.len() - 1] < 0.0 {
            -1.0
        } else {
            1.0
        };
        for &sign in directions {
            let hint: Vec<f64> = tangent.iter().map(|v| sign * rising * v).collect();
            follower.branch_and_doublings(
                &mut computed,
                problem.clone(),
                &z,
                &hint,
                "saved",
                (0, 0),
                lambda,
                partition,
            );
        }
    }
    follower
        .progress
        .finish(&format!("{} branches of orbits", computed.born.len()));
    Ok(computed)
}

/// The columns of the orbits' coordinates: `max x (cluster 1)`, `min x (cluster 1)`, ...
fn coordinate_header(model: &dyn Model, clusters: usize) -> Vec<String> {
    let mut header = Vec::new();
    for c in 0..clusters {
        for name in &model.layout().component_names {
            header.push(format!("max {name} (cluster {})", c + 1));
            header.push(format!("min {name} (cluster {})", c + 1));
        }
    }
    header
}

/// Max and min of each coordinate, empty cells up to `width` coordinates.
fn coordinate_cells(maximum: &[f64], minimum: &[f64], width: usize) -> Vec<Cell> {
    let mut cells: Vec<Cell> = maximum
        .iter()
        .zip(minimum)
        .flat_map(|(&a, &b)| [Cell::Number(a), Cell::Number(b)])
        .collect();
    cells.resize(2 * width, Cell::Empty);
    cells
}

/// Appends the orbit's profile (`nodes` x `n`, NaN beyond its own nodes and coordinates) and
/// its node times (NaN beyond its own) to the arrays of `orbits.npy` and `orbit_times.npy`.
fn push_profile(
    point: &OrbitPoint,
    (nodes, n): (usize, usize),
    profiles: &mut Vec<f64>,
    times: &mut Vec<f64>,
) {
    let own = point.maximum.len();
    for node in point.profile.chunks_exact(own) {
        profiles.extend_from_slice(node);
        profiles.extend(std::iter::repeat_n(f64::NAN, n - own));
    }
    profiles.extend(std::iter::repeat_n(
        f64::NAN,
        (nodes - point.times.len()) * n,
    ));
    times.extend_from_slice(&point.times);
    times.extend(std::iter::repeat_n(f64::NAN, nodes - point.times.len()));
}

/// The multiplier of largest modulus (NaN without one).
fn leading(values: &[crate::linalg::Complex<f64>]) -> f64 {
    values.iter().map(|mu| mu.norm()).fold(f64::NAN, f64::max)
}

/// Writes `orbits.csv`, `orbit_special_points.csv` and `orbits.npy`, and returns the orbits'
/// curves (largest and smallest value of the diagram's coordinate) and marks for the diagram,
/// and the record's summary of the branches.
pub(super) fn write(
    record: &mut RecordBuilder,
    context: &Context<'_>,
    parameter_name: &str,
    computed: &PeriodicBranches,
) -> Result<(WrittenOrbits, Value), AnalysisError> {
    let model = context.model;
    let write_error = |source| AnalysisError::Output {
        analysis: context.name.to_string(),
        source,
    };
    let d = model.layout().unit_dimension;
    // Orbits born at transverse points have more clusters than the branch: the tables and
    // profiles take the most, cells and entries beyond a branch's own left empty (NaN).
    let clusters = computed
        .born
        .iter()
        .map(|o| o.partition.clusters())
        .max()
        .unwrap_or(1);
    let n = clusters * d;
    let integrity_clusters = computed
        .born
        .iter()
        .flat_map(|o| o.branch.points.first())
        .map(|p| p.integrity.len())
        .max()
        .unwrap_or(0);
    let mut header: Vec<String> = [
        "orbit_branch",
        "born_at",
        "partition",
        "point",
        parameter_name,
        "period",
        "frequency",
        "stable",
        "unstable",
        "largest |multiplier|",
        "trivial_defect",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for c in 0..integrity_clusters {
        header.push(format!(
            "largest |integrity multiplier| (cluster {})",
            c + 1
        ));
    }
    header.extend(coordinate_header(model, clusters));
    let mut rows = Vec::new();
    let nodes = computed.nodes();
    let mut profiles = Vec::new();
    let mut times = Vec::new();
    for (k, born) in computed.born.iter().enumerate() {
        for (i, point) in born.branch.points.iter().enumerate() {
            let mut row = vec![
                Cell::Integer(k as i64),
                Cell::Text(born.origin.to_string()),
                Cell::Text(born.partition.label()),
                Cell::Integer(i as i64),
                Cell::Number(point.parameter),
                Cell::Number(point.period),
                point.frequency.map_or(Cell::Empty, Cell::Number),
                Cell::Integer(i64::from(point.unstable == 0)),
                Cell::Integer(point.unstable as i64),
                Cell::Number(leading(&point.multipliers.values)),
                Cell::Number(point.multipliers.trivial_defect()),
            ];
            for c in 0..integrity_clusters {
                row.push(
                    point
                        .integrity
                        .get(c)
                        .filter(|v| !v.is_empty())
                        .map_or(Cell::Empty, |v| Cell::Number(leading(v))),
                );
            }
            row.extend(coordinate_cells(&point.maximum, &point.minimum, n));
            rows.push(row);
            push_profile(point, (nodes, n), &mut profiles, &mut times);
        }
    }
    let mut special_header: Vec<String> = [
        "orbit_branch",
        "kind",
        parameter_name,
        "period",
        "unstable_before",
        "unstable_after",
        "angle",
        "cluster",
        "refinement",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    special_header.extend(coordinate_header(model, clusters));
    let mut special_rows = Vec::new();
    let (mut special_profiles, mut special_times) = (Vec::new(), Vec::new());
    for (k, born) in computed.born.iter().enumerate() {
        for special in &born.branch.special {
            let (angle, cluster) = match special.kind {
                OrbitSpecialKind::NeimarkSacker { angle } => (Cell::Number(angle), Cell::Empty),
                OrbitSpecialKind::Transverse { cluster, angle } => {
                    (Cell::Number(angle), Cell::Integer(cluster as i64 + 1))
                }
                OrbitSpecialKind::PeriodDoubling => {
                    (Cell::Number(std::f64::consts::PI), Cell::Empty)
                }
                OrbitSpecialKind::FoldOfCycles | OrbitSpecialKind::BranchPoint => {
                    (Cell::Number(0.0), Cell::Empty)
                }
            };
            let point = &special.point;
            let mut row = vec![
                Cell::Integer(k as i64),
                Cell::Text(special.kind.label().to_string()),
                Cell::Number(point.parameter),
                Cell::Number(point.period),
                Cell::Integer(special.unstable.0 as i64),
                Cell::Integer(special.unstable.1 as i64),
                angle,
                cluster,
                Cell::Text(match special.refinement {
                    Refinement::Converged => "converged".to_string(),
                    Refinement::Unrefined { bracket, reason } => {
                        let reason = serde_json::to_value(reason)
                            .ok()
                            .and_then(|v| v.as_str().map(str::to_string))
                            .unwrap_or_default();
                        format!("unrefined ({reason}; within {bracket:.3e} in arclength)")
                    }
                }),
            ];
            row.extend(coordinate_cells(&point.maximum, &point.minimum, n));
            special_rows.push(row);
            push_profile(point, (nodes, n), &mut special_profiles, &mut special_times);
        }
    }
    let directory = &context.directory;
    csv::write(&directory.join("orbits.csv"), &header, &rows).map_err(write_error)?;
    csv::write(
        &directory.join("orbit_special_points.csv"),
        &special_header,
        &special_rows,
    )
    .map_err(write_error)?;
    let (orbit_rows, special_count) = (rows.len() as u64, special_rows.len() as u64);
    let (nodes, n) = (nodes as u64, n as u64);
    let arrays: [(&str, &[u64], &[f64]); 4] = [
        ("orbits.npy", &[orbit_rows, nodes, n], &profiles),
        ("orbit_times.npy", &[orbit_rows, nodes], &times),
        (
            "orbit_special_points.npy",
            &[special_count, nodes, n],
            &special_profiles,
        ),
        (
            "orbit_special_times.npy",
            &[special_count, nodes],
            &special_times,
        ),
    ];
    for (name, shape, data) in arrays {
        npy::write(&directory.join(name), shape, data).map_err(write_error)?;
    }
    for file in [
        "orbits.csv",
        "orbit_special_points.csv",
        "orbits.npy",
        "orbit_times.npy",
        "orbit_special_points.npy",
        "orbit_special_times.npy",
    ] {
        record.file(file);
    }
    let summary = json!({
        "mesh_nodes": nodes,
        "branches": computed.born.iter().map(|o| json!({
            "born_at": o.origin,
            "branch": o.born_at.0,
            "parameter": o.parameter,
            "partition": o.partition.label(),
            "points": o.branch.points.len(),
            "special_points": o.branch.special.len(),
            "stop": o.branch.stop,
        })).collect::<Vec<_>>(),
        "start_failures": computed.failures.iter().map(|(at, reason)| json!({
            "parameter": at,
            "reason": reason,
        })).collect::<Vec<_>>(),
    });
    let labels = computed
        .born
        .iter()
        .map(|o| replot::orbit_label(&o.partition.label(), o.origin, o.parameter))
        .collect();
    Ok((
        WrittenOrbits {
            header,
            rows,
            special_header,
            special_rows,
            profiles,
            special_profiles,
            nodes: nodes as usize,
            width: n as usize,
            labels,
        },
        summary,
    ))
}
