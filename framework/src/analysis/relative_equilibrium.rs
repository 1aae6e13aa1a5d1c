//! `kind = "relative-equilibrium"`: a state of a large field refined as a relative
//! equilibrium by Newton-Krylov, its leading eigenvalues, and optionally its branch.
//!
//! The start is the final state of an earlier `simulate` analysis of the same run (`from`)
//! or an `initial` state. The continuous symmetries that move it are frozen (the phase
//! rotation, and on a periodic domain the translations; those that fix it, such as the
//! translations of a uniform field, are left out and listed), each with its rate as an
//! unknown: x' = f(x) - sum_j omega_j T_j x = 0 with one phase condition per generator.
//!
//! Writes `relative_equilibrium.json` (the rates, residual, cost, leading eigenvalues, unstable
//! count among them, the clusters of the state), `state.csv` (one row per unit: a simulation's
//! `initial = { kind = "file" }` reads it), `state.npy` (a field in its grid's shape),
//! `clusters.csv`, `spectrum.png`; with `continuation`, `branch.csv` (per point: parameter,
//! rates, unstable count, leading eigenvalues), `branch_clusters.csv`, `events.csv`,
//! `branch_states.npy` and `branch.png`; and `record.json`.

use serde_json::json;

use super::cluster_series::{self, ClusterSeries};
use super::diagram_data::{DiagramData, SavedPlot, SpectrumData};
use super::initial_state::StartState;
use super::progress::RangeProgress;
use super::record::{RecordBuilder, RunStatus};
use super::simulate::{field_domain, state_shape};
use super::{AnalysisError, AnalysisReport, Context};
use crate::config::{Config, RelativeEquilibriumSection};
use crate::continuation::{
    Continuation, RelativeEquilibriumBranch, RelativeEquilibriumContinuation,
    RelativeEquilibriumPoint, StopReason,
};
use crate::equilibria::{LeadingSpectrum, Newton, NewtonKrylov, RelativeEquilibriumSolution};
use crate::linalg::{dot, Complex};
use crate::model::{Model, Parameters};
use crate::output::csv::{self, Cell};
use crate::output::plot::{DiagramBranch, DiagramMark};
use crate::output::{npy, OutputError};
use crate::symmetry::{continuous_generators, moving_generators, Generator};
use crate::tolerance::STABILITY;

/// A generator whose tangent at the state is below this fraction of |x| fixes the state.
const FIXED_GENERATOR: f64 = 1e-8;

/// A relative-equilibrium analysis ready to run.
pub struct Plan<'a> {
    section: &'a RelativeEquilibriumSection,
    start: StartState,
    parameter: Option<usize>,
}

/// Resolves the start state and the continued parameter.
pub fn prepare<'a>(
    section: &'a RelativeEquilibriumSection,
    key: &str,
    model: &dyn Model,
    parameters: &Parameters,
    config: &Config,
) -> Result<Plan<'a>, AnalysisError> {
    let start = StartState::prepare(
        (section.from.as_deref(), section.initial.as_ref()),
        key,
        model.layout(),
        config,
    )?;
    let parameter = match &section.continuation {
        Some(branch) => {
            let index = parameters.index_of(&branch.parameter).map_err(|e| {
                config.source.invalid(
                    &format!("{key}.continuation.parameter"),
                    format!("\"{}\"", branch.parameter),
                    e.to_string(),
                )
            })?;
            super::start::check_start_in_range(
                &branch.parameter,
                parameters.values()[index],
                branch.range,
                &format!("{key}.continuation.range"),
                config,
            )?;
            Some(index)
        }
        None => None,
    };
    Ok(Plan {
        section,
        start,
        parameter,
    })
}

/// The rate guess of each generator: the projection of f(x) on T_j x,
/// omega_j = <T_j x, f(x)> / |T_j x|^2 (exact for a relative equilibrium moving along one).
fn rate_guesses(
    model: &dyn Model,
    p: &[f64],
    generators: &[Generator],
    x: &[f64],
) -> Result<Vec<f64>, crate::model::FieldError> {
    let mut f = vec![0.0; x.len()];
    model.eval(x, p, &mut f)?;
    let mut tangent = vec![0.0; x.len()];
    Ok(generators
        .iter()
        .map(|g| {
            g.apply(model.layout(), x, &mut tangent);
            dot(&tangent, &f) / dot(&tangent, &tangent)
        })
        .collect())
}

/// The column name of a generator's rate: `frequency` for the phase, `drift_x`, `drift_y`.
fn rate_name(generator: &Generator) -> &'static str {
    match generator {
        Generator::PhaseRotation => "frequency",
        Generator::Translation(t) if t.axis() == 0 => "drift_x",
        Generator::Translation(_) => "drift_y",
    }
}

