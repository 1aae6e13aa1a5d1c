//! `kind = "continuation"`: one branch of cluster states followed in one parameter.
//!
//! Writes `branches.csv`, `special_points.csv`, `bifurcation.png` and `record.json`; with
//! `[analysis.orbits]` also the periodic orbits born at its Hopf points (`orbits.rs`).

use serde_json::json;

use super::diagram_data::{DiagramData, SavedPlot};
use super::record::RecordBuilder;
use super::saved_point::SavedOrbit;
use super::start::{cluster_guess, SavedStart};
use super::{branches, orbits, AnalysisError, AnalysisReport, Context};
use crate::config::{Config, ContinuationSection};
use crate::continuation::{
    branches_through_branch_point, cluster_singularities_on, continue_branch_until,
    continue_through_branch_points, special_curve, tangent_through, BranchStops,
    ClusterBranchProblem, Continuation, ContinuationOptionsError, Refinement, SpecialCurve,
    SpecialKind,
};
use crate::equilibria::{ClusterState, Newton};
use crate::model::{ClusterGuess, Model, Parameters};
use crate::output::csv::{self, Cell};
use crate::output::plot::{DiagramBranch, DiagramMark};
use crate::reduce::ClusterField;

/// A continuation ready to run.
pub struct Plan<'a> {
    section: &'a ContinuationSection,
    parameter: usize,
    second: Option<usize>,
    guess: ClusterGuess,
    /// The special-point label of a start from a saved `special_points.csv` row (`Some("")`
    /// for a saved `branches.csv` row); `None` for a start from a state or a guess.
    saved: Option<String>,
    /// A start from a saved orbit: the run follows its branch of orbits alone.
    orbit: Option<SavedOrbit>,
    stops: BranchStops,
    /// The continuation options, the start value checked to lie in the range.
    options: Continuation,
}

/// The index in a cluster state of `name`: a component name (of cluster 1) or
/// `"name (cluster c)"`, as `branches.csv` heads its columns.
fn coordinate_index(model: &dyn Model, clusters: usize, name: &str) -> Result<usize, String> {
    let components = &model.layout().component_names;
    let (component, cluster) = match name
        .trim()
        .strip_suffix(')')
        .and_then(|n| n.split_once(" (cluster "))
    {
        Some((component, c)) => (
            component,
            c.trim()
                .parse::<usize>()
                .ok()
                .filter(|&c| (1..=clusters).contains(&c))
                .ok_or_else(|| format!("the start state has clusters 1 to {clusters}"))?,
        ),
        None => (name.trim(), 1),
    };
    let i = components
        .iter()
        .position(|c| c == component)
        .ok_or_else(|| format!("the model's components are {}", components.join(", ")))?;
    Ok((cluster - 1) * components.len() + i)
}

/// The user stops of a section: coordinates resolved against the model, labels as the
/// special points' own.
fn stops(
    section: &ContinuationSection,
    key: &str,
    model: &dyn Model,
    clusters: usize,
    config: &Config,
) -> Result<BranchStops, AnalysisError> {
    let (mut coordinates, mut observables) = (Vec::new(), Vec::new());
    let known = model.observables();
    for (k, stop) in section.stop_at.iter().enumerate() {
        let invalid = |what: &str, name: &str, reason: String| {
            config.source.invalid(
                &format!("{key}.stop_at[{k}].{what}"),
                format!("\"{name}\""),
                reason,
            )
        };
        if let Some(name) = &stop.coordinate {
            let index = coordinate_index(model, clusters, name)
                .map_err(|reason| invalid("coordinate", name, reason))?;
            coordinates.push((index, stop.value));
        }
        if let Some(name) = &stop.observable {
            if !known.iter().any(|(n, _)| n == name) {
                let names: Vec<&str> = known.iter().map(|(n, _)| n.as_str()).collect();
                return Err(invalid(
                    "observable",
                    name,
                    if names.is_empty() {
                        "this model defines no observables".into()
                    } else {
                        format!("the model's observables are {}", names.join(", "))
                    },
                )
                .into());
            }
            observables.push((name.clone(), stop.value));
        }
    }
    let special_points = section
        .stop_after
        .iter()
        .filter_map(|(label, &count)| {
            ["LP", "BP", "HB", "T"]
                .into_iter()
                .find(|l| l == label)
                .map(|l| (l, count))
        })
        .collect();
    Ok(BranchStops {
        coordinates,
        observables,
        special_points,
        closed: true,
        interrupt: None,
    })
}

