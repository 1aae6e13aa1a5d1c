//! The periodic orbits of a `continuation` with `[analysis.orbits]`: the branch born at each
//! Hopf point of the computed branches, followed within the continuation's range, and its
//! outputs: `orbits.csv` (one row per orbit), `orbit_special_points.csv` (LPC, PD, NS, T),
//! `orbits.npy` (the profiles) and the orbits' largest and smallest values in the diagram.

use serde_json::{json, Value};

use super::branches::plotted;
use super::progress::RangeProgress;
use super::record::RecordBuilder;
use super::{AnalysisError, Context};
use crate::config::OrbitsSection;
use crate::continuation::{Branch, Refinement, SpecialKind};
use crate::model::Model;
use crate::orbits::{
    continue_orbits, orbit_from_hopf, CollocationMesh, OrbitBranch, OrbitOptions, OrbitSpecialKind,
    PeriodicOrbitProblem,
};
use crate::output::csv::{self, Cell};
use crate::output::npy;
use crate::output::plot::{DiagramBranch, DiagramMark};
use crate::reduce::ClusterField;

/// A branch of orbits and the Hopf point it was born at.
pub(super) struct BornOrbits {
    /// Index of the equilibrium branch and of the Hopf point among its special points.
    pub hopf: (usize, usize),
    /// The parameter of the Hopf point.
    pub parameter: f64,
    /// The orbits.
    pub branch: OrbitBranch,
}

