//! `clusterfold plot DIR`: diagrams redrawn from saved files, other coordinates and formats,
//! and clear errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_clusterfold"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clusterfold-plot-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `examples/<example>` (a path below `examples/`) into `out`.
fn run_example(example: &str, out: &Path) {
    let config = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(example);
    let output = binary()
        .args(["run", "--quiet"])
        .arg(&config)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(output.status.success(), "{example}: {}", stderr(&output));
}

fn plot(args: &[&str]) -> Output {
    binary().arg("plot").args(args).output().unwrap()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// Every diagram below `dir`: each `bifurcation.png`, and each picture saved with its data
/// (`<name>.png` with `<name>_diagram.csv`, `map.png` with `map_curves.csv`, `spectrum.png`
/// with `spectrum_eigenvalues.csv`).
fn diagrams(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            found.extend(diagrams(&path));
        } else if name == "bifurcation.png" {
            found.push(path);
        } else if let Some(stem) = name.strip_suffix("_diagram.csv") {
            found.push(path.with_file_name(format!("{stem}.png")));
        } else if name == "map_curves.csv" {
            found.push(path.with_file_name("map.png"));
        } else if name == "spectrum_eigenvalues.csv" {
            found.push(path.with_file_name("spectrum.png"));
        } else if name == "trajectory.npy" && path.with_file_name("record.json").is_file() {
            // A simulation's pictures: the trajectory always, the field and snapshots where
            // the run drew them (their record).
            found.push(path.with_file_name("trajectory.png"));
            let record = std::fs::read_to_string(path.with_file_name("record.json")).unwrap();
            let record: serde_json::Value = serde_json::from_str(&record).unwrap();
            for picture in ["field", "snapshots"] {
                if !record["plots"][picture].is_null() {
                    found.push(path.with_file_name(format!("{picture}.png")));
                }
            }
        }
    }
    found.sort();
    found
}

