//! `kind = "simulate"`: integrate the model from an initial state and save the trajectory.
//!
//! Writes `trajectory.npy` (samples x state), `times.npy`, `final_state.csv` (one row per unit),
//! `record.json` and `trajectory.png` (amplitudes over time, final state in the complex plane).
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
use super::{AnalysisError, AnalysisReport, Context};
use crate::config::{InitialKind, Method, SimulateSection};
use crate::integrate::{
    solve, AdamsBashforthMoulton, DormandPrince, Etdrk4, Integrator, Observer, Rk4, Rosenbrock,
    Sampling, Status, Trajectory,
};
use crate::output::csv::Cell;
use crate::output::{csv, npy, plot};

/// The integrator a section asks for, with defaults applied.
pub fn integrator(section: &SimulateSection) -> Box<dyn Integrator> {
    let dt = section.dt.unwrap_or(0.01);
    match section.method.unwrap_or(Method::AdamsBashforthMoulton) {
        Method::Rk4 => Box::new(Rk4::new(dt)),
        Method::AdamsBashforthMoulton => Box::new(AdamsBashforthMoulton::new(dt)),
        Method::Rosenbrock => Box::new(Rosenbrock::new(dt)),
        Method::Etdrk4 => Box::new(Etdrk4::new(dt)),
        Method::DormandPrince => Box::new(DormandPrince::new(
            section.rtol.unwrap_or(1e-8),
            section.atol.unwrap_or(1e-10),
        )),
    }
}

/// Samples into a trajectory, drives the progress bar, and stops on interrupt.
struct Watch<'a> {
    trajectory: Trajectory,
    progress: RangeProgress,
    context: &'a Context<'a>,
    steps: u64,
}

impl Observer for Watch<'_> {
    fn sample(&mut self, t: f64, x: &[f64]) {
        self.trajectory.sample(t, x);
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
                section.samples.unwrap_or(1001),
            ),
        },
    })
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
    let mut watch = Watch {
        trajectory: Trajectory::default(),
        progress: RangeProgress::new(
            context.options.show_progress,
            context.name,
            section.t_start,
            section.t_end,
        ),
        context,
        steps: 0,
    };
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
            let (t, x) = match (watch.trajectory.times.last(), watch.trajectory.times.len()) {
                (Some(&t), k) if k > 0 => (t, watch.trajectory.state(k - 1).to_vec()),
                _ => (section.t_start, x0.clone()),
            };
            (RunStatus::Failed, Some(e.to_string()), t, x, None)
        }
    };
    if status == RunStatus::Interrupted && watch.trajectory.times.last() != Some(&final_time) {
        // Keep the state reached as the last sample, so every output ends at the same time.
        watch.trajectory.sample(final_time, &final_state);
    }
    watch.progress.finish(match status {
        RunStatus::Completed => "done",
        RunStatus::Interrupted => "interrupted",
        RunStatus::Failed => "failed",
    });

    let directory = &context.directory;
    let trajectory = &watch.trajectory;
    let n = model.dimension();
    let write = |source| AnalysisError::Output {
        analysis: context.name.to_string(),
        source,
    };
    let domain = model.domain();
    let field = domain
        .as_ref()
        .filter(|d| d.points() == layout.units && layout.unit_dimension == 2);
    if !trajectory.times.is_empty() {
        // A field's samples as (samples, [n_y,] n_x, 2): the grid's shape, then (re, im).
        let mut shape = vec![trajectory.times.len() as u64];
        match field {
            Some(domain) => {
                shape.extend(domain.shape.iter().rev().map(|&k| k as u64));
                shape.push(2);
            }
            None => shape.push(n as u64),
        }
        npy::write(
            &directory.join("trajectory.npy"),
            &shape,
            &trajectory.states,
        )
        .map_err(write)?;
        record.file("trajectory.npy");
        npy::write(
            &directory.join("times.npy"),
            &[trajectory.times.len() as u64],
            &trajectory.times,
        )
        .map_err(write)?;
        record.file("times.npy");
    }
    let d = layout.unit_dimension;
    let mut header = vec!["unit".to_string()];
    header.extend(layout.component_names.iter().cloned());
    csv::write(
        &directory.join("final_state.csv"),
        &header,
        &(0..layout.units)
            .map(|k| {
                let mut row = vec![Cell::Integer(k as i64)];
                row.extend(
                    final_state[k * d..(k + 1) * d]
                        .iter()
                        .map(|&v| Cell::Number(v)),
                );
                row
            })
            .collect::<Vec<_>>(),
    )
    .map_err(write)?;
    record.file("final_state.csv");
    if !trajectory.times.is_empty() && (field.is_some() || section.clusters.is_some()) {
        let detection = cluster_series::detection(section.clusters.as_ref(), field.is_some());
        cluster_series::write(
            &directory.join("clusters.csv"),
            &detection,
            layout,
            field,
            &trajectory.times,
            &trajectory.states,
        )
        .map_err(write)?;
        record.file("clusters.csv");
    }
    if context.options.plots && trajectory.times.len() >= 2 {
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
        plot::trajectory(
            &directory.join("trajectory.png"),
            layout,
            &trajectory.times,
            &trajectory.states,
            &title,
        )
        .map_err(write)?;
        record.file("trajectory.png");
        if let Some(domain) = field {
            plot::field(
                &directory.join("field.png"),
                domain,
                &trajectory.times,
                &trajectory.states,
                &title,
            )
            .map_err(write)?;
            record.file("field.png");
        }
    }
    record.details(json!({
        "method": integrator.name(),
        "integrator": format!("{integrator:?}"),
        "t_start": section.t_start,
        "t_end": section.t_end,
        "final_time": final_time,
        "samples": trajectory.times.len(),
        "counters": counters,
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
                "t = {final_time} reached, {} samples, {} steps",
                trajectory.times.len(),
                counters.map_or(0, |c| c.steps)
            ),
        }),
    }
}
