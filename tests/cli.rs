//! The command line end to end: default run, example configs, errors, interrupt.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_clusterfold"))
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clusterfold-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn repository(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn record(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("record.json")).unwrap()).unwrap()
}

fn npy_shape(path: &Path) -> Vec<u64> {
    let bytes = std::fs::read(path).unwrap();
    npyz::NpyFile::new(&bytes[..]).unwrap().shape().to_vec()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn no_arguments_runs_the_built_in_quick_start() {
    let dir = scratch("default");
    let output = binary().current_dir(&dir).output().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let out = dir.join("clusterfold-out");
    for file in [
        "atlas/branches.csv",
        "atlas/special_points.csv",
        "atlas/bifurcation.png",
        "stability-map/grid.csv",
        "stability-map/map.png",
        "simulation/trajectory.npy",
        "simulation/times.npy",
        "simulation/final_state.csv",
        "simulation/clusters.csv",
        "simulation/trajectory.png",
    ] {
        assert!(out.join(file).is_file(), "missing {file}");
    }
    for analysis in ["atlas", "stability-map", "simulation"] {
        assert_eq!(record(&out.join(analysis))["status"], "completed");
        assert!(
            stdout.contains(&format!("-> clusterfold-out/{analysis}")),
            "{stdout}"
        );
    }
    // The atlas of Fig. 6: the branches 15-1, ..., 8-8 from the sync state's T points.
    let atlas = record(&out.join("atlas"));
    assert_eq!(atlas["model"]["units"], 16);
    // The simulation names the state it ends in, and its clusters.csv says the same: the
    // seeded random start at beta = -2 settles into two clusters of 11 and 5 oscillators.
    let simulation = out.join("simulation");
    assert_eq!(
        npy_shape(&simulation.join("trajectory.npy")),
        vec![2001, 32]
    );
    let record = record(&simulation);
    assert_eq!(record["seed"], 1);
    assert_eq!(record["model"]["parameters"]["beta"], -2.0);
    assert_eq!(record["details"]["final_time"], 200.0);
    assert_eq!(
        record["details"]["final_clusters"],
        "2 clusters of sizes 11-5"
    );
    assert!(
        stdout.contains("ends in 2 clusters of sizes 11-5"),
        "{stdout}"
    );
    let clusters = std::fs::read_to_string(simulation.join("clusters.csv")).unwrap();
    let last: Vec<&str> = clusters.lines().last().unwrap().split(',').collect();
    assert_eq!((last[0], last[1], last[2]), ("200.0", "2", "0.6875"));
    assert_eq!(last[4], "0.3125");
    let csv = std::fs::read_to_string(simulation.join("final_state.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("unit,Re W,Im W"));
    assert_eq!(csv.lines().count(), 17);
    // The closing guide names the files to look at.
    assert!(
        stdout.contains("clusterfold-out/atlas/bifurcation.png"),
        "{stdout}"
    );
    // No temporary files left behind.
    for analysis in ["atlas", "stability-map", "simulation"] {
        let leftovers: Vec<_> = std::fs::read_dir(out.join(analysis))
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
    }
}

#[test]
fn example_config_runs_and_a_final_state_restarts_a_run() {
    let dir = scratch("example");
    let output = binary()
        .args(["run", "--quiet", "--out"])
        .arg(&dir)
        .arg(repository("examples/two_cluster_simulation.toml"))
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let first = dir.join("two-cluster");
    assert_eq!(npy_shape(&first.join("trajectory.npy")), vec![1001, 32]);
    assert_eq!(record(&first)["details"]["method"], "dormand-prince");

    // Restart from final_state.csv: the new run's first sample is the old run's last.
    let config = "[model]\nplugin = \"stuart-landau\"\nunits = 16\nparameters = { c2 = 2.0, alpha = 1.12, beta = -2.0 }\n\
         [[analysis]]\nkind = \"simulate\"\nname = \"again\"\nt_end = 1.0\nmethod = \"rk4\"\nsamples = 2\n\
         initial = { kind = \"file\", path = \"two-cluster/final_state.csv\" }\n";
    std::fs::write(dir.join("again.toml"), config).unwrap();
    let output = binary()
        .args(["run", "--quiet", "--out"])
        .arg(&dir)
        .arg(dir.join("again.toml"))
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let read = |path: PathBuf| -> Vec<f64> {
        let bytes = std::fs::read(path).unwrap();
        npyz::NpyFile::new(&bytes[..]).unwrap().into_vec().unwrap()
    };
    let old = read(first.join("trajectory.npy"));
    let new = read(dir.join("again/trajectory.npy"));
    assert_eq!(&new[..32], &old[old.len() - 32..]);
}

#[test]
fn check_reports_a_located_error_and_fails() {
    let dir = scratch("check");
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "[model]\nplugin = \"stuart-landau\"\nunits = 4\nparameters = { gamma = 1.0 }\n\
         [[analysis]]\nkind = \"simulate\"\nt_end = 1\ninitial = { kind = \"sync\" }\n",
    )
    .unwrap();
    let output = binary().arg("check").arg(&file).output().unwrap();
    assert!(!output.status.success());
    assert!(
        stderr(&output).contains(
            "bad.toml:4:24: `model.parameters.gamma` = 1: unknown parameter `gamma` (this model has: c2, alpha, beta)"
        ),
        "{}",
        stderr(&output)
    );
    let good = binary()
        .arg("check")
        .arg(repository("examples/quickstart.toml"))
        .output()
        .unwrap();
    assert!(good.status.success(), "{}", stderr(&good));
}

#[test]
fn every_example_configuration_passes_check() {
    // Every figure is reproduced from a file in examples/: each must at least validate and
    // build its model (the runs themselves are the gallery, docs/paper.md).
    let mut checked = 0;
    for directory in ["examples", "examples/paper", "benches/peers"] {
        for entry in std::fs::read_dir(repository(directory)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|e| e != "toml") {
                continue;
            }
            // A benchmark config may load a test plugin from the release build; here it
            // loads the same plugin as the tests build it.
            let text = std::fs::read_to_string(&path).unwrap();
            let release = "\"../../target/release/lib";
            let checked_path = match text.find(release) {
                Some(at) => {
                    let name = &text[at + release.len()..];
                    let name = &name[..name.find(".so\"").expect("a quoted .so path")];
                    let copy = scratch("example-check").join(path.file_name().unwrap());
                    let end = at + release.len() + name.len() + ".so\"".len();
                    let library = support::library(name);
                    let text = format!(
                        "{}{:?}{}",
                        &text[..at],
                        library.display().to_string(),
                        &text[end..]
                    );
                    std::fs::write(&copy, text).unwrap();
                    copy
                }
                None => path.clone(),
            };
            let output = binary().arg("check").arg(&checked_path).output().unwrap();
            assert!(
                output.status.success(),
                "{}: {}",
                path.display(),
                stderr(&output)
            );
            checked += 1;
        }
    }
    assert!(checked >= 12, "only {checked} example files");
}

#[test]
fn wrong_initial_value_length_is_located() {
    let dir = scratch("length");
    let file = dir.join("run.toml");
    std::fs::write(
        &file,
        "[model]\nplugin = \"stuart-landau\"\nunits = 4\n[[analysis]]\nkind = \"simulate\"\nt_end = 1\n\
         initial = { kind = \"sync\", value = [1.0, 0.0, 2.0] }\n",
    )
    .unwrap();
    let output = binary()
        .args(["run", "--quiet", "--out"])
        .arg(&dir)
        .arg(&file)
        .output()
        .unwrap();
    assert!(!output.status.success());
    assert!(
        stderr(&output).contains(
            "run.toml:7:36: `analysis[0].initial.value` = [1.0, 0.0, 2.0]: a unit of this model has 2 coordinates (Re W, Im W), got 3"
        ),
        "{}",
        stderr(&output)
    );
}

#[test]
fn blow_up_names_the_time_and_component_and_keeps_a_failed_record() {
    let dir = scratch("blowup");
    let file = dir.join("run.toml");
    std::fs::write(
        &file,
        "[model]\nplugin = \"stuart-landau\"\nunits = 3\n[[analysis]]\nkind = \"simulate\"\nname = \"boom\"\n\
         t_end = 10\nmethod = \"rk4\"\ndt = 0.5\ninitial = { kind = \"random\", amplitude = 30.0, seed = 3 }\n",
    )
    .unwrap();
    let output = binary()
        .args(["run", "--quiet", "--out"])
        .arg(&dir)
        .arg(&file)
        .output()
        .unwrap();
    assert!(!output.status.success());
    let message = stderr(&output);
    assert!(
        message.contains("analysis `boom`: state became non-finite at t = "),
        "{message}"
    );
    assert!(message.contains(": component "), "{message}");
    let record = record(&dir.join("boom"));
    assert_eq!(record["status"], "failed");
    assert!(record["error"].as_str().unwrap().contains("non-finite"));
}

#[test]
fn models_lists_parameters_with_defaults() {
    let output = binary().arg("models").output().unwrap();
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(text.contains("stuart-landau"));
    for line in [
        "c2       default 2",
        "alpha    default 1.12",
        "beta     default -2",
    ] {
        assert!(text.contains(line), "{text}");
    }
    // The named states and closed-form curves a config can ask for, as docs/config.md says.
    for name in [
        "sync",
        "anti-phase",
        "balanced",
        "balanced-other",
        "uniform",
    ] {
        assert!(text.contains(&format!("    {name:<24} ")), "{name}: {text}");
    }
    for curve in [
        "sync-transverse",
        "unbalanced-saddle-node",
        "balanced-existence",
    ] {
        assert!(
            text.contains(&format!("    {curve:<24} ")),
            "{curve}: {text}"
        );
    }
}

/// `clusterfold run --quiet --out dir file`, sent SIGINT after `milliseconds`.
#[cfg(unix)]
fn interrupted_run(dir: &Path, file: &Path, milliseconds: u64) -> Output {
    signalled_run(dir, file, milliseconds, "INT")
}

/// `clusterfold run --quiet --out dir file`, sent `signal` (`INT`, `TERM`) after
/// `milliseconds`.
#[cfg(unix)]
fn signalled_run(dir: &Path, file: &Path, milliseconds: u64, signal: &str) -> Output {
    let child = binary()
        .args(["run", "--quiet", "--out"])
        .arg(dir)
        .arg(file)
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(milliseconds));
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    child.wait_with_output().unwrap()
}

#[cfg(unix)]
#[test]
fn interrupt_stops_cleanly_and_keeps_what_was_computed() {
    let dir = scratch("interrupt");
    let file = dir.join("long.toml");
    std::fs::write(
        &file,
        "[model]\nplugin = \"stuart-landau\"\nunits = 64\n[[analysis]]\nkind = \"simulate\"\nname = \"long\"\n\
         t_end = 1e7\nsample_every = 1000\ninitial = { kind = \"random\", seed = 9 }\n",
    )
    .unwrap();
    let output = interrupted_run(&dir, &file, 1500);
    assert_eq!(output.status.code(), Some(130));
    let out = dir.join("long");
    let record = record(&out);
    assert_eq!(record["status"], "interrupted");
    let shape = npy_shape(&out.join("trajectory.npy"));
    assert!(shape[0] >= 2 && shape[1] == 128, "{shape:?}");
    let final_time = record["details"]["final_time"].as_f64().unwrap();
    assert!(final_time > 0.0 && final_time < 1e7);
}

