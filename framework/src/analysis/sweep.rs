//! `kind = "sweep"`: a persistence sweep, a simulated state carried along a parameter path
//! ([`crate::sweep`]).
//!
//! Writes `sweep.csv` (one row per point: `direction`, `step`, the path's parameters,
//! `partition` like `12-4`, `amplitude_1`, `amplitude_2`, ... (largest cluster first),
//! `frequency`, `order_parameter`, `unit_amplitude` (the first unit's, the paper's Fig. 7
//! quantity), `residual` (the relative speed off the group orbit), `resting`, `time`
//! simulated, `end`, `unstable` and `leading` of the refined cluster state), `transitions.csv`
//! (each change of partition with the stability of the state left, re-solved where it was
//! left), `refined.csv` (each refined cluster state: partition, frequency, one unit state per
//! cluster), `final_state.csv`, `record.json`, and `sweep.png`: for one parameter the first
//! unit's amplitude against it, one colour per direction (solid where the refined state is
//! stable), with the partition entered at each transition; for a polyline the path in the
//! parameter plane with the transitions marked. After an interrupt or a failed simulation
//! the finished points are written.

use std::collections::VecDeque;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::json;

use super::checkpoint::{self, SharedCheckpoint};
use super::cluster_series;
use super::diagram_data::{DiagramData, SavedPlot};
use super::distributed::Share;
use super::initial_state::StartState;
use super::progress::RangeProgress;
use super::record::{RecordBuilder, RunStatus};
use super::simulate::integrator_from;
use super::start::{parameter_index, solved_cluster_state};
use super::Interrupt;
use super::{AnalysisError, AnalysisReport, Context};
use crate::clusters::Stationarity;
use crate::config::{Config, StartSection, SweepSection, DEFAULT_CAP_FACTOR};
use crate::model::{Model, Parameters};
use crate::output::csv::{self, Cell};
use crate::output::plot::{DiagramBranch, DiagramMark};
use crate::sweep::{
    LeftState, Protocol, SettleMode, SettledPoint, StepEnd, Sweep, SweepObserver, SweepPath,
    SweepStep, Transition,
};

/// A sweep ready to run.
#[derive(Clone)]
pub struct Plan<'a> {
    section: &'a SweepSection,
    path: SweepPath,
    names: Vec<String>,
    sweep: Sweep,
    /// Per copy: its `across` value and its parameter vector (one copy without `across`).
    copies: Vec<(Option<f64>, Vec<f64>)>,
    start: Start,
}

/// Where the copies start.
#[derive(Clone)]
enum Start {
    /// All from one state (`from` or `initial`).
    Shared(StartState),
    /// Each from the cluster state `start` solved at its first point.
    Solved(Vec<Vec<f64>>),
}

