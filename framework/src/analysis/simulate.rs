//! `kind = "simulate"`: integrate the model from an initial state and save the trajectory.
//!
//! Writes `trajectory.npy` (samples x state), `times.npy`, `final_state.csv` (one row per unit),
//! `record.json` and `trajectory.png` (amplitudes over time, final state in the complex plane;
//! `[output] diagram_format` chooses the format).
//! For a field on a grid the trajectory has the grid's shape, `(samples, [n_y,] n_x, 2)`, and
//! the run also writes `clusters.csv` (the clusters detected in every sample, with the domain
//! walls) and `field.png` (space-time maps in 1D, images in 2D); `clusters = { ... }` asks
//! for `clusters.csv` on an ensemble too.

use std::ops::ControlFlow;

use serde_json::json;

use super::cluster_series;
use super::initial_state::initial_state;
use super::progress::RangeProgress;
use super::record::{RecordBuilder, RunStatus};
use super::simulation_plots::{self, Samples};
use super::snapshots::Snapshots;
use super::{AnalysisError, AnalysisReport, Context};
use crate::config::{InitialKind, Method, SimulateSection};
use crate::integrate::{
    solve, AdamsBashforthMoulton, DormandPrince, Etdrk4, Integrator, Observer, Rk4, Rosenbrock,
    Sampling, Status, Trajectory, DEFAULT_MAX_STEPS,
};
use crate::output::{csv, npy};

/// The integrator a section asks for, with defaults applied.
pub fn integrator(section: &SimulateSection) -> Box<dyn Integrator> {
    integrator_with_limit(
        (section.method, section.dt, section.rtol, section.atol),
        section.max_steps,
    )
}

/// The step of fixed-step methods when `dt` is not given.
pub const DEFAULT_DT: f64 = 0.01;

/// The integrator of the keys `method`, `dt`, `rtol`, `atol` (of any section that
/// simulates), with defaults applied: Adams-Bashforth-Moulton, dt = 0.01, rtol = 1e-8,
/// atol = 1e-10.
pub fn integrator_from(
    keys: (Option<Method>, Option<f64>, Option<f64>, Option<f64>),
) -> Box<dyn Integrator> {
    integrator_with_limit(keys, None)
}

/// [`integrator_from`] with the step limit of an adaptive method (default
/// [`DEFAULT_MAX_STEPS`]).
fn integrator_with_limit(
    (method, dt, rtol, atol): (Option<Method>, Option<f64>, Option<f64>, Option<f64>),
    max_steps: Option<u64>,
) -> Box<dyn Integrator> {
    let dt = dt.unwrap_or(DEFAULT_DT);
    match method.unwrap_or(Method::AdamsBashforthMoulton) {
        Method::Rk4 => Box::new(Rk4::new(dt)),
        Method::AdamsBashforthMoulton => Box::new(AdamsBashforthMoulton::new(dt)),
        Method::Rosenbrock => Box::new(Rosenbrock::new(dt)),
        Method::Etdrk4 => Box::new(Etdrk4::new(dt)),
        Method::DormandPrince => Box::new(DormandPrince {
            max_steps: max_steps.unwrap_or(DEFAULT_MAX_STEPS),
            ..DormandPrince::new(rtol.unwrap_or(1e-8), atol.unwrap_or(1e-10))
        }),
    }
}

/// Refuses, at `{key}.method`, a method that cannot integrate a system of `dimension`
/// coordinates (the dense Rosenbrock method beyond its limit), before anything runs.
pub fn check_method(
    method: Option<Method>,
    dimension: usize,
    key: &str,
    config: &crate::config::Config,
) -> Result<(), AnalysisError> {
    let limit = crate::integrate::ROSENBROCK_MAX_DIMENSION;
    if method == Some(Method::Rosenbrock) && dimension > limit {
        return Err(config
            .source
            .invalid(
                &format!("{key}.method"),
                "\"rosenbrock\"",
                format!(
                    "the dense Rosenbrock method factors a {dimension} x {dimension} matrix per step and is limited to {limit} dimensions; use an explicit method (rk4, adams-bashforth-moulton, dormand-prince)"
                ),
            )
            .into());
    }
    Ok(())
}

