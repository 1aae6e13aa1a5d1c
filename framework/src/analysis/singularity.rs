//! `kind = "singularity"`: the cluster singularity in the plane of two parameters.
//!
//! Solves det A = 0, q = 0 for the two parameters by Newton's method from `guess`
//! (`continuation::cluster_singularity`) and writes `singularity.json` (the point, the two
//! residuals, the iterations, sync there) and `record.json`.

use serde_json::json;

use super::record::{RecordBuilder, RunStatus};
use super::start::synchronized_guess;
use super::{AnalysisError, AnalysisReport, Context};
use crate::config::{Config, SingularitySection};
use crate::continuation::cluster_singularity;
use crate::equilibria::{ClusterState, Newton};
use crate::model::{ClusterGuess, Model, Parameters};
use crate::output::record;

/// A singularity search ready to run.
pub struct Plan<'a> {
    section: &'a SingularitySection,
    first: usize,
    second: usize,
    guess: ClusterGuess,
}

/// Resolves the two parameters and the synchronized state (evaluated at the guess).
pub fn prepare<'a>(
    section: &'a SingularitySection,
    key: &str,
    model: &dyn Model,
    parameters: &Parameters,
    config: &Config,
) -> Result<Plan<'a>, AnalysisError> {
    let index = |name: &str, field: &str| {
        parameters.index_of(name).map_err(|e| {
            config.source.invalid(
                &format!("{key}.{field}"),
                format!("\"{name}\""),
                e.to_string(),
            )
        })
    };
    let first = index(&section.first, "first")?;
    let second = index(&section.second, "second")?;
    let mut p = parameters.values().to_vec();
    p[first] = section.guess[0];
    p[second] = section.guess[1];
    let guess = synchronized_guess(
        section.start.as_ref(),
        &format!("{key}.start"),
        model,
        &p,
        config,
    )?;
    Ok(Plan {
        section,
        first,
        second,
        guess,
    })
}

/// Runs the search.
pub fn run(plan: Plan<'_>, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
    let mut record = RecordBuilder::start(context, "singularity");
    let section = plan.section;
    record.continued(&[&section.first, &section.second]);
    let model = context.model;
    let failed = |message: String| AnalysisError::Numerics {
        analysis: context.name.to_string(),
        message,
    };
    let mut p = context.parameters.values().to_vec();
    p[plan.first] = section.guess[0];
    p[plan.second] = section.guess[1];
    let sync = ClusterState::solve(
        model,
        plan.guess.partition.clone(),
        &plan.guess.clusters,
        plan.guess.frequency,
        &p,
        &Newton::default(),
    )
    .map_err(|e| failed(format!("no synchronized state at the guess: {e}")))?;
    let found = cluster_singularity(
        model,
        plan.first,
        plan.second,
        &p,
        &sync,
        (section.guess[0], section.guess[1]),
    )
    .map_err(|e| failed(e.to_string()))?;
    let result = json!({
        section.first.as_str(): found.first,
        section.second.as_str(): found.second,
        "transverse_residual": found.transverse_residual,
        "quadratic_coefficient": found.quadratic_coefficient,
        "iterations": found.iterations,
        "guess": { section.first.as_str(): section.guess[0], section.second.as_str(): section.guess[1] },
        "conditions": "det A = 0 (sync's integrity exponent vanishes at eps = 0) and q = <w, G_zz(v, v)> = 0 (the unbalanced branch folds at the branch point)",
    });
    let write = |source| AnalysisError::Output {
        analysis: context.name.to_string(),
        source,
    };
    let directory = &context.directory;
    record::write(&directory.join("singularity.json"), &result).map_err(write)?;
    record.file("singularity.json");
    record.details(result);
    record
        .write(directory, RunStatus::Completed, None)
        .map_err(write)?;
    Ok(AnalysisReport {
        name: context.name.to_string(),
        kind: "singularity",
        directory: directory.clone(),
        status: RunStatus::Completed,
        summary: format!(
            "{} = {}, {} = {} ({} iterations)",
            section.first, found.first, section.second, found.second, found.iterations
        ),
        final_state: None,
    })
}