/// Resolves the path's parameters, builds the path and the sweep's options, and the start.
pub fn prepare<'a>(
    section: &'a SweepSection,
    key: &str,
    model: &dyn Model,
    parameters: &Parameters,
    config: &Config,
) -> Result<Plan<'a>, AnalysisError> {
    let source = &config.source;
    super::simulate::check_method(section.method, model.dimension(), key, config)?;
    let index =
        |at: &str, name: &str| parameter_index(parameters, name, &format!("{key}.{at}"), config);
    let step_error = |e: crate::sweep::SweepError| {
        source.invalid(&format!("{key}.step"), section.step, e.to_string())
    };
    let (path, names) = match (&section.parameter, section.range, &section.path) {
        (Some(name), Some(range), None) => {
            let protocol = match section.direction.as_deref().unwrap_or("up") {
                "down" => Protocol::Down,
                "up-down" => Protocol::UpDown,
                "down-up" => Protocol::DownUp,
                _ => Protocol::Up,
            };
            let parameter = index("parameter", name)?;
            let path =
                SweepPath::line(parameter, range, section.step, protocol).map_err(step_error)?;
            (path, vec![name.clone()])
        }
        (None, None, Some(polyline)) => {
            let first = index("path.parameters[0]", &polyline.parameters[0])?;
            let second = index("path.parameters[1]", &polyline.parameters[1])?;
            let path = SweepPath::polyline(
                [first, second],
                &polyline.vertices,
                section.step,
                polyline.closed.unwrap_or(false),
                section.direction.as_deref() == Some("forward-back"),
            )
            .map_err(step_error)?;
            (path, polyline.parameters.to_vec())
        }
        _ => unreachable!("validated: a parameter with its range, or a path"),
    };
    let adaptive = section.mode.as_deref() == Some("adaptive");
    if adaptive && !model.symmetry().permutes_units() {
        return Err(source
            .invalid(
                &format!("{key}.mode"),
                "\"adaptive\"",
                format!(
                    "the adaptive mode decides by the stability of refined cluster states, and \
                     model `{}` does not permute its units; use mode = \"fixed\"",
                    model.info().name
                ),
            )
            .into());
    }
    let defaults = Stationarity::default();
    let stationary = section.stationary.as_ref();
    let field = model.domain().is_some();
    let sweep = Sweep {
        settle: section.settle,
        mode: if adaptive {
            SettleMode::Adaptive {
                cap: section.cap.unwrap_or(DEFAULT_CAP_FACTOR * section.settle),
            }
        } else {
            SettleMode::Fixed {
                early_stop: section.early_stop.unwrap_or(false),
            }
        },
        stationarity: Stationarity {
            window: stationary.and_then(|s| s.window).unwrap_or(defaults.window),
            tolerance: stationary
                .and_then(|s| s.tolerance)
                .unwrap_or(defaults.tolerance),
        },
        noise: section.noise.unwrap_or(1e-5),
        seed: section.seed.unwrap_or(0),
        detection: cluster_series::detection(section.clusters.as_ref(), field),
        ..Sweep::fixed(section.settle)
    };
    sweep.validate().map_err(|e| {
        let (at, value) = match &e {
            crate::sweep::SweepError::Option { name, value, .. } => match *name {
                "window" | "tolerance" => (format!("stationary.{name}"), *value),
                other => (other.to_string(), *value),
            },
            _ => ("settle".to_string(), section.settle),
        };
        source.invalid(&format!("{key}.{at}"), value, e.to_string())
    })?;
    let copies: Vec<(Option<f64>, Vec<f64>)> = match &section.across {
        Some(across) => {
            let i = index("across.parameter", &across.parameter)?;
            across
                .values
                .iter()
                .map(|&v| {
                    let mut p = parameters.values().to_vec();
                    p[i] = v;
                    (Some(v), p)
                })
                .collect()
        }
        None => vec![(None, parameters.values().to_vec())],
    };
    let start = match &section.start {
        Some(cluster) => Start::Solved(
            copies
                .iter()
                .map(|(_, p)| {
                    solved_start(cluster, &format!("{key}.start"), model, p, &path, config)
                })
                .collect::<Result<_, _>>()?,
        ),
        None => Start::Shared(StartState::prepare(
            (section.from.as_deref(), section.initial.as_ref()),
            key,
            model.layout(),
            config,
        )?),
    };
    Ok(Plan {
        section,
        path,
        names,
        sweep,
        copies,
        start,
    })
}

/// The full state of the cluster state `start` (at key `key`), solved by Newton at the
/// first point of `path` with the other parameters at `p`.
fn solved_start(
    start: &StartSection,
    key: &str,
    model: &dyn Model,
    p: &[f64],
    path: &SweepPath,
    config: &Config,
) -> Result<Vec<f64>, AnalysisError> {
    let mut at = p.to_vec();
    for (&i, &v) in path.parameters.iter().zip(&path.legs[0].points[0]) {
        at[i] = v;
    }
    let state = solved_cluster_state(start, key, model, &at, config)?;
    Ok(state.full_state(model.layout().unit_dimension))
}

/// Takes one copy's finished points as they come: progress, interrupts, a copy for the
/// tables (so that a failed sweep still writes what it finished), and the checkpoint line of
/// each point; hands out the points an earlier attempt finished, for `run --resume`.
struct Watch<'a> {
    interrupt: &'a Interrupt,
    progress: &'a RangeProgress,
    finished: &'a AtomicUsize,
    names: &'a [String],
    steps: Vec<SweepStep>,
    transitions: Vec<Transition>,
    last_state: Option<Vec<f64>>,
    /// This copy's index, and the checkpoint all copies append to.
    copy: usize,
    checkpoint: &'a SharedCheckpoint,
    /// A distributed run's share, which takes the settled points of this rank's paths.
    share: Option<&'a Share>,
    /// The points to replay, in path order, and how many were.
    replay: VecDeque<SettledPoint>,
    replayed: usize,
}

