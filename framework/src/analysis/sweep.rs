//! `kind = "sweep"`: a persistence sweep, a simulated state carried along a parameter path
//! ([`crate::sweep`]).
//!
//! Writes `sweep.csv` (one row per point: `direction`, `step`, the path's parameters,
//! `partition` like `12-4`, `amplitude_1`, `amplitude_2`, ... (largest cluster first),
//! `frequency`, `order_parameter`, `unit_amplitude` (the first unit's, the paper's Fig. 7
//! quantity), `residual` (the relative speed off the group orbit), `resting`, `time`
//! simulated, `end`, `unstable` and `leading` of the refined cluster state), `transitions.csv`
//! (each change of partition with the stability of the state left, re-solved where it was
//! left), `final_state.csv`, `record.json`, and `sweep.png`: for one parameter the first
//! unit's amplitude against it, one colour per direction (solid where the refined state is
//! stable), with the partition entered at each transition; for a polyline the path in the
//! parameter plane with the transitions marked. After an interrupt or a failed simulation
//! the finished points are written.

use std::ops::ControlFlow;

use serde_json::json;

use super::cluster_series;
use super::initial_state::StartState;
use super::progress::RangeProgress;
use super::record::{RecordBuilder, RunStatus};
use super::simulate::integrator_from;
use super::{AnalysisError, AnalysisReport, Context};
use crate::clusters::Stationarity;
use crate::config::{Config, SweepSection, DEFAULT_CAP_FACTOR};
use crate::model::{Model, Parameters};
use crate::output::csv::{self, Cell};
use crate::output::plot::{self, DiagramBranch, DiagramMark};
use crate::sweep::{
    LeftState, Protocol, SettleMode, Sweep, SweepObserver, SweepPath, SweepStep, Transition,
};

/// A sweep ready to run.
pub struct Plan<'a> {
    section: &'a SweepSection,
    path: SweepPath,
    names: Vec<String>,
    sweep: Sweep,
    start: StartState,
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
    let index = |at: &str, name: &str| {
        parameters.index_of(name).map_err(|e| {
            source.invalid(&format!("{key}.{at}"), format!("\"{name}\""), e.to_string())
        })
    };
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
    let start = StartState::prepare(
        (section.from.as_deref(), section.initial.as_ref()),
        key,
        model.layout(),
        config,
    )?;
    Ok(Plan {
        section,
        path,
        names,
        sweep,
        start,
    })
}

/// Takes the finished points as they come: progress, interrupts, and a copy for the tables
/// (so that a failed sweep still writes what it finished).
struct Watch<'a> {
    context: &'a Context<'a>,
    progress: RangeProgress,
    names: &'a [String],
    steps: Vec<SweepStep>,
    transitions: Vec<Transition>,
    last_state: Option<Vec<f64>>,
}

impl SweepObserver for Watch<'_> {
    fn transition(&mut self, transition: &Transition) {
        self.transitions.push(transition.clone());
    }

    fn step(&mut self, step: &SweepStep, state: &[f64]) -> ControlFlow<()> {
        self.steps.push(step.clone());
        self.last_state = Some(state.to_vec());
        let at: Vec<String> = self
            .names
            .iter()
            .zip(&step.values)
            .map(|(n, v)| format!("{n} = {v:.4}"))
            .collect();
        self.progress.update(self.steps.len() as f64, || {
            format!("{} {}: {}", step.direction, at.join(", "), step.partition())
        });
        ControlFlow::Continue(())
    }

    fn stop_requested(&self) -> bool {
        self.context.interrupt.is_requested()
    }
}

/// Runs the sweep.
pub fn run(plan: Plan<'_>, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
    let mut record = RecordBuilder::start(context, "sweep");
    let model = context.model;
    let failed = |message: String| AnalysisError::Numerics {
        analysis: context.name.to_string(),
        message,
    };
    let write = |source: crate::output::OutputError| AnalysisError::Output {
        analysis: context.name.to_string(),
        source,
    };
    let Plan {
        section,
        path,
        names,
        sweep,
        start,
    } = plan;
    let start = start.resolve(context.earlier).map_err(failed)?;
    record.seed(Some(sweep.seed));
    let integrator = integrator_from((section.method, section.dt, section.rtol, section.atol));
    let mut watch = Watch {
        context,
        progress: RangeProgress::new(
            context.options.show_progress,
            context.name,
            0.0,
            path.len() as f64,
        ),
        names: &names,
        steps: Vec::new(),
        transitions: Vec::new(),
        last_state: None,
    };
    let outcome = sweep.run(
        model,
        context.parameters.values(),
        &path,
        &start,
        integrator.as_ref(),
        &mut watch,
    );
    let (status, error) = match &outcome {
        Ok(o) if o.interrupted => (RunStatus::Interrupted, None),
        Ok(_) => (RunStatus::Completed, None),
        Err(e) => (RunStatus::Failed, Some(e.to_string())),
    };
    watch.progress.finish(match status {
        RunStatus::Completed => "done",
        RunStatus::Interrupted => "interrupted",
        RunStatus::Failed => "failed",
    });
    let (steps, transitions) = (&watch.steps, &watch.transitions);
    let directory = &context.directory;

    csv::write(
        &directory.join("sweep.csv"),
        &sweep_header(&names, steps),
        &sweep_rows(steps),
    )
    .map_err(write)?;
    record.file("sweep.csv");
    csv::write(
        &directory.join("transitions.csv"),
        &transition_header(&names),
        &transitions.iter().map(transition_row).collect::<Vec<_>>(),
    )
    .map_err(write)?;
    record.file("transitions.csv");
    if let Some(x) = &watch.last_state {
        csv::write_state(&directory.join("final_state.csv"), model.layout(), x).map_err(write)?;
        record.file("final_state.csv");
    }
    if context.options.plots && !steps.is_empty() {
        plot_sweep(context, (&path, &names), steps, transitions).map_err(write)?;
        record.file("sweep.png");
    }

    let simulated: f64 = steps.iter().map(|s| s.time).sum();
    let refined = steps.iter().filter(|s| s.refined.is_some()).count();
    record.details(json!({
        "integrator": integrator.name(),
        "parameters": names,
        "points": path.len(),
        "finished": steps.len(),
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
        "transitions": transitions.iter().map(|t| json!({
            "direction": t.direction,
            "step": t.step,
            "values": t.values,
            "before": t.before.label(),
            "after": t.after.label(),
            "left": t.left,
        })).collect::<Vec<_>>(),
    }));
    record.write(directory, status, error).map_err(write)?;

    let outcome = outcome.map_err(|e| failed(e.to_string()))?;
    let partitions: Vec<String> = {
        let mut seen: Vec<String> = Vec::new();
        for s in steps {
            let label = s.partition().label();
            if seen.last() != Some(&label) {
                seen.push(label);
            }
        }
        seen
    };
    Ok(AnalysisReport {
        name: context.name.to_string(),
        kind: "sweep",
        directory: directory.clone(),
        status,
        summary: format!(
            "{} of {} points, {} transitions: {}",
            steps.len(),
            path.len(),
            outcome.transitions.len(),
            partitions.join(" > ")
        ),
        final_state: Some(outcome.final_state),
    })
}

