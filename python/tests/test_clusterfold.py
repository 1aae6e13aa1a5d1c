"""The Python package against the CLI (the same files, bit for bit), the model equations in
closed form, finite differences, and the error messages the CLI prints."""

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import clusterfold

FIG5 = "examples/paper/fig5_four_oscillators.toml"
PAPER = {"c2": 2.0, "alpha": 1.12, "beta": -2.0}


def files(directory: Path):
    return sorted(p.relative_to(directory) for p in directory.rglob("*") if p.is_file())


def test_a_run_writes_the_files_of_the_cli_and_reads_them_back_bit_for_bit(root, cli, tmp_path):
    config = root / FIG5
    results = clusterfold.run(config, tmp_path / "python", overrides=["output.plots=false"])
    subprocess.run(
        [cli, "run", "--quiet", "--out", tmp_path / "cli", "--set", "output.plots=false", config],
        check=True,
    )
    (name, result), = results.items()
    assert name == "fig5a-four-oscillators" and result.kind == "atlas"
    assert result.status == "completed" and result.record["status"] == "completed"
    python_dir, cli_dir = tmp_path / "python" / name, tmp_path / "cli" / name
    assert files(python_dir) == files(cli_dir)
    for path in files(python_dir):
        if path.name != "record.json":  # its times and paths differ
            assert (python_dir / path).read_bytes() == (cli_dir / path).read_bytes(), path
    branches = result["branches"]
    again = clusterfold.read_table(cli_dir / "branches.csv")
    assert list(branches) == list(again)
    for column, values in branches.items():
        assert values.dtype == again[column].dtype
        if values.dtype == np.float64:
            assert values.tobytes() == again[column].tobytes(), column
    # The four-oscillator atlas: sync, 3-1 and 2-2 branches and the 2-1-1 ones born on them;
    # beta within the range.
    assert set(branches["partition"]) == {"4", "3-1", "2-2", "2-1-1"}
    assert branches["beta"].min() >= -4.0 and branches["beta"].max() <= -0.8
    assert set(result["special_points"]["kind"]) <= {"LP", "BP", "HB", "T"}


def test_a_config_given_as_text_and_its_errors_carry_the_cli_message(cli, tmp_path):
    text = '[model]\nplugin = "stuart-landau"\nunits = 4\n[[analysis]]\nkind = "simulate"\nt_end = -1.0\n'
    text += 'initial = { kind = "random", seed = 1 }\n'
    with pytest.raises(clusterfold.ClusterfoldError) as raised:
        clusterfold.run(text, tmp_path)
    (tmp_path / "bad.toml").write_text(text)
    cli_run = subprocess.run([cli, "check", tmp_path / "bad.toml"], capture_output=True, text=True)
    assert cli_run.returncode != 0
    message = str(raised.value)
    assert "<config>.toml:6:" in message and "t_end" in message
    # The same words as the CLI's, the file name aside.
    assert message.replace("<config>.toml", str(tmp_path / "bad.toml")) in cli_run.stderr
    with pytest.raises(clusterfold.ClusterfoldError, match="no-such-model"):
        clusterfold.Model("no-such-model", units=2)
    with pytest.raises(clusterfold.ClusterfoldError, match="has 3 values; the model's dimension is 8"):
        clusterfold.Model("stuart-landau", units=4).eval([1.0, 2.0, 3.0])


def test_results_go_where_the_cli_puts_them_and_json_outputs_are_read(tmp_path, monkeypatch):
    # `[output] directory` is relative to the working directory, as for the CLI.
    monkeypatch.chdir(tmp_path)
    text = (
        '[model]\nplugin = "stuart-landau"\nunits = 4\n[output]\ndirectory = "relative-out"\n'
        'plots = false\n[[analysis]]\nkind = "stability"\nname = "sync"\n'
        'start = { state = "sync" }\n'
    )
    (result,) = clusterfold.run(text).values()
    assert result.directory.resolve() == (tmp_path / "relative-out" / "sync").resolve()
    stability = result["stability"]
    assert stability == clusterfold.read_results(tmp_path / "relative-out/sync").extra["stability"]
    with pytest.raises(KeyError, match="wrote"):
        result["branches"]