/// For a fixed-step method: one step of `dt` from the initial state against two of dt / 2
/// ([`step_doubling_defect`](crate::integrate::step_doubling_defect)), warned about on stderr
/// above [`DEFECT_WARNING`](crate::integrate::DEFECT_WARNING); the record's `step_check`.
fn fixed_step_check(
    section: &SimulateSection,
    model: &dyn crate::model::Model,
    context: &Context<'_>,
    x0: &[f64],
) -> serde_json::Value {
    let method = section.method.unwrap_or(Method::AdamsBashforthMoulton);
    if method == Method::DormandPrince {
        return serde_json::Value::Null;
    }
    let dt = section.dt.unwrap_or(DEFAULT_DT);
    let keys = |dt| (Some(method), Some(dt), section.rtol, section.atol);
    let (full, half) = (integrator_from(keys(dt)), integrator_from(keys(0.5 * dt)));
    let p = context.parameters.values();
    let defect = crate::integrate::step_doubling_defect(
        (full.as_ref(), half.as_ref()),
        model,
        p,
        (section.t_start, dt),
        x0,
    );
    let Ok(Some(defect)) = defect else {
        // The run itself reports a step that fails.
        return serde_json::Value::Null;
    };
    let warning = (defect > crate::integrate::DEFECT_WARNING).then(|| {
        format!(
            "dt = {dt} looks too large for {}: one step from the initial state and two half \
             steps differ by {defect:.1e} (relative), so the method is outside its stability \
             region or far from its accuracy; try a dt ten times smaller or dormand-prince",
            full.name()
        )
    });
    if let Some(warning) = &warning {
        eprintln!("warning: analysis `{}`: {warning}", context.name);
    }
    json!({ "dt": dt, "defect": defect, "warning": warning })
}

/// Trajectories of more bytes than this are streamed to disk instead of held in memory.
pub const STREAM_FROM_BYTES: f64 = 256.0 * 1024.0 * 1024.0;

/// Most samples and units a streamed run keeps in memory for its plots.
const KEPT_SAMPLES: usize = 300;
const KEPT_UNITS: usize = 512;

/// A streamed run: every sample goes to `trajectory.npy` as it comes; what the other outputs
/// need is kept (the times, the cluster series, the last sample, and for the plots every
/// k-th sample of at most [`KEPT_UNITS`] evenly spaced units).
struct Streamed<'a> {
    npy: Option<npy::NpyStream>,
    failure: Option<crate::output::OutputError>,
    times: Vec<f64>,
    last: Vec<f64>,
    clusters: Option<cluster_series::ClusterSeries<'a>>,
    kept_units: Vec<usize>,
    kept: Trajectory,
    strides: simulation_plots::Strides,
    unit_dimension: usize,
}

/// Where the samples go.
enum Sink<'a> {
    /// Everything in memory, written at the end.
    Memory(Trajectory),
    /// Streamed to disk.
    Stream(Box<Streamed<'a>>),
}

/// Samples into the sink, drives the progress bar, and stops on interrupt.
struct Watch<'a> {
    sink: Sink<'a>,
    snapshots: Option<Snapshots>,
    progress: RangeProgress,
    context: &'a Context<'a>,
    steps: u64,
}

impl Observer for Watch<'_> {
    fn sample(&mut self, t: f64, x: &[f64]) {
        if let Some(snapshots) = &mut self.snapshots {
            snapshots.offer(t, x);
        }
        match &mut self.sink {
            Sink::Memory(trajectory) => trajectory.sample(t, x),
            Sink::Stream(stream) => stream.sample(t, x),
        }
    }

    fn step_taken(&mut self, t: f64) -> ControlFlow<()> {
        self.steps += 1;
        if self.steps.is_multiple_of(256) {
            self.progress.update(t, || format!("t = {t:.3}"));
        }
        if self.context.interrupt.is_requested() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

impl Streamed<'_> {
    fn sample(&mut self, t: f64, x: &[f64]) {
        if let Some(npy) = &mut self.npy {
            if let Err(e) = npy.append(x) {
                self.failure = Some(e);
                self.npy = None;
            }
        }
        if let Some(series) = &mut self.clusters {
            series.push(t, x);
        }
        if self.times.len().is_multiple_of(self.strides.samples) {
            let d = self.unit_dimension;
            let thinned: Vec<f64> = self
                .kept_units
                .iter()
                .flat_map(|&k| x[k * d..(k + 1) * d].iter().copied())
                .collect();
            self.kept.sample(t, &thinned);
        }
        self.times.push(t);
        self.last.clear();
        self.last.extend_from_slice(x);
    }
}