/// What [`follow`] computed: the branches, and the Hopf points where none could be started.
pub(super) struct PeriodicBranches {
    pub born: Vec<BornOrbits>,
    pub failures: Vec<(f64, String)>,
    /// Mesh nodes per orbit (the profiles' length in `orbits.npy`).
    pub nodes: usize,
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

/// Follows the orbits born at every Hopf point of `branches` (each point once: both directions
/// of a continuation may reach the same one), in the co-rotating frame when the model has the
/// phase rotation. A Hopf point where no orbit starts is noted, not fatal.
pub(super) fn follow(
    section: &OrbitsSection,
    context: &Context<'_>,
    field: &ClusterField<'_>,
    parameter: usize,
    branches: &[Branch],
    bounds: (f64, f64),
) -> Result<PeriodicBranches, AnalysisError> {
    let mesh =
        CollocationMesh::uniform(section.intervals.unwrap_or(40), section.degree.unwrap_or(4))
            .map_err(|e| context.failure(e.to_string()))?;
    let nodes = mesh.nodes();
    let options = options(section, bounds);
    let amplitude = section.amplitude.unwrap_or(1e-3);
    let p = context.parameters.values();
    let mut born: Vec<BornOrbits> = Vec::new();
    let mut failures = Vec::new();
    let progress = RangeProgress::new(context.options.show_progress, "orbits", bounds.0, bounds.1);
    for (b, branch) in branches.iter().enumerate() {
        for (s, special) in branch.special.iter().enumerate() {
            if !matches!(special.kind, SpecialKind::Hopf { .. })
                || born
                    .iter()
                    .any(|o| (o.parameter - special.parameter).abs() < 1e-8)
            {
                continue;
            }
            if context.interrupt.is_requested() {
                break;
            }
            let mut problem =
                PeriodicOrbitProblem::new(field.clone(), parameter, p.to_vec(), mesh.clone(), true);
            let frequency = special.state.frequency.unwrap_or(0.0);
            let start = orbit_from_hopf(
                &mut problem,
                &special.state.clusters,
                frequency,
                special.parameter,
                amplitude,
                options.continuation.tolerance,
            );
            let (z, tangent) = match start {
                Ok(start) => start,
                Err(e) => {
                    failures.push((special.parameter, e.to_string()));
                    continue;
                }
            };
            let label = format!("orbits from HB at {:.6}", special.parameter);
            let orbits = continue_orbits(&problem, &z, &tangent, &options, |point| {
                progress.update(point.parameter, || {
                    format!("{label}: T = {:.4}", point.period)
                });
                !context.interrupt.is_requested()
            });
            born.push(BornOrbits {
                hopf: (b, s),
                parameter: special.parameter,
                branch: orbits,
            });
        }
    }
    progress.finish(&format!("{} branches of orbits", born.len()));
    Ok(PeriodicBranches {
        born,
        failures,
        nodes,
    })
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

fn coordinate_cells(maximum: &[f64], minimum: &[f64]) -> Vec<Cell> {
    maximum
        .iter()
        .zip(minimum)
        .flat_map(|(&a, &b)| [Cell::Number(a), Cell::Number(b)])
        .collect()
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
    clusters: usize,
) -> Result<(Vec<DiagramBranch>, Vec<DiagramMark>, Value), AnalysisError> {
    let model = context.model;
    let write_error = |source| AnalysisError::Output {
        analysis: context.name.to_string(),
        source,
    };
    let d = model.layout().unit_dimension;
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
        "hopf_branch",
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
    let mut profiles = Vec::new();
    let mut diagram = Vec::new();
    for (k, born) in computed.born.iter().enumerate() {
        let mut upper = Vec::new();
        let mut lower = Vec::new();
        for (i, point) in born.branch.points.iter().enumerate() {
            let mut row = vec![
                Cell::Integer(k as i64),
                Cell::Integer(born.hopf.0 as i64),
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
            row.extend(coordinate_cells(&point.maximum, &point.minimum));
            rows.push(row);
            profiles.extend_from_slice(&point.profile);
            let along: Vec<f64> = point
                .profile
                .chunks_exact(n)
                .map(|x| plotted(model, x))
                .collect();
            let stable = point.unstable == 0;
            upper.push((
                point.parameter,
                along.iter().copied().fold(f64::NAN, f64::max),
                stable,
            ));
            lower.push((
                point.parameter,
                along.iter().copied().fold(f64::NAN, f64::min),
                stable,
            ));
        }
        let label = format!("orbits from HB at {:.4} (max, min)", born.parameter);
        diagram.push(DiagramBranch {
            label: label.clone(),
            points: upper,
        });
        diagram.push(DiagramBranch {
            label,
            points: lower,
        });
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
    let mut marks = Vec::new();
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
                OrbitSpecialKind::FoldOfCycles => (Cell::Number(0.0), Cell::Empty),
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
                Cell::Text(
                    match special.refinement {
                        Refinement::Converged => "converged",
                        Refinement::Unrefined { .. } => "unrefined",
                    }
                    .to_string(),
                ),
            ];
            row.extend(coordinate_cells(&point.maximum, &point.minimum));
            special_rows.push(row);
            let top = point
                .profile
                .chunks_exact(n)
                .map(|x| plotted(model, x))
                .fold(f64::NAN, f64::max);
            marks.push(DiagramMark {
                label: special.kind.label().to_string(),
                at: (point.parameter, top),
            });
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
    npy::write(
        &directory.join("orbits.npy"),
        &[rows.len() as u64, computed.nodes as u64, n as u64],
        &profiles,
    )
    .map_err(write_error)?;
    for file in ["orbits.csv", "orbit_special_points.csv", "orbits.npy"] {
        record.file(file);
    }
    let summary = json!({
        "mesh_nodes": computed.nodes,
        "branches": computed.born.iter().map(|o| json!({
            "hopf_branch": o.hopf.0,
            "hopf_parameter": o.parameter,
            "points": o.branch.points.len(),
            "special_points": o.branch.special.len(),
            "stop": o.branch.stop,
        })).collect::<Vec<_>>(),
        "start_failures": computed.failures.iter().map(|(at, reason)| json!({
            "parameter": at,
            "reason": reason,
        })).collect::<Vec<_>>(),
    });
    Ok((diagram, marks, summary))
}