impl SweepObserver for Watch<'_> {
    fn replayed(&mut self) -> Option<SettledPoint> {
        let point = self.replay.pop_front()?;
        self.replayed += 1;
        Some(point)
    }

    fn settled(&mut self, point: &SettledPoint) {
        let line = settled_line(self.copy, point);
        self.checkpoint.append(&line);
        if let Some(share) = self.share {
            share.record(self.copy, &line);
        }
    }

    fn transition(&mut self, transition: &Transition) {
        self.transitions.push(transition.clone());
    }

    fn step(&mut self, step: &SweepStep, state: &[f64]) -> ControlFlow<()> {
        self.steps.push(step.clone());
        self.last_state = Some(state.to_vec());
        let finished = self.finished.fetch_add(1, Ordering::Relaxed) + 1;
        let at: Vec<String> = self
            .names
            .iter()
            .zip(&step.values)
            .map(|(n, v)| format!("{n} = {v:.4}"))
            .collect();
        self.progress.update(finished as f64, || {
            format!("{} {}: {}", step.direction, at.join(", "), step.partition())
        });
        ControlFlow::Continue(())
    }

    fn stop_requested(&self) -> bool {
        // In a distributed run's first step, a path of another rank is left at once.
        self.interrupt.is_requested() || self.share.is_some_and(|s| !s.computes(self.copy))
    }
}

