//! The clusterfold command line: parse arguments, build the registry, read the config, run.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;
use clap::{CommandFactory, Parser, Subcommand};
use clusterfold::framework::analysis::replot::{replot, Replot};
use clusterfold::framework::analysis::{self, Interrupt, RunOptions, RunStatus};
use clusterfold::framework::config::{Config, Override};
use clusterfold::framework::output::plot::PlotFormat;
use clusterfold::framework::plugin::abi::ABI_VERSION;
use clusterfold::framework::plugin::{DynamicPlugin, ModelFactory, ModelSpec};

#[cfg(feature = "mpi")]
mod mpi_ranks;

/// `println!` that ignores a closed stdout (`clusterfold run cfg.toml | head -1`): the run
/// goes on and finishes its files instead of panicking on the broken pipe.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// The end of `--help`: analysis kinds, exit codes, where the docs are.
const AFTER_HELP: &str = "\
A bare `clusterfold` runs the built-in quick start (examples/quickstart.toml: the N = 16
atlas, a stability map and a simulation) into ./clusterfold-out/.

Analysis kinds ([[analysis]] kind = ...): simulate, stability, scan, continuation, atlas,
singularity, relative-equilibrium, sweep, exponents, windows.

Exit codes: 0 done; 1 an error (the message names the file, line, key and value); 130
interrupted by Ctrl-C or SIGTERM (finished work is saved, record.json says `interrupted`).
Each analysis' files replace its previous ones only as a whole set, once written.