/// The entries of a directory, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn output_sets_are_replaced_whole_locked_and_cleaned_of_killed_runs() {
    let dir = scratch("output-sets");
    let file = dir.join("st.toml");
    std::fs::write(
        &file,
        "[model]\nplugin = \"stuart-landau\"\nunits = 2\n[[analysis]]\nkind = \"stability\"\n\
         name = \"st\"\nstart = { state = \"sync\" }\n",
    )
    .unwrap();
    let out = dir.join("out");
    let run = |extra: &[&str]| {
        binary()
            .args(["run", "--quiet", "--out"])
            .arg(&out)
            .arg(&file)
            .args(extra)
            .output()
            .unwrap()
    };
    let first = run(&[]);
    assert!(first.status.success(), "{}", stderr(&first));
    assert_eq!(
        entries(&out.join("st")),
        [
            "parameters.csv",
            "record.json",
            "spectrum.png",
            "spectrum_eigenvalues.csv",
            "stability.json"
        ]
    );
    // What a killed run leaves: its lock (of a pid no process can have), its staging
    // directory, a half-written file in a finished set.
    std::fs::write(out.join(".clusterfold.lock"), "4294967295\n").unwrap();
    std::fs::create_dir_all(out.join(".st.staging-4294967295/inner")).unwrap();
    std::fs::write(out.join("st/.record.json.partial-4294967295"), "{").unwrap();
    // A rerun without plots replaces the set whole: the old plot goes with it, and the
    // leftovers are cleaned.
    let second = run(&["--set", "output.plots=false"]);
    assert!(second.status.success(), "{}", stderr(&second));
    assert_eq!(entries(&out), ["st"]);
    assert_eq!(
        entries(&out.join("st")),
        ["parameters.csv", "record.json", "stability.json"]
    );
    assert_eq!(record(&out.join("st"))["status"], "completed");
    // A rerun that fails (Newton lands on W = 0, where the two clusters coincide) replaces the
    // completed set too: no older "completed" record stays in place looking current.
    let failed = run(&[
        "--set",
        "analysis[0].start={ partition = [1, 1], guess = [[1.0, 0.0], [0.3, 0.4]] }",
        "--set",
        "model.parameters.c2=0",
        "--set",
        "model.parameters.beta=2.5",
        "--set",
        "model.parameters.alpha=2.5",
    ]);
    assert_eq!(failed.status.code(), Some(1));
    let message = "no 1-1 cluster state near the guess: the solution has clusters 1 and 2 merged";
    assert!(stderr(&failed).contains(message), "{}", stderr(&failed));
    let record_of_failure = record(&out.join("st"));
    assert_eq!(record_of_failure["status"], "failed");
    assert!(record_of_failure["error"]
        .as_str()
        .unwrap()
        .contains(message));
    assert_eq!(entries(&out.join("st")), ["parameters.csv", "record.json"]);
    // A directory another live process writes into (pid 1 always runs) is refused and left
    // alone.
    std::fs::write(out.join(".clusterfold.lock"), "1\n").unwrap();
    let locked = run(&[]);
    assert_eq!(locked.status.code(), Some(1));
    assert!(
        stderr(&locked).contains("another clusterfold run (pid 1) is writing into this directory"),
        "{}",
        stderr(&locked)
    );
    assert_eq!(record(&out.join("st"))["status"], "failed");
    std::fs::remove_file(out.join(".clusterfold.lock")).unwrap();
    // `check` refuses an output directory that `run` could not use.
    let taken = dir.join("taken");
    std::fs::write(&taken, "a file").unwrap();
    let check = binary()
        .args(["check", "--out"])
        .arg(&taken)
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(check.status.code(), Some(1));
    assert!(
        stderr(&check).contains("taken: exists and is not a directory"),
        "{}",
        stderr(&check)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs `file` once uninterrupted (into `dir/reference`), then into `dir/out` killed
/// (SIGKILL: no handler runs) at a moment in `moments` (ms) that differs from run to run,
/// resumed and that run interrupted in turn (Ctrl-C after 700 ms), and resumed to the end:
/// analysis `name`'s `tables` must be byte-identical to the reference's. Returns the output
/// directory, the interrupted resume's record and the last one's, and the interrupted
/// resume's exit status (130 when the interrupt came before it finished).
/// The kill-and-resume tests run one at a time: each times its signals in wall-clock
/// milliseconds, and two heavy processes side by side on two cores shift what each one sees
/// (an interrupted atlas resume once had one branch done at 700 ms instead of dozens).
#[cfg(unix)]
static KILL_AND_RESUME: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[cfg(unix)]
fn killed_and_resumed(
    dir: &Path,
    file: &Path,
    name: &str,
    tables: &[&str],
    moments: std::ops::Range<u64>,
) -> (
    PathBuf,
    serde_json::Value,
    serde_json::Value,
    std::process::ExitStatus,
) {
    let _one_at_a_time = KILL_AND_RESUME.lock().unwrap_or_else(|e| e.into_inner());
    // Nor beside the cargo build of the test plugins (a fresh clone's first minutes), which
    // another test starts: wait for it to end.
    let _ = support::plugin_directory();
    let run = |out: &Path, extra: &[&str]| {
        let output = binary()
            .args(["run", "--quiet", "--out"])
            .arg(out)
            .arg(file)
            .args(extra)
            .output()
            .unwrap();
        assert!(output.status.success(), "{}", stderr(&output));
    };
    let reference = dir.join("reference");
    run(&reference, &[]);
    let out = dir.join("out");
    let moment = moments.start
        + std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .subsec_millis() as u64
            % (moments.end - moments.start);
    signalled_run(&out, file, moment, "KILL");
    let interrupted = binary()
        .args(["run", "--quiet", "--resume", "--out"])
        .arg(&out)
        .arg(file)
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    let _ = Command::new("kill")
        .args(["-INT", &interrupted.id().to_string()])
        .status();
    let status = interrupted.wait_with_output().unwrap().status;
    let first_part = record(&out.join(name));
    run(&out, &["--resume"]);
    let last = record(&out.join(name));
    assert_eq!(last["status"], "completed");
    for table in tables {
        assert_eq!(
            std::fs::read(out.join(name).join(table)).unwrap(),
            std::fs::read(reference.join(name).join(table)).unwrap(),
            "the resumed {table} differs (killed at {moment} ms)"
        );
    }
    (out, first_part, last, status)
}

#[cfg(unix)]
#[test]
fn a_killed_and_an_interrupted_scan_resume_to_the_table_of_an_uninterrupted_run() {
    // A 3-1 state from an explicit guess (so the rows are filled across at the end) with 200
    // random starts where it is not found: about 4 s here in a release build.
    let dir = scratch("resume");
    let file = dir.join("mixed.toml");
    std::fs::write(
        &file,
        "[model]\nplugin = \"stuart-landau\"\nunits = 4\nparameters = { c2 = 2.0 }\n\
         [output]\nplots = false\n[[analysis]]\nkind = \"scan\"\nname = \"mixed\"\n\
         start = { partition = [3, 1], guess = [[0.9, 0.2], [-0.5, 0.6]] }\nmultistart = 200\n\
         x = { parameter = \"beta\", range = [-3.0, 1.0], points = 100 }\n\
         y = { parameter = \"alpha\", range = [0.0, 2.0], points = 100 }\n",
    )
    .unwrap();
    let (out, first_part, last, status) =
        killed_and_resumed(&dir, &file, "mixed", &["grid.csv"], 800..2300);
    if status.code() == Some(130) {
        // The interrupted resume left a complete first part, which the last run took over.
        let done = first_part["details"]["rows_completed"].as_u64().unwrap();
        assert!(done > 0 && done < 100, "{done}");
        assert_eq!(last["details"]["rows_resumed"].as_u64().unwrap(), done);
    }
    // No checkpoint and no leftover of the killed run stays behind.
    assert_eq!(entries(&out), ["mixed"]);
    assert_eq!(
        entries(&out.join("mixed")),
        ["grid.csv", "parameters.csv", "record.json"]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(unix)]
#[test]
fn an_interrupted_scan_keeps_a_complete_first_part_of_the_grid() {
    // A state that exists nowhere on the grid, searched for with 100 random starts per point:
    // about 30 ms per row of 100 points and 6 s in all with two threads (release build).
    let dir = scratch("interrupt-scan");
    let file = dir.join("slow.toml");
    std::fs::write(
        &file,
        "[model]\nplugin = \"stuart-landau\"\nunits = 2\nparameters = { c2 = 0.0 }\n\
         [output]\nplots = false\n[[analysis]]\nkind = \"scan\"\nname = \"slow\"\n\
         start = { partition = [1, 1], guess = [[1.0, 0.0], [0.3, 0.4]] }\nmultistart = 100\n\
         x = { parameter = \"beta\", range = [2.0, 3.0], points = 100 }\n\
         y = { parameter = \"alpha\", range = [2.0, 3.0], points = 400 }\n",
    )
    .unwrap();
    let output = interrupted_run(&dir, &file, 1000);
    assert_eq!(output.status.code(), Some(130), "{}", stderr(&output));
    let out = dir.join("slow");
    let record = record(&out);
    assert_eq!(record["status"], "interrupted");
    let rows = record["details"]["rows_completed"].as_u64().unwrap() as usize;
    assert!(
        rows < 400,
        "the scan finished before the interrupt: {rows} rows"
    );
    // Exactly the first `rows` grid rows, whole and in order.
    let text = std::fs::read_to_string(out.join("grid.csv")).unwrap();
    let lines: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(lines.len(), rows * 100);
    for (k, line) in lines.iter().enumerate() {
        let cells: Vec<f64> = line
            .split(',')
            .take(2)
            .map(|v| v.parse().unwrap())
            .collect();
        let (i, j) = (k % 100, k / 100);
        assert!(
            (cells[0] - (2.0 + i as f64 / 99.0)).abs() < 1e-12,
            "line {k}: {line}"
        );
        assert!(
            (cells[1] - (2.0 + j as f64 / 399.0)).abs() < 1e-12,
            "line {k}: {line}"
        );
    }
}

/// Runs `config` (TOML text) into `dir/out`; returns the output.
fn run_text(dir: &Path, config: &str) -> Output {
    std::fs::write(dir.join("run.toml"), config).unwrap();
    binary()
        .args(["run", "--quiet", "--out"])
        .arg(dir.join("out"))
        .arg(dir.join("run.toml"))
        .output()
        .unwrap()
}

const FIELD_MODEL: &str = "[model]\nplugin = \"ginzburg-landau\"\n\
    parameters = { c2 = 2.0, alpha = 1.12, beta = -1.6, d_re = 1e-4 }\n";

#[test]
fn a_field_simulation_streamed_to_disk_writes_the_same_files_as_one_held_in_memory() {
    let dir = scratch("stream");
    for (name, stream) in [("memory", false), ("streamed", true)] {
        let config = format!(
            "{FIELD_MODEL}options = {{ dimension = 2, points = 16 }}\n[[analysis]]\n\
             kind = \"simulate\"\nname = \"{name}\"\nt_end = 5.0\nmethod = \"etdrk4\"\n\
             dt = 0.05\nsamples = 11\nstream = {stream}\n\
             initial = {{ kind = \"random\", seed = 2 }}\n"
        );
        let output = run_text(&dir, &config);
        assert!(output.status.success(), "{}", stderr(&output));
        assert_eq!(
            record(&dir.join("out").join(name))["details"]["streamed"],
            stream
        );
    }
    let out = dir.join("out");
    assert_eq!(
        npy_shape(&out.join("memory/trajectory.npy")),
        vec![11, 16, 16, 2]
    );
    // The same array (the streamed header is padded for a longer row count).
    let array = |name: &str| {
        let bytes = std::fs::read(out.join(name).join("trajectory.npy")).unwrap();
        let file = npyz::NpyFile::new(&bytes[..]).unwrap();
        let shape = file.shape().to_vec();
        (shape, file.into_vec::<f64>().unwrap())
    };
    assert_eq!(array("memory"), array("streamed"));
    for file in ["times.npy", "clusters.csv", "final_state.csv"] {
        let (a, b) = (
            std::fs::read(out.join("memory").join(file)).unwrap(),
            std::fs::read(out.join("streamed").join(file)).unwrap(),
        );
        assert!(
            a == b,
            "{file} differs between the streamed and the held run"
        );
    }
    assert!(out.join("streamed/field.png").exists());
}

#[test]
fn a_constructed_two_plateau_field_is_detected_with_its_fraction_and_walls() {
    // 96 of 256 points at one value, 160 at another: two plateaus and two walls on the ring.
    let dir = scratch("plateaus");
    let config = format!(
        "{FIELD_MODEL}options = {{ points = 256 }}\n[[analysis]]\nkind = \"simulate\"\n\
         name = \"run\"\nt_end = 0.5\nmethod = \"etdrk4\"\ndt = 0.05\nsamples = 2\n\
         initial = {{ kind = \"partition\", sizes = [96, 160], values = [[1.0, 0.0], [0.2, -0.8]] }}\n"
    );
    let output = run_text(&dir, &config);
    assert!(output.status.success(), "{}", stderr(&output));
    let table = std::fs::read_to_string(dir.join("out/run/clusters.csv")).unwrap();
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let first: Vec<&str> = table.lines().nth(1).unwrap().split(',').collect();
    let value = |name: &str| -> f64 {
        let column = header.iter().position(|h| *h == name).unwrap();
        first[column].parse().unwrap()
    };
    // The initial sample, largest amplitude first: |1| > |0.2 - 0.8i| = 0.82.
    assert_eq!((value("t"), value("clusters")), (0.0, 2.0));
    assert_eq!((value("fraction_1"), value("fraction_2")), (0.375, 0.625));
    // The means of 96 and 160 equal values, turned into the mean field's frame, carry the
    // rounding of as many additions and a rotation.
    assert!((value("amplitude_1") - 1.0).abs() < 1e-13);
    assert!((value("amplitude_2") - 0.68f64.sqrt()).abs() < 1e-13);
    assert_eq!(value("walls"), 2.0);
}

#[test]
fn etdrk4_on_a_model_without_a_semilinear_split_is_refused_by_name() {
    let dir = scratch("etdrk4-refused");
    let config = "[model]\nplugin = \"stuart-landau\"\nunits = 4\n[[analysis]]\n\
                  kind = \"simulate\"\nt_end = 1.0\nmethod = \"etdrk4\"\n\
                  initial = { kind = \"random\", seed = 1 }\n";
    let output = run_text(&dir, config);
    assert!(!output.status.success());
    let message = stderr(&output);
    assert!(
        message.contains("etdrk4 cannot integrate this field") && message.contains("semilinear"),
        "{message}"
    );
}

/// A settled two-wall field (n = 256, d = 1e-3) then `relative-equilibrium` from it.
fn two_wall_config(extra: &str) -> String {
    format!(
        "[model]\nplugin = \"ginzburg-landau\"\n\
         parameters = {{ c2 = 2.0, alpha = 1.12, beta = -1.7, d_re = 1e-3 }}\n\
         options = {{ points = 256 }}\n\
         [[analysis]]\nkind = \"simulate\"\nname = \"settle\"\nt_end = 1000.0\n\
         method = \"etdrk4\"\ndt = 0.05\nsamples = 11\n\
         initial = {{ kind = \"partition\", sizes = [128, 128], values = [[1.0, 0.0], [0.3, -0.7]] }}\n\
         [[analysis]]\nkind = \"relative-equilibrium\"\nname = \"two-wall\"\n{extra}"
    )
}

#[test]
fn a_simulated_two_wall_field_is_refined_followed_and_restarts_a_simulation() {
    let dir = scratch("two-wall");
    let config = two_wall_config(
        "from = \"settle\"\neigenvalues = 4\n\
         continuation = { parameter = \"beta\", range = [-1.72, -1.68], step = 0.01 }\n",
    );
    let output = run_text(&dir, &config);
    assert!(output.status.success(), "{}", stderr(&output));
    let out = dir.join("out/two-wall");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("relative_equilibrium.json")).unwrap())
            .unwrap();
    assert!(json["residual"].as_f64().unwrap() <= 1e-10, "{json}");
    let frozen: Vec<&str> = json["frozen"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g["generator"].as_str().unwrap())
        .collect();
    assert_eq!(frozen, ["phase rotation", "translation in x"]);
    assert_eq!(json["deflated_neutral_modes"], 2);
    assert_eq!(json["unstable_among_leading"], 0);
    assert_eq!(json["leading_eigenvalues"].as_array().unwrap().len(), 4);
    assert_eq!(json["clusters"]["clusters"], 2);
    assert_eq!(json["clusters"]["walls"], 2.0);
    assert_eq!(npy_shape(&out.join("state.npy")), vec![256, 2]);
    // The branch spans the range both ways, in order of beta, stable, in one table, from
    // bound to bound exactly.
    let branch = std::fs::read_to_string(out.join("branch.csv")).unwrap();
    let header: Vec<&str> = branch.lines().next().unwrap().split(',').collect();
    assert_eq!(
        &header[..5],
        ["point", "beta", "frequency", "drift_x", "unstable"]
    );
    let betas: Vec<f64> = branch
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert!(betas.windows(2).all(|w| w[0] < w[1]), "{betas:?}");
    assert_eq!((betas[0], *betas.last().unwrap()), (-1.72, -1.68));
    assert!(betas.contains(&-1.7), "the start point once");
    let stops = &record(&out)["details"]["branch"]["stops"];
    assert_eq!(
        stops,
        &serde_json::json!(["parameter-bound", "parameter-bound"])
    );
    assert_eq!(
        npy_shape(&out.join("branch_states.npy")),
        vec![betas.len() as u64, 256, 2]
    );
    for file in [
        "branch_clusters.csv",
        "events.csv",
        "branch.png",
        "branch_diagram.csv",
        "spectrum.png",
    ] {
        assert!(out.join(file).exists(), "{file}");
    }
    // The branch's diagram redraws from its data to the run's own bytes.
    let drawn = std::fs::read(out.join("branch.png")).unwrap();
    std::fs::remove_file(out.join("branch.png")).unwrap();
    let redraw = binary().arg("plot").arg(&out).output().unwrap();
    assert!(redraw.status.success(), "{}", stderr(&redraw));
    assert!(std::fs::read(out.join("branch.png")).unwrap() == drawn);
    // state.csv starts a simulation that only rotates the field: |W| stays put.
    let restart = format!(
        "[model]\nplugin = \"ginzburg-landau\"\n\
         parameters = {{ c2 = 2.0, alpha = 1.12, beta = -1.7, d_re = 1e-3 }}\n\
         options = {{ points = 256 }}\n\
         [[analysis]]\nkind = \"simulate\"\nname = \"again\"\nt_end = 2.0\n\
         method = \"etdrk4\"\ndt = 0.01\nsamples = 2\n\
         initial = {{ kind = \"file\", path = \"{}\" }}\n",
        out.join("state.csv").display()
    );
    let output = run_text(&dir, &restart);
    assert!(output.status.success(), "{}", stderr(&output));
    let moduli = |path: &Path| -> Vec<f64> {
        std::fs::read_to_string(path)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let v: Vec<f64> = l.split(',').skip(1).map(|c| c.parse().unwrap()).collect();
                v[0].hypot(v[1])
            })
            .collect()
    };
    let (before, after) = (
        moduli(&out.join("state.csv")),
        moduli(&dir.join("out/again/final_state.csv")),
    );
    let change = before
        .iter()
        .zip(&after)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(change < 1e-7, "|W| changed by {change:e}");
}

