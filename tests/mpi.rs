//! The `mpi` build under `mpirun -np 2` (OpenMPI, which `.ci/run` installs): the files of a
//! single-process run, byte for byte, and a rank's failure named on the command line. Run with
//! `cargo test --features mpi --test mpi`.

#![cfg(feature = "mpi")]

use std::path::Path;
use std::process::{Command, Output};

mod support;

use support::distributed::{assert_same_files, files, FAILING_SECOND_PATH, SHARED_RUN};
use support::scratch;

const BINARY: &str = env!("CARGO_BIN_EXE_clusterfold");

/// `clusterfold run --quiet --out OUT FILE`, alone or under `mpirun -np RANKS`.
fn run(ranks: Option<usize>, out: &Path, file: &Path) -> Output {
    let mut command = match ranks {
        Some(ranks) => {
            let mut command = Command::new("mpirun");
            // As root (CI's containers), OpenMPI wants both of these; on two cores, two
            // ranks beside the test harness need `--oversubscribe`.
            command
                .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
                .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
                .args(["--oversubscribe", "-np", &ranks.to_string(), BINARY]);
            command
        }
        None => Command::new(BINARY),
    };
    command
        .args(["run", "--quiet", "--out"])
        .arg(out)
        .arg(file)
        .output()
        .expect("mpirun is on PATH (apt-get install openmpi-bin)")
}

fn text(output: &Output) -> String {
    format!(
        "stdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

#[test]
fn mpirun_with_two_ranks_writes_the_files_of_one_process() {
    let dir = scratch("mpi-same");
    let file = dir.join("shared.toml");
    std::fs::write(&file, SHARED_RUN).unwrap();
    let alone = run(None, &dir.join("alone"), &file);
    assert!(alone.status.success(), "{}", text(&alone));
    let shared = run(Some(2), &dir.join("shared"), &file);
    assert!(shared.status.success(), "{}", text(&shared));
    // Rank 0 reports each analysis as one process does; rank 1 says nothing.
    assert_eq!(
        String::from_utf8_lossy(&shared.stdout).replace("/shared/", "/alone/"),
        String::from_utf8_lossy(&alone.stdout)
    );
    let (expected, got) = (files(&dir.join("alone")), files(&dir.join("shared")));
    assert!(expected.len() > 20, "{}", expected.len());
    assert_same_files(&got, &expected, "mpirun -np 2");
    let record: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("shared/map/record.json")).unwrap())
            .unwrap();
    assert_eq!(record["ranks"], 2);
}

#[test]
fn a_path_failing_on_rank_one_is_named_with_its_rank_and_path() {
    let dir = scratch("mpi-failure");
    let file = dir.join("failing.toml");
    std::fs::write(&file, FAILING_SECOND_PATH).unwrap();
    let shared = run(Some(2), &dir.join("shared"), &file);
    assert!(!shared.status.success(), "{}", text(&shared));
    let stderr = String::from_utf8_lossy(&shared.stderr);
    assert!(
        stderr.contains("error: analysis `paths`: rank 1, path 2: up step 0 at [-2.76]: state became non-finite"),
        "{}",
        text(&shared)
    );
    // The failed set is in place, its record saying why.
    let record: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("shared/paths/record.json")).unwrap())
            .unwrap();
    assert_eq!(record["status"], "failed");
}
