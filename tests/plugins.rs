//! Dynamic plugins: the loaded Stuart-Landau library agrees bit for bit with the static one,
//! and broken plugins give specific errors while the host carries on.

mod support;

use std::path::Path;
use std::process::Command;

use clusterfold::framework::integrate::{
    solve, AdamsBashforthMoulton, Integrator, Rk4, Sampling, Trajectory,
};
use clusterfold::framework::model::{FieldError, Model, ModelError, Parameters, VectorField};
use clusterfold::framework::nalgebra::DMatrix;
use clusterfold::framework::plugin::{DynamicPlugin, ModelFactory, ModelSpec, PluginError};
use clusterfold::framework::random::Random;
use clusterfold::stuart_landau::StuartLandau;
use support::{library, scratch};

fn spec(units: usize) -> ModelSpec {
    ModelSpec {
        units: Some(units),
        options: toml::Table::new(),
    }
}

fn loaded_stuart_landau(units: usize) -> Box<dyn Model> {
    DynamicPlugin::load(&library("clusterfold_stuart_landau_plugin"))
        .unwrap()
        .create(&spec(units))
        .unwrap()
}

fn broken(fault: &str) -> Result<Box<dyn Model>, ModelError> {
    let plugin = DynamicPlugin::load(&library("clusterfold_broken_plugin")).unwrap();
    let mut options = toml::Table::new();
    options.insert("fault".into(), toml::Value::String(fault.into()));
    plugin.create(&ModelSpec {
        units: Some(3),
        options,
    })
}

#[test]
fn loaded_plugin_declares_what_the_static_one_declares() {
    let dynamic = loaded_stuart_landau(7);
    let native = StuartLandau::new(7);
    assert_eq!(dynamic.info(), native.info());
    assert_eq!(dynamic.layout(), native.layout());
    assert_eq!(dynamic.symmetry(), native.symmetry());
    assert_eq!(dynamic.parameters(), native.parameters());
    assert_eq!(dynamic.observables(), native.observables());
    // The observable crosses the ABI bit for bit; |<W>| of W = 1, i, 1, i, ... by hand:
    // the components Re W_0, Im W_1, Re W_2, ... (i % 4 == 0 or 3) are 1.
    let x: Vec<f64> = (0..14)
        .map(|i| f64::from(u8::from(i % 4 == 0 || i % 4 == 3)))
        .collect();
    let p = Parameters::defaults(native.parameters());
    let (loaded, built_in) = (
        dynamic.observable("mean-field", &x, p.values()).unwrap(),
        native.observable("mean-field", &x, p.values()).unwrap(),
    );
    assert_eq!(loaded.to_bits(), built_in.to_bits());
    assert!(
        (built_in - (4.0f64.hypot(3.0) / 7.0)).abs() < 1e-15,
        "{built_in}"
    );
    assert_eq!(dynamic.observable("energy", &x, p.values()), None);
    assert!(dynamic.has_analytic_jacobian());
    assert!(dynamic.mean_field().is_some());
}

#[test]
fn field_and_jacobian_are_bit_identical() {
    let dynamic = loaded_stuart_landau(9);
    let native = StuartLandau::new(9);
    let mut rng = Random::seeded(17);
    let p = Parameters::defaults(native.parameters())
        .with("c2", 1.3)
        .unwrap();
    for _ in 0..20 {
        let x: Vec<f64> = (0..18).map(|_| rng.uniform_in(-2.0, 2.0)).collect();
        let (mut a, mut b) = (vec![0.0; 18], vec![0.0; 18]);
        dynamic.eval(&x, p.values(), &mut a).unwrap();
        native.eval(&x, p.values(), &mut b).unwrap();
        assert_eq!(a, b);
        let (mut ja, mut jb) = (DMatrix::zeros(18, 18), DMatrix::zeros(18, 18));
        dynamic.jacobian(&x, p.values(), &mut ja).unwrap();
        native.jacobian(&x, p.values(), &mut jb).unwrap();
        assert_eq!(ja, jb);
    }
    // The mean-field unit derivatives cross the ABI too (ABI version 2), so reduced Jacobians
    // are analytic and identical either way.
    let (dynamic_mean_field, native_mean_field) =
        (dynamic.mean_field().unwrap(), native.mean_field().unwrap());
    assert!(dynamic_mean_field.has_analytic_unit_derivatives());
    for _ in 0..5 {
        let y = [rng.uniform_in(-2.0, 2.0), rng.uniform_in(-2.0, 2.0)];
        let mean = [rng.uniform_in(-1.0, 1.0), rng.uniform_in(-1.0, 1.0)];
        let mut a = [[0.0; 4]; 3];
        let mut b = [[0.0; 4]; 3];
        for (model, out) in [(dynamic_mean_field, &mut a), (native_mean_field, &mut b)] {
            let [by_state, by_mean, coupling] = out;
            model
                .unit_derivatives(&y, &mean, p.values(), by_state, by_mean)
                .unwrap();
            model.coupling_derivative(&y, coupling).unwrap();
        }
        assert_eq!(a, b);
    }
    // The built-in model writes the weighted (cluster-reduced) Jacobian out by hand; the
    // loaded one assembles it with the framework's default from the unit derivatives. Same
    // bits, for unequal weights and more than two clusters.
    for clusters in [1, 2, 3] {
        let weights: Vec<f64> = match clusters {
            1 => vec![1.0],
            2 => vec![0.3, 0.7],
            _ => vec![0.5, 0.125, 0.375],
        };
        let y: Vec<f64> = (0..2 * clusters)
            .map(|_| rng.uniform_in(-2.0, 2.0))
            .collect();
        let n = y.len();
        let (mut ja, mut jb) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        dynamic_mean_field
            .jacobian_weighted(&weights, &y, p.values(), &mut ja)
            .unwrap();
        native_mean_field
            .jacobian_weighted(&weights, &y, p.values(), &mut jb)
            .unwrap();
        assert_eq!(ja, jb, "{clusters} clusters");
    }
}

