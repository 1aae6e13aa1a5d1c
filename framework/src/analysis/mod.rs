//! The runner: each validated `[[analysis]]` becomes calls of the numerical modules, and its
//! results go to `output`. One file per analysis kind.
//!
//! Results of analysis `name` go to `<output directory>/<name>/`. Analyses run in file order;
//! after an interrupt (Ctrl-C) the running analysis writes what it has, marked
//! `interrupted` in its `record.json`, and the remaining ones are skipped.

pub mod atlas;
mod branches;
pub mod budget;
mod checkpoint;
mod cluster_series;
pub mod continuation;
pub mod exponents;
mod initial_state;
mod orbits;
mod progress;
pub mod record;
pub mod relative_equilibrium;
pub mod replot;
pub mod saved_point;
pub mod scan;
mod setup;
pub mod simulate;
pub mod singularity;
mod snapshots;
pub mod stability;
mod start;
pub mod sweep;
pub mod windows;

use std::path::{Path, PathBuf};

pub use crate::interrupt::Interrupt;
pub use budget::{Budget, Resource};
pub use initial_state::initial_state;
pub use progress::RangeProgress;
pub use record::RunStatus;
pub use setup::{build_model, build_model_with_units};
pub use start::cluster_guess;

use crate::config::{AnalysisSection, Config, ConfigError};
use crate::integrate::IntegrationError;
use crate::model::{Model, Parameters};
use crate::output::set::{DirectoryLock, Staging};
use crate::output::OutputError;
use crate::plugin::Registry;

/// How to run: where results go and what to show.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The output directory; each analysis writes into a subdirectory named after it.
    pub output_directory: PathBuf,
    /// Show progress bars on the terminal.
    pub show_progress: bool,
    /// Draw plots.
    pub plots: bool,
    /// The image format of the bifurcation diagrams.
    pub diagram_format: crate::output::plot::PlotFormat,
    /// What the bifurcation diagrams plot; their default when `None`.
    pub diagram_coordinate: Option<replot::Coordinate>,
    /// Continue analyses that an earlier run of the same config left unfinished (killed or
    /// interrupted) from their checkpoints: scans, sweeps, `windows` and atlases. The result is the one an
    /// uninterrupted run gives.
    pub resume: bool,
}

impl RunOptions {
    /// Results into `directory`, with progress bars and plots.
    pub fn new(directory: impl Into<PathBuf>) -> Self {
        Self {
            output_directory: directory.into(),
            show_progress: true,
            plots: true,
            diagram_format: crate::output::plot::PlotFormat::Png,
            diagram_coordinate: None,
            resume: false,
        }
    }