Docs: docs/config.md (every key), docs/concepts.md, docs/plugins.md, docs/paper.md (the
paper's figures, one config each).";

/// The CLI's runs allocate many small, short-lived vectors on two threads (a 400 x 400 scan
/// builds one cluster state per grid point); mimalloc serves them several times faster than
/// the system allocator. The library leaves the choice to whoever embeds it.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Dynamical systems with symmetry: cluster states of coupled oscillators from a TOML file.
///
/// With no command, runs the built-in quick start (16 Stuart-Landau oscillators) into
/// ./clusterfold-out/.
#[derive(Parser)]
#[command(name = "clusterfold", version, about, after_help = AFTER_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run every analysis of a config file.
    Run {
        /// The TOML config.
        file: PathBuf,
        /// Output directory (default: `[output] directory`, else ./clusterfold-out).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Hide progress bars.
        #[arg(long)]
        quiet: bool,
        /// Continue the scans, sweeps, atlases and `windows` runs an earlier run of this
        /// config into the same directory left unfinished (killed or interrupted), from what
        /// they finished.
        #[arg(long)]
        resume: bool,
        /// Override a config value, e.g. `--set model.parameters.beta=-1.9` or
        /// `--set analysis.fig6.range=[-3,-1]` (an analysis by name, or `analysis[0]`); the
        /// value is TOML, a bare word is a string. Repeatable; recorded in record.json.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        overrides: Vec<Override>,
    },
    /// Validate a config file without running it.
    Check {
        /// The TOML config.
        file: PathBuf,
        /// The output directory `run` would use, checked to be usable.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a config value, as for `run`.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        overrides: Vec<Override>,
    },
    /// Print a shell completion script, e.g. `clusterfold completions bash > ~/.local/share/bash-completion/completions/clusterfold`.
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Redraw the plots of a finished analysis from its saved files: the bifurcation
    /// diagram of a `continuation` or `atlas` from its branch tables, the diagrams saved with
    /// their data (`curves`, `exponents`, `sweep`, `windows`, `branch`: each from its
    /// `<name>_diagram.csv`), a scan's `map` (grid.csv, map_curves.csv), a `spectrum`
    /// (spectrum_eigenvalues.csv) and a simulation's `trajectory`, `field` and `snapshots`
    /// (trajectory.npy, times.npy; not of a streamed run). DIR is the analysis's directory,
    /// or a run's output directory: every analysis in it with such a plot is redrawn.
    Plot {
        /// The analysis directory (with record.json), or a run's output directory.
        dir: PathBuf,
        /// What to plot against the parameter: `norm` (RMS over the units), `|W|` or
        /// `|W| (cluster 2)` (a complex component's modulus), `x (cluster 1)` or
        /// `Re W (cluster 2)` (one component; cluster 1 unless given); `range ` before any of
        /// them for its max - min over a cycle (`range |W|`: a periodic branch's amplitude,
        /// equilibria at 0). Default: |W| of cluster 1 for a complex component, else cluster
        /// 1's first component that varies.
        #[arg(long, short = 'y')]
        coordinate: Option<String>,
        /// Image format: png, svg or pdf.
        #[arg(long, default_value = "png")]
        format: String,
        /// Only the plot of this name: `bifurcation`, `curves`, `exponents`, `sweep`,
        /// `windows`, `branch`, `map`, `spectrum`, or a simulation's `trajectory`, `field`
        /// or `snapshots`.
        #[arg(long)]
        only: Option<String>,
        /// The file to write (one plot only); default `<DIR>/<plot>.<format>`.
        #[arg(long, short = 'o')]
        output: Option<PathBuf>,
    },
    /// List the built-in models with their parameters and defaults.
    Models,
    /// Print a plugin library's metadata and parameters without running it.
    Inspect {
        /// The shared library (.so) of a model plugin.
        path: PathBuf,
    },
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {}", describe(&error));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes, each cause added only when the message above does not already
/// quote it (the framework's errors include their sources in their own text).
fn describe(error: &anyhow::Error) -> String {
    let mut text = error.to_string();
    for cause in error.chain().skip(1) {
        let cause = cause.to_string();
        if !text.contains(&cause) {
            text = format!("{text}: {cause}");
        }
    }
    text
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        None => {
            let config = Config::parse(
                clusterfold::DEFAULT_CONFIG,
                Path::new("<built-in quickstart>"),
            )
            .context("the built-in default config is invalid")?;
            say!("running the built-in quick start (examples/quickstart.toml) into ./clusterfold-out/");
            let code = execute(&config, None, false, false)?;
            say!("{QUICK_START_GUIDE}");
            Ok(code)
        }
        Some(Command::Run {
            file,
            out,
            quiet,
            resume,
            overrides,
        }) => {
            let config = Config::load_with_overrides(&file, &overrides)?;
            execute(&config, out, quiet, resume)
        }
        Some(Command::Completions { shell }) => {
            clap_complete::generate(
                shell,
                &mut Cli::command(),
                "clusterfold",
                &mut std::io::stdout(),
            );
            Ok(ExitCode::SUCCESS)
        }
        Some(Command::Check {
            file,
            out,
            overrides,
        }) => {
            let config = Config::load_with_overrides(&file, &overrides)?;
            analysis::check(&config, &clusterfold::builtin_registry())?;
            analysis::check_output_directory(&output_directory(&config, out), &config)?;
            say!(
                "{}: valid ({} analyses: {})",
                file.display(),
                config.analyses.len(),
                config
                    .analyses
                    .iter()
                    .map(|a| format!("{} [{}]", a.name(), a.kind()))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            Ok(ExitCode::SUCCESS)
        }
        Some(Command::Plot {
            dir,
            coordinate,
            format,
            only,
            output,
        }) => {
            let format = PlotFormat::parse(&format).with_context(|| {
                format!("--format `{format}`: not a format plot writes (png, svg, pdf)")
            })?;
            let options = Replot {
                coordinate: coordinate.as_deref().map(str::parse).transpose()?,
                format,
                only,
                output,
            };
            let written = replot(&dir, &options)?;
            if written.is_empty() {
                anyhow::bail!(
                    "{}: no analysis in it has a diagram to redraw{}",
                    dir.display(),
                    options
                        .only
                        .as_ref()
                        .map(|name| format!(" named `{name}`"))
                        .unwrap_or_default()
                );
            }
            for file in written {
                say!("wrote {}", file.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Some(Command::Models) => {
            for factory in clusterfold::builtin_registry().iter() {
                print_factory(factory);
            }
            Ok(ExitCode::SUCCESS)
        }
        Some(Command::Inspect { path }) => {
            let plugin = DynamicPlugin::load(&path)?;
            say!(
                "plugin {} (ABI version {ABI_VERSION})",
                plugin.path().display()
            );
            say!("version {}", plugin.version());
            print_factory(&plugin);
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Printed after the built-in quick start: what its files show and where to go next.
const QUICK_START_GUIDE: &str = "
What the quick start computed (16 Stuart-Landau oscillators, c2 = 2, alpha = 1.12):
  clusterfold-out/atlas/bifurcation.png       every two-cluster branch N-x, x in beta: solid
                                              stable, dashed unstable; LP folds, T transverse
                                              points, T1/T2 the cluster that splits (the
                                              paper's Fig. 6); the numbers in branches.csv and
                                              special_points.csv; redraw it as PDF with
                                              clusterfold plot clusterfold-out/atlas --format pdf
  clusterfold-out/stability-map/map.png       unstable directions of the balanced 8-8 state over
                                              (beta, alpha), with the sync boundary and the
                                              cluster singularity's curves; grid.csv
  clusterfold-out/simulation/trajectory.png   a random start at beta = -2 settling into the
                                              cluster state named above; clusters.csv per sample
Every analysis also writes record.json (config, versions, seed, timings).
Next: clusterfold run examples/paper/<figure>.toml (docs/paper.md lists them), docs/config.md.";

fn print_factory(factory: &dyn ModelFactory) {
    say!(
        "{}\n  {}\n  parameters (with the default options):",
        factory.name(),
        factory.description()
    );
    for p in factory.parameters() {
        say!(
            "    {:<8} default {:<8} {}",
            p.name,
            p.default,
            p.description
        );
    }
    // Named states and closed-form curves belong to a built model: build one with the
    // default options (an ensemble with two units, when it needs `units`).
    let spec = |units| ModelSpec {
        units,
        options: Default::default(),
    };
    let Ok(model) = factory
        .create(&spec(None))
        .or_else(|_| factory.create(&spec(Some(2))))
    else {
        return;
    };
    let list = |title: &str, entries: Vec<(String, String)>| {
        if !entries.is_empty() {
            say!("  {title}:");
            for (name, description) in entries {
                say!("    {name:<24} {description}");
            }
        }
    };
    list(
        "named states (`start = { state = ... }`)",
        model.named_states(),
    );
    list(
        "closed-form curves (`curves = [...]` of a scan)",
        model.analytic_conditions(),
    );
}

/// Where results go: `--out`, else the config's `[output] directory`, else ./clusterfold-out.
fn output_directory(config: &Config, out: Option<PathBuf>) -> PathBuf {
    out.or_else(|| config.output.directory.clone())
        .unwrap_or_else(|| PathBuf::from("clusterfold-out"))
}

fn execute(
    config: &Config,
    out: Option<PathBuf>,
    quiet: bool,
    resume: bool,
) -> anyhow::Result<ExitCode> {
    let registry = clusterfold::builtin_registry();
    // Under `mpirun` (the `mpi` build): this process's rank; the universe lives to the end.
    #[cfg(feature = "mpi")]
    let (_universe, ranks) = if mpi_ranks::launched_by_mpi() {
        let (universe, ranks) = mpi_ranks::MpiRanks::initialize()?;
        let ranks: std::sync::Arc<dyn analysis::distributed::Ranks> = std::sync::Arc::new(ranks);
        (Some(universe), Some(ranks))
    } else {
        (None, None)
    };
    #[cfg(not(feature = "mpi"))]
    let ranks: Option<std::sync::Arc<dyn analysis::distributed::Ranks>> = None;
    // Rank 0 speaks for the run; the others compute quietly.
    let rank = ranks.as_ref().map_or(0, |r| r.rank());
    let options = RunOptions {
        show_progress: !quiet && rank == 0,
        resume,
        ranks: ranks.clone(),
        ..RunOptions::for_config(config, output_directory(config, out))
    };
    let interrupt = Interrupt::new();
    let handler = interrupt.clone();
    // Ctrl-C, SIGTERM (a batch system's stop) and SIGHUP alike: the current step finishes
    // and the analysis' files are saved; a second signal aborts, leaving the previous set of
    // the running analysis in place (its staging directory is removed by the next run).
    ctrlc::set_handler(move || {
        if handler.is_requested() {
            eprintln!("\nsecond interrupt: aborting");
            std::process::exit(130);
        }
        eprintln!(
            "\ninterrupt: finishing the current step and saving results (Ctrl-C again to abort)"
        );
        handler.request();
    })
    .context("installing the Ctrl-C handler")?;

    let mut interrupted = false;
    let run = analysis::run(config, &registry, &options, &interrupt, &mut |report| {
        let status = match report.status {
            RunStatus::Completed => "completed",
            RunStatus::Interrupted => {
                interrupted = true;
                "interrupted"
            }
            RunStatus::Failed => "failed",
        };
        say!(
            "{} [{}]: {status}: {} -> {}",
            report.name,
            report.kind,
            report.summary,
            report.directory.display()
        );
    });
    // Another rank's own failure is named with its rank (rank 0 reports it too, with the
    // piece it failed at).
    if let (Err(error), Some(ranks)) = (&run, &ranks) {
        if rank > 0 {
            anyhow::bail!("rank {rank} of {}: {error}", ranks.size());
        }
    }
    run?;
    Ok(if interrupted {
        ExitCode::from(130)
    } else {
        ExitCode::SUCCESS
    })
}