/// Writes `times.npy`.
fn write_times(
    directory: &std::path::Path,
    times: &[f64],
) -> Result<(), crate::output::OutputError> {
    npy::write(&directory.join("times.npy"), &[times.len() as u64], times)
}

/// Samples of a run that gives neither `samples` nor `sample_every`.
pub const DEFAULT_SAMPLES: usize = 1001;

/// The number of samples a run will take, where it is known in advance.
pub(crate) fn expected_samples(section: &SimulateSection) -> Option<f64> {
    match (section.sample_every, section.samples) {
        (Some(k), _) => section
            .dt
            .map(|dt| (section.t_end - section.t_start) / dt / k as f64 + 2.0),
        (None, samples) => Some(samples.unwrap_or(DEFAULT_SAMPLES) as f64),
    }
}

/// Whether a simulation of a model of dimension `n` streams its samples to disk: as asked
/// (`stream`), else when its trajectory would be larger than [`STREAM_FROM_BYTES`].
pub(crate) fn streams(section: &SimulateSection, n: usize) -> bool {
    section.stream.unwrap_or_else(|| {
        expected_samples(section).is_some_and(|s| s * n as f64 * 8.0 > STREAM_FROM_BYTES)
    })
}

/// A simulation checked against the model and ready to run.
pub struct Plan<'a> {
    section: &'a SimulateSection,
    x0: Vec<f64>,
    seed: Option<u64>,
    integrator: Box<dyn Integrator>,
    sampling: Sampling,
}

/// Builds the initial state and the integrator: every error a simulation can find before
/// integrating, found before any analysis runs.
pub fn prepare<'a>(
    section: &'a SimulateSection,
    key: &str,
    layout: &crate::model::StateLayout,
    config: &crate::config::Config,
) -> Result<Plan<'a>, AnalysisError> {
    let x0 = initial_state(&section.initial, &format!("{key}.initial"), layout, config)?;
    check_method(section.method, x0.len(), key, config)?;
    if let Some(times) = &section.snapshots {
        if !(layout.unit_dimension == 2 && layout.is_all_complex()) {
            return Err(config
                .source
                .invalid(
                    &format!("{key}.snapshots"),
                    format!("{times:?}"),
                    format!(
                        "snapshots draw units of one complex value; this model's units have {} coordinates ({})",
                        layout.unit_dimension,
                        layout.component_names.join(", ")
                    ),
                )
                .into());
        }
    }
    let uses_seed = matches!(section.initial.kind, InitialKind::Random)
        || section.initial.noise.is_some_and(|s| s > 0.0);
    Ok(Plan {
        section,
        x0,
        seed: uses_seed.then_some(section.initial.seed.unwrap_or(0)),
        integrator: integrator(section),
        sampling: match section.sample_every {
            Some(k) => Sampling::EverySteps(k),
            None => Sampling::uniform(
                section.t_start,
                section.t_end,
                section.samples.unwrap_or(DEFAULT_SAMPLES),
            ),
        },
    })
}

/// The shape of one state in an NPY file: a field on a grid as `([n_y,] n_x, 2)`, the grid's
/// shape then (re, im); any other state as `(n)`.
pub(crate) fn state_shape(field: Option<&crate::model::Domain>, n: usize) -> Vec<u64> {
    match field {
        Some(domain) => {
            let mut tail: Vec<u64> = domain.shape.iter().rev().map(|&k| k as u64).collect();
            tail.push(2);
            tail
        }
        None => vec![n as u64],
    }
}

/// The grid of a model whose state is a complex field on it (one unit per grid point, two
/// coordinates each), if it is one.
pub(crate) fn field_domain(model: &dyn crate::model::Model) -> Option<crate::model::Domain> {
    let layout = model.layout();
    model
        .domain()
        .filter(|d| d.points() == layout.units && layout.unit_dimension == 2)
}