fn pairs(values: &[Complex<f64>]) -> Vec<[f64; 2]> {
    values.iter().map(|z| [z.re, z.im]).collect()
}

/// Runs the analysis.
pub fn run(plan: Plan<'_>, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
    let section = plan.section;
    let mut record = RecordBuilder::start(context, "relative-equilibrium");
    if let Some(branch) = &section.continuation {
        record.continued(&[&branch.parameter]);
    }
    let model = context.model;
    let layout = model.layout();
    let p = context.parameters.values();
    let failed = |message: String| AnalysisError::Numerics {
        analysis: context.name.to_string(),
        message,
    };
    let write = |source: OutputError| AnalysisError::Output {
        analysis: context.name.to_string(),
        source,
    };
    let guess = plan.start.resolve(context.earlier).map_err(failed)?;
    let all = continuous_generators(model).map_err(|e| failed(e.to_string()))?;
    let solver = NewtonKrylov {
        newton: Newton {
            tolerance: section.tolerance.unwrap_or(1e-10),
            ..Newton::default()
        },
        ..NewtonKrylov::default()
    };
    let solve = |generators: &[Generator], from: &[f64]| {
        let rates = rate_guesses(model, p, generators, from)
            .map_err(|e| failed(format!("the start state: {e}")))?;
        solver
            .solve_relative_equilibrium(model, p, generators, from, &rates)
            .map_err(|e| failed(format!("no relative equilibrium near the start state: {e}")))
    };
    let (mut generators, mut fixing) = moving_generators(all, layout, &guess, FIXED_GENERATOR);
    let mut solution = solve(&generators, &guess)?;
    // A start near a more symmetric state (a stripe pattern with a trace of noise along the
    // stripes) may converge onto it: a generator that fixes the solution has no neutral mode
    // there to deflate, so it is dropped and the solution refined without it.
    let (moving, dropped) =
        moving_generators(generators.clone(), layout, &solution.state, FIXED_GENERATOR);
    if !dropped.is_empty() {
        fixing.extend(dropped);
        generators = moving;
        let first = solution;
        solution = solve(&generators, &first.state)?;
        solution.iterations += first.iterations;
        solution.products += first.products;
    }
    let spectrum = match section.eigenvalues.unwrap_or(6) {
        0 => None,
        count => Some(LeadingSpectrum {
            count,
            shift: section.shift.unwrap_or(0.5),
            ..LeadingSpectrum::default()
        }),
    };
    let leading = match &spectrum {
        Some(spectrum) => Some(
            spectrum
                .compute(model, p, &generators, &solution)
                .map_err(|e| failed(format!("the leading eigenvalues: {e}")))?,
        ),
        None => None,
    };
    let domain = field_domain(model);
    let field = domain.is_some();
    let directory = &context.directory;
    let mut clusters = ClusterSeries::new(
        cluster_series::detection(None, field),
        layout.unit_dimension,
        domain.as_ref(),
    )
    .indexed_by("point");
    clusters.push(0.0, &solution.state);
    let values = leading.as_ref().map_or(&[][..], |l| &l.values[..]);
    let unstable = values.iter().filter(|z| z.re > STABILITY).count();
    let names: Vec<&str> = generators.iter().map(rate_name).collect();
    let state_record = json!({
        "frozen": generators.iter().zip(&solution.frequencies).map(|(g, w)| json!({
            "generator": g.name(), "rate": w, "column": rate_name(g),
        })).collect::<Vec<_>>(),
        "fixed_by": fixing.iter().map(Generator::name).collect::<Vec<_>>(),
        "residual": solution.residual,
        "newton_iterations": solution.iterations,
        "operator_products": solution.products,
        "leading_eigenvalues": pairs(values),
        "eigenvalues_asked": spectrum.map_or(0, |s| s.count),
        "shift": spectrum.map(|s| s.shift),
        "deflated_neutral_modes": leading.as_ref().map_or(0, |l| l.deflated),
        "unstable_among_leading": unstable,
        "clusters": clusters.summary(0),
    });
    crate::output::record::write(&directory.join("relative_equilibrium.json"), &state_record)
        .map_err(write)?;
    record.file("relative_equilibrium.json");
    csv::write_state(&directory.join("state.csv"), layout, &solution.state).map_err(write)?;
    record.file("state.csv");
    npy::write(
        &directory.join("state.npy"),
        &state_shape(domain.as_ref(), solution.state.len()),
        &solution.state,
    )
    .map_err(write)?;
    record.file("state.npy");
    clusters
        .write(&directory.join("clusters.csv"))
        .map_err(write)?;
    record.file("clusters.csv");
    if context.options.plots && !values.is_empty() {
        SpectrumData::new(
            format!(
                "{}: leading eigenvalues of the relative equilibrium, {unstable} unstable",
                model.info().name
            ),
            pairs(values),
            Vec::new(),
        )
        .write(directory, context.options.diagram_format, &mut record)
        .map_err(write)?;
    }
    let mut status = RunStatus::Completed;
    let mut summary = format!(
        "{} = {}, residual {:.1e}, {unstable} of {} leading eigenvalues unstable",
        names.join(", "),
        solution
            .frequencies
            .iter()
            .map(|v| format!("{v:.10}"))
            .collect::<Vec<_>>()
            .join(", "),
        solution.residual,
        values.len()
    );
    let mut details = json!({ "state": state_record });
    if let (Some(branch), Some(parameter)) = (&section.continuation, plan.parameter) {
        let computed = follow(
            context,
            &generators,
            &solution,
            spectrum,
            solver,
            branch,
            parameter,
        );
        if computed.iter().any(|b| b.stop == StopReason::Interrupted) {
            status = RunStatus::Interrupted;
        }
        let written = write_branch(
            context,
            &branch.parameter,
            &names,
            &computed,
            domain.as_ref(),
            &mut record,
        )
        .map_err(write)?;
        summary.push_str(&format!(
            "; branch in {}: {} points, {} events",
            branch.parameter, written.points, written.events
        ));
        details["branch"] = json!({
            "parameter": branch.parameter,
            "stops": computed.iter().map(|b| b.stop.clone()).collect::<Vec<_>>(),
            "points": written.points,
            "events": written.events,
        });
    }
    record.details(details);
    record.write(directory, status, None).map_err(write)?;
    Ok(AnalysisReport {
        name: context.name.to_string(),
        kind: "relative-equilibrium",
        directory: directory.clone(),
        status,
        summary,
        final_state: Some(solution.state),
    })
}

