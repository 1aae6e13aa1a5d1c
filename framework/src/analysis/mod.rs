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
mod diagram_data;
pub mod distributed;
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
mod simulation_plots;
pub mod singularity;
mod snapshots;
pub mod stability;
mod start;
pub mod sweep;
pub mod windows;

use std::path::{Path, PathBuf};
use std::sync::Arc;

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
use distributed::{Gathered, Ranks, Share, Verdict};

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
    /// The processes this run is shared among, for a distributed run (`mpirun -np K`): every
    /// rank calls [`run`] with its own, rank 0 writes the files ([`distributed`]). `None` (or
    /// one rank) is a single process.
    pub ranks: Option<Arc<dyn Ranks>>,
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
            ranks: None,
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
    /// In a distributed run's first step, this rank's share: the analysis computes only the
    /// pieces the share deals it, hands their checkpoint text to it, and writes no file.
    pub share: Option<&'a Share>,
    /// In a distributed run's rank 0, the checkpoint body of the pieces every rank computed:
    /// the analysis takes them as a resumed run takes its checkpoint's.
    pub gathered: Option<&'a [u8]>,
    /// When the analysis began (in a distributed run, its ranks' step, which its record's
    /// wall time includes).
    pub began: std::time::Instant,
}

impl<'a> Context<'a> {
    /// This context with another directory, share and gathered pieces.
    fn with<'b>(
        &self,
        directory: PathBuf,
        share: Option<&'b Share>,
        gathered: Option<&'b [u8]>,
    ) -> Context<'b>
    where
        'a: 'b,
    {
        Context {
            config: self.config,
            model: self.model,
            parameters: self.parameters,
            index: self.index,
            name: self.name,
            directory,
            options: self.options,
            interrupt: self.interrupt,
            earlier: self.earlier,
            share,
            gathered,
            began: self.began,
        }
    }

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

    /// The report of a distributed run's step in which this rank computed its share of an
    /// analysis of kind `kind` (`summary`: how much of it), interrupted or completed.
    pub fn shared_report(&self, kind: &'static str, summary: String) -> AnalysisReport {
        AnalysisReport {
            name: self.name.to_string(),
            kind,
            directory: self.directory.clone(),
            status: if self.interrupt.is_requested() {
                RunStatus::Interrupted
            } else {
                RunStatus::Completed
            },
            summary,
            final_state: None,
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
    /// Another rank of a distributed run failed at its share of the analysis.
    #[error("analysis `{analysis}`: rank {rank}{}: {message}", piece.as_ref().map(|p| format!(", {p}")).unwrap_or_default())]
    Rank {
        /// The analysis name.
        analysis: String,
        /// The rank that failed.
        rank: usize,
        /// The piece it failed at (`path 3`), when the failure belongs to one.
        piece: Option<String>,
        /// What went wrong there.
        message: String,
    },
    /// Another rank of a distributed run could not prepare the run (build its models, load
    /// its plugins, read its initial states); nothing ran.
    #[error("rank {rank} could not prepare the run: {message}")]
    RankSetup {
        /// The rank that failed.
        rank: usize,
        /// Its error.
        message: String,
    },
    /// Rank 0 of a distributed run stopped it before it began, because another rank could
    /// not prepare it (rank 0 reports which, and why).
    #[error("stopped by rank 0: another rank could not prepare the run (rank 0 says which)")]
    Stopped,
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

impl<'a> Plan<'a> {
    /// A copy of the plan of an analysis whose pieces a distributed run shares out (the
    /// ranks' step and rank 0's whole run each take one), with what one piece is called in
    /// messages; `None` for the kinds rank 0 runs alone.
    fn shared_copy(&self) -> Option<(Self, &'static str)> {
        match self {
            Self::Scan(plan) => Some((Self::Scan(plan.clone()), "row")),
            Self::Sweep(plan) => Some((Self::Sweep(plan.clone()), "path")),
            Self::Windows(plan) => Some((Self::Windows(plan.clone()), "fraction")),
            _ => None,
        }
    }

    /// Runs the analysis.
    fn run(self, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
        match self {
            Self::Simulate(plan) => simulate::run(plan, context),
            Self::Stability(plan) => stability::run(plan, context),
            Self::Scan(plan) => scan::run(plan, context),
            Self::Continuation(plan) => continuation::run(*plan, context),
            Self::Atlas(plan) => atlas::run(plan, context),
            Self::Singularity(plan) => singularity::run(plan, context),
            Self::RelativeEquilibrium(plan) => relative_equilibrium::run(plan, context),
            Self::Sweep(plan) => sweep::run(plan, context),
            Self::Exponents(plan) => exponents::run(plan, context),
            Self::Windows(plan) => windows::run(plan, context),
        }
    }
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
///
/// In a distributed run (`options.ranks` of more than one rank) every rank calls this with
/// its own options: rank 0 writes the files and reports, as a single process would; the
/// others compute their shares of the analyses that have independent pieces and return the
/// reports rank 0 handed them ([`distributed`]).
pub fn run(
    config: &Config,
    registry: &Registry,
    options: &RunOptions,
    interrupt: &Interrupt,
    on_report: &mut dyn FnMut(&AnalysisReport),
) -> Result<Vec<AnalysisReport>, AnalysisError> {
    let ranks = options.ranks.as_deref().filter(|r| r.size() > 1);
    let (models, prepared) = match ranks {
        None => prepare(config, registry)?,
        // Every rank prepares (its models, its plugin libraries); all go on only if all could.
        Some(ranks) => agree(ranks, prepare(config, registry))?,
    };
    match ranks {
        Some(ranks) if ranks.rank() > 0 => {
            let run = Run {
                config,
                models: &models,
                options,
                interrupt,
                ranks: Some(ranks),
            };
            run.follow(ranks, prepared)
        }
        _ => {
            let run = Run {
                config,
                models: &models,
                options,
                interrupt,
                ranks,
            };
            let result = run.lead(prepared, on_report);
            if let Some(ranks) = ranks {
                ranks.broadcast(Verdict::Stop.encode());
            }
            result
        }
    }
}

/// A distributed run's start: every rank hands rank 0 whether it could prepare the run, and
/// rank 0 says go on or stop to all. The first rank (in rank order) that could not is the
/// error, on rank 0 as [`AnalysisError::RankSetup`], on itself as its own error.
fn agree<T>(ranks: &dyn Ranks, prepared: Result<T, AnalysisError>) -> Result<T, AnalysisError> {
    let own = match &prepared {
        Ok(_) => Vec::new(),
        Err(error) => error.to_string().into_bytes(),
    };
    let messages = ranks.gather(own);
    let failed = messages
        .iter()
        .enumerate()
        .skip(1)
        .find(|(_, message)| !message.is_empty());
    let go = prepared.is_ok() && failed.is_none();
    let verdict = if go {
        Verdict::Go { previous: None }
    } else {
        Verdict::Stop
    };
    let told = Verdict::decode(&ranks.broadcast(verdict.encode()));
    let prepared = prepared?;
    match (failed, told) {
        (Some((rank, message)), _) => Err(AnalysisError::RankSetup {
            rank,
            message: String::from_utf8_lossy(message).into_owned(),
        }),
        (None, Some(Verdict::Go { .. })) => Ok(prepared),
        (None, _) => Err(AnalysisError::Stopped),
    }
}

/// What every analysis of one run shares.
struct Run<'a> {
    config: &'a Config,
    models: &'a [Built],
    options: &'a RunOptions,
    interrupt: &'a Interrupt,
    /// The other ranks of a distributed run.
    ranks: Option<&'a dyn Ranks>,
}

impl Run<'_> {
    /// The context of analysis `index` (writing into `directory`), after `earlier`.
    fn context<'c>(
        &'c self,
        index: usize,
        (model, parameters): (usize, &'c Parameters),
        directory: PathBuf,
        earlier: &'c [AnalysisReport],
    ) -> Context<'c> {
        Context {
            config: self.config,
            model: self.models[model].model.as_ref(),
            parameters,
            index,
            name: self.config.analyses[index].name(),
            directory,
            options: self.options,
            interrupt: self.interrupt,
            earlier,
            share: None,
            gathered: None,
            began: std::time::Instant::now(),
        }
    }

    /// The run of a single process, or of a distributed run's rank 0: every analysis in
    /// order, each set written whole.
    fn lead(
        &self,
        prepared: Vec<Prepared<'_>>,
        on_report: &mut dyn FnMut(&AnalysisReport),
    ) -> Result<Vec<AnalysisReport>, AnalysisError> {
        let options = self.options;
        // A resumed run reads the leftovers of killed runs (their checkpoints) before they go.
        let _lock = DirectoryLock::acquire(&options.output_directory, !options.resume)
            .map_err(AnalysisError::OutputDirectory)?;
        let mut reports: Vec<AnalysisReport> = Vec::new();
        for ((index, section), prepared) in self.config.analyses.iter().enumerate().zip(prepared) {
            if self.interrupt.is_requested() {
                break;
            }
            let name = section.name();
            let staging = Staging::begin(&options.output_directory, name).map_err(|source| {
                AnalysisError::Output {
                    analysis: name.to_string(),
                    source,
                }
            })?;
            // Told once nothing can fail before the gather the others then take part in.
            if let Some(ranks) = self.ranks {
                let previous = reports.last().map(|r| (r.status, r.final_state.clone()));
                ranks.broadcast(Verdict::Go { previous }.encode());
            }
            let Prepared {
                model,
                parameters,
                plan,
            } = prepared;
            let directory = staging.path().to_path_buf();
            let context = self.context(index, (model, &parameters), directory, &reports);
            // Started with the analysis, for the record of a failure (an analysis that fails
            // before writing its own record).
            let failure_record = record::RecordBuilder::start(&context, section.kind());
            let result = match (self.ranks, plan.shared_copy()) {
                (Some(ranks), Some((copy, piece))) => {
                    shared(ranks, copy, &context).and_then(|gathered| {
                        let gathered = gathered.unwrap_or_default();
                        let body = gathered.body();
                        let whole = context.with(context.directory.clone(), None, Some(&body));
                        let report = plan.run(&whole);
                        // What the analysis gives without the failed share is written; the
                        // rank's failure is the error.
                        match gathered.failure {
                            Some((rank, failure)) => Err(AnalysisError::Rank {
                                analysis: name.to_string(),
                                rank,
                                piece: failure.piece.map(|p| format!("{piece} {}", p + 1)),
                                message: failure.message,
                            }),
                            None => report,
                        }
                    })
                }
                _ => plan.run(&context),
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
}

/// A distributed run's first step of an analysis with pieces, on every rank: this rank's share
/// computed in a scratch directory of its own (removed after), then gathered. Rank 0 gets
/// every rank's pieces; the others `None`. A failure of this rank's share goes to rank 0 with
/// the share (every rank takes part in the gather whatever happened), and is returned too.
fn shared(
    ranks: &dyn Ranks,
    plan: Plan<'_>,
    context: &Context<'_>,
) -> Result<Option<Gathered>, AnalysisError> {
    let share = Share::new(ranks.rank(), ranks.size());
    let scratch = std::env::temp_dir().join(format!(
        "clusterfold-{}-rank{}-{}",
        std::process::id(),
        ranks.rank(),
        context.name
    ));
    let own = std::fs::create_dir_all(&scratch)
        .map_err(|source| {
            context.output_failure(OutputError::Io {
                path: scratch.clone(),
                source,
            })
        })
        .and_then(|()| plan.run(&context.with(scratch.clone(), Some(&share), None)));
    let _ = std::fs::remove_dir_all(&scratch);
    if let Err(error) = &own {
        share.fail(None, error.to_string());
    }
    let messages = ranks.gather(share.encode());
    own?;
    if ranks.rank() > 0 {
        return Ok(None);
    }
    Gathered::decode(&messages)
        .map(Some)
        .map_err(|rank| AnalysisError::Rank {
            analysis: context.name.to_string(),
            rank,
            piece: None,
            message: "its share arrived cut short or malformed".into(),
        })
}

impl Run<'_> {
    /// A distributed run on a rank other than 0: for each analysis rank 0 says to run, this
    /// rank's share of its pieces if it has them (the rest is rank 0's alone), and the
    /// reports of the analyses before, as rank 0 hands them on (their states, for later
    /// analyses that start from them). Returns when rank 0 says stop, with this rank's first
    /// failure if it had one. An interrupt ends this rank's share early; rank 0 computes
    /// what it did not finish.
    fn follow(
        &self,
        ranks: &dyn Ranks,
        prepared: Vec<Prepared<'_>>,
    ) -> Result<Vec<AnalysisReport>, AnalysisError> {
        let config = self.config;
        let directory = &self.options.output_directory;
        let mut reports: Vec<AnalysisReport> = Vec::new();
        let mut failure = None;
        let mut analyses = prepared.into_iter().enumerate();
        let mut last: Option<&AnalysisSection> = None;
        while let Some(Verdict::Go { previous }) = Verdict::decode(&ranks.broadcast(Vec::new())) {
            if let (Some(section), Some((status, final_state))) = (last, previous) {
                reports.push(AnalysisReport {
                    name: section.name().to_string(),
                    kind: section.kind(),
                    directory: directory.join(section.name()),
                    status,
                    summary: String::new(),
                    final_state,
                });
            }
            let Some((index, prepared)) = analyses.next() else {
                break;
            };
            last = Some(&config.analyses[index]);
            if let Some((copy, _)) = prepared.plan.shared_copy() {
                let at = (prepared.model, &prepared.parameters);
                let context = self.context(index, at, directory.clone(), &reports);
                if let Err(error) = shared(ranks, copy, &context) {
                    failure.get_or_insert(error);
                }
            }
        }
        failure.map_or(Ok(reports), Err)
    }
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
