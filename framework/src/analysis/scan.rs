//! `kind = "scan"`: a cluster state followed over a 2D parameter grid.
//!
//! Each row (one value of the `y` parameter) is swept along `x`, carrying the solution from
//! one grid point to the next; rows are independent and run in parallel, so the result is the
//! same for any number of threads. At every point
//! [`GridPointSolver`] solves for the state from the start
//! guess and the carried solution (in the order and with the acceptance rules it documents)
//! and computes its full stability. Writes `grid.csv`, `map.png` (unstable directions, grey
//! where the state does not exist, closed-form curves on top) and `record.json`.

use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::json;

use rayon::prelude::*;

use super::checkpoint::{self, Checkpoint};
use super::diagram_data::{MapData, SavedPlot};
use super::progress::RangeProgress;
use super::record::{RecordBuilder, RunStatus};
use super::start::cluster_guess;
use super::{AnalysisError, AnalysisReport, Context};
use crate::config::{AxisSection, Config, ScanSection};
use crate::equilibria::{
    Absence, ClusterState, EquilibriumError, GridPoint, GridPointSolver, Newton, StartGuess,
};
use crate::linalg::EigenvalueFailure;
use crate::model::{ClusterGuess, Model, Parameters};
use crate::output::csv;
use crate::output::csv::RowWriter;
use crate::output::plot::{contour, Curve};
use crate::random::Random;

/// A scan ready to run.
#[derive(Clone)]
pub struct Plan<'a> {
    section: &'a ScanSection,
    x_index: usize,
    y_index: usize,
    xs: Vec<f64>,
    ys: Vec<f64>,
    curves: Vec<String>,
    /// The start guess at the base parameters (for a named state that does not exist there,
    /// a placeholder: the state is asked for again at every grid point).
    start: ClusterGuess,
}

fn axis_values(axis: &AxisSection) -> Vec<f64> {
    let [a, b] = axis.range;
    (0..axis.points)
        .map(|i| {
            if i + 1 == axis.points {
                b
            } else {
                a + (b - a) * i as f64 / (axis.points - 1) as f64
            }
        })
        .collect()
}

/// Checks the axes' parameter names, the curves and the start state.
pub fn prepare<'a>(
    section: &'a ScanSection,
    key: &str,
    model: &dyn Model,
    parameters: &Parameters,
    config: &Config,
) -> Result<Plan<'a>, AnalysisError> {
    let source = &config.source;
    let index = |axis: &str, name: &str| {
        parameters.index_of(name).map_err(|e| {
            source.invalid(
                &format!("{key}.{axis}.parameter"),
                format!("\"{name}\""),
                e.to_string(),
            )
        })
    };
    let x_index = index("x", &section.x.parameter)?;
    let y_index = index("y", &section.y.parameter)?;
    let known: Vec<String> = model
        .analytic_conditions()
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    for (k, curve) in section.curves.iter().enumerate() {
        if !known.contains(curve) {
            return Err(source
                .invalid(
                    &format!("{key}.curves[{k}]"),
                    format!("\"{curve}\""),
                    format!(
                        "this model knows no such curve; it knows: {}",
                        if known.is_empty() {
                            "none".to_string()
                        } else {
                            known.join(", ")
                        }
                    ),
                )
                .into());
        }
    }
    let start = cluster_guess(
        &section.start,
        &format!("{key}.start"),
        model,
        parameters.values(),
        config,
    );
    // A named state may not exist at the base parameters yet exist elsewhere on the grid; only
    // a name the model does not know, or a malformed start (wrong partition or guess), is an
    // error here.
    if let Some(name) = &section.start.state {
        if let Err(error @ crate::model::ModelError::UnknownState { .. }) =
            model.named_state(name, parameters.values())
        {
            return Err(source
                .invalid(
                    &format!("{key}.start.state"),
                    format!("\"{name}\""),
                    error.to_string(),
                )
                .into());
        }
    }
    let start = match (start, &section.start.state) {
        (Ok(guess), _) => guess,
        (Err(_), Some(_)) => ClusterGuess {
            partition: crate::symmetry::Partition::synchronized(model.layout().units),
            clusters: Vec::new(),
            frequency: None,
        },
        (Err(e), None) => return Err(e),
    };
    Ok(Plan {
        section,
        x_index,
        y_index,
        xs: axis_values(&section.x),
        ys: axis_values(&section.y),
        curves: section.curves.clone(),
        start,
    })
}