/// The branches followed from the solution, one per direction asked.
fn follow(
    context: &Context<'_>,
    generators: &[Generator],
    solution: &RelativeEquilibriumSolution,
    spectrum: Option<LeadingSpectrum>,
    solver: NewtonKrylov,
    branch: &crate::config::BranchSection,
    parameter: usize,
) -> Vec<RelativeEquilibriumBranch> {
    let [low, high] = branch.range;
    let mut continuation = Continuation::within(low, high);
    continuation.step = branch.step.unwrap_or(continuation.step);
    continuation.max_step = branch.max_step.unwrap_or(continuation.max_step);
    continuation.max_points = branch.max_points.unwrap_or(200);
    continuation.tolerance = solver.newton.tolerance;
    continuation.location_tolerance = 1e-8;
    let options = RelativeEquilibriumContinuation {
        continuation,
        solver,
        spectrum,
    };
    let directions: &[f64] = match branch.direction.as_deref().unwrap_or("both") {
        "up" => &[1.0],
        "down" => &[-1.0],
        _ => &[1.0, -1.0],
    };
    let p = context.parameters.values();
    directions
        .iter()
        .map(|&sign| {
            let progress = RangeProgress::new(
                context.options.show_progress,
                context.name,
                p[parameter],
                if sign > 0.0 { high } else { low },
            );
            let mut on_point = |point: &RelativeEquilibriumPoint| {
                progress.update(point.parameter, || {
                    format!("{} = {:.6}", branch.parameter, point.parameter)
                });
                !context.interrupt.is_requested()
            };
            let computed = options.follow(
                context.model,
                p,
                parameter,
                generators,
                solution,
                sign,
                &mut on_point,
            );
            progress.finish(&format!("{} points", computed.points.len()));
            computed
        })
        .collect()
}

/// What `write_branch` wrote.
struct Written {
    points: usize,
    events: usize,
}