/// Runs the sweep (every copy, in parallel).
pub fn run(plan: Plan<'_>, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
    let mut record = RecordBuilder::start(context, "sweep");
    let model = context.model;
    let failed = |message: String| context.failure(message);
    let write = |source: crate::output::OutputError| context.output_failure(source);
    let Plan {
        section,
        path,
        names,
        sweep,
        copies,
        start,
    } = plan;
    record.continued(&names.iter().map(String::as_str).collect::<Vec<_>>());
    let values: Vec<Option<f64>> = copies.iter().map(|c| c.0).collect();
    let copies: Vec<(Vec<f64>, Vec<f64>)> = match start {
        Start::Solved(states) => copies.into_iter().map(|c| c.1).zip(states).collect(),
        Start::Shared(start) => {
            let x = start.resolve(context.earlier).map_err(failed)?;
            copies.into_iter().map(|c| (c.1, x.clone())).collect()
        }
    };
    record.seed(Some(sweep.seed));
    let integrator = integrator_from((section.method, section.dt, section.rtol, section.atol));
    let progress = RangeProgress::new(
        context.options.show_progress,
        context.name,
        0.0,
        (path.len() * copies.len()) as f64,
    );
    let finished = AtomicUsize::new(0);
    let directory = &context.directory;
    // `run --resume`: how the points an earlier, unfinished attempt at this sweep finished
    // ended, per copy, replayed instead of simulated; every point this run finishes goes to
    // its own checkpoint.
    let (identity, earlier) = checkpoint::earlier_attempt(context, "sweep");
    let mut resumed = earlier
        .map(|body| read_settled(&body, copies.len(), model.dimension()))
        .unwrap_or_default();
    resumed.resize_with(copies.len(), VecDeque::new);
    let checkpoint = SharedCheckpoint::create(directory, &identity).map_err(write)?;
    let mut watches: Vec<Watch> = resumed
        .into_iter()
        .enumerate()
        .map(|(copy, replay)| Watch {
            interrupt: context.interrupt,
            progress: &progress,
            finished: &finished,
            names: &names,
            steps: Vec::new(),
            transitions: Vec::new(),
            last_state: None,
            copy,
            checkpoint: &checkpoint,
            share: context.share,
            // Another rank replays the paths it computes.
            replay: match context.share {
                Some(share) if !share.computes(copy) => VecDeque::new(),
                _ => replay,
            },
            replayed: 0,
        })
        .collect();
    let outcomes = sweep.run_each(model, &copies, &path, integrator.as_ref(), &mut watches);
    if let Some(share) = context.share {
        // A distributed run's first step: the points went to the share; rank 0 writes.
        for (copy, outcome) in outcomes.iter().enumerate() {
            if let Err(error) = outcome {
                share.fail(Some(copy), error.to_string());
            }
        }
        progress.finish("shared");
        let mine = (0..copies.len()).filter(|&k| share.computes(k)).count();
        let summary = format!("{mine} of {} paths", copies.len());
        return Ok(context.shared_report("sweep", summary));
    }
    let resumed_points: usize = watches.iter().map(|w| w.replayed).sum();
    let error = outcomes
        .iter()
        .find_map(|o| o.as_ref().err().map(|e| e.to_string()));
    let status = if error.is_some() {
        RunStatus::Failed
    } else if outcomes
        .iter()
        .any(|o| o.as_ref().is_ok_and(|o| o.interrupted))
    {
        RunStatus::Interrupted
    } else {
        RunStatus::Completed
    };
    progress.finish(match status {
        RunStatus::Completed => "done",
        RunStatus::Interrupted => "interrupted",
        RunStatus::Failed => "failed",
    });
    let across = section.across.as_ref().map(|a| a.parameter.as_str());
    let tables: Vec<Table> = watches
        .iter()
        .zip(values)
        .map(|(w, value)| Table {
            value,
            steps: &w.steps,
            transitions: &w.transitions,
        })
        .collect();
    csv::write(
        &directory.join("sweep.csv"),
        &sweep_header(across, &names, &tables),
        &sweep_rows(&tables),
    )
    .map_err(write)?;
    record.file("sweep.csv");
    csv::write(
        &directory.join("transitions.csv"),
        &transition_header(across, &names),
        &transition_rows(&tables),
    )
    .map_err(write)?;
    record.file("transitions.csv");
    csv::write(
        &directory.join("refined.csv"),
        &refined_header(across, &names, model, &tables),
        &refined_rows(&tables),
    )
    .map_err(write)?;
    record.file("refined.csv");
    for (k, watch) in watches.iter().enumerate() {
        let Some(x) = &watch.last_state else {
            continue;
        };
        let name = if across.is_some() {
            format!("final_state_{k}.csv")
        } else {
            "final_state.csv".to_string()
        };
        csv::write_state(&directory.join(&name), model.layout(), x).map_err(write)?;
        record.file(&name);
    }
    if context.options.plots && tables.iter().any(|t| !t.steps.is_empty()) {
        plot_sweep(context, (&path, &names, across), &tables, &mut record).map_err(write)?;
    }

    let steps = || tables.iter().flat_map(|t| t.steps.iter());
    let simulated: f64 = steps().map(|s| s.time).sum();
    let refined = steps().filter(|s| s.refined.is_some()).count();
    let transitions: Vec<serde_json::Value> = tables
        .iter()
        .flat_map(|table| {
            table.transitions.iter().map(move |t| {
                json!({
                    "copy": table.value,
                    "direction": t.direction,
                    "step": t.step,
                    "values": t.values,
                    "before": t.before.label(),
                    "after": t.after.label(),
                    "left": t.left,
                })
            })
        })
        .collect();
    record.details(json!({
        "integrator": integrator.name(),
        "parameters": names,
        "across": section.across.as_ref().map(|a| json!({
            "parameter": a.parameter,
            "values": a.values,
        })),
        "points": path.len() * copies.len(),
        "finished": steps().count(),
        "settle": sweep.settle,
        "mode": match sweep.mode {
            SettleMode::Fixed { early_stop } => json!({ "fixed": { "early_stop": early_stop } }),
            SettleMode::Adaptive { cap } => json!({ "adaptive": { "cap": cap } }),
        },
        "stationarity": {
            "window": sweep.stationarity.window,
            "tolerance": sweep.stationarity.tolerance,
        },
        "noise": sweep.noise,
        "simulated_time": simulated,
        "refined_points": refined,
        "points_resumed": resumed_points,
        "transitions": transitions,
    }));
    checkpoint
        .finish(status == RunStatus::Completed)
        .map_err(write)?;
    record
        .write(directory, status, error.clone())
        .map_err(write)?;
    if let Some(message) = error {
        return Err(failed(message));
    }

    let sequences: Vec<String> = tables
        .iter()
        .map(|table| {
            let mut seen: Vec<String> = Vec::new();
            for s in table.steps {
                let label = s.partition().label();
                if seen.last() != Some(&label) {
                    seen.push(label);
                }
            }
            match (across, table.value) {
                (Some(name), Some(v)) => format!("{name} = {v}: {}", seen.join(" > ")),
                _ => seen.join(" > "),
            }
        })
        .collect();
    let transitions: usize = tables.iter().map(|t| t.transitions.len()).sum();
    Ok(AnalysisReport {
        name: context.name.to_string(),
        kind: "sweep",
        directory: directory.clone(),
        status,
        summary: format!(
            "{} of {} points, {transitions} transitions: {}",
            steps().count(),
            path.len() * copies.len(),
            sequences.join("; ")
        ),
        // A later analysis continues from the one state a sweep without copies ends in.
        final_state: match watches.as_slice() {
            [only] => only.last_state.clone(),
            _ => None,
        },
    })
}

