//! Distributed runs: a run shared among ranks (here threads of one process, joined by
//! channels: `InProcessRanks`) writes the files of a single-process run, byte for byte, and a
//! rank's failure comes back with its rank and its piece. The same runner under MPI is
//! checked by tests/mpi.rs (feature `mpi`, under `mpirun`).

use std::path::Path;
use std::sync::Arc;

use clusterfold::framework::analysis::distributed::{InProcessRanks, Ranks};
use clusterfold::framework::analysis::{
    self, AnalysisError, AnalysisReport, Interrupt, RunOptions,
};
use clusterfold::framework::config::Config;
use clusterfold::framework::plugin::Registry;

mod support;

use support::distributed::{assert_same_files, files, FAILING_SECOND_PATH, SHARED_RUN};
use support::scratch;

/// Runs `config` shared among `size` in-process ranks into `out`; rank 0's result, and every
/// other rank's.
#[allow(clippy::type_complexity)]
fn distributed(
    config: &Config,
    out: &Path,
    size: usize,
) -> (
    Result<Vec<AnalysisReport>, AnalysisError>,
    Vec<Result<Vec<AnalysisReport>, AnalysisError>>,
) {
    distributed_with(config, out, size, |_| clusterfold::builtin_registry())
}

/// As [`distributed`], rank r's models from `registry(r)`.
#[allow(clippy::type_complexity)]
fn distributed_with(
    config: &Config,
    out: &Path,
    size: usize,
    registry: impl Fn(usize) -> Registry + Sync,
) -> (
    Result<Vec<AnalysisReport>, AnalysisError>,
    Vec<Result<Vec<AnalysisReport>, AnalysisError>>,
) {
    let mut results: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = InProcessRanks::new(size)
            .into_iter()
            .map(|ranks| {
                let ranks: Arc<dyn Ranks> = ranks;
                let options = RunOptions {
                    show_progress: false,
                    ranks: Some(ranks),
                    ..RunOptions::for_config(config, out)
                };
                let registry = &registry;
                scope.spawn(move || {
                    let registry = registry(options.ranks.as_ref().unwrap().rank());
                    analysis::run(config, &registry, &options, &Interrupt::new(), &mut |_| {})
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let root = results.remove(0);
    (root, results)
}

fn single(config: &Config, out: &Path) -> Vec<AnalysisReport> {
    let options = RunOptions {
        show_progress: false,
        ..RunOptions::for_config(config, out)
    };
    let registry = clusterfold::builtin_registry();
    analysis::run(config, &registry, &options, &Interrupt::new(), &mut |_| {}).unwrap()
}

#[test]
fn a_run_shared_among_two_or_three_ranks_writes_the_files_of_one_process() {
    let dir = scratch("same");
    let config = Config::parse(SHARED_RUN, Path::new("distributed.toml")).unwrap();
    let reference = dir.join("single");
    let reports = single(&config, &reference);
    assert_eq!(reports.len(), 4);
    let expected = files(&reference);
    // Tables, plots, NPY and records of all four analyses.
    for name in [
        "paths/sweep.csv",
        "paths/final_state_2.csv",
        "map/grid.csv",
        "map/map.png",
        "windows/windows.csv",
        "warm/record.json",
    ] {
        assert!(expected.iter().any(|(n, _)| n == name), "no {name}");
    }
    for size in [2, 3] {
        let out = dir.join(format!("ranks-{size}"));
        let (root, others) = distributed(&config, &out, size);
        let root = root.unwrap();
        assert_eq!(
            root.iter().map(|r| r.summary.as_str()).collect::<Vec<_>>(),
            reports
                .iter()
                .map(|r| r.summary.as_str())
                .collect::<Vec<_>>()
        );
        for other in others {
            // The others hold the reports rank 0 handed them: names and states.
            let other = other.unwrap();
            assert_eq!(other.len(), 3, "the last analysis needs no handing on");
            assert_eq!(other[0].final_state, reports[0].final_state);
        }
        assert_same_files(&files(&out), &expected, &format!("{size} ranks"));
        let record: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("map/record.json")).unwrap()).unwrap();
        assert_eq!(record["ranks"], size);
        // No scratch directory of a rank, nor a checkpoint, stays behind.
        let left: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.') && n != ".clusterfold.lock")
            .collect();
        assert!(left.is_empty(), "{left:?}");
        assert!(!out.join("map/.checkpoint").exists());
    }
}

#[test]
fn a_path_that_fails_on_another_rank_is_reported_with_its_rank_and_path() {
    // The second path, rank 1's of two, fails.
    let dir = scratch("failure");
    let config = Config::parse(FAILING_SECOND_PATH, Path::new("failing.toml")).unwrap();
    let options = RunOptions {
        show_progress: false,
        ..RunOptions::for_config(&config, dir.join("single"))
    };
    let registry = clusterfold::builtin_registry();
    let alone = analysis::run(&config, &registry, &options, &Interrupt::new(), &mut |_| {})
        .unwrap_err()
        .to_string();
    let (root, others) = distributed(&config, &dir.join("ranks"), 2);
    let error = root.unwrap_err();
    match &error {
        AnalysisError::Rank {
            analysis,
            rank,
            piece,
            message,
        } => {
            assert_eq!((analysis.as_str(), *rank), ("paths", 1));
            assert_eq!(piece.as_deref(), Some("path 2"));
            // The rank's own words: those of the single process's failure.
            assert!(alone.contains(message.as_str()), "{alone} / {message}");
        }
        other => panic!("not a rank's failure: {other}"),
    }
    assert!(
        error
            .to_string()
            .starts_with("analysis `paths`: rank 1, path 2: "),
        "{error}"
    );
    // The failed rank's share was handed over; it ended without an error of its own.
    assert!(others[0].is_ok());
    // Rank 0 wrote what a single process writes: the failed set, its record saying why.
    for file in ["sweep.csv", "transitions.csv"] {
        assert_eq!(
            std::fs::read(dir.join("ranks/paths").join(file)).unwrap(),
            std::fs::read(dir.join("single/paths").join(file)).unwrap(),
            "{file}"
        );
    }
}

#[test]
fn a_rank_that_cannot_build_the_model_stops_every_rank_before_anything_runs() {
    let dir = scratch("setup");
    let config = Config::parse(SHARED_RUN, Path::new("distributed.toml")).unwrap();
    // Rank 1 has no built-in models, as a node without the plugin library would.
    let (root, others) = distributed_with(&config, &dir.join("out"), 3, |rank| {
        if rank == 1 {
            Registry::new()
        } else {
            clusterfold::builtin_registry()
        }
    });
    match root.unwrap_err() {
        AnalysisError::RankSetup { rank, message } => {
            assert_eq!(rank, 1);
            assert!(message.contains("stuart-landau"), "{message}");
        }
        other => panic!("not rank 1's setup failure: {other}"),
    }
    // Rank 1 fails with its own error, rank 2 is told to stop; nothing was written.
    assert!(!matches!(others[0], Err(AnalysisError::Stopped) | Ok(_)));
    assert!(matches!(others[1], Err(AnalysisError::Stopped)));
    assert!(!dir.join("out").exists());
}
