//! `kind = "atlas"`: from the synchronized state, every two-cluster branch (and optionally the
//! three-cluster branches born on them), with full stability and all special points.
//!
//! Writes `branches.csv`, `special_points.csv`, `bifurcation.png` and `record.json`; with
//! `[analysis.orbits]` also the periodic orbits born at the branches' Hopf and oscillatory
//! transverse points (`orbits.rs`).

use serde_json::json;

use super::record::RecordBuilder;
use super::start::synchronized_branch_start;
use super::{branches, orbits, AnalysisError, AnalysisReport, Context};
use crate::config::{AtlasSection, Config};
use crate::continuation::{atlas, AtlasOptions, Continuation};
use crate::equilibria::{ClusterState, Newton};
use crate::model::{ClusterGuess, Model, Parameters};

/// An atlas ready to run.
pub struct Plan<'a> {
    section: &'a AtlasSection,
    parameter: usize,
    guess: ClusterGuess,
    continuation: Continuation,
}

/// Resolves the parameter and the synchronized start (at the first value of the range).
pub fn prepare<'a>(
    section: &'a AtlasSection,
    key: &str,
    model: &dyn Model,
    parameters: &Parameters,
    config: &Config,
) -> Result<Plan<'a>, AnalysisError> {
    let (parameter, guess, continuation) = synchronized_branch_start(
        (
            &section.parameter,
            section.range,
            section.start.as_ref(),
            section.step,
            section.max_step,
        ),
        key,
        model,
        parameters,
        config,
    )?;
    Ok(Plan {
        section,
        parameter,
        guess,
        continuation,
    })
}

/// Runs the atlas.
pub fn run(plan: Plan<'_>, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
    let mut record = RecordBuilder::start(context, "atlas");
    let section = plan.section;
    let model = context.model;
    let mut p = context.parameters.values().to_vec();
    p[plan.parameter] = section.range[0];
    let sync = ClusterState::solve(
        model,
        plan.guess.partition.clone(),
        &plan.guess.clusters,
        plan.guess.frequency,
        &p,
        &Newton::default(),
    )
    .map_err(|e| AnalysisError::Numerics {
        analysis: context.name.to_string(),
        message: format!(
            "no synchronized state at {} = {}: {e}",
            section.parameter, section.range[0]
        ),
    })?;
    let atlas_options = AtlasOptions {
        continuation: plan.continuation,
        perturbation: 1e-3,
        max_clusters: section.clusters.unwrap_or(2),
    };
    let result = atlas(model, plan.parameter, &p, &sync, &atlas_options);
    let refs: Vec<_> = result.branches.iter().map(|b| &b.branch).collect();
    let title = format!(
        "{} ({} units): cluster branches in {}",
        model.info().name,
        model.layout().units,
        section.parameter
    );
    let (periodic_curves, periodic_marks, periodic_summary) = match &section.orbits {
        Some(orbits_section) => {
            let bounds = atlas_options.continuation.bounds;
            let computed = orbits::follow(orbits_section, context, plan.parameter, &refs, bounds)?;
            let (curves, marks, summary) =
                orbits::write(&mut record, context, &section.parameter, &computed)?;
            (curves, marks, Some(summary))
        }
        None => (Vec::new(), Vec::new(), None),
    };
    let written = branches::write(
        &mut record,
        &context.directory,
        context.name,
        model,
        &section.parameter,
        &refs,
        context.options.plots,
        &title,
        (&periodic_curves, &periodic_marks),
    )?;
    record.details(json!({
        "parameter": section.parameter,
        "range": section.range,
        "max_clusters": atlas_options.max_clusters,
        "branches": result.branches.iter().map(|b| json!({
            "partition": b.branch.points.first().map(|p| p.state.partition.label()),
            "parent": b.parent,
            "origin": b.origin,
            "points": b.branch.points.len(),
            "special_points": b.branch.special.len(),
            "stop": b.branch.stop,
        })).collect::<Vec<_>>(),
        "orbits": periodic_summary,
    }));
    branches::complete(
        record,
        context,
        "atlas",
        format!(
            "{} branches, {} points, {} special points",
            result.branches.len(),
            written.counts.0,
            written.counts.1
        ),
    )
}
