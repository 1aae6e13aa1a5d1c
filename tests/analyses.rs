//! The stability and scan analyses end to end: outputs, determinism, located errors.

mod support;

use std::process::{Command, Output};

use clusterfold::framework::analysis::{self, Interrupt, RunOptions};
use clusterfold::framework::config::Config;
use support::scratch;

fn run_cli(config: &std::path::Path, out: &std::path::Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_clusterfold"))
        .args(["run", "--quiet", "--out"])
        .arg(out)
        .arg(config)
        .output()
        .unwrap()
}

fn json(path: std::path::PathBuf) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn stability_reports_counts_eigenvalues_and_orbit_size() {
    let dir = scratch("stability");
    let file = dir.join("run.toml");
    std::fs::write(
        &file,
        "[model]\nplugin = \"stuart-landau\"\nunits = 4\nparameters = { c2 = 2.0, alpha = 1.12 }\n\
         [[analysis]]\nkind = \"stability\"\nname = \"balanced\"\nparameters = { beta = -1.5 }\nstart = { state = \"balanced\" }\n\
         [[analysis]]\nkind = \"stability\"\nname = \"sync\"\nparameters = { beta = -2.0 }\nstart = { state = \"sync\" }\n\
         [[analysis]]\nkind = \"stability\"\nname = \"three-one\"\nparameters = { beta = -1.4 }\n\
         start = { partition = [3, 1], guess = [[1.05, 0.0], [0.5, 0.6]] }\n",
    )
    .unwrap();
    let output = run_cli(&file, &dir);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );

    let balanced = json(dir.join("balanced/stability.json"));
    assert_eq!(balanced["partition"], "2-2");
    assert_eq!(balanced["orbit_size"], 6.0);
    // Stable in the full four-oscillator system at this point of the paper's cut (Fig. 5).
    assert_eq!(balanced["unstable"]["total"], 0);
    assert_eq!(
        balanced["eigenvalues"]["system_orbit"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    let integrity = balanced["eigenvalues"]["integrity"].as_array().unwrap();
    assert_eq!(integrity.len(), 2);
    assert_eq!(integrity[0]["multiplicity"], 1);

    // Sync between the two transverse bifurcations: one positive real integrity exponent,
    // repeated N - 1 = 3 times.
    let sync = json(dir.join("sync/stability.json"));
    assert_eq!(sync["unstable"]["reduced"], 0);
    assert_eq!(sync["unstable"]["integrity"], 3);
    assert_eq!(sync["state"]["frequency"], -2.0);
    let exponents = sync["eigenvalues"]["integrity"][0]["exponents"]
        .as_array()
        .unwrap();
    let leading = exponents[0][0].as_f64().unwrap();
    // Eq. (6) at alpha = 1.12, c2 = 2, beta = -2: det = -0.5056, trace = -4.24, so the
    // integrity eigenvalue is (-4.24 + sqrt(4.24^2 + 4 * 0.5056)) / 2.
    let expected = (-4.24 + (4.24f64 * 4.24 + 4.0 * 0.5056).sqrt()) / 2.0;
    assert!((leading - expected).abs() < 1e-8, "{leading} vs {expected}");

    let three_one = json(dir.join("three-one/stability.json"));
    assert_eq!(three_one["partition"], "3-1");
    assert_eq!(three_one["orbit_size"], 4.0);
    assert_eq!(three_one["eigenvalues"]["integrity"][0]["multiplicity"], 2);
    for name in ["balanced", "sync", "three-one"] {
        assert!(dir.join(name).join("spectrum.png").is_file());
        assert_eq!(
            json(dir.join(name).join("record.json"))["status"],
            "completed"
        );
    }
}

fn scan_config(dir: &std::path::Path) -> Config {
    let text = "[model]\nplugin = \"stuart-landau\"\nunits = 4\nparameters = { c2 = 2.0 }\n\
                [[analysis]]\nkind = \"scan\"\nname = \"map\"\nstart = { state = \"balanced\" }\n\
                x = { parameter = \"beta\", range = [-2.4, -1.2], points = 13 }\n\
                y = { parameter = \"alpha\", range = [1.0, 1.3], points = 7 }\n\
                curves = [\"sync-transverse\"]\n";
    let file = dir.join("scan.toml");
    std::fs::write(&file, text).unwrap();
    Config::load(&file).unwrap()
}

#[test]
fn scan_output_is_identical_with_one_and_two_threads() {
    let dir = scratch("scan-threads");
    let config = scan_config(&dir);
    let registry = clusterfold::builtin_registry();
    let run_in = |threads: usize| {
        let out = dir.join(format!("threads-{threads}"));
        let options = RunOptions {
            show_progress: false,
            plots: threads == 2,
            ..RunOptions::new(out.clone())
        };
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| analysis::run(&config, &registry, &options, &Interrupt::new(), &mut |_| {}))
            .unwrap();
        std::fs::read(out.join("map/grid.csv")).unwrap()
    };
    let (one, two) = (run_in(1), run_in(2));
    assert!(one == two, "grid.csv differs between 1 and 2 threads");
    let text = String::from_utf8(one).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "beta,alpha,exists,unstable_reduced,unstable_integrity,unstable,frequency,Re W (cluster 1),Im W (cluster 1),Re W (cluster 2),Im W (cluster 2)"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 13 * 7);
    // Above the sync boundary the balanced state does not exist; at (beta, alpha) = (-1.5, 1.1)
    // it does and is stable (paper Fig. 4b).
    let at = |beta: f64, alpha: f64| {
        rows.iter()
            .find(|r| {
                let v: Vec<f64> = r.split(',').take(2).map(|c| c.parse().unwrap()).collect();
                (v[0] - beta).abs() < 1e-9 && (v[1] - alpha).abs() < 1e-9
            })
            .unwrap()
            .split(',')
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    assert_eq!(at(-2.0, 1.3)[2], "0");
    assert_eq!(at(-1.5, 1.1)[2..6], ["1", "0", "0", "0"]);
    assert!(dir.join("threads-2/map/map.png").is_file());
}

