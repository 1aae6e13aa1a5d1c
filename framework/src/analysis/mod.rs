//! The runner: each validated `[[analysis]]` becomes calls of the numerical modules, and its
//! results go to `output`. One file per analysis kind.
//!
//! Results of analysis `name` go to `<output directory>/<name>/`. Analyses run in file order;
//! after an interrupt (Ctrl-C) the running analysis writes what it has, marked
//! `interrupted` in its `record.json`, and the remaining ones are skipped.

mod initial_state;
mod interrupt;
mod progress;
pub mod record;
mod setup;
pub mod simulate;

use std::path::{Path, PathBuf};

pub use initial_state::initial_state;
pub use interrupt::Interrupt;
pub use progress::RangeProgress;
pub use record::RunStatus;
pub use setup::build_model;

use crate::config::{AnalysisSection, Config, ConfigError};
use crate::integrate::IntegrationError;
use crate::model::{Model, Parameters};
use crate::output::OutputError;
use crate::plugin::Registry;

/// How to run: where results go and what to show.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The output directory; each analysis writes into a subdirectory named after it.
    pub output_directory: PathBuf,
    /// Show progress bars on the terminal.
    pub show_progress: bool,
    /// Draw PNG plots.
    pub plots: bool,
}

impl RunOptions {
    /// Results into `directory`, with progress bars and plots.
    pub fn new(directory: impl Into<PathBuf>) -> Self {
        Self {
            output_directory: directory.into(),
            show_progress: true,
            plots: true,
        }
    }
}

/// What one analysis produced.
#[derive(Debug, Clone)]
pub struct AnalysisReport {
    /// The analysis name.
    pub name: String,
    /// Its kind.
    pub kind: &'static str,
    /// Where its files are.
    pub directory: PathBuf,
    /// Completed or interrupted.
    pub status: RunStatus,
    /// One line for the terminal.
    pub summary: String,
}

/// Everything an analysis needs.
pub struct Context<'a> {
    /// The whole config.
    pub config: &'a Config,
    /// The model.
    pub model: &'a dyn Model,
    /// Parameter values from `[model]`.
    pub parameters: &'a Parameters,
    /// Position of the analysis among `[[analysis]]` tables.
    pub index: usize,
    /// The analysis name.
    pub name: &'a str,
    /// Its output directory (created).
    pub directory: PathBuf,
    /// Run options.
    pub options: &'a RunOptions,
    /// The stop flag.
    pub interrupt: &'a Interrupt,
}

impl Context<'_> {
    /// The key path of one of this analysis' keys, for located errors.
    pub fn key(&self, key: &str) -> String {
        format!("analysis[{}].{key}", self.index)
    }
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// The config (or something it names, such as an initial-state file) is unusable.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Integration failed; the analysis directory holds what was computed before.
    #[error("analysis `{analysis}`: {source}")]
    Integration {
        /// The analysis name.
        analysis: String,
        /// What went wrong.
        source: IntegrationError,
    },
    /// A result file could not be written.
    #[error("analysis `{analysis}`: writing results: {source}")]
    Output {
        /// The analysis name.
        analysis: String,
        /// What went wrong.
        source: OutputError,
    },
}

/// An analysis checked against the model, ready to run.
enum Plan<'a> {
    Simulate(simulate::Plan<'a>),
}

fn prepare<'a>(config: &'a Config, model: &dyn Model) -> Result<Vec<Plan<'a>>, AnalysisError> {
    config
        .analyses
        .iter()
        .enumerate()
        .map(|(index, section)| {
            let key = format!("analysis[{index}]");
            Ok(match section {
                AnalysisSection::Simulate(s) => {
                    Plan::Simulate(simulate::prepare(s, &key, model.layout(), config)?)
                }
            })
        })
        .collect()
}

/// Checks `config` as far as possible without running it: the model is built and every
/// analysis prepared (initial states read, dimensions matched).
pub fn check(config: &Config, registry: &Registry) -> Result<(), AnalysisError> {
    let (model, _) = build_model(config, registry)?;
    prepare(config, model.as_ref()).map(|_| ())
}

/// Runs every analysis of `config`, in order, handing each report to `on_report` as soon as
/// it is written. Every analysis is prepared (and so checked) before the first one runs.
pub fn run(
    config: &Config,
    registry: &Registry,
    options: &RunOptions,
    interrupt: &Interrupt,
    on_report: &mut dyn FnMut(&AnalysisReport),
) -> Result<Vec<AnalysisReport>, AnalysisError> {
    let (model, parameters) = build_model(config, registry)?;
    let plans = prepare(config, model.as_ref())?;
    let mut reports = Vec::new();
    for ((index, section), plan) in config.analyses.iter().enumerate().zip(plans) {
        if interrupt.is_requested() {
            break;
        }
        let name = section.name();
        let directory = options.output_directory.join(name);
        create_directory(&directory, name)?;
        let context = Context {
            config,
            model: model.as_ref(),
            parameters: &parameters,
            index,
            name,
            directory,
            options,
            interrupt,
        };
        let report = match plan {
            Plan::Simulate(plan) => simulate::run(plan, &context)?,
        };
        on_report(&report);
        reports.push(report);
    }
    Ok(reports)
}

fn create_directory(directory: &Path, name: &str) -> Result<(), AnalysisError> {
    std::fs::create_dir_all(directory).map_err(|source| AnalysisError::Output {
        analysis: name.to_string(),
        source: OutputError::Io {
            path: directory.to_path_buf(),
            source,
        },
    })
}