/// Resolves the parameter and the start state (a `saved` start, read by the run, gives its
/// own).
pub fn prepare<'a>(
    section: &'a ContinuationSection,
    key: &str,
    model: &dyn Model,
    parameters: &Parameters,
    config: &Config,
    saved: Option<SavedStart>,
) -> Result<Plan<'a>, AnalysisError> {
    let parameter = parameters.index_of(&section.parameter).map_err(|e| {
        config.source.invalid(
            &format!("{key}.parameter"),
            format!("\"{}\"", section.parameter),
            e.to_string(),
        )
    })?;
    let start_key = format!("{key}.start");
    let (point, orbit) = match saved {
        Some(SavedStart::Point(point)) => (Some(point), None),
        Some(SavedStart::Orbit(orbit)) => (None, Some(orbit)),
        None => (None, None),
    };
    let from_value = || format!("\"{}\"", section.start.from.as_deref().unwrap_or_default());
    let (guess, saved) = if let Some(orbit) = &orbit {
        let refuse = |reason: &str| -> AnalysisError {
            config
                .source
                .invalid(&format!("{start_key}.from"), from_value(), reason)
                .into()
        };
        if section.orbits.is_none() {
            return Err(refuse(
                "a saved orbit restarts a branch of periodic orbits: add `[analysis.orbits]` \
                 to this continuation",
            ));
        }
        if section.second_parameter.is_some() {
            return Err(refuse(
                "curves in two parameters start from the special points of equilibria, not \
                 from a saved orbit: drop `second_parameter`",
            ));
        }
        let equilibrium_options = [
            ("stop_at", !section.stop_at.is_empty()),
            ("stop_after", !section.stop_after.is_empty()),
            ("switch_depth", section.switch_depth.is_some()),
        ];
        if let Some((option, _)) = equilibrium_options.iter().find(|(_, given)| *given) {
            return Err(config
                .source
                .invalid(
                    &format!("{key}.{option}"),
                    "(set)",
                    "applies to branches of equilibria; a start from a saved orbit follows \
                     orbits only",
                )
                .into());
        }
        let d = model.layout().unit_dimension * orbit.partition.clusters();
        let guess = ClusterGuess {
            partition: orbit.partition.clone(),
            clusters: orbit.profile[..d].to_vec(),
            frequency: orbit.frequency,
        };
        (guess, None)
    } else if let Some(saved) = point {
        if saved.parameter.0 != section.parameter {
            return Err(config
                .source
                .invalid(
                    &format!("{start_key}.from"),
                    format!("\"{}\"", section.start.from.as_deref().unwrap_or_default()),
                    format!(
                        "the point was saved on a branch in `{}`, this continuation is in `{}`",
                        saved.parameter.0, section.parameter
                    ),
                )
                .into());
        }
        (saved.guess, Some(saved.kind.unwrap_or_default()))
    } else {
        let guess = cluster_guess(
            &section.start,
            &start_key,
            model,
            parameters.values(),
            config,
        )?;
        (guess, None)
    };
    let second = match &section.second_parameter {
        Some(name) => Some(parameters.index_of(name).map_err(|e| {
            config.source.invalid(
                &format!("{key}.second_parameter"),
                format!("\"{name}\""),
                e.to_string(),
            )
        })?),
        None => None,
    };
    let stops = stops(section, key, model, guess.partition.clusters(), config)?;
    let options = checked_options(section, parameters.values()[parameter], key, config)?;
    Ok(Plan {
        section,
        parameter,
        second,
        guess,
        saved,
        orbit,
        stops,
        options,
    })
}