    /// Results into `directory`, plots as the config's `[output]` says. A value there that
    /// does not parse falls back to its default here; [`run`] and [`check`] refuse it, with
    /// its place in the file, before anything runs.
    pub fn for_config(config: &Config, directory: impl Into<PathBuf>) -> Self {
        let output = &config.output;
        Self {
            plots: output.plots.unwrap_or(true),
            diagram_format: output
                .diagram_format
                .as_deref()
                .and_then(crate::output::plot::PlotFormat::parse)
                .unwrap_or(crate::output::plot::PlotFormat::Png),
            diagram_coordinate: output
                .diagram_coordinate
                .as_deref()
                .and_then(|c| c.parse().ok()),
            ..Self::new(directory)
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
    /// The state it ended in, when it has one (a simulation's final state, a refined
    /// relative equilibrium): later analyses of the run may start from it.
    pub final_state: Option<Vec<f64>>,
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
    /// The reports of the analyses that ran before this one, in order.
    pub earlier: &'a [AnalysisReport],
}

impl Context<'_> {
    /// The key path of one of this analysis' keys, for located errors.
    pub fn key(&self, key: &str) -> String {
        format!("analysis[{}].{key}", self.index)
    }

    /// A numerical failure of this analysis (Newton did not converge, ...).
    pub fn failure(&self, message: String) -> AnalysisError {
        AnalysisError::Numerics {
            analysis: self.name.to_string(),
            message,
        }
    }

    /// A result file of this analysis that could not be written.
    pub fn output_failure(&self, source: OutputError) -> AnalysisError {
        AnalysisError::Output {
            analysis: self.name.to_string(),
            source,
        }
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
    /// A numerical method failed (Newton did not converge, ...).
    #[error("analysis `{analysis}`: {message}")]
    Numerics {
        /// The analysis name.
        analysis: String,
        /// What failed, and where.
        message: String,
    },
    /// The output directory cannot be used: another run holds it, or it is not a directory.
    #[error("output directory {0}")]
    OutputDirectory(OutputError),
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
    Stability(stability::Plan),
    Scan(scan::Plan<'a>),
    Continuation(Box<continuation::Plan<'a>>),
    Atlas(atlas::Plan<'a>),
    Singularity(singularity::Plan<'a>),
    RelativeEquilibrium(relative_equilibrium::Plan<'a>),
    Sweep(sweep::Plan<'a>),
    Exponents(exponents::Plan<'a>),
    Windows(windows::Plan<'a>),
}

/// A model built for one or more analyses (they differ only by `units`).
struct Built {
    units: Option<usize>,
    model: Box<dyn Model>,
    parameters: Parameters,
}

/// One analysis with its model and parameter values, checked and ready to run.
struct Prepared<'a> {
    model: usize,
    parameters: Parameters,
    plan: Plan<'a>,
}

/// Builds the models the analyses need and prepares every analysis.
fn prepare<'a>(
    config: &'a Config,
    registry: &Registry,
) -> Result<(Vec<Built>, Vec<Prepared<'a>>), AnalysisError> {
    let budget = Budget::of(config);
    budget::check_units(&budget, config, config.model.units, "model.units")?;
    let (model, parameters) = build_model(config, registry)?;
    replot::diagram_choice(config, model.as_ref())?;
    let mut models = vec![Built {
        units: config.model.units,
        model,
        parameters,
    }];
    let mut prepared = Vec::new();
    for (index, section) in config.analyses.iter().enumerate() {
        let key = format!("analysis[{index}]");
        let units = section.units().or(config.model.units);
        let m = match models.iter().position(|b| b.units == units) {
            Some(m) => m,
            None => {
                budget::check_units(&budget, config, units, &format!("{key}.units"))?;
                let (model, parameters) =
                    build_model_with_units(config, registry, units, &format!("{key}.units"))?;
                models.push(Built {
                    units,
                    model,
                    parameters,
                });
                models.len() - 1
            }
        };
        let mut parameters = models[m].parameters.clone();
        for (name, &value) in section.parameters().into_iter().flatten() {
            parameters.set(name, value).map_err(|e| {
                config
                    .source
                    .invalid(&format!("{key}.parameters.{name}"), value, e.to_string())
            })?;
        }
        let model = models[m].model.as_ref();
        budget::check_section(&budget, config, section, &key, model)?;
        // A start from a saved point sets the continued parameter of the run that saved it.
        let saved_start = match section {
            AnalysisSection::Stability(s) => Some(&s.start),
            AnalysisSection::Continuation(s) => Some(&s.start),
            _ => None,
        };
        let saved = match saved_start {
            Some(start) => start::read_saved_start(start, &format!("{key}.start"), model, config)?,
            None => None,
        };
        if let (Some(start), Some(saved)) = (saved_start, &saved) {
            let key = format!("{key}.start");
            let (name, value) = saved.parameter();
            parameters.set(name, *value).map_err(|e| {
                config.source.invalid(
                    &format!("{key}.from"),
                    format!("\"{}\"", start.from.as_deref().unwrap_or_default()),
                    format!("the saved point's parameter: {e}"),
                )
            })?;
        }
        let plan = match section {
            AnalysisSection::Simulate(s) => {
                Plan::Simulate(simulate::prepare(s, &key, model.layout(), config)?)
            }
            AnalysisSection::Stability(s) => Plan::Stability(stability::prepare(
                s,
                &key,
                model,
                &parameters,
                config,
                saved,
            )?),
            AnalysisSection::Scan(s) => {
                Plan::Scan(scan::prepare(s, &key, model, &parameters, config)?)
            }
            AnalysisSection::Continuation(s) => Plan::Continuation(Box::new(
                continuation::prepare(s, &key, model, &parameters, config, saved)?,
            )),
            AnalysisSection::Atlas(s) => {
                Plan::Atlas(atlas::prepare(s, &key, model, &parameters, config)?)
            }
            AnalysisSection::Singularity(s) => {
                Plan::Singularity(singularity::prepare(s, &key, model, &parameters, config)?)
            }
            AnalysisSection::RelativeEquilibrium(s) => Plan::RelativeEquilibrium(
                relative_equilibrium::prepare(s, &key, model, &parameters, config)?,
            ),
            AnalysisSection::Sweep(s) => {
                Plan::Sweep(sweep::prepare(s, &key, model, &parameters, config)?)
            }
            AnalysisSection::Exponents(s) => {
                Plan::Exponents(exponents::prepare(s, &key, model, &parameters, config)?)
            }
            AnalysisSection::Windows(s) => {
                Plan::Windows(windows::prepare(s, &key, model, &parameters, config)?)
            }
        };
        prepared.push(Prepared {
            model: m,
            parameters,
            plan,
        });
    }
    Ok((models, prepared))
}

/// Checks `config` as far as possible without running it: models are built and every
/// analysis prepared (initial states read, start states resolved, dimensions matched).
pub fn check(config: &Config, registry: &Registry) -> Result<(), AnalysisError> {
    prepare(config, registry).map(|_| ())
}

/// Checks that the analyses of `config` can write into `directory` without creating
/// anything: the directory, or its nearest existing ancestor, is a directory, and no analysis'
/// set name is taken by a file.
pub fn check_output_directory(directory: &Path, config: &Config) -> Result<(), AnalysisError> {
    let existing = directory
        .ancestors()
        .find(|path| path.as_os_str().is_empty() || path.exists())
        .filter(|path| !path.as_os_str().is_empty());
    let sets = config.analyses.iter().map(|a| directory.join(a.name()));
    existing
        .map(Path::to_path_buf)
        .into_iter()
        .chain(sets)
        .try_for_each(|path| crate::output::set::check_writable(&path))
        .map_err(AnalysisError::OutputDirectory)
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
    let (models, prepared) = prepare(config, registry)?;
    // A resumed run reads the leftovers of killed runs (their checkpoints) before they go.
    let _lock = DirectoryLock::acquire(&options.output_directory, !options.resume)
        .map_err(AnalysisError::OutputDirectory)?;
    let mut reports = Vec::new();
    for ((index, section), prepared) in config.analyses.iter().enumerate().zip(prepared) {
        if interrupt.is_requested() {
            break;
        }
        let name = section.name();
        let staging = Staging::begin(&options.output_directory, name).map_err(|source| {
            AnalysisError::Output {
                analysis: name.to_string(),
                source,
            }
        })?;
        let context = Context {
            config,
            model: models[prepared.model].model.as_ref(),
            parameters: &prepared.parameters,
            index,
            name,
            directory: staging.path().to_path_buf(),
            options,
            interrupt,
            earlier: &reports,
        };
        // Started with the analysis, for the record of a failure (an analysis that fails
        // before writing its own record).
        let failure_record = record::RecordBuilder::start(&context, section.kind());
        let result = match prepared.plan {
            Plan::Simulate(plan) => simulate::run(plan, &context),
            Plan::Stability(plan) => stability::run(plan, &context),
            Plan::Scan(plan) => scan::run(plan, &context),
            Plan::Continuation(plan) => continuation::run(*plan, &context),
            Plan::Atlas(plan) => atlas::run(plan, &context),
            Plan::Singularity(plan) => singularity::run(plan, &context),
            Plan::RelativeEquilibrium(plan) => relative_equilibrium::run(plan, &context),
            Plan::Sweep(plan) => sweep::run(plan, &context),
            Plan::Exponents(plan) => exponents::run(plan, &context),
            Plan::Windows(plan) => windows::run(plan, &context),
        };
        let commit = |staging: Staging| {
            staging
                .commit()
                .map_err(|source| context.output_failure(source))
        };
        match result {
            Ok(mut report) => {
                report.directory = commit(staging)?;
                on_report(&report);
                reports.push(report);
            }
            Err(error) => {
                // The failed set replaces the previous one, so no older "completed" record
                // stays in place looking current: what the analysis wrote before it failed,
                // and a record saying why (unless the analysis wrote its own).
                record_failure(failure_record, &context.directory, &error);
                // The analysis' own error is the one to report, even if the set could not
                // be put in place (the staging directory is then removed).
                let _ = commit(staging);
                return Err(error);
            }
        }
    }
    if options.resume {
        crate::output::set::remove_leftovers(&options.output_directory)
            .map_err(AnalysisError::OutputDirectory)?;
    }
    Ok(reports)
}

/// Writes a `failed` record.json for an analysis that returned `error`, listing the files it
/// wrote before; keeps a record the analysis wrote itself.
fn record_failure(mut record: record::RecordBuilder, directory: &Path, error: &AnalysisError) {
    if directory.join("record.json").exists() {
        return;
    }
    let mut files: Vec<String> = std::fs::read_dir(directory)
        .into_iter()
        .flatten()
        .flatten()
        .map(|entry| entry.file_name().to_string_lossy().into_owned())
        .filter(|name| !name.starts_with('.'))
        .collect();
    files.sort();
    for file in files {
        record.file(&file);
    }
    // Best effort: the analysis' own error is the one to report.
    let _ = record.write(directory, RunStatus::Failed, Some(error.to_string()));
}