/// One copy's finished points and transitions, for the tables.
struct Table<'a> {
    value: Option<f64>,
    steps: &'a [SweepStep],
    transitions: &'a [Transition],
}

/// The most clusters at any point: the number of `amplitude_k` columns.
fn most_clusters(tables: &[Table]) -> usize {
    tables
        .iter()
        .flat_map(|t| t.steps.iter())
        .map(|s| s.clusters.clusters.len())
        .max()
        .unwrap_or(1)
}

/// The leading columns: the `across` parameter (when given), direction, step, the path's
/// parameters.
fn leading_header(across: Option<&str>, names: &[String]) -> Vec<String> {
    let mut header: Vec<String> = across.map(String::from).into_iter().collect();
    header.extend(["direction".to_string(), "step".to_string()]);
    header.extend(names.iter().cloned());
    header
}

fn leading_cells(value: Option<f64>, direction: &str, step: usize, values: &[f64]) -> Vec<Cell> {
    let mut row: Vec<Cell> = value.map(Cell::Number).into_iter().collect();
    row.extend([Cell::Text(direction.into()), Cell::Integer(step as i64)]);
    row.extend(values.iter().map(|&v| Cell::Number(v)));
    row
}

fn sweep_header(across: Option<&str>, names: &[String], tables: &[Table]) -> Vec<String> {
    let mut header = leading_header(across, names);
    header.push("partition".into());
    for k in 1..=most_clusters(tables) {
        header.push(format!("amplitude_{k}"));
    }
    for name in [
        "frequency",
        "order_parameter",
        "unit_amplitude",
        "residual",
        "resting",
        "time",
        "end",
        "unstable",
        "leading",
    ] {
        header.push(name.into());
    }
    header
}

fn sweep_rows(tables: &[Table]) -> Vec<Vec<Cell>> {
    let columns = most_clusters(tables);
    let optional = |v: Option<f64>| v.map_or(Cell::Empty, Cell::Number);
    let mut rows = Vec::new();
    for table in tables {
        for s in table.steps {
            let mut row = leading_cells(table.value, s.direction, s.step, &s.values);
            row.push(Cell::Text(s.partition().label()));
            for k in 0..columns {
                row.push(optional(s.clusters.clusters.get(k).map(|c| c.amplitude)));
            }
            row.push(optional(s.frequency));
            row.push(optional(s.order_parameter));
            row.push(Cell::Number(s.unit_amplitude));
            row.push(Cell::Number(s.residual));
            row.push(Cell::Integer(i64::from(s.resting)));
            row.push(Cell::Number(s.time));
            row.push(Cell::Text(s.end.label().into()));
            match &s.refined {
                Some(r) => {
                    row.push(Cell::Integer(r.unstable() as i64));
                    row.push(Cell::Number(r.leading()));
                }
                None => row.extend([Cell::Empty, Cell::Empty]),
            }
            rows.push(row);
        }
    }
    rows
}

/// The most clusters of any refined state: the number of cluster column groups of
/// `refined.csv`.
fn most_refined_clusters(tables: &[Table]) -> usize {
    tables
        .iter()
        .flat_map(|t| t.steps.iter())
        .filter_map(|s| s.refined.as_ref())
        .map(|r| r.state.partition.clusters())
        .max()
        .unwrap_or(0)
}

fn refined_header(
    across: Option<&str>,
    names: &[String],
    model: &dyn Model,
    tables: &[Table],
) -> Vec<String> {
    let mut header = leading_header(across, names);
    header.extend(["partition".to_string(), "frequency".to_string()]);
    for k in 1..=most_refined_clusters(tables) {
        for name in &model.layout().component_names {
            header.push(format!("{name} (cluster {k})"));
        }
    }
    header
}