/// The continuation options of a section's keys `range`, `step`, `max_step`, `max_points`
/// (under `key`), checked: steps the engine cannot take, an empty range or no points are
/// refused at their keys, before anything runs.
pub(super) fn options(
    range: [f64; 2],
    step: Option<f64>,
    max_step: Option<f64>,
    max_points: Option<usize>,
    key: &str,
    config: &Config,
) -> Result<Continuation, AnalysisError> {
    let mut options = Continuation::within(range[0], range[1]);
    if let Some(step) = step {
        options.step = step;
    }
    if let Some(max) = max_step {
        options.max_step = max;
    }
    options.step = options.step.min(options.max_step);
    if let Some(points) = max_points {
        options.max_points = points;
    }
    let refuse = |name: &str, value: String, reason: String| -> AnalysisError {
        config
            .source
            .invalid(&format!("{key}.{name}"), value, reason)
            .into()
    };
    match options.validate() {
        Ok(()) => Ok(options),
        Err(ContinuationOptionsError::StepOrder { min_step, .. }) => {
            // The first step is at most max_step, so whichever of the two was given small.
            let (name, value) = match (step, max_step) {
                (_, Some(max)) if max < min_step => ("max_step", max),
                _ => ("step", options.step),
            };
            Err(refuse(
                name,
                crate::config::shown_number(value),
                format!(
                    "below the smallest step the continuation takes (min_step = {min_step:e}): steps this short cannot advance along a branch"
                ),
            ))
        }
        Err(ContinuationOptionsError::NoPoints) => Err(refuse(
            "max_points",
            "0".into(),
            "a branch needs at least its start point".into(),
        )),
        Err(e @ ContinuationOptionsError::Bounds { .. }) => {
            Err(refuse("range", format!("{range:?}"), e.to_string()))
        }
        Err(e) => Err(refuse(
            "step",
            crate::config::shown_number(options.step),
            e.to_string(),
        )),
    }
}

/// The branch directions a section asks for: +1 up, -1 down.
fn directions(section: &ContinuationSection) -> &'static [f64] {
    match section.direction.as_deref().unwrap_or("both") {
        "up" => &[1.0],
        "down" => &[-1.0],
        _ => &[1.0, -1.0],
    }
}

/// The continuation options of a section, with the start value checked to lie in its range.
fn checked_options(
    section: &ContinuationSection,
    lambda: f64,
    key: &str,
    config: &Config,
) -> Result<Continuation, AnalysisError> {
    let options = Continuation {
        // One branch, studied on its own: where it ends on a more symmetric state, say where.
        record_junctions: true,
        ..options(
            section.range,
            section.step,
            section.max_step,
            section.max_points,
            key,
            config,
        )?
    };
    super::start::check_start_in_range(
        &section.parameter,
        lambda,
        section.range,
        &format!("{key}.range"),
        config,
    )?;
    Ok(options)
}

/// Runs a continuation from a saved orbit: its branch of orbits (or, from a period doubling,
/// the doubled one), no equilibria.
fn run_from_orbit(
    plan: &Plan<'_>,
    saved: &SavedOrbit,
    context: &Context<'_>,
) -> Result<AnalysisReport, AnalysisError> {
    let section = plan.section;
    let mut record = RecordBuilder::start(context, "continuation");
    record.continued(&[&section.parameter]);
    let model = context.model;
    let options = plan.options;
    let orbits_section = section.orbits.as_ref().expect("prepare requires it");
    let computed = orbits::follow_saved(
        orbits_section,
        context,
        plan.parameter,
        saved,
        options.bounds,
        directions(section),
    )?;
    let (orbits, summary) = orbits::write(&mut record, context, &section.parameter, &computed)?;
    let title = format!(
        "{} ({} units): {} orbits in {} from a saved orbit",
        model.info().name,
        model.layout().units,
        saved.partition,
        section.parameter
    );
    branches::write(
        &mut record,
        &context.directory,
        context.name,
        model,
        &section.parameter,
        &[],
        context.options,
        &title,
        Some(&orbits),
    )?;
    let orbits: usize = computed.born.iter().map(|b| b.branch.points.len()).sum();
    let special: usize = computed.born.iter().map(|b| b.branch.special.len()).sum();
    record.details(json!({
        "parameter": section.parameter,
        "range": section.range,
        "partition": saved.partition.label(),
        "start": {
            "from": section.start.from,
            "row": section.start.row,
            "label": section.start.label,
            "kind": saved.kind,
            "saved_parameter": saved.parameter.0,
            "saved_value": saved.parameter.1,
        },
        "branches": [],
        "orbits": summary,
    }));
    branches::complete(
        record,
        context,
        "continuation",
        branches::status_after(context),
        format!("{orbits} orbits, {special} special points of orbits"),
    )
}

