//! The custom-plugin kit (`examples/custom-plugin`): built as its own crate outside the
//! workspace, its example config runs through the CLI, and the loaded model is the
//! FitzHugh-Nagumo ensemble it claims to be.

mod support;

use std::process::Command;

use clusterfold::framework::model::{Model, Parameters, VectorField};
use clusterfold::framework::plugin::{DynamicPlugin, ModelFactory, ModelSpec};
use clusterfold::framework::random::Random;
use support::{custom_plugin_library, scratch};

/// The library path as the kit's `simulate.toml` writes it (relative to the config's directory).
const CONFIG_LIBRARY: &str = "\"target/debug/libclusterfold_fitzhugh_nagumo.so\"";

fn loaded_model(units: usize) -> Box<dyn Model> {
    DynamicPlugin::load(custom_plugin_library())
        .unwrap()
        .create(&ModelSpec {
            units: Some(units),
            options: toml::Table::new(),
        })
        .unwrap()
}

#[test]
fn the_kits_simulate_config_runs_through_the_cli() {
    let library = custom_plugin_library();
    let example = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/custom-plugin/simulate.toml");
    let text = std::fs::read_to_string(&example).unwrap();
    assert!(
        text.contains(CONFIG_LIBRARY),
        "simulate.toml no longer names {CONFIG_LIBRARY}"
    );
    let text = text.replace(
        CONFIG_LIBRARY,
        &format!("{:?}", library.display().to_string()),
    );

    // What the run should produce, read from the config itself.
    let table: toml::Table = text.parse().unwrap();
    let units = table["model"]["units"].as_integer().unwrap() as usize;
    let analysis = &table["analysis"].as_array().unwrap()[0];
    let name = analysis["name"].as_str().unwrap();
    let samples = analysis["samples"].as_integer().unwrap() as u64;

    let dir = scratch("custom-plugin");
    let config = dir.join("simulate.toml");
    std::fs::write(&config, &text).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_clusterfold"))
        .args(["run", "--quiet", "--out"])
        .arg(&dir)
        .arg(&config)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );

    let results = dir.join(name);
    let bytes = std::fs::read(results.join("trajectory.npy")).unwrap();
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    assert_eq!(npy.shape(), &[samples, 2 * units as u64]);

    let record: serde_json::Value =
        serde_json::from_slice(&std::fs::read(results.join("record.json")).unwrap()).unwrap();
    assert_eq!(record["status"], "completed", "{record:#}");
    assert_eq!(record["model"]["name"], "fitzhugh-nagumo");
    assert_eq!(record["model"]["units"], units);
    assert_eq!(record["model"]["analytic_jacobian"], true);

    // The stability analysis of the synchronized equilibrium: no phase rotation, so no
    // frequency and no neutral mode; one unit's complex pair is unstable (the units oscillate)
    // and the integrity exponents, 19 copies, are that pair shifted by -K/2 = -0.05.
    let stability: serde_json::Value = serde_json::from_slice(
        &std::fs::read(dir.join("sync-equilibrium/stability.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(stability["state"]["frequency"], serde_json::Value::Null);
    assert_eq!(
        stability["eigenvalues"]["neutral"]
            .as_array()
            .unwrap()
            .len(),
        0
    );
    assert_eq!(stability["unstable"]["reduced"], 2);
    assert_eq!(stability["unstable"]["integrity"], 38);
    let reduced = stability["eigenvalues"]["system_orbit"][0][0]
        .as_f64()
        .unwrap();
    let integrity = stability["eigenvalues"]["integrity"][0]["exponents"][0][0]
        .as_f64()
        .unwrap();
    assert!(
        (reduced - integrity - 0.05).abs() < 1e-8,
        "{reduced} {integrity}"
    );
}

#[test]
fn the_loaded_kit_passes_the_conformance_check() {
    use clusterfold::framework::testing::Conformance;
    let model = loaded_model(5);
    let p = Parameters::defaults(model.parameters());
    let report = Conformance::default()
        .check(model.as_ref(), p.values())
        .unwrap_or_else(|failure| panic!("{failure}"));
    // The kit declares the mean-field structure: its weighted evaluation is checked too.
    assert!(report.mean_field.is_some(), "{report:?}");
}

#[test]
fn the_loaded_model_is_the_fitzhugh_nagumo_ensemble() {
    let model = loaded_model(5);
    assert_eq!(model.info().name, "fitzhugh-nagumo");
    assert_eq!(model.dimension(), 10);
    assert!(model.symmetry().permutes_units());
    assert!(!model.symmetry().has_phase_rotation());
    assert_eq!(model.layout().component_names, ["u", "v"]);
    assert!(model.has_analytic_jacobian());
    assert_eq!(model.mean_field().map(|m| m.coupling_dimension()), Some(1));

    let p = Parameters::defaults(model.parameters())
        .with("eps", 0.12)
        .and_then(|p| p.with("a", 0.6))
        .and_then(|p| p.with("b", 0.9))
        .and_then(|p| p.with("I", 0.35))
        .and_then(|p| p.with("K", 0.4))
        .unwrap();
    let get = |name: &str| p.get(name).unwrap();
    let (eps, a, b, current, coupling) = (get("eps"), get("a"), get("b"), get("I"), get("K"));

    let mut rng = Random::seeded(29);
    for _ in 0..10 {
        let x: Vec<f64> = (0..10).map(|_| rng.uniform_in(-2.0, 2.0)).collect();
        let mut dx = vec![0.0; 10];
        model.eval(&x, p.values(), &mut dx).unwrap();

        let mean = (0..5).map(|k| x[2 * k]).sum::<f64>() / 5.0;
        for k in 0..5 {
            let (u, v) = (x[2 * k], x[2 * k + 1]);
            let du = u - u.powi(3) / 3.0 - v + current + coupling * (mean - u);
            let dv = eps * (u + a - b * v);
            assert!(
                (dx[2 * k] - du).abs() < 1e-14,
                "du[{k}]: {} vs {du}",
                dx[2 * k]
            );
            assert!(
                (dx[2 * k + 1] - dv).abs() < 1e-14,
                "dv[{k}]: {} vs {dv}",
                dx[2 * k + 1]
            );
        }
    }
}

#[test]
fn inspect_describes_the_kit() {
    let output = Command::new(env!("CARGO_BIN_EXE_clusterfold"))
        .arg("inspect")
        .arg(custom_plugin_library())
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
    assert!(text.contains("fitzhugh-nagumo"), "{text}");
    assert!(text.contains("eps      default 0.08"), "{text}");
}

#[test]
fn fold_curves_of_the_loaded_model_meet_in_the_analytic_cusp() {
    // Sync of the FitzHugh-Nagumo ensemble: v = (u + a)/b and u - u^3/3 - (u + a)/b + I = 0.
    // Its folds lie at u^2 = 1 - 1/b (for b > 1) and the two fold curves meet in a cusp at
    // u = 0, b = 1, I = a/b = a. A test of the continuation on a model without the phase
    // rotation, through the dynamic library.
    use clusterfold::framework::continuation::{
        continue_branch, special_curve, ClusterBranchProblem, Continuation, MeetingKind,
        SpecialKind,
    };
    use clusterfold::framework::equilibria::{ClusterState, Newton};
    use clusterfold::framework::reduce::ClusterField;
    use clusterfold::framework::symmetry::Partition;
    let model = loaded_model(3);
    let p = Parameters::defaults(model.parameters())
        .with("a", 0.7)
        .and_then(|p| p.with("b", 1.5))
        .and_then(|p| p.with("I", 0.0))
        .unwrap()
        .values()
        .to_vec();
    let (b, current) = (
        model
            .parameters()
            .iter()
            .position(|s| s.name == "b")
            .unwrap(),
        model
            .parameters()
            .iter()
            .position(|s| s.name == "I")
            .unwrap(),
    );
    let sync = ClusterState::solve(
        model.as_ref(),
        Partition::synchronized(3),
        &[-1.4, -1.4],
        None,
        &p,
        &Newton::default(),
    )
    .unwrap();
    let field = ClusterField::new(model.as_ref(), sync.partition.clone()).unwrap();
    let mut problem = ClusterBranchProblem::new(field, current, p.clone(), &sync.clusters);
    let z = problem.pack(&sync, 0.0);
    let mut up = vec![0.0; z.len()];
    up[z.len() - 1] = 1.0;
    let branch = continue_branch(&mut problem, &z, &up, &Continuation::within(0.0, 1.2));
    let fold = branch
        .special
        .iter()
        .find(|s| s.kind == SpecialKind::Fold)
        .expect("a fold of sync");
    // u^2 = 1 - 1/b at the fold.
    assert!((fold.state.clusters[0].powi(2) - (1.0 - 1.0 / 1.5)).abs() < 1e-8);
    let field = ClusterField::new(model.as_ref(), sync.partition.clone()).unwrap();
    let problem = ClusterBranchProblem::new(field, current, p, &fold.state.clusters);
    let curve = special_curve(&problem, fold, b, [(0.0, 1.2), (0.5, 2.0)], 0.01, 600).unwrap();
    let cusp = curve
        .meetings
        .iter()
        .find(|m| m.kind == MeetingKind::Cusp)
        .expect("a cusp on the fold curve");
    assert!(
        (cusp.second - 1.0).abs() < 1e-6 && (cusp.first - 0.7).abs() < 1e-6,
        "cusp at I = {}, b = {}",
        cusp.first,
        cusp.second
    );
    assert!(cusp.state.clusters[0].abs() < 1e-4, "{:?}", cusp.state);
    eprintln!("cusp at I = {}, b = {}", cusp.first, cusp.second);
}