impl Plan<'_> {
    /// The number of clusters of the scanned state, which fixes the table's columns: the
    /// partition of an explicit start, or for a named state the partition of the model's guess
    /// at the first grid point (row by row) where it has one: a named state is only ever
    /// solved for from that guess. Zero if the named state exists nowhere on the grid.
    fn clusters(&self, model: &dyn Model, base: &[f64]) -> usize {
        let Some(name) = &self.section.start.state else {
            return self.start.partition.clusters();
        };
        let mut p = base.to_vec();
        // Any point where the state exists will do: look on a coarse subgrid first.
        for stride in [16, 1] {
            for &y in self.ys.iter().step_by(stride) {
                p[self.y_index] = y;
                for &x in self.xs.iter().step_by(stride) {
                    p[self.x_index] = x;
                    if let Ok(guess) = model.named_state(name, &p) {
                        return guess.partition.clusters();
                    }
                }
            }
        }
        0
    }
}

/// Runs the scan.
pub fn run(plan: Plan<'_>, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
    let mut record = RecordBuilder::start(context, "scan");
    let section = plan.section;
    record.varied(&[&section.x.parameter, &section.y.parameter]);
    let seed = section.seed.unwrap_or(0);
    record.seed(section.multistart.filter(|&m| m > 0).map(|_| seed));
    let model = context.model;
    let solver = GridPointSolver {
        model,
        start: match &section.start.state {
            Some(name) => StartGuess::Named {
                name: name.clone(),
                frequency: section.start.frequency,
            },
            None => StartGuess::Explicit(plan.start.clone()),
        },
        // Grid points are close together: a good guess converges in a few iterations, and a
        // point where the state does not exist should not cost sixty.
        newton: Newton {
            max_iterations: 20,
            ..Newton::default()
        },
        multistart: section.multistart.unwrap_or(0),
    };
    let base = context.parameters.values().to_vec();
    let (xs, ys) = (&plan.xs, &plan.ys);
    let progress = RangeProgress::new(
        context.options.show_progress,
        context.name,
        0.0,
        ys.len() as f64,
    );
    let done = AtomicUsize::new(0);
    let layout = model.layout();
    let d = layout.unit_dimension;
    let clusters = plan.clusters(model, &base);
    let mut header = vec![
        section.x.parameter.clone(),
        section.y.parameter.clone(),
        "exists".into(),
        "unstable_reduced".into(),
        "unstable_integrity".into(),
        "unstable".into(),
        "frequency".into(),
    ];
    for c in 0..clusters {
        for name in &layout.component_names {
            header.push(format!("{name} (cluster {})", c + 1));
        }
    }
    // The grid values repeat along rows and columns: format each once.
    let text = |v: f64| {
        let mut out = Vec::new();
        RowWriter::new(&mut out).number(v);
        out
    };
    let x_text: Vec<Vec<u8>> = xs.iter().map(|&x| text(x)).collect();
    // Where the state does not exist the rest of the row is always the same: `0` and empties.
    let mut absent = Vec::new();
    let mut absent_row = RowWriter::new(&mut absent);
    absent_row.integer(0);
    for _ in 0..4 + clusters * d {
        absent_row.empty();
    }
    // One grid row: swept along x carrying the solution from point to point. Returns the
    // row's points with their states (the writer below keeps them as long as it needs them).
    let solve_row = |j: usize, y: f64| -> Vec<Result<GridPoint, Absence>> {
        let mut rng = Random::seeded(seed ^ (j as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let mut p = base.clone();
        p[plan.y_index] = y;
        // The carried solution is the last point of the row found so far (no copy of it).
        let mut carried: Option<usize> = None;
        let mut field = None;
        let mut points: Vec<Result<GridPoint, Absence>> = Vec::with_capacity(xs.len());
        for &x in xs.iter() {
            p[plan.x_index] = x;
            let from = carried
                .and_then(|i| points[i].as_ref().ok())
                .map(|c| &c.state);
            let point = solver.solve(&p, from, &mut rng, &mut field);
            if point.is_ok() {
                carried = Some(points.len());
            }
            points.push(point);
        }
        let finished = done.fetch_add(1, Ordering::Relaxed) + 1;
        progress.update(finished as f64, || format!("row {finished}/{}", ys.len()));
        points
    };
    // A row as table text, with its unstable counts (None where the state does not exist or
    // its stability failed) and the number of points whose stability failed.
    let format_row = |j: usize, points: &[Result<GridPoint, Absence>]| {
        let y_text = text(ys[j]);
        // About 150 bytes per point where the state exists and 30 where it does not.
        let mut out = Vec::with_capacity(xs.len() * 160);
        let mut counts = Vec::with_capacity(xs.len());
        let mut failed = 0;
        for (i, point) in points.iter().enumerate() {
            let mut row = RowWriter::new(&mut out);
            row.formatted(&x_text[i]).formatted(&y_text);
            match point {
                Ok(point) => {
                    row.integer(1);
                    match point.unstable {
                        Ok((reduced, integrity)) => {
                            let unstable = reduced + integrity;
                            row.integer(reduced as i64)
                                .integer(integrity as i64)
                                .integer(unstable as i64);
                            counts.push(Some(unstable));
                        }
                        // The state was solved, its stability was not: the counts stay empty.
                        Err(_) => {
                            row.empty().empty().empty();
                            counts.push(None);
                            failed += 1;
                        }
                    }
                    match point.state.frequency {
                        Some(omega) => row.number(omega),
                        None => row.empty(),
                    };
                    for &v in point.state.clusters.iter().take(clusters * d) {
                        row.number(v);
                    }
                }
                Err(_) => {
                    row.formatted(&absent);
                    counts.push(None);
                }
            }
            row.finish();
        }
        (out, counts, failed)
    };
    // Across rows: a point an explicit start did not reach along its row is solved again from
    // the state at the same x in the neighbouring row, once downwards through the grid and
    // once upwards, so a state found in one row reaches every row connected to it. (A named
    // state exists only where the model has a guess: nothing to fill.)
    let fill = section.start.state.is_none();
    let filler = GridPointSolver {
        multistart: 0,
        start: solver.start.clone(),
        ..solver
    };
    let fill_from = |j: usize,
                     row: &mut [Result<GridPoint, Absence>],
                     neighbour: &[Result<GridPoint, Absence>]| {
        // Random guesses are off (multistart 0): the generator is never drawn from.
        let mut rng = Random::seeded(seed);
        let mut field = None;
        let mut p = base.clone();
        p[plan.y_index] = ys[j];
        for (i, (point, beside)) in row.iter_mut().zip(neighbour).enumerate() {
            if let (Err(_), Ok(beside)) = (&*point, beside) {
                p[plan.x_index] = xs[i];
                if let Ok(found) = filler.solve(&p, Some(&beside.state), &mut rng, &mut field) {
                    *point = Ok(found);
                }
            }
        }
    };
    let mut counts: Vec<Option<usize>> = vec![None; xs.len() * ys.len()];
    let mut rows_completed = 0;
    let mut stability_failed = 0;
    let write = |source| AnalysisError::Output {
        analysis: context.name.to_string(),
        source,
    };
    let directory = &context.directory;
    // `run --resume`: the raw rows (before any filling across rows) an earlier, unfinished
    // attempt at this scan completed, read back from its checkpoint; every row this run
    // completes goes to its own checkpoint, in order.
    let (identity, earlier) = checkpoint::earlier_attempt(context, "scan");
    let resumed = earlier
        .map(|body| {
            let expected = |j: usize, i: usize| (x_text[i].as_slice(), text(ys[j]));
            read_rows(&body, xs.len(), ys.len(), expected, &plan.start.partition)
        })
        .unwrap_or_default();
    let resumed_rows = resumed.len();
    if let Some(share) = context.share {
        // A distributed run's first step: this rank's rows, raw (rank 0 fills across rows),
        // as the checkpoint text rank 0 resumes from; no file.
        let mine: Vec<usize> = (0..ys.len()).filter(|&j| share.computes(j)).collect();
        mine.par_iter().for_each(|&j| {
            if context.interrupt.is_requested() {
                return;
            }
            let solved;
            let points = match resumed.get(j) {
                Some(points) => points,
                None => {
                    solved = solve_row(j, ys[j]);
                    &solved
                }
            };
            share.record(j, &format_row(j, points).0);
        });
        progress.finish("shared");
        let summary = format!("{} of {} rows", mine.len(), ys.len());
        return Ok(context.shared_report("scan", summary));
    }
    let mut checkpoint = Checkpoint::create(directory, &identity).map_err(write)?;
    done.store(resumed_rows, Ordering::Relaxed);
    // Rows are dealt out in order, one at a time, to every thread of the pool; this thread
    // writes them in order as they arrive, holding back the few that finish ahead of a slower
    // one. No thread waits for the others between rows, and an interrupted run stops dealing
    // and keeps every row dealt so far: the table is always a complete first part of the grid.
    csv::write_streamed(&directory.join("grid.csv"), &header, |w| {
        let threads = rayon::current_num_threads().max(1);
        let (sender, receiver) = std::sync::mpsc::sync_channel(2 * threads);
        let next_row = AtomicUsize::new(resumed_rows);
        std::thread::scope(|scope| {
            let (solve_row, next_row) = (&solve_row, &next_row);
            scope.spawn(move || {
                rayon::scope(|pool| {
                    for _ in 0..threads {
                        let sender = sender.clone();
                        pool.spawn(move |_| {
                            while !context.interrupt.is_requested() {
                                let j = next_row.fetch_add(1, Ordering::Relaxed);
                                // The writer stops receiving only when writing failed.
                                if j >= ys.len() || sender.send((j, solve_row(j, ys[j]))).is_err() {
                                    break;
                                }
                            }
                        });
                    }
                });
            });
            let mut waiting = std::collections::BTreeMap::new();
            let mut emit = |j: usize, points: &[Result<GridPoint, Absence>]| {
                let (text, row_counts, failed) = format_row(j, points);
                stability_failed += failed;
                counts[j * xs.len()..(j + 1) * xs.len()].copy_from_slice(&row_counts);
                rows_completed += 1;
                w.write_all(&text).map(|()| text)
            };
            // Rows in order; with filling across rows they are kept until every row is in
            // (the states of a 400 x 400 grid take tens of megabytes), else written at once.
            let mut kept: Vec<Vec<Result<GridPoint, Absence>>> = Vec::new();
            let mut next = 0;
            for (j, row) in resumed.into_iter().enumerate().chain(receiver) {
                waiting.insert(j, row);
                while let Some(points) = waiting.remove(&next) {
                    // The checkpoint holds the raw rows; without filling that is the table's.
                    if fill {
                        checkpoint.append(&format_row(next, &points).0)?;
                        kept.push(points);
                    } else {
                        checkpoint.append(&emit(next, &points)?)?;
                    }
                    next += 1;
                }
            }
            for j in 1..kept.len() {
                let (before, after) = kept.split_at_mut(j);
                fill_from(j, &mut after[0], &before[j - 1]);
            }
            for j in (1..kept.len()).rev() {
                let (before, after) = kept.split_at_mut(j);
                fill_from(j - 1, &mut before[j - 1], &after[0]);
            }
            for (j, points) in kept.iter().enumerate() {
                emit(j, points)?;
            }
            Ok(())
        })
    })
    .map_err(write)?;
    let complete = rows_completed == ys.len();
    if complete {
        checkpoint.remove().map_err(write)?;
    }
    let status = if complete {
        RunStatus::Completed
    } else {
        RunStatus::Interrupted
    };
    progress.finish(if complete { "done" } else { "interrupted" });
    let exists = counts.iter().filter(|c| c.is_some()).count() + stability_failed;
    let stable = counts.iter().filter(|c| **c == Some(0)).count();
    record.file("grid.csv");
    if context.options.plots {
        let x_range = (xs[0], xs[xs.len() - 1]);
        let y_range = (ys[0], ys[ys.len() - 1]);
        let curves: Vec<Curve> = plan
            .curves
            .iter()
            .map(|name| {
                let segments = contour::zero_set(
                    |x, y| {
                        let mut p = base.clone();
                        p[plan.x_index] = x;
                        p[plan.y_index] = y;
                        model.analytic_condition(name, &p).unwrap_or(f64::NAN)
                    },
                    x_range,
                    y_range,
                    400,
                );
                Curve {
                    label: name.clone(),
                    segments,
                }
            })
            .collect();
        let fixed: Vec<String> = context
            .parameters
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != plan.x_index && *k != plan.y_index)
            .map(|(_, (name, v))| format!("{name} = {v}"))
            .collect();
        let what = section.start.state.clone().unwrap_or_else(|| {
            section
                .start
                .partition
                .as_ref()
                .map(|p| format!("{p:?}"))
                .unwrap_or_default()
        });
        MapData::new(
            format!(
                "{} ({} units) {what}: unstable directions, {}",
                model.info().name,
                layout.units,
                fixed.join(", ")
            ),
            (&section.x.parameter, xs.to_vec()),
            (&section.y.parameter, ys.to_vec()),
            counts,
            curves,
        )
        .write(directory, context.options.diagram_format, &mut record)
        .map_err(write)?;
    }
    record.details(json!({
        "x": { "parameter": section.x.parameter, "range": section.x.range, "points": section.x.points },
        "y": { "parameter": section.y.parameter, "range": section.y.range, "points": section.y.points },
        "start": section.start,
        "points_with_state": exists,
        "points_stable": stable,
        "points_whose_stability_failed": stability_failed,
        "rows_completed": rows_completed,
        "rows_resumed": resumed_rows,
        "curves": plan.curves,
        "threads": rayon::current_num_threads(),
    }));
    record.write(directory, status, None).map_err(write)?;
    Ok(AnalysisReport {
        name: context.name.to_string(),
        kind: "scan",
        directory: directory.clone(),
        status,
        summary: format!(
            "{exists} of {} grid points have the state, {stable} of them stable",
            xs.len() * ys.len()
        ),
        final_state: None,
    })
}

/// The whole rows at the start of a checkpoint's `body` (`columns` points each, at most
/// `rows`), read back as grid points; a row stops the reading where one of its lines is not
/// at the grid point `expected(j, i)` gives (x and y as the table writes them) or does not
/// parse, so a checkpoint of another grid gives nothing. The states come back with the
/// values the table holds (shortest round-trip text: the same numbers) in `partition`; a
/// stability that failed comes back failed.
fn read_rows<'x>(
    body: &[u8],
    columns: usize,
    rows: usize,
    expected: impl Fn(usize, usize) -> (&'x [u8], Vec<u8>),
    partition: &crate::symmetry::Partition,
) -> Vec<Vec<Result<GridPoint, Absence>>> {
    let lines: Vec<&[u8]> = body.split(|&b| b == b'\n').collect();
    let mut read = Vec::new();
    for (j, chunk) in lines.chunks_exact(columns).take(rows).enumerate() {
        let row: Option<Vec<_>> = chunk
            .iter()
            .enumerate()
            .map(|(i, line)| {
                let (x, y) = expected(j, i);
                let line = std::str::from_utf8(line).ok()?;
                let fields: Vec<&str> = line.split(',').collect();
                if fields.len() < 7 || fields[0].as_bytes() != x || fields[1].as_bytes() != y {
                    return None;
                }
                read_point(&fields, partition)
            })
            .collect();
        match row {
            Some(row) => read.push(row),
            None => break,
        }
    }
    read
}

/// One grid point from its table fields (x, y, exists, unstable_reduced, unstable_integrity,
/// unstable, frequency, cluster values...).
fn read_point(
    fields: &[&str],
    partition: &crate::symmetry::Partition,
) -> Option<Result<GridPoint, Absence>> {
    match fields[2] {
        "0" => Some(Err(Absence::NotFound)),
        "1" => {
            let number = |text: &str| text.parse::<f64>().ok();
            let clusters: Option<Vec<f64>> = fields[7..].iter().map(|v| number(v)).collect();
            let frequency = match fields[6] {
                "" => None,
                text => Some(number(text)?),
            };
            let clusters = clusters?;
            let unstable = match (fields[3].parse(), fields[4].parse()) {
                (Ok(reduced), Ok(integrity)) => Ok((reduced, integrity)),
                // The earlier attempt's stability failed here: only the failure is kept.
                _ => Err(EquilibriumError::Eigenvalues(EigenvalueFailure {
                    dimension: clusters.len(),
                })),
            };
            Some(Ok(GridPoint {
                state: ClusterState {
                    partition: partition.clone(),
                    clusters,
                    frequency,
                    residual: 0.0,
                },
                unstable,
            }))
        }
        _ => None,
    }
}