/// Runs the continuation.
pub fn run(plan: Plan<'_>, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
    if let Some(orbit) = &plan.orbit {
        return run_from_orbit(&plan, orbit, context);
    }
    let section = plan.section;
    let mut record = RecordBuilder::start(context, "continuation");
    record.continued(&[&section.parameter]);
    let model = context.model;
    let p = context.parameters.values();
    let failed = |message: String| AnalysisError::Numerics {
        analysis: context.name.to_string(),
        message,
    };
    let start = ClusterState::solve(
        model,
        plan.guess.partition.clone(),
        &plan.guess.clusters,
        plan.guess.frequency,
        p,
        &Newton::default(),
    )
    .map_err(|e| {
        failed(format!(
            "no {} state at the start: {e}",
            plan.guess.partition
        ))
    })?;
    let lambda = p[plan.parameter];
    let options = plan.options;
    let stops = BranchStops {
        interrupt: Some(context.interrupt.clone()),
        ..plan.stops.clone()
    };
    let directions = directions(section);
    let field =
        ClusterField::new(model, start.partition.clone()).map_err(|e| failed(e.to_string()))?;
    let derivative = field.derivative();
    let first_problem =
        ClusterBranchProblem::new(field, plan.parameter, p.to_vec(), &start.clusters);
    let z = first_problem.pack(&start, lambda);
    let first = match plan.saved.as_deref() {
        // A saved branch point: every branch through it (its tangent was not saved).
        Some("BP") => branches_through_branch_point(&first_problem, &z, &options, &stops)
            .map_err(|e| failed(format!("switching at the saved branch point: {e}")))?,
        saved => {
            // From a saved point (a fold, say, where the parameter direction is normal to
            // the branch) along the branch's tangent; otherwise along the parameter.
            let axis = match saved {
                Some(_) => tangent_through(&first_problem, &z)
                    .map_err(|e| failed(format!("no tangent at the saved point: {e}")))?,
                None => {
                    let mut axis = vec![0.0; z.len()];
                    axis[z.len() - 1] = 1.0;
                    axis
                }
            };
            directions
                .iter()
                .map(|&sign| {
                    let mut problem = first_problem.clone();
                    let direction: Vec<f64> = axis.iter().map(|v| sign * v).collect();
                    continue_branch_until(&mut problem, &z, &direction, &options, &stops)
                })
                .collect()
        }
    };
    let (switched, switch_failures) = continue_through_branch_points(
        &first_problem,
        first,
        section.switch_depth.unwrap_or(0),
        &options,
        &stops,
    );
    let computed: Vec<_> = switched.iter().map(|s| s.branch.clone()).collect();
    let refs: Vec<_> = computed.iter().collect();
    // After an interrupt the branches end where they were; nothing new is started from them.
    let interrupted = context.interrupt.is_requested();
    // The cluster singularities found on the curves, in the curves' plane.
    let mut singularities: Option<serde_json::Value> = None;
    if let (Some(second), Some(range), false) = (plan.second, section.second_range, interrupted) {
        let field =
            ClusterField::new(model, start.partition.clone()).map_err(|e| failed(e.to_string()))?;
        let problem = ClusterBranchProblem::new(field, plan.parameter, p.to_vec(), &start.clusters);
        let mut curves = Vec::new();
        // Both directions of a branch may reach the same point: continue each point once.
        let mut continued: Vec<(&'static str, f64)> = Vec::new();
        for branch in &computed {
            for point in &branch.special {
                let label = point.kind.label();
                if continued
                    .iter()
                    .any(|&(l, at)| l == label && (at - point.parameter).abs() < 1e-8)
                {
                    continue;
                }
                continued.push((label, point.parameter));
                // Two special points of one branch may lie on one curve (the two branch points
                // of the anti-phase branch on its pitchfork curve): continue it once. The
                // polyline's chords stray from the curve by ~ step^2 curvature / 8, hence the
                // tolerance; the kinds (and a transverse point's cluster) must agree as well.
                let in_plane = (point.parameter, p[second]);
                let same_kind = |a: &SpecialKind, b: &SpecialKind| match (a, b) {
                    (
                        SpecialKind::Transverse { cluster: i, .. },
                        SpecialKind::Transverse { cluster: j, .. },
                    ) => i == j,
                    _ => a.label() == b.label(),
                };
                if curves.iter().any(|c: &SpecialCurve| {
                    same_kind(&c.kind, &point.kind) && c.passes_through(in_plane, 1e-3)
                }) {
                    continue;
                }
                let problem = ClusterBranchProblem::new(
                    problem.field().clone(),
                    plan.parameter,
                    p.to_vec(),
                    &point.state.clusters,
                );
                if let Some(curve) = special_curve(
                    &problem,
                    point,
                    second,
                    [(options.bounds.0, options.bounds.1), (range[0], range[1])],
                    options.step,
                    2000,
                ) {
                    curves.push(curve);
                }
            }
        }
        let second_name = section.second_parameter.as_deref().unwrap_or_default();
        let d = model.layout().unit_dimension;
        let clusters = start.partition.clusters();
        // The frequency, then the state, as in branches.csv.
        let mut state_header = vec!["frequency".to_string()];
        for c in 0..clusters {
            for name in &model.layout().component_names {
                state_header.push(format!("{name} (cluster {})", c + 1));
            }
        }
        let state_cells = |state: &ClusterState| {
            let mut cells = vec![state.frequency.map_or(Cell::Empty, Cell::Number)];
            cells.extend((0..clusters * d).map(|i| {
                state
                    .clusters
                    .get(i)
                    .map_or(Cell::Empty, |&v| Cell::Number(v))
            }));
            cells
        };
        let rows: Vec<Vec<Cell>> = curves
            .iter()
            .enumerate()
            .flat_map(|(c, curve)| {
                curve.points.iter().zip(&curve.states).enumerate().map(
                    move |(i, (&(a, b), state))| {
                        let mut row = vec![
                            Cell::Integer(c as i64),
                            Cell::Text(curve.kind.label().to_string()),
                            Cell::Integer(i as i64),
                            Cell::Number(a),
                            Cell::Number(b),
                        ];
                        row.extend(state_cells(state));
                        row
                    },
                )
            })
            .collect();
        // curves.csv and codimension_two.csv: curve, kind, what the row is, both parameters,
        // the state.
        let header = |third: &str| -> Vec<String> {
            [
                "curve",
                "kind",
                third,
                section.parameter.as_str(),
                second_name,
            ]
            .iter()
            .map(|s| s.to_string())
            .chain(state_header.iter().cloned())
            .collect()
        };
        let write = |source| AnalysisError::Output {
            analysis: context.name.to_string(),
            source,
        };
        csv::write(
            &context.directory.join("curves.csv"),
            &header("point"),
            &rows,
        )
        .map_err(write)?;
        record.file("curves.csv");
        let meeting_rows: Vec<Vec<Cell>> = curves
            .iter()
            .enumerate()
            .flat_map(|(c, curve)| {
                curve.meetings.iter().map(move |meeting| {
                    let mut row = vec![
                        Cell::Integer(c as i64),
                        Cell::Text(curve.kind.label().to_string()),
                        Cell::Text(meeting.kind.label().to_string()),
                        Cell::Number(meeting.first),
                        Cell::Number(meeting.second),
                    ];
                    row.extend(state_cells(&meeting.state));
                    row
                })
            })
            .collect();
        csv::write(
            &context.directory.join("codimension_two.csv"),
            &header("meeting"),
            &meeting_rows,
        )
        .map_err(write)?;
        record.file("codimension_two.csv");
        // Where the curves run along sync's transverse bifurcation, the point on them where
        // the unbalanced branch's fold meets it (the paper's cluster singularity).
        let found = cluster_singularities_on(model, (plan.parameter, second), p, &curves);
        singularities = Some(serde_json::Value::Array(
            found
                .iter()
                .map(|f| {
                    json!({
                        section.parameter.as_str(): f.first,
                        second_name: f.second,
                        "transverse_residual": f.transverse_residual,
                        "quadratic_coefficient": f.quadratic_coefficient,
                    })
                })
                .collect(),
        ));
        if context.options.plots && !curves.is_empty() {
            let marks: Vec<DiagramMark> = curves
                .iter()
                .flat_map(|c| &c.meetings)
                .map(|m| DiagramMark {
                    label: m.kind.label().to_string(),
                    at: (m.first, m.second),
                })
                .chain(found.iter().map(|f| DiagramMark {
                    label: "CS".to_string(),
                    at: (f.first, f.second),
                }))
                .collect();
            let diagram: Vec<DiagramBranch> = curves
                .iter()
                .map(|c| DiagramBranch {
                    label: c.kind.label().to_string(),
                    points: c.points.iter().map(|&(a, b)| (a, b, true)).collect(),
                })
                .collect();
            DiagramData::new(
                "curves",
                format!(
                    "{} state {}: special points in two parameters",
                    model.info().name,
                    start.partition
                ),
                (&section.parameter, second_name),
                diagram,
                marks,
            )
            .write(
                &context.directory,
                context.options.diagram_format,
                &mut record,
            )
            .map_err(write)?;
        }
    }
    let periodic = match &section.orbits {
        Some(orbits_section) if !interrupted => {
            let computed = orbits::follow(
                orbits_section,
                context,
                plan.parameter,
                &refs,
                options.bounds,
            )?;
            Some(orbits::write(
                &mut record,
                context,
                &section.parameter,
                &computed,
            )?)
        }
        _ => None,
    };
    let (periodic, periodic_summary) = match periodic {
        Some((orbits, summary)) => (Some(orbits), Some(summary)),
        None => (None, None),
    };
    let title = format!(
        "{} ({} units): {} branch in {}",
        model.info().name,
        model.layout().units,
        start.partition,
        section.parameter
    );
    let written = branches::write(
        &mut record,
        &context.directory,
        context.name,
        model,
        &section.parameter,
        &refs,
        context.options,
        &title,
        periodic.as_ref(),
    )?;
    let mut details = json!({
        "parameter": section.parameter,
        "range": section.range,
        "partition": start.partition.label(),
        "derivative": derivative.label(),
        "branches": switched.iter().map(|s| json!({
            "points": s.branch.points.len(),
            "special_points": s.branch.special.len(),
            "stop": s.branch.stop,
            "born_at": s.parent.map(|(branch, point)| json!({
                "branch": branch,
                "parameter": computed[branch].special[point].parameter,
            })),
        })).collect::<Vec<_>>(),
        "unrefined_special_points": computed.iter().enumerate().flat_map(|(b, branch)| {
            branch.special.iter().filter_map(move |s| match s.refinement {
                Refinement::Unrefined { bracket, reason } => Some(json!({
                    "branch": b,
                    "kind": s.kind.label(),
                    "parameter": s.parameter,
                    "bracket": bracket,
                    "reason": reason,
                })),
                Refinement::Converged => None,
            })
        }).collect::<Vec<_>>(),
        "switch_failures": switch_failures.iter().map(|(at, e)| json!({
            "parameter": at,
            "reason": e.to_string(),
        })).collect::<Vec<_>>(),
        "orbits": periodic_summary,
    });
    if let (Some(found), Some(object)) = (singularities, details.as_object_mut()) {
        object.insert("cluster_singularities".to_string(), found);
    }
    record.details(details);
    branches::complete(
        record,
        context,
        "continuation",
        branches::status_after(context),
        format!(
            "{} points, {} special points",
            written.counts.0, written.counts.1
        ),
    )
}