def test_the_field_is_the_stuart_landau_equation_and_the_jacobian_its_derivative():
    model = clusterfold.Model("stuart-landau", units=3, parameters=PAPER)
    assert model.parameters == PAPER and model.dimension == 6 and model.units == 3
    rng = np.random.default_rng(7)
    x = rng.normal(size=6)
    w = x[0::2] + 1j * x[1::2]
    kappa = PAPER["alpha"] + 1j * PAPER["beta"]
    dw = w - (1 + 1j * PAPER["c2"]) * abs(w) ** 2 * w + kappa * (w.mean() - w)
    f = model.eval(x)
    assert np.allclose(f[0::2], dw.real, rtol=0, atol=1e-14)
    assert np.allclose(f[1::2], dw.imag, rtol=0, atol=1e-14)
    h = 1e-6
    columns = [(model.eval(x + h * e) - model.eval(x - h * e)) / (2 * h) for e in np.eye(6)]
    assert np.abs(model.jacobian(x) - np.array(columns).T).max() < 1e-8
    model.set_parameters(beta=-1.0)
    assert model.parameters["beta"] == -1.0


def test_cluster_states_their_stability_and_their_branch():
    model = clusterfold.Model("stuart-landau", units=16, parameters=PAPER)
    # Sync: |W| = 1 rotating at -c2.
    sync = model.solve("sync")
    assert sync.partition == [16]
    assert abs(math.hypot(*sync.clusters) - 1.0) < 1e-12 and abs(sync.frequency + 2.0) < 1e-12
    # The 12-4 state of the ClusterState docs is stable; a guess that collapses is refused.
    state = model.solve([12, 4], [0.82, 0.24, 1.10, -0.22])
    assert state.residual < 1e-10
    stability = model.stability(state)
    assert stability["unstable"] == 0 and stability["orbit_size"] == 1820.0
    assert [c["cluster"] for c in stability["integrity"]] == [1, 2]
    with pytest.raises(clusterfold.ClusterfoldError, match="merged"):
        model.solve([12, 4], [1.0, 0.0, -0.6, 0.5])
    # Its branch up in beta ends exactly on the bound, its transverse point numbered from 1.
    branch = model.continue_branch(state, "beta", (-2.5, -1.5))
    assert branch["stop"] == "parameter-bound" and branch["parameter"][-1] == -1.5
    assert branch["clusters"].shape == (len(branch["parameter"]), 4)
    assert np.all(np.diff(branch["parameter"]) > 0)
    assert all(s["kind"]["kind"] in {"LP", "BP", "HB", "T"} for s in branch["special"])
    assert all(s["kind"]["cluster"] >= 1 for s in branch["special"] if s["kind"]["kind"] == "T")


def test_a_loaded_plugin_evaluates_as_the_built_in_model_bit_for_bit(stuart_landau_library):
    built_in = clusterfold.Model("stuart-landau", units=5, parameters=PAPER)
    loaded = clusterfold.Model(plugin=stuart_landau_library, units=5, parameters=PAPER)
    assert loaded.name == "stuart-landau" and loaded.parameters == built_in.parameters
    x = np.random.default_rng(3).normal(size=10)
    assert loaded.eval(x).tobytes() == built_in.eval(x).tobytes()
    assert loaded.jacobian(x).tobytes() == built_in.jacobian(x).tobytes()
    assert loaded.solve("sync").clusters.tobytes() == built_in.solve("sync").clusters.tobytes()


def test_the_fig6_example_redraws_the_diagram(root, tmp_path):
    pytest.importorskip("matplotlib")
    script = root / "python/examples/fig6.py"
    out = tmp_path / "fig6.png"
    package = Path(clusterfold.__file__).parents[1]
    environment = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": str(package)}
    subprocess.run([sys.executable, script, out], check=True, cwd=root, env=environment)
    assert out.stat().st_size > 10_000


def test_plot_redraws_a_diagram_as_the_cli_does_and_refuses_a_bad_coordinate(root, cli, tmp_path):
    results = clusterfold.run(root / FIG5, tmp_path / "run")
    directory = results["fig5a-four-oscillators"].directory
    written = clusterfold.plot(directory, coordinate="norm", format="svg")
    assert written == [directory / "bifurcation.svg"]
    ours = written[0].read_bytes()
    subprocess.run([cli, "plot", directory, "-y", "norm", "--format", "svg"], check=True)
    assert written[0].read_bytes() == ours
    assert b"norm per unit" in ours
    with pytest.raises(clusterfold.ClusterfoldError, match="has no such column"):
        clusterfold.plot(directory, coordinate="x")
