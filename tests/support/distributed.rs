//! What the distributed-run tests share: configs with pieces to share out, and the files of a
//! run compared across runs.

use std::path::Path;

/// A simulation whose final state a sweep across three values of alpha starts from; a scan
/// of a 3-1 state (rows filled across at the end); the stability windows of two ensembles.
pub const SHARED_RUN: &str = "\
[model]
plugin = \"stuart-landau\"
units = 16
parameters = { c2 = 2.0, alpha = 1.12, beta = -2.76 }

[[analysis]]
kind = \"simulate\"
name = \"warm\"
t_end = 20.0
method = \"rk4\"
dt = 0.01
samples = 5
initial = { kind = \"sync\" }

[[analysis]]
kind = \"sweep\"
name = \"paths\"
parameter = \"beta\"
range = [-2.76, -2.66]
step = 0.02
settle = 100
noise = 1e-5
seed = 3
from = \"warm\"
across = { parameter = \"alpha\", values = [1.1, 1.12, 1.14] }

[[analysis]]
kind = \"scan\"
name = \"map\"
units = 4
start = { partition = [3, 1], guess = [[0.9, 0.2], [-0.5, 0.6]] }
multistart = 10
x = { parameter = \"beta\", range = [-3.0, 1.0], points = 9 }
y = { parameter = \"alpha\", range = [0.0, 2.0], points = 7 }

[[analysis]]
kind = \"windows\"
name = \"windows\"
parameter = \"beta\"
range = [-5.0, -0.8]
ensembles = [16, 24]
";

/// A sweep of three paths across alpha whose second fails: RK4 at dt = 0.05 is stable at
/// alpha around 1 and blows up at alpha = 10^6 (the noise takes the units apart, and their
/// differences decay at rate alpha).
pub const FAILING_SECOND_PATH: &str = "\
[model]
plugin = \"stuart-landau\"
units = 4
parameters = { c2 = 2.0, alpha = 1.12 }

[[analysis]]
kind = \"sweep\"
name = \"paths\"
parameter = \"beta\"
range = [-2.76, -2.72]
step = 0.02
settle = 20
noise = 1e-5
seed = 1
method = \"rk4\"
dt = 0.05
initial = { kind = \"sync\" }
across = { parameter = \"alpha\", values = [1.1, 1e6, 1.2] }
";

/// Every file of every analysis directory under `out`, relative path and bytes, record.json
/// with what differs between any two runs taken out (times, and the count of ranks).
pub fn files(out: &Path) -> Vec<(String, Vec<u8>)> {
    let mut found = Vec::new();
    for set in std::fs::read_dir(out).unwrap().flatten() {
        if !set.file_type().unwrap().is_dir() {
            continue;
        }
        for file in std::fs::read_dir(set.path()).unwrap().flatten() {
            let name = format!(
                "{}/{}",
                set.file_name().to_string_lossy(),
                file.file_name().to_string_lossy()
            );
            let mut bytes = std::fs::read(file.path()).unwrap();
            if name.ends_with("record.json") {
                let mut record: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                let object = record.as_object_mut().unwrap();
                for key in ["started_unix_seconds", "wall_time_seconds", "ranks"] {
                    object.remove(key);
                }
                // Rank 0 takes every piece the ranks computed as a resumed run takes its
                // checkpoint's, and these count them; `threads` is the machine's (mpirun
                // binds each rank to a core of its own).
                if let Some(details) = object.get_mut("details").and_then(|d| d.as_object_mut()) {
                    for key in [
                        "rows_resumed",
                        "points_resumed",
                        "branches_resumed",
                        "threads",
                    ] {
                        details.remove(key);
                    }
                }
                bytes = serde_json::to_vec_pretty(&record).unwrap();
            }
            found.push((name, bytes));
        }
    }
    found.sort();
    found
}

/// Asserts that two runs' [`files`] are the same files with the same bytes (`what` names the
/// run compared, in the message).
pub fn assert_same_files(got: &[(String, Vec<u8>)], expected: &[(String, Vec<u8>)], what: &str) {
    assert_eq!(
        got.iter().map(|f| &f.0).collect::<Vec<_>>(),
        expected.iter().map(|f| &f.0).collect::<Vec<_>>(),
        "{what}: not the same files"
    );
    for ((name, bytes), (_, want)) in got.iter().zip(expected) {
        assert!(bytes == want, "{what}: {name} differs");
    }
}
