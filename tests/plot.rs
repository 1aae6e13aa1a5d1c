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

fn run_example(example: &str, out: &Path) {
    let config = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/paper")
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

/// Every `bifurcation.png` below `dir`.
fn diagrams(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            found.extend(diagrams(&path));
        } else if path.file_name().is_some_and(|n| n == "bifurcation.png") {
            found.push(path);
        }
    }
    found.sort();
    found
}

/// An atlas (Fig. 5), continuations of two states (Fig. 2) and a continuation with periodic
/// orbits (Fig. 3): `plot` on a run's output directory redraws each analysis's diagram from
/// its saved tables (and orbit profiles) to the same bytes the run wrote.
#[test]
fn plot_redraws_the_examples_diagrams_byte_for_byte() {
    let dir = scratch("examples");
    for example in [
        "fig5_four_oscillators.toml",
        "fig2_two_oscillator_cuts.toml",
        "fig3_periodic_orbits.toml",
    ] {
        let out = dir.join(example.trim_end_matches(".toml"));
        run_example(example, &out);
        let drawn = diagrams(&out);
        assert!(!drawn.is_empty(), "{example} drew no diagram");
        let before: Vec<Vec<u8>> = drawn.iter().map(|p| std::fs::read(p).unwrap()).collect();
        for p in &drawn {
            std::fs::remove_file(p).unwrap();
        }
        let output = plot(&[out.to_str().unwrap()]);
        assert!(output.status.success(), "{}", stderr(&output));
        assert_eq!(
            diagrams(&out),
            drawn,
            "{example}: not every diagram redrawn"
        );
        for (path, bytes) in drawn.iter().zip(&before) {
            assert!(
                std::fs::read(path).unwrap() == *bytes,
                "{} differs from the run's own",
                path.display()
            );
        }
    }
}

/// Another coordinate changes the picture and names its axis; SVG carries the legend as text;
/// bad choices are refused with what would work.
#[test]
fn plot_draws_other_coordinates_in_svg_and_names_what_it_cannot_do() {
    let dir = scratch("choices");
    run_example("fig5_four_oscillators.toml", &dir);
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