/// One row per point whose state was refined: its cluster state, one unit state per cluster
/// (largest first), the form a `start = { partition, guess }` takes.
fn refined_rows(tables: &[Table]) -> Vec<Vec<Cell>> {
    let columns = most_refined_clusters(tables);
    let mut rows = Vec::new();
    for table in tables {
        for s in table.steps {
            let Some(refined) = &s.refined else {
                continue;
            };
            let state = &refined.state;
            let mut row = leading_cells(table.value, s.direction, s.step, &s.values);
            row.push(Cell::Text(state.partition.label()));
            row.push(state.frequency.map_or(Cell::Empty, Cell::Number));
            row.extend(state.clusters.iter().map(|&v| Cell::Number(v)));
            let d = state.clusters.len() / state.partition.clusters().max(1);
            row.extend(
                (state.partition.clusters()..columns).flat_map(|_| (0..d).map(|_| Cell::Empty)),
            );
            rows.push(row);
        }
    }
    rows
}

fn transition_header(across: Option<&str>, names: &[String]) -> Vec<String> {
    let mut header = leading_header(across, names);
    for name in ["before", "after", "left", "left_unstable", "left_leading"] {
        header.push(name.into());
    }
    header
}

fn transition_rows(tables: &[Table]) -> Vec<Vec<Cell>> {
    let mut rows = Vec::new();
    for table in tables {
        for t in table.transitions {
            let mut row = leading_cells(table.value, t.direction, t.step, &t.values);
            row.push(Cell::Text(t.before.label()));
            row.push(Cell::Text(t.after.label()));
            let (state, unstable, leading) = match t.left {
                LeftState::Unstable { unstable, leading } => (
                    "unstable",
                    Cell::Integer(unstable as i64),
                    Cell::Number(leading),
                ),
                LeftState::Stable { leading } => {
                    ("stable", Cell::Integer(0), Cell::Number(leading))
                }
                LeftState::Vanished => ("vanished", Cell::Empty, Cell::Empty),
                LeftState::Unknown => ("unknown", Cell::Empty, Cell::Empty),
            };
            row.extend([Cell::Text(state.into()), unstable, leading]);
            rows.push(row);
        }
    }
    rows
}

/// `sweep.png`: one parameter, the first unit's amplitude against it per direction (and
/// copy); two, the path in their plane. Transitions are marked with the partition entered.
fn plot_sweep(
    context: &Context<'_>,
    (path, names, across): (&SweepPath, &[String], Option<&str>),
    tables: &[Table],
    record: &mut RecordBuilder,
) -> Result<(), crate::output::OutputError> {
    let model = context.model;
    let title = format!(
        "{} ({} units): persistence sweep",
        model.info().name,
        model.layout().units
    );
    let one = names.len() == 1;
    let position = |s: &SweepStep| {
        if one {
            (s.values[0], s.unit_amplitude)
        } else {
            (s.values[0], s.values[1])
        }
    };
    let mut branches = Vec::new();
    let mut marks = Vec::new();
    for table in tables {
        for (leg, l) in path.legs.iter().enumerate() {
            let label = match (across, table.value) {
                (Some(name), Some(v)) => format!("{name} = {v}, {}", l.label),
                _ => l.label.to_string(),
            };
            let points: Vec<(f64, f64, bool)> = table
                .steps
                .iter()
                .filter(|s| s.leg == leg)
                .map(|s| {
                    let (x, y) = position(s);
                    (x, y, s.refined.as_ref().is_some_and(|r| r.unstable() == 0))
                })
                .collect();
            if !points.is_empty() {
                branches.push(DiagramBranch { label, points });
            }
        }
        marks.extend(table.transitions.iter().map(|t| DiagramMark {
            label: t.after.label(),
            at: position(&table.steps[t.index]),
        }));
    }
    let labels = if one {
        (names[0].as_str(), "amplitude of unit 1")
    } else {
        (names[0].as_str(), names[1].as_str())
    };
    DiagramData::new("sweep", title, labels, branches, marks).write(
        &context.directory,
        context.options.diagram_format,
        record,
    )
}

/// A point's checkpoint line: `copy end time x_1 ... x_n`, then `| y_1 ... y_n` with the state
/// the adaptive mode refined; numbers in shortest round-trip exponent form, so they read back
/// as the same bits.
fn settled_line(copy: usize, point: &SettledPoint) -> Vec<u8> {
    use std::fmt::Write;
    let mut line = format!("{copy} {} {:e}", point.end.label(), point.time);
    for v in &point.state {
        let _ = write!(line, " {v:e}");
    }
    if let Some(look) = &point.refined_from {
        line.push_str(" |");
        for v in look {
            let _ = write!(line, " {v:e}");
        }
    }
    line.push('\n');
    line.into_bytes()
}