/// The branch files: the down branch reversed, then the up branch, the shared start once.
fn write_branch(
    context: &Context<'_>,
    parameter: &str,
    names: &[&str],
    computed: &[RelativeEquilibriumBranch],
    domain: Option<&crate::model::Domain>,
    record: &mut RecordBuilder,
) -> Result<Written, OutputError> {
    let directory = &context.directory;
    let layout = context.model.layout();
    // Order along the parameter's path: the second direction (down) reversed, then the first.
    let mut ordered: Vec<&RelativeEquilibriumPoint> = Vec::new();
    if let Some(down) = computed.get(1) {
        ordered.extend(down.points.iter().skip(1).rev());
    }
    if let Some(up) = computed.first() {
        ordered.extend(up.points.iter());
    }
    let count = ordered.iter().map(|p| p.leading.len()).max().unwrap_or(0);
    let mut header = vec!["point".to_string(), parameter.to_string()];
    header.extend(names.iter().map(|n| n.to_string()));
    header.push("unstable".to_string());
    for j in 1..=count {
        header.push(format!("re_{j}"));
        header.push(format!("im_{j}"));
    }
    let mut clusters = ClusterSeries::new(
        cluster_series::detection(None, domain.is_some()),
        layout.unit_dimension,
        domain,
    )
    .indexed_by(parameter);
    let rows: Vec<Vec<Cell>> = ordered
        .iter()
        .enumerate()
        .map(|(i, point)| {
            clusters.push(point.parameter, &point.state);
            let mut row = vec![Cell::Integer(i as i64), Cell::Number(point.parameter)];
            row.extend(point.frequencies.iter().map(|&w| Cell::Number(w)));
            row.push(Cell::Integer(point.unstable as i64));
            for j in 0..count {
                match point.leading.get(j) {
                    Some(z) => row.extend([Cell::Number(z.re), Cell::Number(z.im)]),
                    None => row.extend([Cell::Empty, Cell::Empty]),
                }
            }
            row
        })
        .collect();
    csv::write(&directory.join("branch.csv"), &header, &rows)?;
    record.file("branch.csv");
    clusters.write(&directory.join("branch_clusters.csv"))?;
    record.file("branch_clusters.csv");
    let events: Vec<_> = computed.iter().flat_map(|b| &b.events).collect();
    let mut header = vec!["kind".to_string(), parameter.to_string()];
    header.extend(names.iter().map(|n| n.to_string()));
    header.extend(["unstable_before".to_string(), "unstable_after".to_string()]);
    let event_rows: Vec<Vec<Cell>> = events
        .iter()
        .map(|e| {
            let mut row = vec![
                Cell::Text(e.kind.label().to_string()),
                Cell::Number(e.point.parameter),
            ];
            row.extend(e.point.frequencies.iter().map(|&w| Cell::Number(w)));
            row.extend([
                Cell::Integer(e.unstable_before as i64),
                Cell::Integer(e.unstable_after as i64),
            ]);
            row
        })
        .collect();
    csv::write(&directory.join("events.csv"), &header, &event_rows)?;
    record.file("events.csv");
    let n = layout.dimension();
    let mut shape = vec![ordered.len() as u64];
    shape.extend(state_shape(domain, n));
    let states: Vec<f64> = ordered
        .iter()
        .flat_map(|p| p.state.iter().copied())
        .collect();
    npy::write(&directory.join("branch_states.npy"), &shape, &states)?;
    record.file("branch_states.npy");
    if context.options.plots && ordered.len() > 1 {
        // A field's branch against the share of its first cluster; any other against its
        // first rate.
        let (label, value): (&str, Box<dyn Fn(usize) -> f64>) = match domain {
            Some(_) => (
                "fraction of cluster 1",
                Box::new(|i| clusters.fraction(i, 0).unwrap_or(f64::NAN)),
            ),
            None => (
                names.first().copied().unwrap_or("rate"),
                Box::new(|i| ordered[i].frequencies.first().copied().unwrap_or(0.0)),
            ),
        };
        let points: Vec<(f64, f64, bool)> = (0..ordered.len())
            .map(|i| (ordered[i].parameter, value(i), ordered[i].unstable == 0))
            .filter(|(_, v, _)| v.is_finite())
            .collect();
        let marks: Vec<DiagramMark> = events
            .iter()
            .map(|e| DiagramMark {
                label: e.kind.label().to_string(),
                at: (
                    e.point.parameter,
                    nearest_value(&ordered, &value, e.point.parameter),
                ),
            })
            .collect();
        DiagramData::new(
            "branch",
            format!(
                "{}: branch of the relative equilibrium",
                context.model.info().name
            ),
            (parameter, label),
            vec![DiagramBranch {
                label: "relative equilibrium".to_string(),
                points,
            }],
            marks,
        )
        .write(directory, context.options.diagram_format, record)?;
    }
    Ok(Written {
        points: ordered.len(),
        events: events.len(),
    })
}

/// The plotted value of the branch point nearest `parameter` (where an event's marker goes).
fn nearest_value(
    ordered: &[&RelativeEquilibriumPoint],
    value: &dyn Fn(usize) -> f64,
    parameter: f64,
) -> f64 {
    (0..ordered.len())
        .min_by(|&a, &b| {
            (ordered[a].parameter - parameter)
                .abs()
                .total_cmp(&(ordered[b].parameter - parameter).abs())
        })
        .map_or(f64::NAN, value)
}