#[test]
fn the_loaded_plugin_passes_the_conformance_check_bit_for_bit_with_the_static_one() {
    use clusterfold::framework::testing::Conformance;
    let dynamic = loaded_stuart_landau(6);
    let native = StuartLandau::new(6);
    let p = Parameters::defaults(native.parameters())
        .with("beta", -1.5)
        .unwrap();
    let report = Conformance::default()
        .check(dynamic.as_ref(), p.values())
        .unwrap();
    // ABI 3 carries the named states: the loaded sync state solves.
    assert!(
        report.named_states_solved.contains(&"sync".to_string()),
        "{report:?}"
    );
    Conformance::default()
        .check_bit_identical(&native, &dynamic, p.values())
        .unwrap();
}

#[test]
fn named_states_and_closed_form_conditions_cross_the_abi_bit_for_bit() {
    let dynamic = loaded_stuart_landau(4);
    let native = StuartLandau::new(4);
    assert_eq!(dynamic.named_states(), native.named_states());
    assert_eq!(dynamic.analytic_conditions(), native.analytic_conditions());
    assert!(dynamic.named_states().len() >= 4);
    let mut existing = 0;
    for (alpha, beta) in [(0.5, -2.0), (1.12, -2.0), (-0.3, 0.4), (0.2, 1.5)] {
        let p = Parameters::defaults(native.parameters())
            .with("alpha", alpha)
            .and_then(|p| p.with("beta", beta))
            .unwrap();
        for (name, _) in native.named_states() {
            let (a, b) = (
                native.named_state(&name, p.values()),
                dynamic.named_state(&name, p.values()),
            );
            match (&a, &b) {
                (Ok(a), Ok(b)) => {
                    existing += 1;
                    assert_eq!(a.partition, b.partition, "{name}");
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&a.clusters), bits(&b.clusters), "{name}");
                    assert_eq!(a.frequency.map(f64::to_bits), b.frequency.map(f64::to_bits));
                }
                (
                    Err(ModelError::StateDoesNotExist { reason: ra, .. }),
                    Err(ModelError::StateDoesNotExist { reason: rb, .. }),
                ) => assert_eq!(ra, rb, "{name}"),
                _ => panic!("{name} at alpha = {alpha}, beta = {beta}: {a:?} vs {b:?}"),
            }
        }
        for (name, _) in native.analytic_conditions() {
            assert_eq!(
                native
                    .analytic_condition(&name, p.values())
                    .map(f64::to_bits),
                dynamic
                    .analytic_condition(&name, p.values())
                    .map(f64::to_bits),
                "{name}"
            );
        }
    }
    // Sync everywhere, anti-phase where alpha < 1, balanced states at some of the points.
    assert!(existing >= 8, "{existing}");
    assert!(matches!(
        dynamic.named_state("no-such-state", &[2.0, 1.0, -1.0]),
        Err(ModelError::UnknownState { .. })
    ));
}

#[test]
fn simulations_are_bit_identical_through_the_generic_and_fused_paths() {
    for (units, integrator, t_end) in [
        (
            16,
            Box::new(AdamsBashforthMoulton::new(0.01)) as Box<dyn Integrator>,
            20.0,
        ),
        (9_000, Box::new(Rk4::new(0.01)), 0.5),
    ] {
        let dynamic = loaded_stuart_landau(units);
        let native = StuartLandau::new(units);
        let p = Parameters::defaults(native.parameters());
        let mut rng = Random::seeded(units as u64);
        let x0: Vec<f64> = (0..2 * units).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
        let run = |model: &dyn Model| {
            let mut trajectory = Trajectory::default();
            solve(
                model,
                p.values(),
                integrator.as_ref(),
                0.0,
                t_end,
                &x0,
                &Sampling::uniform(0.0, t_end, 11),
                &mut trajectory,
            )
            .unwrap();
            trajectory
        };
        assert_eq!(run(dynamic.as_ref()), run(&native), "N = {units}");
    }
}

#[test]
fn cli_run_with_a_plugin_path_matches_the_built_in_model_byte_for_byte() {
    let body = "units = 16\nparameters = { c2 = 2.0, alpha = 1.12, beta = -2.0 }\n\
                [[analysis]]\nkind = \"simulate\"\nname = \"run\"\nt_end = 20\nsamples = 101\n\
                initial = { kind = \"random\", seed = 4 }\n";
    static_and_dynamic_agree(
        "plugin-cli",
        body,
        &["run/trajectory.npy", "run/times.npy", "run/final_state.csv"],
    );
}

/// Runs the config `body` (everything after the model's name) once with the built-in model and
/// once with the loaded library, and asserts that the given output files are byte-identical.
fn static_and_dynamic_agree(scratch_name: &str, body: &str, files: &[&str]) -> std::path::PathBuf {
    models_agree(
        ("stuart-landau", "clusterfold_stuart_landau_plugin"),
        scratch_name,
        body,
        files,
    )
}

