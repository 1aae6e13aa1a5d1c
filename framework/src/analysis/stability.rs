//! `kind = "stability"`: one cluster state at one parameter point, with its full stability.
//!
//! Writes `stability.json` (state, frequency, every eigenvalue as [re, im], unstable counts,
//! group-orbit size), `spectrum.png` and `record.json`.

use serde_json::json;

use super::diagram_data::{SavedPlot, SpectrumData};
use super::record::{RecordBuilder, RunStatus};
use super::start::{cluster_guess, SavedStart};
use super::{AnalysisError, AnalysisReport, Context};
use crate::config::{Config, StabilitySection};
use crate::equilibria::{ClusterState, Newton, DEFAULT_TOLERANCE};
use crate::model::{ClusterGuess, Model, Parameters};
use crate::output::record;
use crate::reduce::ClusterField;

/// A stability analysis ready to run.
pub struct Plan {
    guess: ClusterGuess,
}

/// Resolves the start state (named states are evaluated at the analysis' parameters; a
/// `saved` start, read by the run, gives its own).
pub fn prepare(
    section: &StabilitySection,
    key: &str,
    model: &dyn Model,
    parameters: &Parameters,
    config: &Config,
    saved: Option<SavedStart>,
) -> Result<Plan, AnalysisError> {
    let key = format!("{key}.start");
    let guess = match saved {
        Some(saved) => saved.point_guess(&section.start, &key, config)?,
        None => cluster_guess(&section.start, &key, model, parameters.values(), config)?,
    };
    Ok(Plan { guess })
}

/// Explains the neutral modes removed from the count.
pub(crate) fn neutral_modes(model: &dyn Model) -> &'static str {
    if model.symmetry().has_phase_rotation() {
        "one eigenvalue 0 removed: the direction T x along the phase-rotation orbit of the relative equilibrium"
    } else {
        "none: the model has no continuous symmetry"
    }
}

/// Runs the analysis.
pub fn run(plan: Plan, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
    let mut record = RecordBuilder::start(context, "stability");
    let model = context.model;
    let p = context.parameters.values();
    let failed = |error: String| AnalysisError::Numerics {
        analysis: context.name.to_string(),
        message: error,
    };
    let guess = plan.guess;
    let state = ClusterState::solve(
        model,
        guess.partition.clone(),
        &guess.clusters,
        guess.frequency,
        p,
        &Newton::default(),
    )
    .map_err(|e| {
        failed(format!(
            "no {} cluster state near the guess: {e}",
            guess.partition
        ))
    })?;
    let field =
        ClusterField::new(model, state.partition.clone()).map_err(|e| failed(e.to_string()))?;
    let stability = state
        .stability(&field, p, DEFAULT_TOLERANCE)
        .map_err(|e| failed(e.to_string()))?;
    let d = model.layout().unit_dimension;
    let separation = state.cluster_separation(d);
    let result = json!({
        "partition": state.partition.label(),
        "sizes": state.partition.sizes(),
        "parameters": context.parameters.iter().map(|(k, v)| (k.to_string(), v)).collect::<std::collections::BTreeMap<_, _>>(),
        "state": {
            "clusters": state.clusters.chunks(d).collect::<Vec<_>>(),
            "components": model.layout().component_names,
            "frequency": state.frequency,
            "residual": state.residual,
            "smallest_cluster_separation": separation,
        },
        "eigenvalues": {
            "system_orbit": stability.system_orbit,
            "neutral": stability.neutral,
            "integrity": stability.integrity,
        },
        "unstable": {
            "reduced": stability.unstable_reduced,
            "integrity": stability.unstable_integrity,
            "total": stability.unstable,
        },
        "neutral_modes": neutral_modes(model),
        "orbit_size": stability.orbit_size,
        "tolerance": DEFAULT_TOLERANCE,
    });
    let write = |source| AnalysisError::Output {
        analysis: context.name.to_string(),
        source,
    };
    let directory = &context.directory;
    record::write(&directory.join("stability.json"), &result).map_err(write)?;
    record.file("stability.json");
    if context.options.plots {
        let integrity: Vec<(String, Vec<[f64; 2]>)> = stability
            .integrity
            .iter()
            .map(|c| {
                (
                    format!("integrity, cluster {} (x{})", c.cluster + 1, c.multiplicity),
                    c.exponents.pairs(),
                )
            })
            .collect();
        SpectrumData::new(
            format!(
                "{} state {}: {} unstable",
                model.info().name,
                state.partition.label(),
                stability.unstable
            ),
            stability.system_orbit.pairs(),
            integrity,
        )
        .write(directory, context.options.diagram_format, &mut record)
        .map_err(write)?;
    }
    record.details(result);
    record
        .write(directory, RunStatus::Completed, None)
        .map_err(write)?;
    Ok(AnalysisReport {
        name: context.name.to_string(),
        kind: "stability",
        directory: directory.clone(),
        status: RunStatus::Completed,
        summary: format!(
            "{} state{}: {} unstable ({} reduced + {} integrity)",
            state.partition.label(),
            state
                .frequency
                .map_or(String::new(), |omega| format!(", frequency {omega:.10}")),
            stability.unstable,
            stability.unstable_reduced,
            stability.unstable_integrity
        ),
        final_state: None,
    })
}
