//! Shared helpers of the integration tests: building the plugin libraries once per test binary.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

pub mod distributed;

/// The profile directory the tests run from (`target/debug` or `target/release`).
fn profile_directory() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test binary>
    exe.parent()
        .and_then(Path::parent)
        .expect("target/<profile>")
        .to_path_buf()
}

/// Builds the Stuart-Landau and Ginzburg-Landau plugin libraries, the deliberately broken test
/// plugins and the normal-forms and Brusselator test plugins with the same cargo and profile as the tests,
/// once; returns their directory.
///
/// They go to their own target directory (`target/plugins`): building a crate with another
/// feature set into the tests' own directory would leave two versions of it side by side,
/// which confuses later doctest builds.
pub fn plugin_directory() -> &'static Path {
    static BUILT: OnceLock<PathBuf> = OnceLock::new();
    BUILT.get_or_init(|| {
        let profile = profile_directory();
        let target = profile.parent().expect("target directory").join("plugins");
        let mut command = Command::new(env!("CARGO"));
        command
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["build", "--quiet", "--lib"])
            .args(["-p", "clusterfold-stuart-landau-library"])
            .args(["-p", "clusterfold-ginzburg-landau-library"])
            .args([
                "-p",
                "clusterfold-broken-plugin",
                "-p",
                "clusterfold-wrong-abi-plugin",
                "-p",
                "clusterfold-normal-forms-plugin",
                "-p",
                "clusterfold-brusselator-plugin",
            ])
            .arg("--target-dir")
            .arg(&target);
        if profile.file_name().is_some_and(|n| n == "release") {
            command.arg("--release");
        }
        let status = command
            .status()
            .expect("running cargo build for the plugins");
        assert!(status.success(), "building the plugin libraries failed");
        target.join(profile.file_name().expect("profile name"))
    })
}

/// The shared library of a plugin crate, e.g. `library("clusterfold_stuart_landau_plugin")`.
pub fn library(crate_name: &str) -> PathBuf {
    let (prefix, suffix) = (std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
    plugin_directory().join(format!("{prefix}{crate_name}{suffix}"))
}

/// A fresh scratch directory.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clusterfold-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Builds the custom-plugin kit (`examples/custom-plugin`, a crate outside the workspace) with
/// the same cargo and profile as the tests, once; returns the path of its shared library.
///
/// It goes to `target/plugins` with the workspace's plugin libraries: the kit locks the same
/// dependency versions and uses the same profiles, so cargo reuses their compiled dependencies
/// and only the framework and the kit itself are compiled again.
pub fn custom_plugin_library() -> &'static Path {
    static BUILT: OnceLock<PathBuf> = OnceLock::new();
    BUILT.get_or_init(|| {
        let profile = profile_directory();
        let target = profile.parent().expect("target directory").join("plugins");
        let manifest =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/custom-plugin/Cargo.toml");
        let mut command = Command::new(env!("CARGO"));
        command
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["build", "--quiet", "--manifest-path"])
            .arg(&manifest)
            .arg("--target-dir")
            .arg(&target);
        if profile.file_name().is_some_and(|n| n == "release") {
            command.arg("--release");
        }
        let status = command
            .status()
            .expect("running cargo build for the custom-plugin kit");
        assert!(status.success(), "building the custom-plugin kit failed");
        let (prefix, suffix) = (std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
        target
            .join(profile.file_name().expect("profile name"))
            .join(format!("{prefix}clusterfold_fitzhugh_nagumo{suffix}"))
    })
}