#[test]
fn analysis_errors_are_located() {
    let dir = scratch("analysis-errors");
    let cases = [
        (
            "start = { state = \"splay\" }\n",
            "`analysis[0].start.state` = \"splay\": unknown state `splay` (this model knows: sync, anti-phase, balanced, balanced-other)",
        ),
        (
            "start = { partition = [3, 1], guess = [[1.0, 0.0, 0.5], [0.0, 1.0]] }\n",
            "`analysis[0].start.guess[0]` = [1.0, 0.0, 0.5]: a unit of this model has 2 coordinates (Re W, Im W), got 3",
        ),
        (
            "start = { partition = [3, 2], guess = [[1.0, 0.0], [0.0, 1.0]] }\n",
            "`analysis[0].start.partition` = [3, 2]: cluster sizes [3, 2] add up to 5, the ensemble has 4 units",
        ),
        (
            "parameters = { gamma = 1.0 }\nstart = { state = \"sync\" }\n",
            "`analysis[0].parameters.gamma` = 1: unknown parameter `gamma` (this model has: c2, alpha, beta)",
        ),
    ];
    for (k, (body, expected)) in cases.iter().enumerate() {
        let file = dir.join(format!("case{k}.toml"));
        std::fs::write(&file, format!("[model]\nplugin = \"stuart-landau\"\nunits = 4\n[[analysis]]\nkind = \"stability\"\n{body}")).unwrap();
        let output = Command::new(env!("CARGO_BIN_EXE_clusterfold"))
            .arg("check")
            .arg(&file)
            .output()
            .unwrap();
        assert!(!output.status.success());
        let message = String::from_utf8_lossy(&output.stderr);
        assert!(message.contains(expected), "case {k}: {message}");
    }
    let file = dir.join("curve.toml");
    std::fs::write(
        &file,
        "[model]\nplugin = \"stuart-landau\"\nunits = 2\n[[analysis]]\nkind = \"scan\"\nstart = { state = \"sync\" }\n\
         x = { parameter = \"beta\", range = [-1.0, 1.0], points = 3 }\ny = { parameter = \"alpha\", range = [-1.0, 1.0], points = 3 }\n\
         curves = [\"circle\"]\n",
    )
    .unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_clusterfold"))
        .arg("check")
        .arg(&file)
        .output()
        .unwrap();
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains(
            "curve.toml:9:11: `analysis[0].curves[0]` = \"circle\": this model knows no such curve"
        ),
        "{message}"
    );
}