/// The points of a checkpoint's `body` ([`settled_line`]s), per copy in order, for `copies`
/// copies of a field of `dimension` numbers; reading stops at the first line that does not
/// parse or does not fit (a checkpoint of another model gives nothing).
fn read_settled(body: &[u8], copies: usize, dimension: usize) -> Vec<VecDeque<SettledPoint>> {
    let mut read = vec![VecDeque::new(); copies];
    let parse = |line: &str| -> Option<(usize, SettledPoint)> {
        let mut tokens = line.split(' ');
        let copy: usize = tokens.next()?.parse().ok().filter(|&k| k < copies)?;
        let end = StepEnd::from_label(tokens.next()?).filter(|&e| e != StepEnd::Interrupted)?;
        let time: f64 = tokens.next()?.parse().ok()?;
        let rest: Vec<&str> = tokens.collect();
        let (state, look) = match rest.iter().position(|&t| t == "|") {
            Some(bar) => (&rest[..bar], Some(&rest[bar + 1..])),
            None => (&rest[..], None),
        };
        let numbers = |tokens: &[&str]| -> Option<Vec<f64>> {
            let values: Option<Vec<f64>> = tokens.iter().map(|t| t.parse().ok()).collect();
            values.filter(|v| v.len() == dimension)
        };
        let refined_from = match look {
            Some(look) => Some(numbers(look)?),
            None => None,
        };
        Some((
            copy,
            SettledPoint {
                state: numbers(state)?,
                time,
                end,
                refined_from,
            },
        ))
    };
    for line in body.split(|&b| b == b'\n').filter(|l| !l.is_empty()) {
        let Some((copy, point)) = std::str::from_utf8(line).ok().and_then(parse) else {
            break;
        };
        read[copy].push_back(point);
    }
    read
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Checkpoint lines read back as the same bits (NaN, infinities, subnormals, -0 included),
    /// per copy in order; reading stops at the first line that is cut, mis-sized, of another
    /// copy count, or of an interrupted point.
    #[test]
    fn checkpoint_lines_read_back_bit_for_bit_and_stop_at_the_first_bad_one() {
        let point = |state: Vec<f64>, look: Option<Vec<f64>>| SettledPoint {
            state,
            time: 1.0 / 3.0,
            end: StepEnd::Stationary,
            refined_from: look,
        };
        let odd = vec![f64::NAN, f64::NEG_INFINITY, 5e-324, -0.0, 0.1 + 0.2, 1e300];
        let points = [
            (1, point(odd.clone(), None)),
            (0, point(vec![1.0; 6], Some(odd.clone()))),
            (
                1,
                SettledPoint {
                    end: StepEnd::Cap,
                    ..point(vec![-2.5; 6], None)
                },
            ),
        ];
        let mut body: Vec<u8> = points
            .iter()
            .flat_map(|(copy, p)| settled_line(*copy, p))
            .collect();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let read = read_settled(&body, 2, 6);
        assert_eq!(read[0].len(), 1);
        assert_eq!(read[1].len(), 2);
        assert_eq!(bits(&read[1][0].state), bits(&odd));
        assert_eq!(bits(read[0][0].refined_from.as_ref().unwrap()), bits(&odd));
        assert_eq!(read[1][0].time.to_bits(), (1.0f64 / 3.0).to_bits());
        assert_eq!(read[1][1].end, StepEnd::Cap);
        assert_eq!(read[1][1].state, vec![-2.5; 6]);
        // Another field size or copy count: nothing fits.
        assert!(read_settled(&body, 2, 5).iter().all(VecDeque::is_empty));
        assert!(read_settled(&body, 1, 6).iter().all(VecDeque::is_empty));
        // A bad line ends the reading, whatever follows.
        for bad in [
            "0 stationary 1e0 1 2 3\n",
            "0 interrupted 1e0 1 1 1 1 1 1\n",
            "0 stationary 1e0 1 1 1 1 1 1 | 1\n",
            "0 resting 1e0 1 1 1 1 1 1\n",
            "0 stationary x 1 1 1 1 1 1\n",
        ] {
            let mut spoilt = settled_line(0, &points[1].1);
            spoilt.extend(bad.as_bytes());
            spoilt.extend(settled_line(0, &points[1].1));
            assert_eq!(read_settled(&spoilt, 1, 6)[0].len(), 1, "{bad}");
        }
        body.clear();
        assert!(read_settled(&body, 2, 6).iter().all(VecDeque::is_empty));
    }
}
