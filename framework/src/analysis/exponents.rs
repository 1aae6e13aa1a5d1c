//! `kind = "exponents"`: Lyapunov exponents along a trajectory by the QR method, and the
//! time-averaged integrity exponents of each cluster of a cluster state
//! ([`crate::exponents::Lyapunov`]).
//!
//! The full system's exponents come from its tangent flow (J(x) v products, any
//! integrator); the integrity exponents of cluster j from the reduced trajectory on
//! Fix(Sigma) with d tangent vectors under the cluster's integrity matrix A_j(y(t)), each with
//! multiplicity n_j - 1. At a relative equilibrium both are the real parts of its eigenvalues;
//! along a time-dependent cluster state (a two-cluster state past its Hopf bifurcation,
//! periodic in the co-rotating frame) they are what decides whether the clusters hold together.
//!
//! Writes `exponents.json` (exponents with standard errors, their sum, the integrity exponents
//! per cluster with multiplicity), `exponents.csv` (the running estimates against time:
//! `t`, `lambda_1`, ...; with integrity also `cluster_j_i`), `final_state.csv`,
//! `exponents.png` (the running estimates) and `record.json`.

use std::ops::ControlFlow;

use serde_json::json;

use super::diagram_data::{DiagramData, SavedPlot};
use super::initial_state::StartState;
use super::progress::RangeProgress;
use super::record::{RecordBuilder, RunStatus};
use super::simulate::integrator_from;
use super::start::solved_cluster_state;
use super::{AnalysisError, AnalysisReport, Context};
use crate::config::{Config, ExponentsSection, InitialKind, Method};
use crate::exponents::{FullTangent, IntegrityTangent, Lyapunov, LyapunovSpectrum};
use crate::model::{Model, Parameters};
use crate::output::csv::{self, Cell};
use crate::output::plot::DiagramBranch;
use crate::reduce::ClusterField;
use crate::symmetry::Partition;

/// Most exponents computed when `count` is not given for a large state.
const DEFAULT_COUNT_LARGE: usize = 8;
/// States up to this size get all their exponents by default.
const ALL_UP_TO: usize = 64;
/// Most rows of `exponents.csv` (the running estimates are thinned evenly beyond this).
const MOST_ROWS: usize = 2000;

/// An exponents analysis ready to run.
pub struct Plan<'a> {
    section: &'a ExponentsSection,
    start: StartState,
    /// The cluster state whose integrity exponents are averaged: its partition and one unit
    /// state per cluster.
    clusters: Option<(Partition, Vec<f64>)>,
    count: usize,
    options: Lyapunov,
}

/// Resolves the start, the cluster state for the integrity exponents and the options.
pub fn prepare<'a>(
    section: &'a ExponentsSection,
    key: &str,
    model: &dyn Model,
    parameters: &Parameters,
    config: &Config,
) -> Result<Plan<'a>, AnalysisError> {
    let source = &config.source;
    let layout = model.layout();
    let d = layout.unit_dimension;
    let n = model.dimension();
    super::simulate::check_method(section.method, n, key, config)?;
    let (start, clusters) = match &section.start {
        Some(cluster) => {
            let state = solved_cluster_state(
                cluster,
                &format!("{key}.start"),
                model,
                parameters.values(),
                config,
            )?;
            (
                StartState::State(state.full_state(d)),
                Some((state.partition.clone(), state.clusters.clone())),
            )
        }
        None => {
            let start = StartState::prepare(
                (section.from.as_deref(), section.initial.as_ref()),
                key,
                layout,
                config,
            )?;
            let clusters = match &section.initial {
                Some(initial) if initial.kind == InitialKind::Partition => {
                    let sizes = initial.sizes.clone().unwrap_or_default();
                    let partition = Partition::of(layout.units, &sizes).map_err(|e| {
                        source.invalid(
                            &format!("{key}.initial.sizes"),
                            format!("{sizes:?}"),
                            e.to_string(),
                        )
                    })?;
                    let values: Vec<f64> =
                        initial.values.iter().flatten().flatten().copied().collect();
                    Some((partition, values))
                }
                _ => None,
            };
            (start, clusters)
        }
    };
    let integrity = section.integrity.unwrap_or(clusters.is_some());
    let clusters = clusters.filter(|_| integrity);
    if let Some((partition, _)) = &clusters {
        ClusterField::new(model, partition.clone())
            .map_err(|e| source.invalid(&format!("{key}.integrity"), "true", e.to_string()))?;
    }
    let count = section.count.unwrap_or(if n <= ALL_UP_TO {
        n
    } else {
        DEFAULT_COUNT_LARGE
    });
    if count > n {
        return Err(source
            .invalid(
                &format!("{key}.count"),
                count,
                format!("the state has only {n} components"),
            )
            .into());
    }
    let defaults = Lyapunov::default();
    let options = Lyapunov {
        interval: section.interval.unwrap_or(defaults.interval),
        transient: section.transient.unwrap_or(defaults.transient),
        duration: section.duration.unwrap_or(defaults.duration),
        batches: section.batches.unwrap_or(defaults.batches),
        seed: section.seed.unwrap_or(defaults.seed),
    };
    options
        .validate()
        .map_err(|e| source.invalid(&format!("{key}.duration"), options.duration, e.to_string()))?;
    Ok(Plan {
        section,
        start,
        clusters,
        count,
        options,
    })
}