#[test]
fn the_singularity_example_reproduces_appendix_b_and_bad_keys_are_located() {
    use clusterfold::stuart_landau::analytic;
    let dir = scratch("singularity");
    let example = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/paper/cluster_singularity.toml");
    let output = run_cli(&example, &dir);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    for (c2, name) in [(2.0, "c2-2"), (1.0, "c2-1"), (3.0, "c2-3")] {
        let found = json(dir.join(format!("singularity-{name}/singularity.json")));
        let (alpha, beta) = analytic::cluster_singularities(c2)[1];
        let (a, b) = (
            found["alpha"].as_f64().unwrap(),
            found["beta"].as_f64().unwrap(),
        );
        assert!(
            (a - alpha).abs() < 1e-6 && (b - beta).abs() < 1e-6,
            "c2 = {c2}: ({b}, {a}) vs Appendix B ({beta}, {alpha})"
        );
    }
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "[model]\nplugin = \"stuart-landau\"\nunits = 2\n[[analysis]]\nkind = \"singularity\"\n\
         first = \"beta\"\nsecond = \"gamma\"\nguess = [-1.8, 1.2]\n",
    )
    .unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_clusterfold"))
        .arg("check")
        .arg(&file)
        .output()
        .unwrap();
    assert!(!output.status.success());
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains(
            "`analysis[0].second` = \"gamma\": unknown parameter `gamma` (this model has: c2, alpha, beta)"
        ),
        "{message}"
    );
}

/// The anti-phase state of two oscillators, W_2 = -W_1 with |W_1|^2 = 1 - alpha, scanned from
/// one explicit guess made for alpha = 0.9. Along a row the guess is accepted only near that
/// alpha (farther it is a jump of more than a quarter of the state); every other row is
/// reached from its neighbour row, and every point found is the closed form.
#[test]
fn an_explicit_scan_reaches_rows_its_guess_cannot_from_the_neighbouring_row() {
    let dir = scratch("scan-neighbour-rows");
    let file = dir.join("run.toml");
    let r = 0.1f64.sqrt();
    std::fs::write(
        &file,
        format!(
            "[model]\nplugin = \"stuart-landau\"\nunits = 2\nparameters = {{ c2 = 0.5 }}\n\
             [[analysis]]\nkind = \"scan\"\nname = \"anti\"\n\
             start = {{ partition = [1, 1], guess = [[{r}, 0.0], [{m}, 0.0]], frequency = -0.45 }}\n\
             x = {{ parameter = \"beta\", range = [-0.5, 0.5], points = 3 }}\n\
             y = {{ parameter = \"alpha\", range = [-1.5, 0.9], points = 25 }}\n",
            m = -r
        ),
    )
    .unwrap();
    let output = run_cli(&file, &dir);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let grid = std::fs::read_to_string(dir.join("anti/grid.csv")).unwrap();
    let rows: Vec<Vec<f64>> = grid
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 75);
    for row in &rows {
        let (alpha, exists) = (row[1], row[2]);
        assert_eq!(
            exists, 1.0,
            "no state at alpha = {alpha}, beta = {}",
            row[0]
        );
        let (w1, w2) = ((row[7], row[8]), (row[9], row[10]));
        let amplitude = w1.0.hypot(w1.1);
        assert!(
            (amplitude * amplitude - (1.0 - alpha)).abs() < 1e-8,
            "alpha = {alpha}: |W_1|^2 = {}",
            amplitude * amplitude
        );
        assert!((w1.0 + w2.0).abs() < 1e-8 && (w1.1 + w2.1).abs() < 1e-8);
    }
}