/// The most clusters at any point: the number of `amplitude_k` columns.
fn most_clusters(steps: &[SweepStep]) -> usize {
    steps
        .iter()
        .map(|s| s.clusters.clusters.len())
        .max()
        .unwrap_or(1)
}

fn sweep_header(names: &[String], steps: &[SweepStep]) -> Vec<String> {
    let mut header = vec!["direction".to_string(), "step".to_string()];
    header.extend(names.iter().cloned());
    header.push("partition".into());
    for k in 1..=most_clusters(steps) {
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

fn sweep_rows(steps: &[SweepStep]) -> Vec<Vec<Cell>> {
    let columns = most_clusters(steps);
    let optional = |v: Option<f64>| v.map_or(Cell::Empty, Cell::Number);
    steps
        .iter()
        .map(|s| {
            let mut row = vec![Cell::Text(s.direction.into()), Cell::Integer(s.step as i64)];
            row.extend(s.values.iter().map(|&v| Cell::Number(v)));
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
            row.push(Cell::Text(end_label(s).into()));
            match &s.refined {
                Some(r) => {
                    row.push(Cell::Integer(r.unstable() as i64));
                    row.push(Cell::Number(r.leading()));
                }
                None => row.extend([Cell::Empty, Cell::Empty]),
            }
            row
        })
        .collect()
}

fn end_label(step: &SweepStep) -> &'static str {
    use crate::sweep::StepEnd;
    match step.end {
        StepEnd::Settled => "settled",
        StepEnd::Stationary => "stationary",
        StepEnd::Cap => "cap",
        StepEnd::Interrupted => "interrupted",
    }
}

fn transition_header(names: &[String]) -> Vec<String> {
    let mut header = vec!["direction".to_string(), "step".to_string()];
    header.extend(names.iter().cloned());
    for name in ["before", "after", "left", "left_unstable", "left_leading"] {
        header.push(name.into());
    }
    header
}

fn transition_row(t: &Transition) -> Vec<Cell> {
    let mut row = vec![Cell::Text(t.direction.into()), Cell::Integer(t.step as i64)];
    row.extend(t.values.iter().map(|&v| Cell::Number(v)));
    row.push(Cell::Text(t.before.label()));
    row.push(Cell::Text(t.after.label()));
    let (state, unstable, leading) = match t.left {
        LeftState::Unstable { unstable, leading } => (
            "unstable",
            Cell::Integer(unstable as i64),
            Cell::Number(leading),
        ),
        LeftState::Stable { leading } => ("stable", Cell::Integer(0), Cell::Number(leading)),
        LeftState::Vanished => ("vanished", Cell::Empty, Cell::Empty),
        LeftState::Unknown => ("unknown", Cell::Empty, Cell::Empty),
    };
    row.extend([Cell::Text(state.into()), unstable, leading]);
    row
}

/// `sweep.png`: one parameter, the first unit's amplitude against it per direction; two,
/// the path in their plane. Transitions are marked with the partition entered.
fn plot_sweep(
    context: &Context<'_>,
    (path, names): (&SweepPath, &[String]),
    steps: &[SweepStep],
    transitions: &[Transition],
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
    let branches: Vec<DiagramBranch> = path
        .legs
        .iter()
        .enumerate()
        .map(|(leg, l)| DiagramBranch {
            label: l.label.to_string(),
            points: steps
                .iter()
                .filter(|s| s.leg == leg)
                .map(|s| {
                    let (x, y) = position(s);
                    let stable = s.refined.as_ref().is_some_and(|r| r.unstable() == 0);
                    (x, y, stable)
                })
                .collect(),
        })
        .filter(|b| !b.points.is_empty())
        .collect();
    let marks: Vec<DiagramMark> = transitions
        .iter()
        .map(|t| DiagramMark {
            label: t.after.label(),
            at: position(&steps[t.index]),
        })
        .collect();
    let labels = if one {
        (names[0].as_str(), "amplitude of unit 1")
    } else {
        (names[0].as_str(), names[1].as_str())
    };
    plot::bifurcation(
        &context.directory.join("sweep.png"),
        &title,
        labels,
        &branches,
        &marks,
    )
}