/// Runs the analysis.
pub fn run(plan: Plan<'_>, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
    let mut record = RecordBuilder::start(context, "exponents");
    let section = plan.section;
    let model = context.model;
    let p = context.parameters.values();
    let failed = |message: String| context.failure(message);
    let write = |source: crate::output::OutputError| context.output_failure(source);
    record.seed(Some(plan.options.seed));
    let x0 = plan.start.resolve(context.earlier).map_err(failed)?;
    let integrator = integrator_from((
        Some(section.method.unwrap_or(Method::Rk4)),
        section.dt,
        section.rtol,
        section.atol,
    ));
    let options = plan.options;
    let total = options.transient + options.duration;
    let clusters_to_average: Vec<usize> = plan
        .clusters
        .as_ref()
        .map(|(partition, _)| {
            (0..partition.clusters())
                .filter(|&j| partition.sizes()[j] >= 2)
                .collect()
        })
        .unwrap_or_default();
    // One progress range over every flow integrated.
    let flows = 1 + clusters_to_average.len();
    let progress = RangeProgress::new(
        context.options.show_progress,
        context.name,
        0.0,
        total * flows as f64,
    );
    let watch = |flow: usize, label: &str, t: f64| {
        progress.update(flow as f64 * total + t, || format!("{label}: t = {t:.0}"));
        if context.interrupt.is_requested() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let flow = FullTangent::new(model, plan.count);
    let full = options
        .spectrum(&flow, p, &x0, integrator.as_ref(), &mut |t| {
            watch(0, "system", t)
        })
        .map_err(|e| failed(format!("the system's exponents: {e}")))?;
    let mut integrity: Vec<(usize, usize, LyapunovSpectrum)> = Vec::new();
    if let Some((partition, values)) = &plan.clusters {
        let field =
            ClusterField::new(model, partition.clone()).map_err(|e| failed(e.to_string()))?;
        for (k, &j) in clusters_to_average.iter().enumerate() {
            if full.interrupted {
                break;
            }
            let flow = IntegrityTangent::new(&field, j);
            let spectrum = options
                .spectrum(&flow, p, values, integrator.as_ref(), &mut |t| {
                    watch(1 + k, "integrity", t)
                })
                .map_err(|e| {
                    failed(format!("the integrity exponents of cluster {}: {e}", j + 1))
                })?;
            integrity.push((j, partition.sizes()[j] - 1, spectrum));
        }
    }
    let interrupted = full.interrupted || integrity.iter().any(|(_, _, s)| s.interrupted);
    let status = if interrupted {
        RunStatus::Interrupted
    } else {
        RunStatus::Completed
    };
    progress.finish(if interrupted { "interrupted" } else { "done" });

    let directory = &context.directory;
    // The running estimates, thinned evenly to at most MOST_ROWS rows.
    let rows = full.history.len();
    let stride = rows.div_ceil(MOST_ROWS).max(1);
    let mut header = vec!["t".to_string()];
    header.extend((1..=plan.count).map(|i| format!("lambda_{i}")));
    for (j, _, s) in &integrity {
        header.extend((1..=s.exponents.len()).map(|i| format!("cluster_{}_{i}", j + 1)));
    }
    let table: Vec<Vec<Cell>> = (0..rows)
        .filter(|r| r % stride == stride - 1 || r + 1 == rows)
        .map(|r| {
            let estimate = &full.history[r];
            let mut row = vec![Cell::Number(estimate.time)];
            row.extend(estimate.exponents.iter().map(|&v| Cell::Number(v)));
            for (_, _, s) in &integrity {
                match s.history.get(r) {
                    Some(e) => row.extend(e.exponents.iter().map(|&v| Cell::Number(v))),
                    None => row.extend(s.exponents.iter().map(|_| Cell::Empty)),
                }
            }
            row
        })
        .collect();
    csv::write(&directory.join("exponents.csv"), &header, &table).map_err(write)?;
    record.file("exponents.csv");
    csv::write_state(
        &directory.join("final_state.csv"),
        model.layout(),
        &full.final_state,
    )
    .map_err(write)?;
    record.file("final_state.csv");
    let result = json!({
        "exponents": full.exponents,
        "standard_errors": full.standard_errors,
        "sum": full.exponents.iter().sum::<f64>(),
        "time": full.time,
        "integrity": integrity.iter().map(|(j, multiplicity, s)| json!({
            "cluster": j + 1,
            "size": multiplicity + 1,
            "multiplicity": multiplicity,
            "exponents": s.exponents,
            "standard_errors": s.standard_errors,
        })).collect::<Vec<_>>(),
    });
    crate::output::record::write(&directory.join("exponents.json"), &result).map_err(write)?;
    record.file("exponents.json");
    if context.options.plots && !full.history.is_empty() {
        let mut branches: Vec<DiagramBranch> = (0..plan.count)
            .map(|i| DiagramBranch {
                label: format!("lambda_{}", i + 1),
                points: full
                    .history
                    .iter()
                    .step_by(stride)
                    .map(|e| (e.time, e.exponents[i], true))
                    .collect(),
            })
            .collect();
        for (j, _, s) in &integrity {
            for i in 0..s.exponents.len() {
                branches.push(DiagramBranch {
                    label: format!("cluster {} integrity {}", j + 1, i + 1),
                    points: s
                        .history
                        .iter()
                        .step_by(stride)
                        .map(|e| (e.time, e.exponents[i], false))
                        .collect(),
                });
            }
        }
        DiagramData::new(
            "exponents",
            format!("{}: exponents by the QR method", model.info().name),
            ("t", "running estimate"),
            branches,
            Vec::new(),
        )
        .write(directory, context.options.diagram_format, &mut record)
        .map_err(write)?;
    }
    record.details(json!({
        "integrator": integrator.name(),
        "count": plan.count,
        "interval": options.interval,
        "transient": options.transient,
        "duration": options.duration,
        "batches": options.batches,
        "result": result,
    }));
    record.write(directory, status, None).map_err(write)?;
    let leading = full.exponents.first().copied().unwrap_or(f64::NAN);
    Ok(AnalysisReport {
        name: context.name.to_string(),
        kind: "exponents",
        directory: directory.clone(),
        status,
        summary: format!(
            "{} exponents to t = {}, largest {leading:.6} +- {:.1e}{}",
            plan.count,
            full.time,
            full.standard_errors.first().copied().unwrap_or(f64::NAN),
            if integrity.is_empty() {
                String::new()
            } else {
                format!(
                    "; largest integrity exponent {:.6}",
                    integrity
                        .iter()
                        .filter_map(|(_, _, s)| s.exponents.first().copied())
                        .fold(f64::NEG_INFINITY, f64::max)
                )
            }
        ),
        final_state: Some(full.final_state),
    })
}
