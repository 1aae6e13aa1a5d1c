//! Test support that ships with the framework: the conformance check every model passes
//! ([`Conformance`]), models with exact answers ([`models::StuartLandauRing`]) used alike
//! by tests and benchmarks, and a fresh scratch directory for tests that write files.

mod conformance;
pub mod models;

pub use conformance::{Conformance, ConformanceFailure, ConformanceReport};

/// A fresh, empty directory `clusterfold-<name>-<process id>` in the system's temporary
/// directory (whatever an earlier test left there is removed first).
///
/// # Panics
///
/// If the directory cannot be created: it is for tests.
pub fn scratch_directory(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("clusterfold-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}
