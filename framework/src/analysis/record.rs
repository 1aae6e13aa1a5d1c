//! The `record.json` every analysis writes: the exact config, versions, seed and outcome.

use std::collections::BTreeMap;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use serde::Serialize;

use super::Context;

/// How an analysis ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RunStatus {
    /// Everything requested was computed.
    Completed,
    /// Stopped by Ctrl-C; the files hold what was computed until then.
    Interrupted,
    /// Stopped by an error, named in `error`; the files hold what was computed until then.
    Failed,
}

/// The model as it was run.
#[derive(Debug, Clone, Serialize)]
pub struct ModelRecord {
    /// Registry name.
    pub name: String,
    /// Implementation version.
    pub version: String,
    /// State dimension.
    pub dimension: usize,
    /// Number of units.
    pub units: usize,
    /// Parameter values, all of them (defaults included).
    pub parameters: BTreeMap<String, f64>,
    /// Whether the Jacobian is analytic or by finite differences.
    pub analytic_jacobian: bool,
}

/// Contents of `record.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Record {
    /// Version of the framework that ran.
    pub clusterfold_version: &'static str,
    /// The analysis name (its output directory).
    pub analysis: String,
    /// The analysis kind.
    pub kind: String,
    /// The config file's path as given.
    pub config_file: String,
    /// The config file's absolute path, when it is a file on disk (not the built-in default).
    pub config_path: Option<String>,
    /// The config file's full text.
    pub config: String,
    /// Command-line overrides (`--set PATH=VALUE`) applied on top of `config`, in order.
    pub overrides: Vec<String>,
    /// The model.
    pub model: ModelRecord,
    /// The seed of every random number used, when there were any.
    pub seed: Option<u64>,
    /// Start, in seconds since the Unix epoch.
    pub started_unix_seconds: f64,
    /// Wall-clock duration in seconds.
    pub wall_time_seconds: f64,
    /// Completed, interrupted or failed.
    pub status: RunStatus,
    /// The error, when failed.
    pub error: Option<String>,
    /// Analysis-specific facts: integrator, step counts, final time, ...
    pub details: serde_json::Value,
    /// Files written, relative to the analysis directory.
    pub files: Vec<String>,
    /// How the plots that `clusterfold plot` can redraw were drawn (title, axes), by plot
    /// (`bifurcation`).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub plots: BTreeMap<String, super::replot::PlotRecord>,
    /// How many processes shared the run (a distributed run: `mpirun -np K`); absent for one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ranks: Option<usize>,
}

/// Collects a record while an analysis runs.
#[derive(Debug)]
pub struct RecordBuilder {
    record: Record,
    clock: Instant,
    /// Parameters the analysis moves (recorded at their start values): not fixed, so not in
    /// `parameters.csv`.
    continued: Vec<String>,
}

impl RecordBuilder {
    /// The record of the analysis of `context`, its clock running from when the analysis
    /// began.
    pub fn start(context: &Context<'_>, kind: &str) -> Self {
        let model = context.model;
        let began = context.began;
        let now = SystemTime::now();
        let started = now
            .checked_sub(began.elapsed())
            .unwrap_or(now)
            .duration_since(UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        Self {
            record: Record {
                clusterfold_version: env!("CARGO_PKG_VERSION"),
                analysis: context.name.to_string(),
                kind: kind.to_string(),
                config_file: context.config.source.file().display().to_string(),
                config_path: std::fs::canonicalize(context.config.source.file())
                    .ok()
                    .map(|path| path.display().to_string()),
                config: context.config.text.clone(),
                overrides: context.config.overrides.clone(),
                model: ModelRecord {
                    name: model.info().name.clone(),
                    version: model.info().version.clone(),
                    dimension: model.dimension(),
                    units: model.layout().units,
                    parameters: context
                        .parameters
                        .iter()
                        .map(|(k, v)| (k.to_string(), v))
                        .collect(),
                    analytic_jacobian: model.has_analytic_jacobian(),
                },
                seed: None,
                started_unix_seconds: started,
                wall_time_seconds: 0.0,
                status: RunStatus::Completed,
                error: None,
                details: serde_json::Value::Null,
                files: Vec::new(),
                plots: BTreeMap::new(),
                ranks: context
                    .options
                    .ranks
                    .as_ref()
                    .map(|r| r.size())
                    .filter(|&k| k > 1),
            },
            clock: began,
            continued: Vec::new(),
        }
    }

    /// Takes the parameters an analysis varies (a scan's axes) out of `model.parameters`,
    /// which then holds only the fixed ones; the analysis records their ranges in `details`.
    pub fn varied(&mut self, names: &[&str]) {
        self.record
            .model
            .parameters
            .retain(|name, _| !names.contains(&name.as_str()));
    }

    /// The model's parameter values as recorded (for a scan, the fixed ones only).
    pub fn parameters(&self) -> &BTreeMap<String, f64> {
        &self.record.model.parameters
    }

    /// Names the parameters the analysis moves (a continuation's, a sweep's path): they keep
    /// their start values in `model.parameters` and are left out of `parameters.csv`.
    pub fn continued(&mut self, names: &[&str]) {
        self.continued.extend(names.iter().map(|n| n.to_string()));
    }

    /// Records the seed.
    pub fn seed(&mut self, seed: Option<u64>) {
        self.record.seed = seed;
    }

    /// Records analysis-specific facts.
    pub fn details(&mut self, details: serde_json::Value) {
        self.record.details = details;
    }

    /// Notes a file written.
    pub fn file(&mut self, name: &str) {
        self.record.files.push(name.to_string());
    }

    /// Notes how a plot `clusterfold plot` can redraw was drawn.
    pub fn plot(&mut self, name: &str, plot: super::replot::PlotRecord) {
        self.record.plots.insert(name.to_string(), plot);
    }

    /// The finished record.
    pub fn finish(mut self, status: RunStatus, error: Option<String>) -> Record {
        self.record.wall_time_seconds = self.clock.elapsed().as_secs_f64();
        self.record.status = status;
        self.record.error = error;
        self.record
    }

    /// The last step of every analysis: writes `parameters.csv` (the parameters held fixed,
    /// one per row: `parameter,value`, beside every table of the analysis) and `record.json`,
    /// each atomically into `directory`, and lists them among its files.
    pub fn write(
        mut self,
        directory: &std::path::Path,
        status: RunStatus,
        error: Option<String>,
    ) -> Result<(), crate::output::OutputError> {
        use crate::output::csv::{self, Cell};
        let fixed: Vec<Vec<Cell>> = self
            .record
            .model
            .parameters
            .iter()
            .filter(|(name, _)| !self.continued.contains(name))
            .map(|(name, value)| vec![Cell::Text(name.clone()), Cell::Number(*value)])
            .collect();
        csv::write(
            &directory.join("parameters.csv"),
            &["parameter".to_string(), "value".to_string()],
            &fixed,
        )?;
        self.file("parameters.csv");
        self.file("record.json");
        crate::output::record::write(&directory.join("record.json"), &self.finish(status, error))
    }
}
