//! The clusterfold command line: parse arguments, build the registry, read the config, run.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;
use clap::{Parser, Subcommand};
use clusterfold::framework::analysis::{self, Interrupt, RunOptions, RunStatus};
use clusterfold::framework::config::Config;

/// Dynamical systems with symmetry: cluster states of coupled oscillators from a TOML file.
///
/// With no command, runs the built-in quick start (16 Stuart-Landau oscillators) into
/// ./clusterfold-out/.
#[derive(Parser)]
#[command(name = "clusterfold", version, about, long_about = None)]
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
    },
    /// Validate a config file without running it.
    Check {
        /// The TOML config.
        file: PathBuf,
    },
    /// List the built-in models with their parameters and defaults.
    Models,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        None => {
            let config = Config::parse(
                clusterfold::DEFAULT_CONFIG,
                Path::new("<built-in quickstart>"),
            )
            .context("the built-in default config is invalid")?;
            println!("running the built-in quick start (examples/quickstart.toml) into ./clusterfold-out/");
            execute(&config, None, false)
        }
        Some(Command::Run { file, out, quiet }) => {
            let config = Config::load(&file)?;
            execute(&config, out, quiet)
        }
        Some(Command::Check { file }) => {
            let config = Config::load(&file)?;
            let registry = clusterfold::builtin_registry();
            analysis::build_model(&config, &registry)?;
            println!(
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
        Some(Command::Models) => {
            for factory in clusterfold::builtin_registry().iter() {
                println!(
                    "{}\n  {}\n  parameters:",
                    factory.name(),
                    factory.description()
                );
                for p in factory.parameters() {
                    println!(
                        "    {:<8} default {:<8} {}",
                        p.name, p.default, p.description
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn execute(config: &Config, out: Option<PathBuf>, quiet: bool) -> anyhow::Result<ExitCode> {
    let registry = clusterfold::builtin_registry();
    let directory = out
        .or_else(|| config.output.directory.clone())
        .unwrap_or_else(|| PathBuf::from("clusterfold-out"));
    let options = RunOptions {
        output_directory: directory,
        show_progress: !quiet,
        plots: config.output.plots.unwrap_or(true),
    };
    let interrupt = Interrupt::new();
    let handler = interrupt.clone();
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

    let reports = analysis::run(config, &registry, &options, &interrupt)?;
    let mut interrupted = false;
    for report in &reports {
        let status = match report.status {
            RunStatus::Completed => "completed",
            RunStatus::Interrupted => {
                interrupted = true;
                "interrupted"
            }
            RunStatus::Failed => "failed",
        };
        println!(
            "{} [{}]: {status}: {} -> {}",
            report.name,
            report.kind,
            report.summary,
            report.directory.display()
        );
    }
    Ok(if interrupted {
        ExitCode::from(130)
    } else {
        ExitCode::SUCCESS
    })
}