/// Writes `text` as `dir/<name>.toml`, runs it through the CLI into `dir/<name>` and asserts
/// that the run succeeded.
fn run_cli(dir: &Path, name: &str, text: &str) {
    let config = dir.join(format!("{name}.toml"));
    std::fs::write(&config, text).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_clusterfold"))
        .args(["run", "--quiet", "--out"])
        .arg(dir.join(name))
        .arg(&config)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// A config whose model is loaded from `library`, followed by `body`.
fn loaded_config(library: &Path, body: &str) -> String {
    format!(
        "[model]\npath = {:?}\n{body}",
        library.display().to_string()
    )
}

/// [`static_and_dynamic_agree`] for any built-in model (name, library crate name).
fn models_agree(
    (plugin, library_name): (&str, &str),
    scratch_name: &str,
    body: &str,
    files: &[&str],
) -> std::path::PathBuf {
    let dir = scratch(scratch_name);
    run_cli(
        &dir,
        "static",
        &format!("[model]\nplugin = \"{plugin}\"\n{body}"),
    );
    run_cli(
        &dir,
        "dynamic",
        &loaded_config(&library(library_name), body),
    );
    for file in files {
        let a = std::fs::read(dir.join("static").join(file)).unwrap();
        let b = std::fs::read(dir.join("dynamic").join(file)).unwrap();
        assert!(
            a == b,
            "{file} differs between the static and the loaded plugin"
        );
    }
    dir
}

fn loaded_ginzburg_landau(options: &str) -> Box<dyn Model> {
    DynamicPlugin::load(&library("clusterfold_ginzburg_landau_plugin"))
        .unwrap()
        .create(&ModelSpec {
            units: None,
            options: options.parse().unwrap(),
        })
        .unwrap()
}

#[test]
fn the_loaded_ginzburg_landau_plugin_is_the_static_one_bit_for_bit() {
    use clusterfold::framework::integrate::Etdrk4;
    use clusterfold::framework::testing::Conformance;
    use clusterfold::ginzburg_landau::{from_spec, parameter_specs};
    for options in ["points = 24", "dimension = 2\npoints = 8\nlength = 2.0"] {
        let dynamic = loaded_ginzburg_landau(options);
        let native = from_spec(&ModelSpec {
            units: None,
            options: options.parse().unwrap(),
        })
        .unwrap();
        // The ABI carries the lattice symmetries, the domain and the semilinear split.
        assert_eq!(dynamic.symmetry(), native.symmetry());
        assert_eq!(dynamic.domain(), native.domain());
        assert_eq!(
            dynamic.semilinear().map(|s| s.spectral_size()),
            native.semilinear().map(|s| s.spectral_size())
        );
        let p = Parameters::defaults(&parameter_specs())
            .with("d_re", 0.01)
            .unwrap()
            .with("d_im", -0.004)
            .unwrap();
        let report = Conformance::default()
            .check(dynamic.as_ref(), p.values())
            .unwrap();
        assert!(report.semilinear.is_some(), "{report:?}");
        Conformance::default()
            .check_bit_identical(&native, &dynamic, p.values())
            .unwrap();
        // ETDRK4 through the ABI's semilinear calls lands on the same bits.
        let mut rng = Random::seeded(3);
        let x0: Vec<f64> = (0..native.dimension())
            .map(|_| rng.uniform_in(-1.0, 1.0))
            .collect();
        let run = |model: &dyn Model| {
            solve(
                model,
                p.values(),
                &Etdrk4::new(0.05),
                0.0,
                5.0,
                &x0,
                &Sampling::uniform(0.0, 5.0, 11),
                &mut Trajectory::default(),
            )
            .unwrap()
            .state
        };
        assert_eq!(run(dynamic.as_ref()), run(&native));
        // ABI 5 carries the preconditioner of the Krylov solvers, bit for bit.
        let shift = clusterfold::framework::nalgebra::Complex::new(0.3, -1.7);
        let r: Vec<f64> = (0..native.dimension())
            .map(|_| rng.uniform_in(-1.0, 1.0))
            .collect();
        let apply = |model: &dyn Model| {
            let mut out = vec![0.0; r.len()];
            model
                .preconditioner(&x0, p.values(), shift)
                .expect("a preconditioner")
                .apply(&r, &mut out);
            out
        };
        assert_eq!(apply(dynamic.as_ref()), apply(&native));
    }
}

#[test]
fn a_ginzburg_landau_run_through_the_library_matches_the_built_in_byte_for_byte() {
    let body = "parameters = { c2 = 2.0, alpha = 1.12, beta = -1.6, d_re = 1e-4 }\n\
                options = { points = 64 }\n\
                [[analysis]]\nkind = \"simulate\"\nname = \"run\"\nt_end = 20\nsamples = 41\n\
                method = \"etdrk4\"\ndt = 0.05\n\
                initial = { kind = \"random\", seed = 4 }\n";
    models_agree(
        ("ginzburg-landau", "clusterfold_ginzburg_landau_plugin"),
        "plugin-cli-ginzburg-landau",
        body,
        &[
            "run/trajectory.npy",
            "run/clusters.csv",
            "run/final_state.csv",
        ],
    );
}

#[test]
fn a_relative_equilibrium_and_its_branch_through_the_library_match_the_built_in_byte_for_byte() {
    // Newton-Krylov, the shift-invert spectrum and the matrix-free branch use the model's
    // preconditioner: through the library it is the plugin's `precondition` call.
    let body = "parameters = { c2 = 2.0, alpha = 1.12, beta = -1.7, d_re = 1e-3 }
                options = { points = 256 }
                [[analysis]]
kind = \"simulate\"
name = \"settle\"
t_end = 1000
                samples = 2
method = \"etdrk4\"
dt = 0.05
                initial = { kind = \"partition\", sizes = [128, 128], values = [[1.0, 0.0], [0.3, -0.7]] }
                [[analysis]]
kind = \"relative-equilibrium\"
name = \"state\"
                from = \"settle\"
eigenvalues = 4
                continuation = { parameter = \"beta\", range = [-1.71, -1.69], step = 0.01 }
";
    models_agree(
        ("ginzburg-landau", "clusterfold_ginzburg_landau_plugin"),
        "plugin-cli-relative-equilibrium",
        body,
        &[
            "state/relative_equilibrium.json",
            "state/state.csv",
            "state/branch.csv",
            "state/events.csv",
        ],
    );
}

#[test]
fn a_panicking_rhs_is_caught_and_the_host_carries_on() {
    let model = broken("panic-rhs").unwrap();
    let mut dx = vec![0.0; 3];
    let error = model.eval(&[1.0, 2.0, 3.0], &[1.0], &mut dx).unwrap_err();
    assert_eq!(
        error,
        FieldError::Panic {
            plugin: "broken".into(),
            call: "rhs",
            message: "deliberate panic in rhs".into()
        }
    );
    // The process survived: the same library still serves healthy models.
    let healthy = broken("none").unwrap();
    healthy.eval(&[1.0, 2.0, 3.0], &[2.0], &mut dx).unwrap();
    assert_eq!(dx, vec![-2.0, -4.0, -6.0]);
}

#[test]
fn a_nan_returning_rhs_is_reported_with_its_component() {
    let model = broken("nan-rhs").unwrap();
    let mut dx = vec![0.0; 3];
    let error = model.eval(&[1.0, 2.0, 3.0], &[1.0], &mut dx).unwrap_err();
    assert_eq!(
        error,
        FieldError::NonFiniteOutput {
            plugin: "broken".into(),
            call: "rhs",
            component: 2
        }
    );
    assert_eq!(
        error.to_string(),
        "plugin `broken` returned a non-finite value from `rhs` at component 2"
    );
}

#[test]
fn a_nan_appearing_during_rk4_names_the_plugin_call_and_the_time() {
    // RK4 evaluates its stages unchecked and scans the new state; when that fails it replays
    // the step checked, so the error still names the plugin call rather than just the state.
    use clusterfold::framework::integrate::{solve, IntegrationError, Rk4, Sampling, Trajectory};
    let model = broken("nan-late").unwrap();
    let mut trajectory = Trajectory::default();
    let error = solve(
        model.as_ref(),
        &[1.0],
        &Rk4::new(0.01),
        0.0,
        2.0,
        &[1.0, 1.0, 1.0],
        &Sampling::EverySteps(1),
        &mut trajectory,
    )
    .unwrap_err();
    let IntegrationError::Field { time, source } = &error else {
        panic!("expected the plugin's error, got {error}");
    };
    assert_eq!(
        source,
        &FieldError::NonFiniteOutput {
            plugin: "broken".into(),
            call: "rhs",
            component: 2
        }
    );
    // x_0 = exp(-t) falls below 0.5 at t = ln 2; the failing step starts within one step of it.
    assert!((time - std::f64::consts::LN_2).abs() < 0.011, "time {time}");
    // Every sample delivered before the failure is finite.
    assert!(trajectory.states.iter().all(|v| v.is_finite()));
}

#[test]
fn an_error_in_rhs_carries_the_plugins_message() {
    let model = broken("error-rhs").unwrap();
    let error = model
        .eval(&[1.0, 2.0, 3.0], &[1.0], &mut [0.0; 3])
        .unwrap_err();
    assert_eq!(
        error.to_string(),
        "plugin `broken` failed in `rhs`: state outside the domain of the field: deliberate error in rhs"
    );
}

#[test]
fn create_failures_carry_the_plugins_message() {
    let err = broken("error-create").err().unwrap();
    assert_eq!(
        err.to_string(),
        "plugin `broken`: model option `options.fault`: deliberate failure in create"
    );
    let err = broken("panic-create").err().unwrap();
    assert_eq!(
        err.to_string(),
        "plugin `broken`: panicked in create: deliberate panic in create"
    );
}

#[test]
fn wrong_abi_version_is_refused() {
    let path = library("clusterfold_wrong_abi_plugin");
    let err = DynamicPlugin::load(&path).unwrap_err();
    assert_eq!(
        err,
        PluginError::AbiVersion {
            path: path.clone(),
            found: 999,
            expected: clusterfold::framework::plugin::abi::ABI_VERSION
        }
    );
}

/// The C library this test process has loaded: a real shared library without our entry symbol.
fn libc_path() -> std::path::PathBuf {
    let maps = std::fs::read_to_string("/proc/self/maps").unwrap();
    maps.lines()
        .filter_map(|l| l.split_whitespace().nth(5))
        .find(|p| p.contains("libc.so") || p.contains("libc-"))
        .map(Into::into)
        .expect("libc is mapped into every test process on Linux")
}

#[test]
fn missing_file_non_library_and_missing_symbol_are_told_apart() {
    let missing = Path::new("/nonexistent/libmodel.so");
    assert_eq!(
        DynamicPlugin::load(missing).unwrap_err(),
        PluginError::NotFound {
            path: missing.into()
        }
    );
    let dir = scratch("not-a-library");
    let text = dir.join("libfake.so");
    std::fs::write(&text, "this is not ELF").unwrap();
    assert!(matches!(
        DynamicPlugin::load(&text).unwrap_err(),
        PluginError::NotALibrary { .. }
    ));
    let libc = libc_path();
    assert_eq!(
        DynamicPlugin::load(&libc).unwrap_err(),
        PluginError::MissingEntry { path: libc }
    );
    // A directory and a device have their own messages, not "does not exist".
    let error = DynamicPlugin::load(&dir).unwrap_err();
    assert_eq!(
        error,
        PluginError::NotAFile {
            path: dir.clone(),
            what: "a directory"
        }
    );
    assert!(error
        .to_string()
        .ends_with("is a directory, not a shared library file"));
    assert!(matches!(
        DynamicPlugin::load(Path::new("/dev/null")).unwrap_err(),
        PluginError::NotAFile {
            what: "a device, socket or FIFO",
            ..
        }
    ));
    // A relative path is opened as that file (made absolute), never looked up on the
    // loader's search path: the error names the absolute path.
    let relative = Path::new("no-such-dir-here/libmodel.so");
    let PluginError::NotFound { path } = DynamicPlugin::load(relative).unwrap_err() else {
        panic!("a missing relative path is not NotFound");
    };
    assert!(path.is_absolute() && path.ends_with(relative), "{path:?}");
}

#[test]
fn inspect_prints_metadata_and_refuses_a_non_library() {
    let output = Command::new(env!("CARGO_BIN_EXE_clusterfold"))
        .arg("inspect")
        .arg(library("clusterfold_stuart_landau_plugin"))
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = String::from_utf8_lossy(&output.stdout);
    let version = format!(
        "(ABI version {})",
        clusterfold::framework::plugin::abi::ABI_VERSION
    );
    assert!(text.contains(&version), "{text}");
    assert!(text.contains("stuart-landau"), "{text}");
    assert!(text.contains("alpha    default 1.12"), "{text}");

    let dir = scratch("inspect");
    let file = dir.join("notes.txt");
    std::fs::write(&file, "plain text").unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_clusterfold"))
        .arg("inspect")
        .arg(&file)
        .output()
        .unwrap();
    assert!(!output.status.success());
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains("is not a loadable shared library"),
        "{message}"
    );
}

#[test]
fn simulate_reports_a_plugin_panic_with_its_time() {
    let dir = scratch("plugin-panic");
    let config = format!(
        "[model]\npath = {:?}\nunits = 3\noptions = {{ fault = \"panic-rhs\" }}\n\
         [[analysis]]\nkind = \"simulate\"\nname = \"p\"\nt_end = 1\ninitial = {{ kind = \"sync\" }}\n",
        library("clusterfold_broken_plugin").display().to_string()
    );
    std::fs::write(dir.join("run.toml"), config).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_clusterfold"))
        .args(["run", "--quiet", "--out"])
        .arg(&dir)
        .arg(dir.join("run.toml"))
        .output()
        .unwrap();
    assert!(!output.status.success());
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains("evaluating the field at t = 0: plugin `broken` panicked in `rhs`: deliberate panic in rhs"),
        "{message}"
    );
}

#[test]
fn stability_and_scan_are_byte_identical_through_the_loaded_plugin() {
    let body = "units = 4\nparameters = { c2 = 2.0, alpha = 1.12 }\n\
                [[analysis]]\nkind = \"stability\"\nname = \"s\"\nparameters = { beta = -1.5 }\n\
                start = { partition = [2, 2], guess = [[1.04, 0.0], [0.70, 0.37]] }\n\
                [[analysis]]\nkind = \"scan\"\nname = \"g\"\nstart = { partition = [2, 2], guess = [[1.04, 0.0], [0.70, 0.37]] }\n\
                x = { parameter = \"beta\", range = [-1.6, -1.4], points = 5 }\n\
                y = { parameter = \"alpha\", range = [1.10, 1.14], points = 3 }\n\
                [[analysis]]\nkind = \"scan\"\nname = \"n\"\nstart = { state = \"balanced\" }\n\
                curves = [\"balanced-existence\", \"sync-transverse\"]\n\
                x = { parameter = \"beta\", range = [-3.0, 3.0], points = 13 }\n\
                y = { parameter = \"alpha\", range = [-1.5, 2.0], points = 8 }\n";
    // The last scan needs the named state and the closed-form curves: ABI 3 carries them.
    let dir = static_and_dynamic_agree(
        "plugin-analyses",
        body,
        &["s/stability.json", "g/grid.csv", "n/grid.csv"],
    );
    let named = std::fs::read_to_string(dir.join("dynamic/n/grid.csv")).unwrap();
    assert!(
        named.lines().any(|l| l.split(',').nth(2) == Some("1")),
        "{named}"
    );
    let grid = std::fs::read_to_string(dir.join("static/g/grid.csv")).unwrap();
    assert_eq!(
        grid.lines()
            .filter(|l| l.split(',').nth(2) == Some("1"))
            .count(),
        15
    );
}

fn normal_forms(options: &str) -> Result<Box<dyn Model>, ModelError> {
    let plugin = DynamicPlugin::load(&library("clusterfold_normal_forms_plugin")).unwrap();
    plugin.create(&ModelSpec {
        units: None,
        options: options.parse().unwrap(),
    })
}

#[test]
fn a_plugin_chooses_its_parameters_from_its_options() {
    use clusterfold::framework::testing::models::{NormalForm, NormalFormKind};
    use clusterfold::framework::testing::Conformance;
    let plugin = DynamicPlugin::load(&library("clusterfold_normal_forms_plugin")).unwrap();
    let names = |specs: &[clusterfold::framework::model::ParameterSpec]| {
        specs.iter().map(|p| p.name.clone()).collect::<Vec<_>>()
    };
    assert_eq!(names(&plugin.parameters()), ["lambda", "a"]);
    let forms = NormalFormKind::ALL.map(|kind| (kind.name(), kind));
    for (form, kind) in forms {
        for imperfect in [false, true] {
            let loaded = normal_forms(&format!("form = \"{form}\"\nimperfect = {imperfect}"))
                .unwrap_or_else(|e| panic!("{form}: {e}"));
            let native = if imperfect {
                NormalForm::imperfect(kind)
            } else {
                NormalForm::new(kind)
            };
            assert_eq!(
                loaded.parameters(),
                native.parameters(),
                "{form} {imperfect}"
            );
            assert_eq!(loaded.layout(), native.layout(), "{form}");
            assert_eq!(loaded.symmetry(), native.symmetry(), "{form}");
            let p: Vec<f64> = [0.7, -0.3, 0.05][..native.parameters().len()].to_vec();
            Conformance::default()
                .check(&loaded, &p)
                .unwrap_or_else(|e| panic!("{form} {imperfect}: {e}"));
            Conformance::default()
                .check_bit_identical(&native, &loaded, &p)
                .unwrap_or_else(|e| panic!("{form} {imperfect}: {e}"));
        }
    }
    // The loaded imperfect model reads a third parameter value, epsilon, added to x'.
    let loaded = normal_forms("form = \"pitchfork\"\nimperfect = true").unwrap();
    let mut dx = [0.0];
    loaded.eval(&[0.5], &[1.0, 0.0, 0.25], &mut dx).unwrap();
    assert_eq!(dx[0], 0.5 - 0.125 + 0.25);
    for (options, message) in [
        ("form = \"saddle\"", "`saddle` is not one of"),
        ("imperfect = 1", "expected true or false"),
        ("shape = 2", "unknown option"),
    ] {
        let error = normal_forms(options).err().expect(options).to_string();
        assert!(error.contains(message), "{options}: {error}");
    }
}

#[test]
fn a_parameter_that_exists_only_with_an_option_is_continued_through_the_loaded_plugin() {
    // x' = mu x - x^3 + epsilon (mu = lambda - a): the imperfection breaks the pitchfork; the
    // lower branch turns in a fold at mu = 3 (epsilon / 2)^(2/3), x = -(epsilon / 2)^(1/3).
    let dir = scratch("imperfect-pitchfork");
    let model = |options: &str, parameters: &str| {
        format!(
            "[model]\npath = {:?}\noptions = {{ form = \"pitchfork\"{options} }}\n\
             parameters = {{ {parameters} }}\n",
            library("clusterfold_normal_forms_plugin")
                .display()
                .to_string()
        )
    };
    let analysis = "[[analysis]]\nkind = \"continuation\"\nname = \"c\"\nparameter = \"lambda\"\n\
                    range = [-0.5, 1.0]\ndirection = \"down\"\n\
                    start = { partition = [1], guess = [[-1.0]] }\nparameters = { lambda = 1.0 }\n";
    let run = |config: String| {
        std::fs::write(dir.join("run.toml"), config).unwrap();
        let output = Command::new(env!("CARGO_BIN_EXE_clusterfold"))
            .args(["run", "--quiet", "--out"])
            .arg(dir.join("out"))
            .arg(dir.join("run.toml"))
            .output()
            .unwrap();
        let special = std::fs::read_to_string(dir.join("out/c/special_points.csv"));
        (output, special)
    };
    let (output, special) = run(model(", imperfect = true", "epsilon = 0.002") + analysis);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let special = special.unwrap();
    let rows: Vec<Vec<&str>> = special
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 1, "{special}");
    assert_eq!(rows[0][2], "LP", "{special}");
    let lambda: f64 = rows[0][3].parse().unwrap();
    assert!((lambda - 0.03).abs() < 1e-9, "{lambda}");

    // Without the option the model has no `epsilon`, and the config says where it went wrong.
    let (output, _) = run(model("", "epsilon = 0.002") + analysis);
    assert!(!output.status.success());
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains("unknown parameter `epsilon` (this model has: lambda, a)"),
        "{message}"
    );
}