/// Runs one prepared simulation.
pub fn run(plan: Plan<'_>, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
    let Plan {
        section,
        x0,
        seed,
        integrator,
        sampling,
    } = plan;
    let mut record = RecordBuilder::start(context, "simulate");
    record.seed(seed);
    let model = context.model;
    let layout = model.layout();
    let domain = field_domain(model);
    let field = domain.as_ref();
    let n = model.dimension();
    let streamed = streams(section, n);
    let detect = field.is_some() || section.clusters.is_some();
    let detection = cluster_series::detection(section.clusters.as_ref(), field.is_some());
    let directory = &context.directory;
    let write = |source| AnalysisError::Output {
        analysis: context.name.to_string(),
        source,
    };
    let tail = state_shape(field, n);
    let sink = if streamed {
        let units = layout.units;
        let unit_stride = units.div_ceil(KEPT_UNITS).max(1);
        let samples = expected_samples(section).unwrap_or(KEPT_SAMPLES as f64);
        Sink::Stream(Box::new(Streamed {
            npy: Some(
                npy::NpyStream::create(&directory.join("trajectory.npy"), &tail).map_err(write)?,
            ),
            failure: None,
            times: Vec::new(),
            last: Vec::new(),
            clusters: detect.then(|| {
                cluster_series::ClusterSeries::new(detection, layout.unit_dimension, field)
            }),
            kept_units: (0..units).step_by(unit_stride).collect(),
            kept: Trajectory::default(),
            strides: simulation_plots::Strides {
                samples: (samples / KEPT_SAMPLES as f64).ceil().max(1.0) as usize,
                units: unit_stride,
            },
            unit_dimension: layout.unit_dimension,
        }))
    } else {
        Sink::Memory(Trajectory::default())
    };
    let mut watch = Watch {
        sink,
        snapshots: section.snapshots.as_deref().map(Snapshots::new),
        progress: RangeProgress::new(
            context.options.show_progress,
            context.name,
            section.t_start,
            section.t_end,
        ),
        context,
        steps: 0,
    };
    let step_check = fixed_step_check(section, model, context, &x0);
    let outcome = solve(
        model,
        context.parameters.values(),
        integrator.as_ref(),
        section.t_start,
        section.t_end,
        &x0,
        &sampling,
        &mut watch,
    );
    let (status, error, final_time, final_state, counters) = match &outcome {
        Ok(solution) => {
            let status = match solution.status {
                Status::Completed => RunStatus::Completed,
                Status::Interrupted => RunStatus::Interrupted,
            };
            (
                status,
                None,
                solution.time,
                solution.state.clone(),
                Some(solution.counters),
            )
        }
        Err(e) => {
            let last = match &watch.sink {
                Sink::Memory(trajectory) => trajectory
                    .times
                    .last()
                    .map(|&t| (t, trajectory.state(trajectory.times.len() - 1).to_vec())),
                Sink::Stream(stream) => stream.times.last().map(|&t| (t, stream.last.clone())),
            };
            let (t, x) = last.unwrap_or_else(|| (section.t_start, x0.clone()));
            (RunStatus::Failed, Some(e.to_string()), t, x, None)
        }
    };
    let last_sample_time = match &watch.sink {
        Sink::Memory(trajectory) => trajectory.times.last().copied(),
        Sink::Stream(stream) => stream.times.last().copied(),
    };
    if status == RunStatus::Interrupted && last_sample_time != Some(final_time) {
        // Keep the state reached as the last sample, so every output ends at the same time.
        watch.sample(final_time, &final_state);
    }
    watch.progress.finish(match status {
        RunStatus::Completed => "done",
        RunStatus::Interrupted => "interrupted",
        RunStatus::Failed => "failed",
    });

    let title = format!(
        "{} ({} units): {}",
        model.info().name,
        layout.units,
        context
            .parameters
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let plots = context.options.plots;
    if let (true, Some(snapshots)) = (plots, &watch.snapshots) {
        let picked = snapshots.picked();
        if !picked.is_empty() {
            let colour = if field.is_some_and(|d| d.dimension() == 1) {
                "x"
            } else {
                "unit index"
            };
            simulation_plots::write_snapshots(
                (directory, context.options.diagram_format),
                &picked,
                (&title, colour),
                &mut record,
            )
            .map_err(write)?;
        }
    }
    let mut final_clusters = None;
    let samples = match watch.sink {
        Sink::Memory(trajectory) => {
            let samples = trajectory.times.len();
            if samples > 0 {
                let mut shape = vec![samples as u64];
                shape.extend_from_slice(&tail);
                npy::write(
                    &directory.join("trajectory.npy"),
                    &shape,
                    &trajectory.states,
                )
                .map_err(write)?;
                record.file("trajectory.npy");
                write_times(directory, &trajectory.times).map_err(write)?;
                record.file("times.npy");
            }
            if samples > 0 && detect {
                let mut series =
                    cluster_series::ClusterSeries::new(detection, layout.unit_dimension, field);
                for (k, &t) in trajectory.times.iter().enumerate() {
                    series.push(t, trajectory.state(k));
                }
                final_clusters = series.describe_last();
                series
                    .write(&directory.join("clusters.csv"))
                    .map_err(write)?;
                record.file("clusters.csv");
            }
            if plots && samples >= 2 {
                // Held in memory, the pictures draw every sample that trajectory.npy saves.
                let format = context.options.diagram_format;
                let drawn = Samples {
                    times: &trajectory.times,
                    states: &trajectory.states,
                    strides: None,
                };
                simulation_plots::write_trajectory(
                    (directory, format),
                    (layout, &drawn),
                    &title,
                    &mut record,
                )
                .map_err(write)?;
                if let Some(domain) = field {
                    simulation_plots::write_field(
                        (directory, format),
                        (domain, &drawn),
                        &title,
                        &mut record,
                    )
                    .map_err(write)?;
                }
            }
            samples
        }
        Sink::Stream(stream) => {
            let Streamed {
                npy,
                failure,
                times,
                last,
                clusters,
                kept_units,
                kept,
                strides,
                ..
            } = *stream;
            if let Some(failure) = failure {
                return Err(write(failure));
            }
            if let Some(npy) = npy {
                npy.finish().map_err(write)?;
                record.file("trajectory.npy");
            }
            write_times(directory, &times).map_err(write)?;
            record.file("times.npy");
            if let Some(series) = clusters {
                final_clusters = series.describe_last();
                series
                    .write(&directory.join("clusters.csv"))
                    .map_err(write)?;
                record.file("clusters.csv");
            }
            if plots && kept.times.len() >= 2 {
                // The pictures of a streamed run draw the samples and units it kept, and a
                // 2D field its last sample; the strides are recorded for a redraw.
                let format = context.options.diagram_format;
                let drawn = Samples {
                    times: &kept.times,
                    states: &kept.states,
                    strides: Some(strides),
                };
                let mut thinned = layout.clone();
                thinned.units = kept_units.len();
                simulation_plots::write_trajectory(
                    (directory, format),
                    (&thinned, &drawn),
                    &title,
                    &mut record,
                )
                .map_err(write)?;
                if let Some(domain) = field {
                    let (shape, drawn) = match domain.shape[..] {
                        [_] => (vec![kept_units.len()], drawn),
                        _ => (
                            domain.shape.clone(),
                            Samples {
                                times: &times[times.len() - 1..],
                                states: &last,
                                ..drawn
                            },
                        ),
                    };
                    let thinned = crate::model::Domain {
                        shape,
                        length: domain.length,
                    };
                    simulation_plots::write_field(
                        (directory, format),
                        (&thinned, &drawn),
                        &title,
                        &mut record,
                    )
                    .map_err(write)?;
                }
            }
            times.len()
        }
    };
    csv::write_state(&directory.join("final_state.csv"), layout, &final_state).map_err(write)?;
    record.file("final_state.csv");
    record.details(json!({
        "method": integrator.name(),
        "integrator": format!("{integrator:?}"),
        "t_start": section.t_start,
        "t_end": section.t_end,
        "final_time": final_time,
        "samples": samples,
        "streamed": streamed,
        "counters": counters,
        "final_clusters": final_clusters,
        "step_check": step_check,
    }));
    record.write(directory, status, error).map_err(write)?;

    match outcome {
        Err(source) => Err(AnalysisError::Integration {
            analysis: context.name.to_string(),
            source,
        }),
        Ok(_) => Ok(AnalysisReport {
            name: context.name.to_string(),
            kind: "simulate",
            directory: directory.clone(),
            status,
            summary: format!(
                "t = {final_time} reached, {samples} samples, {} steps{}",
                counters.map_or(0, |c| c.steps),
                final_clusters
                    .as_ref()
                    .map_or(String::new(), |c| format!("; ends in {c}"))
            ),
            final_state: Some(final_state),
        }),
    }
}