#[test]
fn a_relative_equilibrium_start_is_checked_by_key() {
    let dir = scratch("two-wall-errors");
    for (extra, key, words) in [
        (
            "from = \"nothing\"\n",
            "analysis[1].from",
            "no `simulate` or `sweep` analysis",
        ),
        (
            "from = \"settle\"\ninitial = { kind = \"sync\" }\n",
            "analysis[1].from",
            "not both",
        ),
        ("eigenvalues = 3\n", "analysis[1]", "give `from`"),
        (
            "from = \"settle\"\ncontinuation = { parameter = \"gamma\", range = [0.0, 1.0] }\n",
            "analysis[1].continuation.parameter",
            "gamma",
        ),
        (
            "from = \"settle\"\ncontinuation = { parameter = \"beta\", range = [0.0, 1.0] }\n",
            "analysis[1].continuation.range",
            "outside the range",
        ),
    ] {
        std::fs::write(dir.join("run.toml"), two_wall_config(extra)).unwrap();
        let output = binary()
            .arg("check")
            .arg(dir.join("run.toml"))
            .output()
            .unwrap();
        assert!(!output.status.success(), "{extra}");
        let message = stderr(&output);
        assert!(
            message.contains(key) && message.contains(words),
            "{extra}: {message}"
        );
    }
}

#[test]
fn snapshots_draw_the_samples_nearest_the_chosen_times_and_are_checked() {
    let dir = scratch("snapshots");
    let run = |snapshots: &str| {
        run_text(
            &dir,
            &format!(
                "{FIELD_MODEL}options = {{ points = 64 }}\n[[analysis]]\nkind = \"simulate\"\n\
                 name = \"run\"\nt_end = 2.0\nmethod = \"etdrk4\"\ndt = 0.05\nsamples = 5\n\
                 snapshots = {snapshots}\ninitial = {{ kind = \"random\", seed = 3 }}\n"
            ),
        )
    };
    let output = run("[0.0, 0.6, 2.0]");
    assert!(output.status.success(), "{}", stderr(&output));
    let files = record(&dir.join("out/run"))["files"].clone();
    assert!(
        files
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f == "snapshots.png"),
        "{files}"
    );
    assert!(dir.join("out/run/snapshots.png").metadata().unwrap().len() > 1000);
    for (snapshots, key, words) in [
        (
            "[0.5, 3.0]",
            "analysis[0].snapshots[1]",
            "[t_start, t_end] = [0, 2]",
        ),
        ("[]", "analysis[0].snapshots", "1 to 12 times"),
    ] {
        let output = run(snapshots);
        assert!(!output.status.success(), "{snapshots}");
        let message = stderr(&output);
        assert!(
            message.contains(key) && message.contains(words),
            "{message}"
        );
    }
}

const SIXTEEN: &str = "[model]\nplugin = \"stuart-landau\"\nunits = 16\n\
    parameters = { c2 = 2.0, alpha = 1.12 }\n";

/// A short sweep across sync's loss of stability near beta = -2.70.
fn short_sweep(name: &str, extra: &str) -> String {
    format!(
        "[[analysis]]\nkind = \"sweep\"\nname = \"{name}\"\nparameter = \"beta\"\n\
         range = [-2.76, -2.6]\nstep = 0.02\nsettle = 300\n{extra}"
    )
}

fn table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