/// Removes every diagram below `dir`, redraws them with `plot dir` and asserts that each is
/// back, byte for byte.
fn assert_redrawn_byte_for_byte(dir: &Path, what: &str) -> Vec<PathBuf> {
    let drawn = diagrams(dir);
    assert!(!drawn.is_empty(), "{what} drew no diagram");
    let before: Vec<Vec<u8>> = drawn.iter().map(|p| std::fs::read(p).unwrap()).collect();
    for p in &drawn {
        std::fs::remove_file(p).unwrap();
    }
    let output = plot(&[dir.to_str().unwrap()]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(diagrams(dir), drawn, "{what}: not every diagram redrawn");
    for (path, bytes) in drawn.iter().zip(&before) {
        assert!(
            std::fs::read(path).unwrap() == *bytes,
            "{} differs from the run's own",
            path.display()
        );
    }
    drawn
}

/// The shipped examples: atlases (Figs. 5, 6 and the quick start), continuations with curves
/// in two parameters and periodic orbits (Figs. 1-4), scans and stability spectra (Figs. 3, 4),
/// a sweep (Fig. 7), simulations of an ensemble and of a field: `plot` on a run's output
/// directory redraws each analysis's pictures from its saved tables, arrays and orbit
/// profiles to the same bytes the run wrote.
#[test]
fn plot_redraws_the_examples_diagrams_byte_for_byte() {
    let dir = scratch("examples");
    // Every shipped example that runs in a few seconds; the others (the Ginzburg-Landau
    // studies, Fig. 8's N = 100 sweeps, the atlas up to N = 10^4, the 2D field) draw the same
    // kinds of picture and were checked by hand (docs/testing.md).
    for example in [
        "quickstart.toml",
        "two_cluster_simulation.toml",
        "ginzburg-landau/simulate_1d.toml",
        "paper/fig1_pitchfork_curves.toml",
        "paper/fig1_sync_antiphase_c2_0.toml",
        "paper/fig2_two_oscillator_cuts.toml",
        "paper/fig3_asymmetric_maps.toml",
        "paper/fig3_hopf_curve.toml",
        "paper/fig3_periodic_orbits.toml",
        "paper/fig4_balanced_two_vs_four.toml",
        "paper/fig4_bifurcation_curves.toml",
        "paper/fig5_four_oscillators.toml",
        "paper/fig6_sixteen_oscillators.toml",
        "paper/fig7_hysteresis_sixteen.toml",
    ] {
        let out = dir.join(example.trim_end_matches(".toml").replace('/', "-"));
        run_example(example, &out);
        let drawn = assert_redrawn_byte_for_byte(&out, example);
        if example == "paper/fig3_periodic_orbits.toml" {
            // The orbits' amplitude, max - min of |W| over a cycle, instead of their extremes.
            let analysis = out.join("fig3-periodic-orbits");
            let output = plot(&[
                analysis.to_str().unwrap(),
                "--format",
                "svg",
                "-y",
                "range |W|",
            ]);
            assert!(output.status.success(), "{}", stderr(&output));
            let svg = std::fs::read_to_string(analysis.join("bifurcation.svg")).unwrap();
            assert!(
                svg.contains("max - min of |W| (cluster 1) over a cycle"),
                "the range's axis label"
            );
        }
        if example == "paper/fig4_balanced_two_vs_four.toml" {
            let names: Vec<String> = drawn
                .iter()
                .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
                .collect();
            assert_eq!(
                names,
                ["spectrum.png", "spectrum.png", "map.png", "map.png"],
                "{drawn:?}"
            );
            // A map and a spectrum in the vector formats, their legends as text.
            let map = out.join("fig4a-two-oscillators");
            let output = plot(&[map.to_str().unwrap(), "--format", "pdf"]);
            assert!(output.status.success(), "{}", stderr(&output));
            assert!(std::fs::read(map.join("map.pdf"))
                .unwrap()
                .starts_with(b"%PDF-1.4"));
            let spectrum = out.join("fig4-cut-point-2-2");
            let output = plot(&[spectrum.to_str().unwrap(), "--format", "svg"]);
            assert!(output.status.success(), "{}", stderr(&output));
            let svg = std::fs::read_to_string(spectrum.join("spectrum.svg")).unwrap();
            assert!(
                svg.contains("system orbit") && svg.contains("integrity, cluster 2"),
                "the spectrum's legend"
            );
        }
    }
}

/// Every kind of diagram that is saved with its data: a continuation's curves in two
/// parameters (with the cluster singularity marked, and not searched for on the anti-phase
/// state's curve), running exponents, a sweep, stability windows. Each is redrawn from its `<name>_diagram.csv` to the run's own bytes, in SVG too;
/// the cluster singularities are found where the paper's closed form puts them.
const DIAGRAMS: &str = "\
[model]
plugin = \"stuart-landau\"
units = 4
parameters = { c2 = 2.0, alpha = 1.12, beta = -1.6 }

[[analysis]]
kind = \"continuation\"
name = \"curves\"
parameter = \"beta\"
range = [-2.6, -1.0]
start = { state = \"balanced\" }
second_parameter = \"alpha\"
second_range = [0.9, 1.5]

[[analysis]]
kind = \"continuation\"
name = \"sync-curves\"
parameters = { c2 = 0.0, alpha = -0.5, beta = 0.0 }
parameter = \"beta\"
range = [-2.0, 2.0]
start = { state = \"sync\" }
second_parameter = \"alpha\"
second_range = [-1.5, 0.99]

[[analysis]]
kind = \"continuation\"
name = \"anti-phase-curves\"
parameters = { c2 = 0.0, alpha = 0.3, beta = 0.0 }
parameter = \"beta\"
range = [-2.0, 2.0]
start = { state = \"anti-phase\" }
second_parameter = \"alpha\"
second_range = [-1.5, 0.99]

[[analysis]]
kind = \"exponents\"
name = \"exponents\"
initial = { kind = \"partition\", sizes = [2, 2], values = [[1.0, 0.0], [-0.5, 0.6]] }
transient = 20
duration = 40
method = \"rk4\"
dt = 0.01

[[analysis]]
kind = \"sweep\"
name = \"sweep\"
parameter = \"beta\"
range = [-2.76, -2.7]
step = 0.02
settle = 40
noise = 1e-5
seed = 3
initial = { kind = \"sync\" }
across = { parameter = \"alpha\", values = [1.1, 1.14] }

[[analysis]]
kind = \"windows\"
name = \"windows\"
parameter = \"beta\"
range = [-5.0, -0.8]
ensembles = [8, 12]
";

#[test]
fn every_diagram_saved_with_its_data_redraws_and_the_cluster_singularity_is_marked() {
    let dir = scratch("saved-diagrams");
    let config = dir.join("diagrams.toml");
    std::fs::write(&config, DIAGRAMS).unwrap();
    let out = dir.join("out");
    let output = binary()
        .args(["run", "--quiet"])
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let drawn = assert_redrawn_byte_for_byte(&out, "the diagrams config");
    let names: Vec<String> = drawn
        .iter()
        .map(|p| {
            let analysis = p.parent().unwrap().file_name().unwrap().to_string_lossy();
            format!("{analysis}/{}", p.file_name().unwrap().to_string_lossy())
        })
        .collect();
    assert_eq!(
        names,
        [
            "anti-phase-curves/bifurcation.png",
            "anti-phase-curves/curves.png",
            "curves/bifurcation.png",
            "curves/curves.png",
            "exponents/exponents.png",
            "sweep/sweep.png",
            "sync-curves/bifurcation.png",
            "sync-curves/curves.png",
            "windows/windows.png",
        ]
    );

    // The paper's Eqs. (9, 10): at c2 = 2 one singularity in the plotted range, on the 2-2
    // state's junction with sync; at c2 = 0 both, mirror images under beta -> -beta, on
    // sync's transverse curve, and (0, 0), where the coupling vanishes and the units'
    // extra symmetry (complex conjugation at c2 = 0, beta = 0) makes q vanish too.
    let singularities = |analysis: &str| -> Vec<(f64, f64)> {
        let record: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join(analysis).join("record.json")).unwrap())
                .unwrap();
        let mut found: Vec<(f64, f64)> = record["details"]["cluster_singularities"]
            .as_array()
            .unwrap_or_else(|| panic!("{analysis}: no cluster_singularities"))
            .iter()
            .map(|s| (s["beta"].as_f64().unwrap(), s["alpha"].as_f64().unwrap()))
            .collect();
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        found
    };
    let root3 = 3f64.sqrt();
    let close = |found: &[(f64, f64)], expected: &[(f64, f64)]| {
        found.len() == expected.len()
            && found
                .iter()
                .zip(expected)
                .all(|(f, e)| (f.0 - e.0).abs() < 1e-8 && (f.1 - e.1).abs() < 1e-8)
    };
    let found = singularities("curves");
    assert!(
        close(&found, &[(-(2.0 + root3) / 2.0, (2.0 * root3 - 1.0) / 2.0)]),
        "{found:?}"
    );
    let found = singularities("sync-curves");
    assert!(
        close(
            &found,
            &[(-root3 / 2.0, -0.5), (0.0, 0.0), (root3 / 2.0, -0.5)]
        ),
        "{found:?}"
    );
    // The anti-phase state's pitchfork curve (the ellipse 3 alpha^2 - 2 alpha + beta^2 = 0)
    // crosses sync's circle at (0, 0), but the state on it is not synchronized: no search.
    assert_eq!(singularities("anti-phase-curves"), []);
    let data = std::fs::read_to_string(out.join("curves/curves_diagram.csv")).unwrap();
    assert_eq!(data.lines().filter(|l| l.starts_with(",CS,")).count(), 1);

    // Another format, one plot, and the choices refused with what there is.
    let curves = out.join("curves");
    let output = plot(&[
        curves.to_str().unwrap(),
        "--only",
        "curves",
        "--format",
        "svg",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let svg = std::fs::read_to_string(curves.join("curves.svg")).unwrap();
    assert!(svg.contains("cluster singularity"), "no legend entry");
    assert!(!curves.join("bifurcation.svg").exists());
    let output = plot(&[curves.to_str().unwrap(), "-o", "one.png"]);
    assert!(!output.status.success());
    assert!(
        stderr(&output).contains("bifurcation, curves") && stderr(&output).contains("--only"),
        "{}",
        stderr(&output)
    );
    let output = plot(&[curves.to_str().unwrap(), "--only", "spectrum"]);
    assert!(!output.status.success());
    assert!(
        stderr(&output).contains("no plot `spectrum`")
            && stderr(&output).contains("bifurcation, curves"),
        "{}",
        stderr(&output)
    );
    std::fs::write(
        out.join("sweep/sweep_diagram.csv"),
        "curve,label,x,y,stable
0,a,1,?,1
",
    )
    .unwrap();
    let output = plot(&[out.join("sweep").to_str().unwrap()]);
    assert!(!output.status.success());
    assert!(
        stderr(&output).contains("sweep_diagram.csv, line 2") && stderr(&output).contains("`?`"),
        "{}",
        stderr(&output)
    );
}

/// A simulation's trajectory, field and snapshot pictures are redrawn from `trajectory.npy`
/// and `times.npy` to the run's own bytes, and in SVG: held in memory, from every sample;
/// streamed, from every k-th sample of every j-th grid point, read row by row (1D), and from
/// the last sample on the whole grid (2D). A missing array is named.
#[test]
fn a_simulations_pictures_are_redrawn_from_its_saved_trajectory() {
    let dir = scratch("simulation");
    let example = |name: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples/ginzburg-landau")
            .join(name)
    };
    let run = |config: &Path, out: &Path, set: &[&str]| {
        let mut command = binary();
        command
            .args(["run", "--quiet"])
            .arg(config)
            .arg("--out")
            .arg(out);
        for s in set {
            command.args(["--set", s]);
        }
        let output = command.output().unwrap();
        assert!(output.status.success(), "{}", stderr(&output));
    };
    let held = dir.join("held");
    run(
        &example("simulate_1d.toml"),
        &held,
        &[
            "analysis.field.t_end=40.0",
            "analysis.field.snapshots=[0.0, 20.0, 40.0]",
        ],
    );
    let drawn = assert_redrawn_byte_for_byte(&held, "a field simulation");
    let names: Vec<String> = drawn
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["field.png", "snapshots.png", "trajectory.png"]);
    let analysis = held.join("field");
    let output = plot(&[
        analysis.to_str().unwrap(),
        "--only",
        "trajectory",
        "--format",
        "svg",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let svg = std::fs::read_to_string(analysis.join("trajectory.svg")).unwrap();
    assert!(
        svg.contains("|W|") && svg.contains("final state, t = 40"),
        "the trajectory's text"
    );
    assert!(!analysis.join("field.svg").exists());

    // 1024 grid points and 401 samples: the pictures keep every 2nd of each.
    let streamed = dir.join("streamed");
    run(
        &example("simulate_1d.toml"),
        &streamed,
        &[
            "model.options.points=1024",
            "analysis.field.t_end=40.0",
            "analysis.field.stream=true",
            "analysis.field.snapshots=[20.0]",
        ],
    );
    let record = std::fs::read_to_string(streamed.join("field/record.json")).unwrap();
    for stride in ["\"sample_stride\": 2", "\"unit_stride\": 2"] {
        assert!(record.contains(stride), "{record}");
    }
    assert_redrawn_byte_for_byte(&streamed, "a streamed field simulation");
    let streamed_2d = dir.join("streamed-2d");
    run(
        &example("simulate_2d.toml"),
        &streamed_2d,
        &[
            "model.options.points=32",
            "analysis.field-2d.t_end=5.0",
            "analysis.field-2d.stream=true",
        ],
    );
    assert_redrawn_byte_for_byte(&streamed_2d, "a streamed 2D field simulation");

    std::fs::remove_file(analysis.join("times.npy")).unwrap();
    let output = plot(&[analysis.to_str().unwrap()]);
    assert!(!output.status.success());
    assert!(stderr(&output).contains("times.npy"), "{}", stderr(&output));
}

/// Another coordinate changes the picture and names its axis; SVG carries the legend as text;
/// bad choices are refused with what would work.
#[test]
fn plot_draws_other_coordinates_in_svg_and_names_what_it_cannot_do() {
    let dir = scratch("choices");
    run_example("paper/fig5_four_oscillators.toml", &dir);
    let analysis = dir.join("fig5a-four-oscillators");
    let default = std::fs::read(analysis.join("bifurcation.png")).unwrap();
    let second = analysis.join("second.png");
    let output = plot(&[
        analysis.to_str().unwrap(),
        "-y",
        "|W| (cluster 2)",
        "--output",
        second.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_ne!(std::fs::read(&second).unwrap(), default);

    let output = plot(&[analysis.to_str().unwrap(), "--format", "svg", "-y", "norm"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let svg = std::fs::read_to_string(analysis.join("bifurcation.svg")).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..80.min(svg.len())]);
    for text in [
        "stable",
        "unstable",
        "norm per unit",
        "transverse",
        "3-1",
        "beta",
    ] {
        assert!(svg.contains(text), "no `{text}` in the SVG");
    }
    assert!(!svg.contains(">-0<"), "a -0 tick");

    let output = plot(&[analysis.to_str().unwrap(), "-y", "x"]);
    assert!(!output.status.success());
    let message = stderr(&output);
    assert!(
        message.contains("x (cluster 1)") && message.contains("`|W| (cluster 1)`"),
        "{message}"
    );
    let output = plot(&[analysis.to_str().unwrap(), "--format", "eps"]);
    assert!(
        stderr(&output).contains("--format `eps`"),
        "{}",
        stderr(&output)
    );
    let output = plot(&[dir.join("nowhere").to_str().unwrap()]);
    assert!(!output.status.success());
    assert!(stderr(&output).contains("nowhere"), "{}", stderr(&output));
}

/// `[output] diagram_format` and `diagram_coordinate` choose what a run draws; `plot` with the
/// same choice redraws that file to the same bytes; a format no writer has is refused at its
/// key.
#[test]
fn the_output_section_chooses_the_diagrams_format_and_coordinate() {
    let dir = scratch("output");
    let example =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/paper/fig5_four_oscillators.toml");
    let text = std::fs::read_to_string(example).unwrap();
    let config = dir.join("pdf.toml");
    std::fs::write(
        &config,
        format!("{text}\n[output]\ndiagram_format = \"pdf\"\ndiagram_coordinate = \"norm\"\n"),
    )
    .unwrap();
    let output = binary()
        .args(["run", "--quiet"])
        .arg(&config)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let analysis = dir.join("out/fig5a-four-oscillators");
    let pdf = std::fs::read(analysis.join("bifurcation.pdf")).unwrap();
    assert!(pdf.starts_with(b"%PDF-1.4") && pdf.ends_with(b"%%EOF\n"));
    assert!(!analysis.join("bifurcation.png").exists());
    let record: serde_json::Value =
        serde_json::from_slice(&std::fs::read(analysis.join("record.json")).unwrap()).unwrap();
    assert_eq!(
        record["plots"]["bifurcation"]["y"],
        "norm per unit (RMS over the units)"
    );
    assert!(record["files"]
        .as_array()
        .unwrap()
        .iter()
        .any(|f| f == "bifurcation.pdf"));
    std::fs::remove_file(analysis.join("bifurcation.pdf")).unwrap();
    let output = plot(&[analysis.to_str().unwrap(), "--format", "pdf", "-y", "norm"]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(std::fs::read(analysis.join("bifurcation.pdf")).unwrap() == pdf);

    // `check` refuses a bad choice at its key, saying what would do.
    let refused = |output_section: &str| {
        std::fs::write(&config, format!("{text}\n[output]\n{output_section}\n")).unwrap();
        let output = binary().arg("check").arg(&config).output().unwrap();
        assert!(!output.status.success(), "{output_section} accepted");
        stderr(&output)
    };
    let message = refused("diagram_format = \"eps\"");
    assert!(
        message.contains("output.diagram_format") && message.contains("`pdf`"),
        "{message}"
    );
    let message = refused("diagram_coordinate = \"x\"");
    assert!(
        message.contains("output.diagram_coordinate") && message.contains("`Re W`"),
        "{message}"
    );
}