#[test]
fn branches_switched_through_the_loaded_plugin_stop_on_its_observable() {
    // x' = lambda x - x^3: from x = 0 up through the pitchfork at lambda = 0, onto
    // x = +-sqrt(lambda), each half stopped where the plugin's observable |x| reaches 0.5,
    // at lambda = 0.25.
    let dir = scratch("observable-stop");
    let config = format!(
        "[model]\npath = {:?}\noptions = {{ form = \"pitchfork\" }}\n\
         [[analysis]]\nkind = \"continuation\"\nname = \"c\"\nparameter = \"lambda\"\n\
         range = [-0.5, 1.0]\ndirection = \"up\"\nparameters = {{ lambda = -0.5 }}\n\
         start = {{ partition = [1], guess = [[0.0]] }}\nswitch_depth = 1\n\
         stop_at = [{{ observable = \"radius\", value = 0.5 }}]\n",
        library("clusterfold_normal_forms_plugin")
            .display()
            .to_string()
    );
    std::fs::write(dir.join("run.toml"), config).unwrap();
    let run = |file: &str| {
        Command::new(env!("CARGO_BIN_EXE_clusterfold"))
            .args(["run", "--quiet", "--out"])
            .arg(dir.join("out"))
            .arg(dir.join(file))
            .output()
            .unwrap()
    };
    let output = run("run.toml");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/c/record.json")).unwrap())
            .unwrap();
    let branches = record["details"]["branches"].as_array().unwrap();
    let switched: Vec<_> = branches
        .iter()
        .filter(|b| !b["born_at"].is_null())
        .collect();
    assert_eq!(switched.len(), 2, "{branches:?}");
    for branch in &switched {
        assert_eq!(
            branch["stop"]["observable-value"]["observable"], "radius",
            "{branch}"
        );
    }
    let rows = std::fs::read_to_string(dir.join("out/c/branches.csv")).unwrap();
    let header: Vec<&str> = rows.lines().next().unwrap().split(',').collect();
    let x_column = header.iter().position(|h| h.starts_with('x')).unwrap();
    let branch_ends: Vec<(f64, f64)> = (1..=2)
        .map(|b| {
            let last = rows
                .lines()
                .rfind(|l| l.split(',').next() == Some(&b.to_string()))
                .unwrap_or_else(|| panic!("branch {b}:\n{rows}"));
            let cells: Vec<&str> = last.split(',').collect();
            (cells[3].parse().unwrap(), cells[x_column].parse().unwrap())
        })
        .collect();
    for (lambda, x) in &branch_ends {
        assert!((lambda - 0.25).abs() < 1e-9, "{branch_ends:?}");
        assert!((x.abs() - 0.5).abs() < 1e-9, "{branch_ends:?}");
    }
    assert!(branch_ends[0].1 * branch_ends[1].1 < 0.0, "{branch_ends:?}");

    let text = std::fs::read_to_string(dir.join("run.toml"))
        .unwrap()
        .replace("observable = \"radius\"", "observable = \"energy\"");
    std::fs::write(dir.join("bad.toml"), text).unwrap();
    let output = run("bad.toml");
    assert!(!output.status.success());
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains(
            "`analysis[0].stop_at[0].observable` = \"energy\": the model's observables are radius"
        ),
        "{message}"
    );
}