#[test]
fn a_sweep_writes_its_tables_and_a_later_sweep_starts_from_its_final_state() {
    let dir = scratch("sweep");
    let config = format!(
        "{SIXTEEN}{}{}",
        short_sweep("first", "initial = { kind = \"sync\" }\n"),
        short_sweep("back", "direction = \"down\"\nfrom = \"first\"\n"),
    );
    let output = run_text(&dir, &config);
    assert!(output.status.success(), "{}", stderr(&output));
    let first = dir.join("out/first");
    let (header, rows) = table(&first.join("sweep.csv"));
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(rows.len(), 9);
    assert_eq!(&header[..4], ["direction", "step", "beta", "partition"]);
    let betas: Vec<f64> = rows.iter().map(|r| r[2].parse().unwrap()).collect();
    assert_eq!(betas[0], -2.76);
    assert_eq!(betas[8], -2.6);
    assert_eq!(betas[3], -2.7);
    assert_eq!(betas[2], -2.72);
    // Sync while it is stable (its transverse exponent is -0.0030 at -2.72 and +0.0037 at
    // -2.70), then a two-cluster state; which one, the noise decides.
    for row in &rows[..3] {
        assert_eq!(row[column("partition")], "16");
        assert_eq!(row[column("unstable")], "0", "{row:?}");
    }
    assert_eq!(rows[3][column("unstable")], "15", "{:?}", rows[3]);
    let last = &rows[8][column("partition")];
    assert!(last == "15-1" || last == "14-2", "{last}");
    for row in &rows {
        let order: f64 = row[column("order_parameter")].parse().unwrap();
        assert!(order > 0.5 && order <= 1.0 + 1e-12, "{row:?}");
    }
    let (transition_header, transitions) = table(&first.join("transitions.csv"));
    assert_eq!(
        transition_header,
        [
            "direction",
            "step",
            "beta",
            "before",
            "after",
            "left",
            "left_unstable",
            "left_leading"
        ]
    );
    assert_eq!(transitions.len(), 1, "{transitions:?}");
    assert_eq!(transitions[0][3], "16");
    assert_eq!(&transitions[0][4], last);
    assert_eq!(transitions[0][5..7], ["unstable", "15"]);
    // The refined states: sync's single cluster at first, two clusters at the end.
    let (refined_header, refined) = table(&first.join("refined.csv"));
    assert_eq!(
        refined_header[3..6],
        ["partition", "frequency", "Re W (cluster 1)"]
    );
    assert_eq!(refined.len(), 9);
    assert_eq!(refined[0][3], "16");
    // Sync rotates on the unit circle: |W| = 1, at the simulated phase.
    let (re, im): (f64, f64) = (
        refined[0][5].parse().unwrap(),
        refined[0][6].parse().unwrap(),
    );
    assert!((re.hypot(im) - 1.0).abs() < 1e-9, "{re} {im}");
    assert_eq!(refined[0][7], "");
    assert_eq!(&refined[8][3], last);
    assert_ne!(refined[8][7], "");
    let record = record(&first);
    assert_eq!(record["details"]["finished"], 9);
    assert_eq!(record["seed"], 0);
    assert!(first.join("sweep.png").exists());
    // Going back down from the state it was left in: two-cluster states persist below
    // where sync lost stability (the paper's hysteresis), so the down sweep starts on it.
    let (_, back) = table(&dir.join("out/back/sweep.csv"));
    assert_eq!(back[0][0], "down");
    assert_eq!(&back[0][3], last);
    assert_eq!(&back[8][3], last);
}

#[test]
fn sweep_copies_across_a_parameter_start_on_a_solved_cluster_state() {
    let dir = scratch("sweep-across");
    let config = format!(
        "{SIXTEEN}[output]\nplots = false\n[[analysis]]\nkind = \"sweep\"\nname = \"copies\"\n\
         parameter = \"beta\"\nrange = [-1.6, -1.5]\nstep = 0.05\nsettle = 100\n\
         start = {{ state = \"balanced\" }}\n\
         across = {{ parameter = \"alpha\", values = [1.1, 1.12] }}\n"
    );
    let output = run_text(&dir, &config);
    assert!(output.status.success(), "{}", stderr(&output));
    let out = dir.join("out/copies");
    let (header, rows) = table(&out.join("sweep.csv"));
    assert_eq!(
        &header[..5],
        ["alpha", "direction", "step", "beta", "partition"]
    );
    assert_eq!(rows.len(), 6);
    let alphas: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(alphas, ["1.1", "1.1", "1.1", "1.12", "1.12", "1.12"]);
    // The balanced state is stable on this cut (Fig. 4(b)): every copy stays on it.
    for row in &rows {
        assert_eq!(row[4], "8-8", "{row:?}");
    }
    assert!(out.join("final_state_0.csv").exists() && out.join("final_state_1.csv").exists());
    assert!(!out.join("final_state.csv").exists());
    let record = record(&out);
    assert_eq!(record["details"]["finished"], 6);
}

#[test]
fn a_sweep_config_is_checked_by_key() {
    let dir = scratch("sweep-errors");
    let field = "[model]\nplugin = \"ginzburg-landau\"\n";
    for (model, extra, key, words) in [
        (SIXTEEN, "parameter = \"gamma\"\nrange = [0.0, 1.0]\n", "parameter", "gamma"),
        (SIXTEEN, "range = [0.0, 1.0]\n", "parameter", "missing"),
        (SIXTEEN, "parameter = \"beta\"\n", "range", "missing"),
        (SIXTEEN, "parameter = \"beta\"\nrange = [1.0, 0.0]\n", "range", "smaller first"),
        (SIXTEEN, "parameter = \"beta\"\nrange = [0.0, 1.0]\ndirection = \"sideways\"\n", "direction", "up-down"),
        (SIXTEEN, "parameter = \"beta\"\nrange = [0.0, 1.0]\nmode = \"quick\"\n", "mode", "adaptive"),
        (SIXTEEN, "parameter = \"beta\"\nrange = [0.0, 1.0]\ncap = 10.0\n", "cap", "adaptive"),
        (SIXTEEN, "parameter = \"beta\"\nrange = [0.0, 1.0]\nmode = \"adaptive\"\nearly_stop = true\n", "early_stop", "fixed mode"),
        (SIXTEEN, "parameter = \"beta\"\nrange = [0.0, 1.0]\nnoise = -1.0\n", "noise", ">= 0"),
        (SIXTEEN, "parameter = \"beta\"\nrange = [0.0, 1e7]\n", "step", "larger step"),
        (SIXTEEN, "parameter = \"beta\"\nrange = [0.0, 1.0]\nearly_stop = true\nstationary = { window = 400.0 }\n", "stationary.window", "half"),
        (SIXTEEN, "path = { parameters = [\"alpha\", \"beta\"], vertices = [[1.0, -2.0]] }\n", "path.vertices", "2 vertices"),
        (SIXTEEN, "path = { parameters = [\"alpha\", \"beta\"], vertices = [[1.0, -2.0], [1.0, -2.0]] }\n", "path.vertices[1]", "repeats"),
        (SIXTEEN, "path = { parameters = [\"alpha\", \"beta\"], vertices = [[1.0, -2.0], [1.1, -2.0]] }\ndirection = \"up\"\n", "direction", "forward-back"),
        (field, "parameter = \"beta\"\nrange = [-2.0, -1.0]\nmode = \"adaptive\"\n", "mode", "does not permute"),
        (SIXTEEN, "parameter = \"beta\"\nrange = [0.0, 1.0]\nacross = { parameter = \"beta\", values = [1.0] }\n", "across.parameter", "moved along the path"),
        (SIXTEEN, "parameter = \"beta\"\nrange = [0.0, 1.0]\nacross = { parameter = \"alpha\", values = [] }\n", "across.values", "at least one"),
        (SIXTEEN, "parameter = \"beta\"\nrange = [0.0, 1.0]\nacross = { parameter = \"gamma\", values = [1.0] }\n", "across.parameter", "gamma"),
        (SIXTEEN, "parameter = \"beta\"\nrange = [0.0, 1.0]\nstart = { state = \"sync\" }\n", "initial", "not both"),
    ] {
        let config = format!(
            "{model}[[analysis]]\nkind = \"sweep\"\nstep = 0.1\nsettle = 600\n\
             initial = {{ kind = \"sync\" }}\n{extra}"
        );
        std::fs::write(dir.join("run.toml"), config).unwrap();
        let output = binary()
            .arg("check")
            .arg(dir.join("run.toml"))
            .output()
            .unwrap();
        assert!(!output.status.success(), "{extra}");
        let message = stderr(&output);
        assert!(
            message.contains(&format!("analysis[0].{key}")) && message.contains(words),
            "{extra}: {message}"
        );
    }
}

#[cfg(unix)]
#[test]
fn an_interrupted_sweep_keeps_the_points_it_finished() {
    let dir = scratch("interrupt-sweep");
    let file = dir.join("long.toml");
    std::fs::write(
        &file,
        format!(
            "{SIXTEEN}[output]\nplots = false\n[[analysis]]\nkind = \"sweep\"\nname = \"long\"\n\
             parameter = \"beta\"\nrange = [-3.0, -0.8]\nstep = 0.001\nsettle = 600\n\
             direction = \"up-down\"\ninitial = {{ kind = \"sync\" }}\n"
        ),
    )
    .unwrap();
    // SIGTERM (what a batch system sends at the end of a job's time) is handled like Ctrl-C.
    let output = signalled_run(&dir, &file, 1500, "TERM");
    assert_eq!(output.status.code(), Some(130), "{}", stderr(&output));
    let out = dir.join("long");
    let record = record(&out);
    assert_eq!(record["status"], "interrupted");
    let finished = record["details"]["finished"].as_u64().unwrap() as usize;
    assert!(finished > 0 && finished < 4402, "{finished}");
    let (_, rows) = table(&out.join("sweep.csv"));
    assert_eq!(rows.len(), finished);
    // Whole rows of the first points, in order.
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[1], k.to_string());
        let beta: f64 = row[2].parse().unwrap();
        assert!((beta - (-3.0 + 0.001 * k as f64)).abs() < 1e-12, "{row:?}");
    }
    assert!(out.join("final_state.csv").exists());
}

/// A noisy adaptive sweep in two copies (their points interleave in the checkpoint), killed
/// and resumed: every table and final state as an uninterrupted run writes them, so the noise
/// stream and the adaptive mode's refined states are replayed, not drawn or found anew.
#[cfg(unix)]
#[test]
fn a_killed_and_an_interrupted_sweep_resume_to_the_tables_of_an_uninterrupted_run() {
    let dir = scratch("resume-sweep");
    let file = dir.join("adaptive.toml");
    std::fs::write(
        &file,
        format!(
            "{SIXTEEN}[output]\nplots = false\n[[analysis]]\nkind = \"sweep\"\nname = \"adaptive\"\n\
             parameter = \"beta\"\nrange = [-3.0, -0.8]\nstep = 0.025\ndirection = \"up-down\"\n\
             settle = 300\nmode = \"adaptive\"\nnoise = 1e-5\nseed = 3\n\
             across = {{ parameter = \"alpha\", values = [1.1, 1.12] }}\n\
             initial = {{ kind = \"sync\" }}\n"
        ),
    )
    .unwrap();
    let tables = [
        "sweep.csv",
        "transitions.csv",
        "refined.csv",
        "final_state_0.csv",
        "final_state_1.csv",
    ];
    let (out, first_part, last, status) =
        killed_and_resumed(&dir, &file, "adaptive", &tables, 300..1300);
    let (_, rows) = table(&out.join("adaptive/sweep.csv"));
    assert_eq!(rows.len(), 2 * 2 * 89);
    assert!(rows.iter().any(|r| r[13] == "stationary"));
    if status.code() == Some(130) {
        let done = first_part["details"]["finished"].as_u64().unwrap();
        assert!(done > 0 && done < 356, "{done}");
        assert_eq!(last["details"]["points_resumed"].as_u64().unwrap(), done);
    }
    // No checkpoint and no leftover of the killed run stays behind.
    let mut expected = vec!["parameters.csv", "record.json"];
    expected.extend(tables);
    expected.sort();
    assert_eq!(entries(&out.join("adaptive")), expected);
    assert_eq!(entries(&out), ["adaptive"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_exponents_example_splits_the_spectrum_and_bad_keys_are_located() {
    let dir = scratch("exponents");
    let output = binary()
        .args(["run", "--quiet", "--out"])
        .arg(&dir)
        .arg(repository(
            "examples/exponents_two_cluster_oscillation.toml",
        ))
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let out = dir.join("two-cluster-oscillation");
    let result: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("exponents.json")).unwrap()).unwrap();
    let exponents: Vec<f64> = result["exponents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(exponents.len(), 8);
    assert!(exponents.windows(2).all(|w| w[0] >= w[1]), "{exponents:?}");
    // Each cluster's integrity exponents are among the ensemble's.
    let integrity = result["integrity"].as_array().unwrap();
    assert_eq!(integrity.len(), 2);
    for cluster in integrity {
        assert_eq!(cluster["multiplicity"], 1);
        for e in cluster["exponents"].as_array().unwrap() {
            let e = e.as_f64().unwrap();
            assert!(exponents.iter().any(|x| (x - e).abs() < 1e-6), "{e}");
        }
    }
    let (header, rows) = table(&out.join("exponents.csv"));
    assert_eq!(header[..2], ["t", "lambda_1"]);
    assert_eq!(header.len(), 1 + 8 + 4);
    assert_eq!(rows.last().unwrap()[0].parse::<f64>().unwrap(), 2500.0);
    assert!(out.join("exponents.png").exists());

    for (extra, key, words) in [
        (
            "count = 9\ninitial = { kind = \"sync\" }\n",
            "count",
            "only 8",
        ),
        (
            "integrity = true\ninitial = { kind = \"sync\" }\n",
            "integrity",
            "cluster state",
        ),
        (
            "batches = 1\ninitial = { kind = \"sync\" }\n",
            "batches",
            "at least 2",
        ),
        (
            "duration = 5\ninitial = { kind = \"sync\" }\n",
            "duration",
            "one interval per batch",
        ),
        (
            "initial = { kind = \"sync\" }\nstart = { state = \"sync\" }\n",
            "initial",
            "not both",
        ),
        (
            "transient = -1\ninitial = { kind = \"sync\" }\n",
            "transient",
            ">= 0",
        ),
    ] {
        let config = format!(
            "[model]\nplugin = \"stuart-landau\"\nunits = 4\n[[analysis]]\nkind = \"exponents\"\n{extra}"
        );
        std::fs::write(dir.join("bad.toml"), config).unwrap();
        let output = binary()
            .arg("check")
            .arg(dir.join("bad.toml"))
            .output()
            .unwrap();
        assert!(!output.status.success(), "{extra}");
        let message = stderr(&output);
        assert!(
            message.contains(&format!("analysis[0].{key}")) && message.contains(words),
            "{extra}: {message}"
        );
    }
}

/// The stability windows of every two-cluster state of 16 to 2000 units (1003 distinct
/// fractions), killed and resumed: the table an uninterrupted run writes; an interrupted run's
/// table holds the states whose fraction was finished, and the last run takes every fraction
/// the interrupted one finished from its checkpoint.
#[cfg(unix)]
#[test]
fn killed_and_interrupted_windows_resume_to_the_table_of_an_uninterrupted_run() {
    let dir = scratch("resume-windows");
    let file = dir.join("windows.toml");
    std::fs::write(
        &file,
        format!(
            "{SIXTEEN}[output]\nplots = false\n[[analysis]]\nkind = \"windows\"\n\
             name = \"growing\"\nparameter = \"beta\"\nrange = [-5.0, -0.8]\n\
             ensembles = [16, 100, 1000, 2000]\n"
        ),
    )
    .unwrap();
    let (out, first_part, last, status) =
        killed_and_resumed(&dir, &file, "growing", &["windows.csv"], 300..1500);
    let branches = last["details"]["branches"].as_u64().unwrap();
    assert_eq!(
        last["details"]["branches_completed"].as_u64(),
        Some(branches)
    );
    if status.code() == Some(130) {
        assert_eq!(first_part["status"], "interrupted");
        let done = first_part["details"]["branches_completed"]
            .as_u64()
            .unwrap();
        assert!(done > 0 && done < branches, "{done} of {branches}");
        assert_eq!(last["details"]["branches_resumed"].as_u64().unwrap(), done);
    }
    assert_eq!(entries(&out), ["growing"]);
    assert_eq!(
        entries(&out.join("growing")),
        ["parameters.csv", "record.json", "windows.csv"]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(unix)]
#[test]
fn a_killed_and_an_interrupted_atlas_resume_to_the_tables_of_an_uninterrupted_run() {
    // 64 oscillators with their three-cluster branches: 3846 branches in about 3.5 s here.
    let dir = scratch("resume-atlas");
    let file = dir.join("atlas.toml");
    std::fs::write(
        &file,
        "[model]\nplugin = \"stuart-landau\"\nunits = 64\n\
         parameters = { c2 = 2.0, alpha = 1.12 }\n[output]\nplots = false\n\
         [[analysis]]\nkind = \"atlas\"\nname = \"tree\"\nparameter = \"beta\"\n\
         range = [-4.0, -0.8]\nclusters = 3\n",
    )
    .unwrap();
    let (out, first_part, last, status) = killed_and_resumed(
        &dir,
        &file,
        "tree",
        &["branches.csv", "special_points.csv"],
        300..1500,
    );
    let branches = last["details"]["branches"].as_array().unwrap().len();
    if status.code() == Some(130) {
        assert_eq!(first_part["status"], "interrupted");
        // The interrupted run's branches: the finished ones, then those the interrupt ended
        // (none, when it came while the killed run's branches were being taken over, before
        // a branch was under way: seen once, 1676 of 1676 finished).
        let found = first_part["details"]["branches"].as_array().unwrap();
        let finished = found.iter().filter(|b| b["stop"] != "interrupted").count();
        assert!(
            finished > 1 && finished <= found.len() && found.len() < branches,
            "finished {finished}, found {}, branches {branches}",
            found.len()
        );
        // Starts with no branch are resumed too, so at least the finished branches are.
        let resumed = last["details"]["branches_resumed"].as_u64().unwrap() as usize;
        assert!(resumed >= finished, "{resumed} resumed of {finished}");
    }
    assert!(last["details"]["branches"]
        .as_array()
        .unwrap()
        .iter()
        .all(|b| b["stop"] != "interrupted"));
    assert_eq!(entries(&out), ["tree"]);
    assert_eq!(
        entries(&out.join("tree")),
        [
            "branches.csv",
            "parameters.csv",
            "record.json",
            "special_points.csv"
        ]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_atlas_over_its_memory_limit_fails_with_the_branches_it_found() {
    // The 16-oscillator tree with three clusters holds 4267 points; 1 MB holds 3205.
    let dir = scratch("atlas-limit");
    let config = format!(
        "{SIXTEEN}[limits]\nmemory_gb = 0.001\n[output]\nplots = false\n[[analysis]]\n\
         kind = \"atlas\"\nname = \"tree\"\nparameter = \"beta\"\nrange = [-4.0, -0.8]\n\
         clusters = 3\n"
    );
    let output = run_text(&dir, &config);
    assert_eq!(output.status.code(), Some(1));
    let message = stderr(&output);
    assert!(
        message.contains("over the 3205 that `[limits] memory_gb` = 1.0 MB allows"),
        "{message}"
    );
    let record = record(&dir.join("out/tree"));
    assert_eq!(record["status"], "failed");
    let (_, rows) = table(&dir.join("out/tree/branches.csv"));
    assert!(
        rows.len() >= 3205 && rows.len() < 4267,
        "{} rows",
        rows.len()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(unix)]
#[test]
fn an_interrupted_continuation_keeps_its_branch_and_says_so() {
    let dir = scratch("interrupt-continuation");
    let file = dir.join("slow.toml");
    std::fs::write(
        &file,
        format!(
            "{SIXTEEN}[output]\nplots = false\n[[analysis]]\nkind = \"continuation\"\n\
             name = \"slow\"\nparameter = \"beta\"\nrange = [-4.0, 4.0]\n\
             start = {{ state = \"sync\" }}\nstep = 1e-6\nmax_step = 1e-6\n\
             max_points = 1000000\n"
        ),
    )
    .unwrap();
    let output = signalled_run(&dir.join("out"), &file, 700, "INT");
    assert_eq!(output.status.code(), Some(130), "{}", stderr(&output));
    let record = record(&dir.join("out/slow"));
    assert_eq!(record["status"], "interrupted");
    let stops: Vec<&str> = record["details"]["branches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["stop"].as_str().unwrap())
        .collect();
    assert_eq!(stops[0], "interrupted");
    let (_, rows) = table(&dir.join("out/slow/branches.csv"));
    assert!(rows.len() > 10, "{} rows", rows.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn stability_windows_are_shared_by_equal_fractions_and_match_the_atlas_cut() {
    let dir = scratch("windows");
    let config = format!(
        "{SIXTEEN}[[analysis]]\nkind = \"windows\"\nparameter = \"beta\"\nrange = [-5.0, -0.8]\n\
         ensembles = [16, 100]\ncurves = [\"sync-transverse\"]\n"
    );
    let output = run_text(&dir, &config);
    assert!(output.status.success(), "{}", stderr(&output));
    let out = dir.join("out/windows");
    let (header, rows) = table(&out.join("windows.csv"));
    assert_eq!(
        header,
        [
            "units",
            "x",
            "eps",
            "partition",
            "window",
            "low",
            "high",
            "low_kind",
            "high_kind"
        ]
    );
    let windows = |n: &str, x: &str| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r[0] == n && r[1] == x)
            .map(|r| (r[5].parse().unwrap(), r[6].parse().unwrap()))
            .collect()
    };
    // 15-1: from its lower saddle node to its T point, and from a T point to its upper
    // saddle node (Fig. 6: -3.74429 and -0.99731).
    let single = windows("16", "1");
    assert_eq!(single.len(), 2, "{single:?}");
    assert!((single[0].0 + 3.744288).abs() < 1e-5 && (single[1].1 + 0.997310).abs() < 1e-5);
    // The balanced states of 16 and 100 units are one fraction, 1/2; 12-4 and 75-25 too.
    assert_eq!(windows("16", "8"), windows("100", "50"));
    assert_eq!(windows("16", "4"), windows("100", "25"));
    assert_eq!(windows("16", "8").len(), 1);
    assert_eq!(
        rows.iter()
            .filter(|r| r[0] == "100")
            .map(|r| &r[1])
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        50
    );
    let record = record(&out);
    // 50 fractions of 100 units and 8 of 16, of which 1/4 and 1/2 are shared: 56 branches.
    assert_eq!(record["details"]["branches"], 56);
    let zeros = record["details"]["zeros"].as_array().unwrap();
    assert_eq!(zeros.len(), 2, "{zeros:?}");
    assert!(out.join("windows.png").exists());
}

/// The anti-phase branch of two oscillators (c2 = 0, beta = 0.4) in alpha: switching at its
/// first pitchfork follows the asymmetric branch to the synchronized state's transverse point,
/// alpha = -1 + sqrt(1 - beta^2) (Eq. (6) at c2 = 0); a stop on Re W and one after the first
/// branch point end the branch where they say; bad stops are named.
#[test]
fn continuation_switches_at_branch_points_and_stops_where_asked() {
    let dir = scratch("switching");
    let model = "[model]\nplugin = \"stuart-landau\"\nunits = 2\nparameters = { c2 = 0.0 }\n";
    let analysis = |extra: &str| {
        format!(
            "{model}[[analysis]]\nkind = \"continuation\"\nname = \"anti\"\n\
             parameters = {{ beta = 0.4, alpha = 0.0 }}\nparameter = \"alpha\"\n\
             range = [-1.0, 0.99]\nstart = {{ state = \"anti-phase\" }}\n{extra}"
        )
    };
    let output = run_text(&dir, &analysis("switch_depth = 1\n"));
    assert!(output.status.success(), "{}", stderr(&output));
    let out = dir.join("out/anti");
    let details = &record(&out)["details"];
    assert_eq!(details["derivative"], "mean-field");
    let branches = details["branches"].as_array().unwrap();
    let born: Vec<_> = branches
        .iter()
        .filter(|b| !b["born_at"].is_null())
        .collect();
    assert!(born.len() >= 2, "{branches:?}");
    let transverse = -1.0 + (1.0f64 - 0.16).sqrt();
    let special = std::fs::read_to_string(out.join("special_points.csv")).unwrap();
    let junctions: Vec<f64> = special
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(2) == Some("BP"))
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .filter(|alpha: &f64| *alpha < 0.0)
        .collect();
    assert_eq!(junctions.len(), 2, "both halves reach sync:\n{special}");
    for alpha in junctions {
        assert!((alpha - transverse).abs() < 1e-9, "{alpha} vs {transverse}");
    }

    let output = run_text(
        &dir,
        &analysis("direction = \"up\"\nstop_at = [{ coordinate = \"Re W\", value = 0.8 }]\n"),
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let stop = &record(&out)["details"]["branches"][0]["stop"];
    assert_eq!(stop["coordinate-value"]["value"], 0.8, "{stop}");
    let rows = std::fs::read_to_string(out.join("branches.csv")).unwrap();
    let last: Vec<&str> = rows.lines().last().unwrap().split(',').collect();
    let re_w: f64 = last[9].parse().unwrap();
    assert!((re_w - 0.8).abs() < 1e-9, "{last:?}");

    let output = run_text(
        &dir,
        &analysis("direction = \"up\"\nstop_after = { BP = 1 }\n"),
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let details = &record(&out)["details"];
    assert_eq!(
        details["branches"][0]["stop"]["special-point-count"]["count"],
        1
    );
    assert_eq!(details["branches"][0]["special_points"], 1);

    for (extra, message) in [
        (
            "stop_at = [{ coordinate = \"Q\", value = 1.0 }]\n",
            "`analysis[0].stop_at[0].coordinate` = \"Q\": the model's components are Re W, Im W",
        ),
        (
            "stop_at = [{ coordinate = \"Re W (cluster 3)\", value = 1.0 }]\n",
            "the start state has clusters 1 to 2",
        ),
        (
            "stop_after = { XP = 1 }\n",
            "`analysis[0].stop_after.XP` = 1: special points are LP, BP, HB or T",
        ),
        (
            "switch_depth = 99\n",
            "`analysis[0].switch_depth` = 99: at most 8 switches",
        ),
    ] {
        let output = run_text(&dir, &analysis(extra));
        assert!(!output.status.success());
        assert!(stderr(&output).contains(message), "{}", stderr(&output));
    }
}

/// The two-oscillator anti-phase branch (c2 = 0, beta = 0.4) saved by one run restarts in
/// another from its first branch point: the branches born there run into sync at its
/// transverse point alpha = -1 + sqrt(1 - beta^2), and the anti-phase branch comes back.
#[test]
fn a_saved_branch_point_of_the_anti_phase_branch_restarts_a_continuation() {
    let dir = scratch("restart-anti-phase");
    let model = "[model]\nplugin = \"stuart-landau\"\nunits = 2\nparameters = { c2 = 0.0 }\n";
    let analysis = |name: &str, start: &str| {
        format!(
            "{model}[[analysis]]\nkind = \"continuation\"\nname = \"{name}\"\n\
             parameters = {{ beta = 0.4, alpha = 0.0 }}\nparameter = \"alpha\"\n\
             range = [-1.0, 0.99]\nstart = {start}\n"
        )
    };
    let output = run_text(&dir, &analysis("anti", "{ state = \"anti-phase\" }"));
    assert!(output.status.success(), "{}", stderr(&output));
    let saved = std::fs::read_to_string(dir.join("out/anti/special_points.csv")).unwrap();
    let first: Vec<&str> = saved.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first[2], "BP", "{saved}");
    let output = run_text(
        &dir,
        &analysis(
            "restart",
            "{ from = \"out/anti/special_points.csv\", row = 1 }",
        ),
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let out = dir.join("out/restart");
    let stops: Vec<String> = record(&out)["details"]["branches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["stop"].as_str().unwrap_or("other").to_string())
        .collect();
    assert_eq!(stops.len(), 4, "{stops:?}");
    assert_eq!(
        stops.iter().filter(|s| *s == "clusters-merged").count(),
        2,
        "{stops:?}"
    );
    let transverse = -1.0 + (1.0f64 - 0.16).sqrt();
    let special = std::fs::read_to_string(out.join("special_points.csv")).unwrap();
    let junctions: Vec<f64> = special
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .filter(|alpha: &f64| *alpha < 0.0)
        .collect();
    assert_eq!(junctions.len(), 2, "{special}");
    for alpha in junctions {
        assert!((alpha - transverse).abs() < 1e-9, "{alpha} vs {transverse}");
    }

    // By label (AUTO's IRS): the table has two BP rows, so `label` alone is ambiguous, a
    // label it lacks is named with the ones it has, and label with row is row 1 again.
    for (start, message) in [
        ("label = \"BP\"", "`analysis[0].start.label` = \"BP\": "),
        ("label = \"HB\"", "has no row of kind `HB` (its kinds: BP)"),
        (
            "label = \"BP\", row = 3",
            "has rows 1 to 2 under its header, not row 3",
        ),
    ] {
        let config = analysis(
            "by-label",
            &format!("{{ from = \"out/anti/special_points.csv\", {start} }}"),
        );
        let output = run_text(&dir, &config);
        assert!(!output.status.success(), "{start}");
        assert!(
            stderr(&output).contains(message),
            "{start}: {}",
            stderr(&output)
        );
    }
    let output = run_text(
        &dir,
        &analysis(
            "by-label",
            "{ from = \"out/anti/special_points.csv\", label = \"BP\" }",
        ),
    );
    assert!(
        stderr(&output).contains("2 rows of kind `BP` (rows 1, 2): give `row` as well"),
        "{}",
        stderr(&output)
    );
    let output = run_text(
        &dir,
        &analysis(
            "by-label",
            "{ from = \"out/anti/special_points.csv\", label = \"BP\", row = 1 }",
        ),
    );
    assert!(output.status.success(), "{}", stderr(&output));
    for file in ["special_points.csv", "branches.csv"] {
        assert_eq!(
            std::fs::read(dir.join("out/by-label").join(file)).unwrap(),
            std::fs::read(out.join(file)).unwrap(),
            "{file}"
        );
    }
}

/// `[analysis.orbits]` follows the periodic orbits born at the Hopf point of the balanced
/// branch (paper Fig. 3c): the first orbit's period is 2 pi / omega of the Hopf point in
/// `special_points.csv`, the profiles in `orbits.npy` have one row per orbit in `orbits.csv`,
/// and a bad mesh is refused at its key.
#[test]
fn a_continuation_follows_the_periodic_orbits_born_at_its_hopf_point() {
    let dir = scratch("orbits");
    let config = |orbits: &str| {
        format!(
            "[model]\nplugin = \"stuart-landau\"\nunits = 2\n\
             parameters = {{ c2 = 1.0, alpha = -0.25, beta = 2.0 }}\n\
             [[analysis]]\nkind = \"continuation\"\nname = \"orbits\"\nparameter = \"beta\"\n\
             range = [1.0, 2.4]\nstart = {{ state = \"balanced\" }}\ndirection = \"down\"\n\
             [analysis.orbits]\n{orbits}\n"
        )
    };
    // amplitude 1e-4: the first orbit lies ~1e-8 below the Hopf point in beta, where
    // dT / dbeta is about -14, so its period is the onset period to ~1e-7
    let output = run_text(
        &dir,
        &config("intervals = 20\nmax_points = 30\namplitude = 1e-4"),
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let out = dir.join("out/orbits");
    let special = std::fs::read_to_string(out.join("special_points.csv")).unwrap();
    let hopf: Vec<&str> = special
        .lines()
        .find(|l| l.split(',').nth(2) == Some("HB"))
        .expect("a Hopf point")
        .split(',')
        .collect();
    let (beta_hopf, frequency): (f64, f64) = (hopf[3].parse().unwrap(), hopf[6].parse().unwrap());
    let orbits = std::fs::read_to_string(out.join("orbits.csv")).unwrap();
    let rows: Vec<Vec<f64>> = orbits
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 30);
    let (beta, period) = (rows[0][4], rows[0][5]);
    assert!(
        (beta - beta_hopf).abs() < 1e-5,
        "first orbit at {beta}, HB at {beta_hopf}"
    );
    let onset = 2.0 * std::f64::consts::PI / frequency;
    assert!((period - onset).abs() < 1e-5, "period {period} vs {onset}");
    assert!(
        orbits.lines().nth(1).unwrap().starts_with("0,HB,1-1,0,"),
        "{orbits}"
    );
    assert!(rows.iter().all(|r| r[7] == 1.0), "the orbits are stable");
    assert!(rows.last().unwrap()[4] < beta_hopf - 0.01);
    assert_eq!(npy_shape(&out.join("orbits.npy")), [30, 80, 4]);
    assert_eq!(npy_shape(&out.join("orbit_times.npy")), [30, 80]);
    let details = &record(&out)["details"]["orbits"]["branches"][0];
    assert_eq!(details["stop"], "point-limit", "{details}");
    let too_deep = run_text(&dir, &config("doublings = 9"));
    assert!(
        stderr(&too_deep).contains("`analysis[0].orbits.doublings` = 9: at most 4 doublings"),
        "{}",
        stderr(&too_deep)
    );
    let too_fine = run_text(&dir, &config("intervals = 100\ndoublings = 3"));
    assert!(
        stderr(&too_fine).contains(
            "`analysis[0].orbits.doublings` = 3: the orbits after 3 doublings would have 3200 nodes"
        ),
        "{}",
        stderr(&too_fine)
    );
    let bad = run_text(&dir, &config("degree = 9"));
    assert!(!bad.status.success());
    assert!(
        stderr(&bad)
            .contains("`analysis[0].orbits.degree` = 9: the collocation degree must be 1 to 7"),
        "{}",
        stderr(&bad)
    );
}

/// At alpha = -1 the integrity exponents of the synchronized pair cross the imaginary axis as a
/// complex pair (an oscillatory transverse point: alpha + 1 changes sign with Eq. (6) positive):
/// an equivariant Hopf bifurcation, whose orbits live in the 1-1 partition with the two
/// oscillators half a period apart (the same range in every coordinate, never equal). The
/// first orbit's period is 2 pi over the crossing frequency.
#[test]
fn orbits_born_at_an_oscillatory_transverse_point_split_the_synchronized_pair() {
    let dir = scratch("orbits-transverse");
    let output = run_text(
        &dir,
        "[model]\nplugin = \"stuart-landau\"\nunits = 2\n\
         parameters = { c2 = 2.0, alpha = -0.5, beta = 0.8 }\n\
         [[analysis]]\nkind = \"continuation\"\nname = \"sync\"\nparameter = \"alpha\"\n\
         range = [-1.5, -0.5]\nstart = { state = \"sync\" }\ndirection = \"down\"\n\
         [analysis.orbits]\nintervals = 20\nmax_points = 40\namplitude = 1e-4\n",
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let out = dir.join("out/sync");
    let special = std::fs::read_to_string(out.join("special_points.csv")).unwrap();
    let transverse: Vec<f64> = special
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap_or(f64::NAN))
        .collect();
    assert!((transverse[3] + 1.0).abs() < 1e-9, "{special}");
    let frequency = transverse[6];
    let orbits = std::fs::read_to_string(out.join("orbits.csv")).unwrap();
    let lines: Vec<&str> = orbits.lines().skip(1).collect();
    assert_eq!(lines.len(), 40);
    assert!(lines.iter().all(|l| l.starts_with("0,T,1-1,")), "{orbits}");
    let rows: Vec<Vec<f64>> = lines
        .iter()
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let onset = 2.0 * std::f64::consts::PI / frequency;
    assert!(
        (rows[0][5] - onset).abs() < 1e-6,
        "{} vs {onset}",
        rows[0][5]
    );
    let last = rows.last().unwrap();
    assert!(
        last[4] < -1.1 && last[7] == 1.0,
        "stable orbits below alpha = -1: {last:?}"
    );
    // columns 13.. are max/min of Re W, Im W of cluster 1, then of cluster 2
    for c in 0..4 {
        assert!((last[13 + c] - last[17 + c]).abs() < 1e-8, "{last:?}");
    }
    let (shape, profiles) = {
        let bytes = std::fs::read(out.join("orbits.npy")).unwrap();
        let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
        let shape = npy.shape().to_vec();
        (shape, npy.into_vec::<f64>().unwrap())
    };
    assert_eq!(shape, [40, 80, 4]);
    let first_node = &profiles[39 * 80 * 4..39 * 80 * 4 + 4];
    assert!(
        (first_node[0] - first_node[2]).abs() + (first_node[1] - first_node[3]).abs() > 0.1,
        "the two oscillators differ: {first_node:?}"
    );
    // An atlas over the same range (sync continued up from alpha = -1.5) starts the same orbits
    let atlas = run_text(
        &dir,
        "[model]\nplugin = \"stuart-landau\"\nunits = 2\n\
         parameters = { c2 = 2.0, alpha = -0.5, beta = 0.8 }\n\
         [[analysis]]\nkind = \"atlas\"\nname = \"atlas\"\nparameter = \"alpha\"\n\
         range = [-1.5, -0.5]\n\
         [analysis.orbits]\nintervals = 20\nmax_points = 5\namplitude = 1e-4\n",
    );
    assert!(atlas.status.success(), "{}", stderr(&atlas));
    let orbits = std::fs::read_to_string(dir.join("out/atlas/orbits.csv")).unwrap();
    let first: Vec<&str> = orbits.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(&first[..3], ["0", "T", "1-1"]);
    let period: f64 = first[5].parse().unwrap();
    assert!(
        (period - rows[0][5]).abs() < 1e-8,
        "{period} vs {}",
        rows[0][5]
    );
}

/// Four oscillators: the oscillatory transverse point of sync at alpha = -1 starts orbits in
/// the 3-1 and 2-2 partitions; the 3-1 orbits period-double at alpha = -1.06724, where with
/// `doublings = 1` the branch of twice the period is followed (twice the mesh nodes in the
/// profiles), and the 2-2 orbits have transverse points (integrity multipliers of their
/// two-oscillator clusters crossing the unit circle), located to the tolerance.
#[test]
fn a_period_doubling_of_periodic_cluster_states_starts_the_doubled_branch() {
    let dir = scratch("orbits-doubling");
    let output = run_text(
        &dir,
        "[model]\nplugin = \"stuart-landau\"\nunits = 4\n\
         parameters = { c2 = 2.0, alpha = -0.5, beta = 0.8 }\n\
         [[analysis]]\nkind = \"continuation\"\nname = \"sync\"\nparameter = \"alpha\"\n\
         range = [-1.5, -0.5]\nstart = { state = \"sync\" }\ndirection = \"down\"\n\
         [analysis.orbits]\nintervals = 20\nmax_points = 200\namplitude = 1e-4\ndoublings = 1\n",
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let out = dir.join("out/sync");
    let special = std::fs::read_to_string(out.join("orbit_special_points.csv")).unwrap();
    let rows: Vec<Vec<&str>> = special
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let doubling = rows
        .iter()
        .find(|r| r[0] == "0" && r[1] == "PD")
        .unwrap_or_else(|| panic!("{special}"));
    let (alpha, period): (f64, f64) = (doubling[2].parse().unwrap(), doubling[3].parse().unwrap());
    assert!((alpha + 1.0672352).abs() < 1e-6, "PD at {alpha}");
    assert_eq!(doubling[8], "converged");
    let transverse: Vec<_> = rows.iter().filter(|r| r[1] == "T").collect();
    assert!(!transverse.is_empty(), "{special}");
    assert!(transverse.iter().all(|r| r[8] == "converged"), "{special}");
    let orbits = std::fs::read_to_string(out.join("orbits.csv")).unwrap();
    let doubled: Vec<Vec<&str>> = orbits
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .filter(|r: &Vec<&str>| r[1] == "PD")
        .collect();
    assert!(doubled.len() > 10, "{orbits}");
    assert_eq!(doubled[0][2], "3-1");
    let first: f64 = doubled[0][5].parse().unwrap();
    assert!(
        (first - 2.0 * period).abs() < 1e-3,
        "{first} vs 2 x {period}"
    );
    let shape = npy_shape(&out.join("orbit_times.npy"));
    assert_eq!(shape[1], 160, "the doubled orbits have twice the 80 nodes");
    let details = &record(&out)["details"]["orbits"]["branches"];
    assert_eq!(details.as_array().unwrap().len(), 3, "{details}");
}

#[test]
fn set_overrides_change_the_run_and_are_recorded() {
    let dir = scratch("overrides");
    let config = repository("examples/two_cluster_simulation.toml");
    let overrides = [
        "model.parameters.beta=-1.5",
        "analysis.two-cluster.t_end=2.5",
        "analysis[0].samples=11",
        "analysis.two-cluster.initial.seed=8",
    ];
    let mut command = binary();
    command
        .args(["run", "--quiet", "--out"])
        .arg(&dir)
        .arg(&config);
    for item in overrides {
        command.args(["--set", item]);
    }
    let output = command.output().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let out = dir.join("two-cluster");
    let record = record(&out);
    assert_eq!(record["model"]["parameters"]["beta"], -1.5);
    assert_eq!(record["details"]["final_time"], 2.5);
    assert_eq!(record["seed"], 8);
    assert_eq!(npy_shape(&out.join("trajectory.npy")), vec![11, 32]);
    let recorded: Vec<&str> = record["overrides"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(recorded, overrides);
    // The file's text is recorded as it is, with its absolute path.
    assert_eq!(
        record["config"].as_str().unwrap(),
        std::fs::read_to_string(&config).unwrap()
    );
    assert_eq!(
        record["config_path"].as_str().unwrap(),
        std::fs::canonicalize(&config)
            .unwrap()
            .display()
            .to_string()
    );

    // Errors name the argument, and where in it a value is wrong.
    let check = |item: &str| {
        let output = binary()
            .args(["check", "--set", item])
            .arg(&config)
            .output()
            .unwrap();
        assert!(!output.status.success(), "{item} was accepted");
        stderr(&output)
    };
    let message = check("analysis.two-cluster.dt=-1");
    assert!(
        message.contains("--set analysis.two-cluster.dt=-1:1:")
            && message.contains("`analysis[0].dt` = -1"),
        "{message}"
    );
    let message = check("analysis.fig7.t_end=1");
    assert!(
        message.contains("no analysis is called `fig7`")
            && message.contains("two-cluster [simulate] (analysis[0])"),
        "{message}"
    );
    let message = check("model.units.size=3");
    assert!(
        message.contains("`model.units` is not a table but a value of type integer"),
        "{message}"
    );
    let message = check("model.parameters.beta=[1");
    assert!(message.contains("is not TOML"), "{message}");
    let message = check("model.parameters.gamma=1");
    assert!(message.contains("unknown parameter `gamma`"), "{message}");
}

#[test]
fn completions_are_printed_for_a_shell() {
    let output = binary().args(["completions", "bash"]).output().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let script = String::from_utf8(output.stdout).unwrap();
    assert!(script.contains("clusterfold") && script.contains("--set"));
}

#[test]
fn outputs_describe_themselves_with_one_numbering_and_one_column_order() {
    let dir = scratch("self-describing");
    let config = "[model]\nplugin = \"stuart-landau\"\nunits = 4\n\
        parameters = { c2 = 2.0, alpha = 1.12, beta = -1.5 }\n\
        [[analysis]]\nkind = \"scan\"\nname = \"map\"\nstart = { state = \"balanced\" }\n\
        x = { parameter = \"beta\", range = [-1.6, -1.4], points = 3 }\n\
        y = { parameter = \"alpha\", range = [1.1, 1.12], points = 2 }\n\
        [[analysis]]\nkind = \"stability\"\nname = \"point\"\nstart = { state = \"balanced\" }\n\
        [[analysis]]\nkind = \"continuation\"\nname = \"curve\"\nparameter = \"beta\"\n\
        range = [-2.6, -1.0]\nsecond_parameter = \"alpha\"\nsecond_range = [0.9, 1.5]\nstart = { state = \"balanced\" }\n\
        [[analysis]]\nkind = \"simulate\"\nname = \"sim\"\nt_end = 0.1\ninitial = { kind = \"sync\" }\n";
    let output = run_text(&dir, config);
    assert!(output.status.success(), "{}", stderr(&output));
    let out = dir.join("out");
    // A scan's record: the fixed parameters only, its axes, and the state it followed.
    let scan = record(&out.join("map"));
    let fixed: Vec<&String> = scan["model"]["parameters"]
        .as_object()
        .unwrap()
        .keys()
        .collect();
    assert_eq!(fixed, ["c2"]);
    // Beside every table, the parameters held fixed: not a scan's axes, not a continuation's
    // parameter.
    let fixed = |analysis: &str| {
        std::fs::read_to_string(out.join(analysis).join("parameters.csv")).unwrap()
    };
    assert_eq!(fixed("map"), "parameter,value\nc2,2.0\n");
    assert_eq!(fixed("curve"), "parameter,value\nalpha,1.12\nc2,2.0\n");
    assert_eq!(
        fixed("sim"),
        "parameter,value\nalpha,1.12\nbeta,-1.5\nc2,2.0\n"
    );
    assert_eq!(scan["details"]["x"]["parameter"], "beta");
    assert_eq!(
        scan["details"]["start"],
        serde_json::json!({ "state": "balanced" })
    );
    // Clusters count from 1 in stability.json as in the CSV headers; units in final_state.csv.
    let stability: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("point/stability.json")).unwrap()).unwrap();
    let clusters: Vec<u64> = stability["eigenvalues"]["integrity"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["cluster"].as_u64().unwrap())
        .collect();
    assert_eq!(clusters, [1, 2]);
    let state = std::fs::read_to_string(out.join("sim/final_state.csv")).unwrap();
    let units: Vec<&str> = state
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(units, ["1", "2", "3", "4"]);
    // curves.csv lists the frequency before the state, as branches.csv does.
    let header = |file: &str| {
        let text = std::fs::read_to_string(out.join("curve").join(file)).unwrap();
        let first = text.lines().next().unwrap().to_string();
        first
    };
    let branches = header("branches.csv");
    let curves = header("curves.csv");
    let tail = |h: &str| h[h.find("frequency").unwrap()..].to_string();
    assert_eq!(tail(&curves), tail(&branches));
    assert!(
        curves.starts_with("curve,kind,point,beta,alpha,frequency,"),
        "{curves}"
    );
}

/// `clusterfold check` of `text` written to `dir/name`: whether it passed, and its stderr.
fn check_text(dir: &Path, name: &str, text: &str) -> (bool, String) {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    let output = binary().arg("check").arg(&file).output().unwrap();
    (output.status.success(), stderr(&output))
}

#[test]
fn sizes_over_the_limits_are_refused_before_anything_is_allocated() {
    let dir = scratch("limits");
    let check = |name: &str, text: &str| check_text(&dir, name, text);
    let model = |units: &str| format!("[model]\nplugin = \"stuart-landau\"\nunits = {units}\n");
    let simulate = "[[analysis]]\nkind = \"simulate\"\nt_end = 1\ninitial = { kind = \"sync\" }\n";
    // Each case: the config, and the exact message after the file's name.
    let cases = [
        (
            format!("{}{simulate}samples = 1000000000000\n", model("4")),
            ":8:11: `analysis[0].samples` = 1000000000000: the times of 1000000000000 samples \
             would take 8.0 TB of memory, over the limit of 8.0 GB (`[limits] memory_gb`): \
             lower `samples` (or raise `sample_every`), or raise the limit",
        ),
        (
            format!("{}{simulate}", model("18446744073709551615")),
            ":3:9: `model.units` = 18446744073709551615: the states of 18446744073709551615 \
             units would take 2361 EB of memory, over the limit of 8.0 GB (`[limits] \
             memory_gb`): lower `units`, or raise the limit",
        ),
        (
            format!("{}{simulate}samples = 10000000\n", model("1000")),
            ":8:11: `analysis[0].samples` = 10000000: a trajectory of 10000000 samples of \
             dimension 2000 would take 160 GB of disk, over the limit of 100 GB (`[limits] \
             disk_gb`): lower `samples` (or raise `sample_every`), or raise the limit",
        ),
        (
            format!(
                "{}[[analysis]]\nkind = \"scan\"\nstart = {{ state = \"sync\" }}\n\
                 x = {{ parameter = \"beta\", range = [-2, -1], points = 100000 }}\n\
                 y = {{ parameter = \"alpha\", range = [1, 1.2], points = 100000 }}\n",
                model("4")
            ),
            ":7:54: `analysis[0].x.points` = 100000: a grid of 100000 x 100000 points would \
             take 2.6 TB of memory, over the limit of 8.0 GB (`[limits] memory_gb`): lower \
             `x.points` or `y.points`, or raise the limit",
        ),
        (
            format!(
                "{}[[analysis]]\nkind = \"continuation\"\nparameter = \"beta\"\n\
                 range = [-3, -1]\nmax_points = 1000000000000\nstart = {{ state = \"sync\" }}\n",
                model("4")
            ),
            ":8:14: `analysis[0].max_points` = 1000000000000: a branch of 2000000000000 points \
             would take 640 TB of memory, over the limit of 8.0 GB (`[limits] memory_gb`): \
             lower `max_points`, or raise the limit",
        ),
    ];
    for (k, (text, message)) in cases.iter().enumerate() {
        let name = format!("case{k}.toml");
        let (ok, error) = check(&name, text);
        assert!(!ok, "{name} passed");
        assert!(
            error.contains(&format!("{name}{message}")),
            "{name}: {error}"
        );
    }
    // The documented way out: a higher limit lets the same config through.
    let (ok, error) = check(
        "raised.toml",
        &format!(
            "{}[limits]\ndisk_gb = 200\n{simulate}samples = 10000000\n",
            model("1000")
        ),
    );
    assert!(ok, "{error}");
    let (ok, error) = check(
        "bad-limit.toml",
        &format!("{}[limits]\nmemory_gb = -1\n{simulate}", model("4")),
    );
    assert!(
        !ok && error.contains("`limits.memory_gb` = -1: a limit must be a positive"),
        "{error}"
    );
}

#[test]
fn a_long_value_is_shown_cut_in_an_error() {
    let dir = scratch("long-value");
    let junk = vec!["1.5"; 200_000].join(",");
    let file = dir.join("long.toml");
    std::fs::write(
        &file,
        format!(
            "[model]\nplugin = \"stuart-landau\"\nunits = 4\noptions = {{ junk = [{junk}] }}\n\
             [[analysis]]\nkind = \"simulate\"\nt_end = 1\ninitial = {{ kind = \"sync\" }}\n"
        ),
    )
    .unwrap();
    let output = binary().arg("check").arg(&file).output().unwrap();
    assert!(!output.status.success());
    let message = stderr(&output);
    assert!(
        message.contains(
            "long.toml:4:20: `model.options.junk` = [1.5, 1.5, 1.5, ..., 1.5, 1.5] (200000 elements): this model takes no options"
        ),
        "{}",
        &message[..message.len().min(500)]
    );
    assert!(message.len() < 300, "{} characters", message.len());
}

#[test]
fn help_says_what_a_bare_run_does_and_lists_kinds_and_exit_codes() {
    let output = binary().arg("--help").output().unwrap();
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        text.contains("A bare `clusterfold` runs the built-in quick start"),
        "{text}"
    );
    for kind in clusterfold::framework::config::ANALYSIS_KINDS {
        assert!(text.contains(kind), "{kind} is not listed: {text}");
    }
    for code in ["0 done", "1 an error", "130"] {
        assert!(text.contains(code), "{code}: {text}");
    }
    assert!(text.contains("docs/config.md"));
}

#[test]
fn check_refuses_what_run_refuses_with_the_same_message() {
    let dir = scratch("check-as-run");
    let model = |units: usize| format!("[model]\nplugin = \"stuart-landau\"\nunits = {units}\n");
    let simulate = "[[analysis]]\nkind = \"simulate\"\nt_end = 1\ninitial = { kind = \"sync\" }\n";
    let long_name = "a".repeat(201);
    // Each case: the config and the message after the file's name; `check` used to pass
    // them all and `run` to refuse them (the Rosenbrock limit and the range only after
    // building everything, the name at the first file it wrote).
    let cases = [
        (
            format!("{}{simulate}method = \"rosenbrock\"\n", model(3000)),
            ":8:10: `analysis[0].method` = \"rosenbrock\": the dense Rosenbrock method factors a \
             6000 x 6000 matrix per step and is limited to 4096 dimensions; use an explicit \
             method (rk4, adams-bashforth-moulton, dormand-prince)",
        ),
        (
            format!("{}{simulate}name = \"{long_name}\"\n", model(4)),
            ":8:8: `analysis[0].name` = \"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa \
             ... aaaaaaaaaaaaaaaaaaa\" (203 characters): names become directory names: at most \
             200 characters (201 given)",
        ),
        (
            format!(
                "{}[[analysis]]\nkind = \"continuation\"\nparameter = \"beta\"\n\
                 range = [0.0, 1.0]\nstart = {{ state = \"sync\" }}\n",
                model(2)
            ),
            ":7:9: `analysis[0].range` = [0.0, 1.0]: the start value beta = -2 lies outside the \
             range",
        ),
        // Steps the continuation cannot take, and no points: each branch used to "complete"
        // with 0 points.
        (
            format!(
                "{}[[analysis]]\nkind = \"continuation\"\nparameter = \"beta\"\n\
                 range = [-3.0, 0.0]\nstart = {{ state = \"sync\" }}\nstep = 1e-300\n\
                 max_step = 1e-300\n",
                model(2)
            ),
            ":10:12: `analysis[0].max_step` = 1e-300: below the smallest step the continuation \
             takes (min_step = 1e-7): steps this short cannot advance along a branch",
        ),
        (
            format!(
                "{}[[analysis]]\nkind = \"atlas\"\nparameter = \"beta\"\n\
                 range = [-3.0, 0.0]\nstep = 1e-9\n",
                model(4)
            ),
            ":8:8: `analysis[0].step` = 1e-9: below the smallest step the continuation takes \
             (min_step = 1e-7): steps this short cannot advance along a branch",
        ),
        (
            format!(
                "{}[[analysis]]\nkind = \"continuation\"\nparameter = \"beta\"\n\
                 range = [-3.0, 0.0]\nstart = {{ state = \"sync\" }}\nmax_points = 0\n",
                model(2)
            ),
            ":9:14: `analysis[0].max_points` = 0: a branch needs at least its start point",
        ),
    ];
    for (k, (text, message)) in cases.iter().enumerate() {
        let file = dir.join(format!("case{k}.toml"));
        std::fs::write(&file, text).unwrap();
        let expected = format!("error: {}{message}\n", file.display());
        let check = binary().arg("check").arg(&file).output().unwrap();
        assert_eq!(check.status.code(), Some(1));
        assert_eq!(stderr(&check), expected);
        let run = binary()
            .args(["run", "--quiet", "--out"])
            .arg(dir.join("out"))
            .arg(&file)
            .output()
            .unwrap();
        assert_eq!(run.status.code(), Some(1));
        assert_eq!(stderr(&run), expected);
    }
    // Nothing was written by the refused runs.
    assert!(!dir.join("out").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_fixed_step_too_large_for_the_method_is_warned_about() {
    // The case: Rosenbrock at dt = 3 "completed" at |W| = 0.70 where the state has
    // |W| = 1, without a word.
    let dir = scratch("step-check");
    let file = dir.join("coarse.toml");
    let run = |dt: f64| {
        std::fs::write(
            &file,
            format!(
                "[model]\nplugin = \"stuart-landau\"\nunits = 4\n[output]\nplots = false\n\
                 [[analysis]]\nkind = \"simulate\"\nname = \"s\"\nt_end = 30\n\
                 method = \"rosenbrock\"\ndt = {dt}\ninitial = {{ kind = \"sync\" }}\n"
            ),
        )
        .unwrap();
        let output = binary()
            .args(["run", "--quiet", "--out"])
            .arg(dir.join("out"))
            .arg(&file)
            .output()
            .unwrap();
        assert!(output.status.success(), "{}", stderr(&output));
        (
            stderr(&output),
            record(&dir.join("out/s"))["details"]["step_check"].clone(),
        )
    };
    let (warned, check) = run(3.0);
    assert!(
        warned.contains("warning: analysis `s`: dt = 3 looks too large for rosenbrock"),
        "{warned}"
    );
    assert!(check["defect"].as_f64().unwrap() > 1e-2);
    assert!(check["warning"].is_string());
    let (quiet, check) = run(0.01);
    assert!(!quiet.contains("warning"), "{quiet}");
    // ROS2 is of order 2: at dt = 0.01 its local defect here is about 2e-5.
    assert!(check["defect"].as_f64().unwrap() < 1e-4, "{check}");
    assert!(check["warning"].is_null());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn configs_that_gave_silent_wrong_output_are_refused_or_work() {
    let dir = scratch("silent");
    let check = |name: &str, text: &str| check_text(&dir, name, text);
    let model = "[model]\nplugin = \"stuart-landau\"\nunits = 4\n";
    // A scan of a state the model does not know (it used to complete with an empty map).
    let (ok, error) = check(
        "scan.toml",
        &format!(
            "{model}[[analysis]]\nkind = \"scan\"\nstart = {{ state = \"nonexistent\" }}\n\
             x = {{ parameter = \"beta\", range = [-2, -1], points = 3 }}\n\
             y = {{ parameter = \"alpha\", range = [1, 1.2], points = 3 }}\n"
        ),
    );
    assert!(!ok);
    assert!(
        error.contains("scan.toml:6:19: `analysis[0].start.state` = \"nonexistent\": unknown state `nonexistent` (this model knows: sync, anti-phase, balanced, balanced-other)"),
        "{error}"
    );
    // A second parameter equal to the first (it used to write two contradictory columns).
    let (ok, error) = check(
        "curves.toml",
        &format!(
            "{model}[[analysis]]\nkind = \"continuation\"\nparameter = \"beta\"\n\
             range = [-3, -1]\nsecond_parameter = \"beta\"\nsecond_range = [-3, -1]\n\
             start = {{ state = \"sync\" }}\n"
        ),
    );
    assert!(!ok);
    assert!(
        error.contains("curves.toml:8:20: `analysis[0].second_parameter` = \"beta\": the second parameter must differ from `parameter`"),
        "{error}"
    );
    // A plugin path that is a directory.
    std::fs::create_dir_all(dir.join("plugins")).unwrap();
    let (ok, error) = check(
        "plugin.toml",
        "[model]\npath = \"plugins\"\nunits = 4\n[[analysis]]\nkind = \"simulate\"\n\
         t_end = 1\ninitial = { kind = \"sync\" }\n",
    );
    assert!(!ok);
    assert!(
        error.contains("is a directory, not a shared library file"),
        "{error}"
    );

    // The cluster singularity of the eps -> 0 limit does not depend on N: 16 units give the
    // closed form of Appendix B as 2 do (it used to work only with 2).
    let config = std::fs::read_to_string(repository("examples/paper/cluster_singularity.toml"))
        .unwrap()
        .replace("units = 2", "units = 16");
    let output = run_text(&dir, &config);
    assert!(output.status.success(), "{}", stderr(&output));
    let found: serde_json::Value = serde_json::from_slice(
        &std::fs::read(dir.join("out/singularity-c2-2/singularity.json")).unwrap(),
    )
    .unwrap();
    let root3 = 3f64.sqrt();
    let (alpha, beta) = ((2.0 * root3 - 1.0) / 2.0, -(2.0 + root3) / 2.0);
    assert!(
        (found["alpha"].as_f64().unwrap() - alpha).abs() < 1e-8,
        "{found}"
    );
    assert!(
        (found["beta"].as_f64().unwrap() - beta).abs() < 1e-8,
        "{found}"
    );
}