#[test]
fn a_saved_branch_point_or_fold_restarts_a_continuation() {
    // The pitchfork x' = lambda x - x^3: a first run saves its branch point (lambda = 0);
    // a second run from that row follows all four halves through it, with nothing else given:
    // x = 0 both ways and x = +-sqrt(lambda), to the range's ends.
    let dir = scratch("saved-points");
    let plugin = library("clusterfold_normal_forms_plugin")
        .display()
        .to_string();
    let model = |options: &str| format!("[model]\npath = {plugin:?}\noptions = {{ {options} }}\n");
    let continuation = |name: &str, start: &str| {
        format!(
            "[[analysis]]\nkind = \"continuation\"\nname = \"{name}\"\nparameter = \"lambda\"\n\
             range = [-0.5, 1.0]\nparameters = {{ lambda = -0.5 }}\nstart = {start}\n"
        )
    };
    let run = |config: String| {
        std::fs::write(dir.join("run.toml"), config).unwrap();
        Command::new(env!("CARGO_BIN_EXE_clusterfold"))
            .args(["run", "--quiet", "--out"])
            .arg(dir.join("out"))
            .arg(dir.join("run.toml"))
            .output()
            .unwrap()
    };
    let rows = |name: &str, file: &str| -> Vec<Vec<String>> {
        std::fs::read_to_string(dir.join("out").join(name).join(file))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(String::from).collect())
            .collect()
    };
    let succeeded = |output: std::process::Output| {
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        )
    };
    let pitchfork = model("form = \"pitchfork\"");
    succeeded(run(pitchfork.clone()
        + &continuation(
            "trivial",
            "{ partition = [1], guess = [[0.0]] }",
        )));
    let special = rows("trivial", "special_points.csv");
    assert_eq!(special.len(), 1, "{special:?}");
    assert_eq!(special[0][2], "BP");
    let saved = dir
        .join("out/trivial/special_points.csv")
        .display()
        .to_string();
    succeeded(run(pitchfork.clone()
        + &continuation(
            "through",
            &format!("{{ from = {saved:?}, row = 1 }}"),
        )));
    let points = rows("through", "branches.csv");
    let mut ends: Vec<(i64, i64)> = (0..4)
        .map(|b| {
            let last = points
                .iter()
                .rfind(|r| r[0] == b.to_string())
                .unwrap_or_else(|| panic!("branch {b} of {points:?}"));
            let (lambda, x): (f64, f64) = (last[3].parse().unwrap(), last[9].parse().unwrap());
            // An equilibrium, at a range end (branches stop at the first point reaching it).
            assert!((x * (lambda - x * x)).abs() < 1e-9, "{last:?}");
            assert!(lambda >= 1.0 - 1e-9 || lambda <= -0.5 + 1e-9, "{last:?}");
            ((2.0 * lambda).round() as i64, x.round() as i64)
        })
        .collect();
    ends.sort();
    assert_eq!(ends, [(-1, 0), (2, -1), (2, 0), (2, 1)], "{points:?}");

    // The imperfect pitchfork's fold, saved, restarts both ways along the branch's tangent
    // (normal to the parameter there): the lower and the middle branch to lambda = 1.
    let imperfect =
        model("form = \"pitchfork\", imperfect = true") + "parameters = { epsilon = 0.002 }\n";
    let lower = "[[analysis]]\nkind = \"continuation\"\nname = \"lower\"\nparameter = \"lambda\"\n\
                 range = [-0.5, 1.0]\ndirection = \"down\"\nparameters = { lambda = 1.0 }\n\
                 start = { partition = [1], guess = [[-1.0]] }\n";
    succeeded(run(imperfect.clone() + lower));
    let saved = dir
        .join("out/lower/special_points.csv")
        .display()
        .to_string();
    succeeded(run(imperfect.clone()
        + &continuation(
            "fold",
            &format!("{{ from = {saved:?}, row = 1 }}"),
        )));
    let points = rows("fold", "branches.csv");
    let first = &points[0];
    assert!(
        (first[3].parse::<f64>().unwrap() - 0.03).abs() < 1e-9,
        "{first:?}"
    );
    let mut ends: Vec<f64> = (0..2)
        .map(|b| {
            let last = points.iter().rfind(|r| r[0] == b.to_string()).unwrap();
            let (lambda, x): (f64, f64) = (last[3].parse().unwrap(), last[9].parse().unwrap());
            assert!(lambda >= 1.0 - 1e-9, "{last:?}");
            assert!((lambda * x - x.powi(3) + 0.002).abs() < 1e-9, "{last:?}");
            x
        })
        .collect();
    ends.sort_by(f64::total_cmp);
    assert!(
        ends[0] < -0.99 && (-0.01..0.0).contains(&ends[1]),
        "{ends:?}"
    );

    // Bad restarts are named at their keys.
    for (start, message) in [
        (
            format!("{{ from = {saved:?}, row = 2 }}"),
            "`analysis[0].start.row` = 2: ",
        ),
        (
            format!("{{ from = {saved:?} }}"),
            "`analysis[0].start.row` = (missing)",
        ),
        (
            format!("{{ from = {saved:?}, row = 1, state = \"sync\" }}"),
            "`analysis[0].start.state` = (set): a start `from` a saved point takes its state",
        ),
        (
            "{ from = \"nowhere.csv\", row = 1 }".to_string(),
            "`analysis[0].start.from` = \"nowhere.csv\": cannot read",
        ),
    ] {
        let output = run(imperfect.clone() + &continuation("bad", &start));
        assert!(!output.status.success(), "{start}");
        let text = String::from_utf8_lossy(&output.stderr);
        assert!(text.contains(message), "{start}: {text}");
    }
    let output = run(imperfect.clone()
        + &continuation("bad", &format!("{{ from = {saved:?}, row = 1 }}"))
            .replace("parameter = \"lambda\"", "parameter = \"a\""));
    assert!(!output.status.success());
    assert!(
        String::from_utf8_lossy(&output.stderr)
            .contains("the point was saved on a branch in `lambda`, this continuation is in `a`"),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// A branch of periodic orbits through a loaded plugin is the statically linked one, bit for
/// bit: the subcritical Hopf normal form from its Hopf point through its fold of cycles.
#[test]
fn periodic_orbits_through_a_loaded_plugin_are_bit_identical_to_static_ones() {
    use clusterfold::framework::orbits::{
        continue_orbits, orbit_from_hopf, CollocationMesh, OrbitBranch, OrbitOptions,
        PeriodicOrbitProblem,
    };
    use clusterfold::framework::reduce::ClusterField;
    use clusterfold::framework::symmetry::Partition;
    use clusterfold::framework::testing::models::{NormalForm, NormalFormKind};
    let branch = |model: &dyn Model| -> OrbitBranch {
        let field = ClusterField::new(model, Partition::new(&[1]).unwrap()).unwrap();
        let mesh = CollocationMesh::uniform(16, 4).unwrap();
        let mut problem = PeriodicOrbitProblem::new(field, 0, vec![0.0, 0.0], mesh, false);
        let (z, t) = orbit_from_hopf(&mut problem, &[0.0, 0.0], 0.0, 0.0, 0.02, 1e-11).unwrap();
        let mut options = OrbitOptions::within(-1.0, 0.3);
        options.continuation.max_points = 60;
        continue_orbits(&problem, &z, &t, &options, |_| true)
    };
    let loaded = normal_forms("form = \"subcritical-hopf\"").unwrap();
    let native = NormalForm::new(NormalFormKind::SubcriticalHopf);
    let (a, b) = (branch(loaded.as_ref()), branch(&native));
    assert_eq!(a.special.len(), 1, "the fold of cycles: {:?}", a.special);
    assert!(
        a.points.len() > 10,
        "{} points, {:?}",
        a.points.len(),
        a.stop
    );
    assert_eq!(a, b);
}

/// The Brusselator test plugin (a model with S_N alone, no phase rotation): loaded, it passes
/// the conformance check and is the framework's model bit for bit, and a continuation of its
/// synchronized state with periodic orbits (born at the Hopf and the oscillatory transverse
/// point) through the loaded library writes the tables the statically linked model writes.
#[test]
fn the_loaded_brusselator_and_its_periodic_orbits_are_the_static_ones_byte_for_byte() {
    use clusterfold::framework::analysis::{self, Interrupt, RunOptions};
    use clusterfold::framework::config::Config;
    use clusterfold::framework::plugin::{BuiltinModel, Registry};
    use clusterfold::framework::testing::models::Brusselator;
    use clusterfold::framework::testing::Conformance;

    let plugin = DynamicPlugin::load(&library("clusterfold_brusselator_plugin")).unwrap();
    let spec = ModelSpec {
        units: Some(3),
        options: toml::Table::new(),
    };
    let loaded = plugin.create(&spec).unwrap();
    let native = Brusselator::new(3);
    let p = Parameters::defaults(native.parameters())
        .with("ky", 0.3)
        .unwrap();
    let report = Conformance::default()
        .check(loaded.as_ref(), p.values())
        .unwrap();
    assert_eq!(report.named_states_solved, ["sync"]);
    Conformance::default()
        .check_bit_identical(&native, &loaded, p.values())
        .unwrap();

    let dir = scratch("plugin-brusselator-orbits");
    let body = "units = 3\nparameters = { a = 1.3, b = 1.8, kx = -0.5 }\n\
                [[analysis]]\nkind = \"continuation\"\nname = \"sync\"\nparameter = \"b\"\n\
                range = [1.8, 3.0]\nstart = { state = \"sync\" }\ndirection = \"up\"\n\
                [analysis.orbits]\nintervals = 16\nmax_points = 20\n";
    std::fs::write(
        dir.join("static.toml"),
        format!("[model]\nplugin = \"brusselator\"\n{body}"),
    )
    .unwrap();
    let mut registry = Registry::new();
    registry.register(BuiltinModel {
        name: "brusselator",
        version: "static",
        description: "the framework's Brusselator test model",
        parameters: || Brusselator::new(1).parameters().to_vec(),
        create: |spec| Ok(Box::new(Brusselator::new(spec.required_units()?))),
    });
    let config = Config::load(&dir.join("static.toml")).unwrap();
    let options = RunOptions {
        show_progress: false,
        plots: false,
        ..RunOptions::new(dir.join("static"))
    };
    analysis::run(&config, &registry, &options, &Interrupt::new(), &mut |_| {}).unwrap();

    let library = library("clusterfold_brusselator_plugin");
    run_cli(&dir, "dynamic", &loaded_config(&library, body));
    for file in [
        "special_points.csv",
        "branches.csv",
        "orbits.csv",
        "orbit_special_points.csv",
        "orbits.npy",
    ] {
        let a = std::fs::read(dir.join("static/sync").join(file)).unwrap();
        let b = std::fs::read(dir.join("dynamic/sync").join(file)).unwrap();
        assert!(
            a == b,
            "{file} differs between the static and the loaded model"
        );
    }
    // the 2-1 orbits from the transverse point and the sync orbits from the Hopf point
    let orbits = std::fs::read_to_string(dir.join("static/sync/orbits.csv")).unwrap();
    for start in [",T,2-1,0,", ",HB,3,0,"] {
        assert!(orbits.contains(start), "no row `{start}`: {orbits}");
    }
}
