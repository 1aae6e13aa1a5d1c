"""clusterfold from Python: run TOML-configured analyses and get their results as NumPy
arrays and dicts; build a model, evaluate its field and Jacobian, solve a cluster state,
compute its stability and continue its branch.

    import clusterfold
    results = clusterfold.run("examples/paper/fig6_sixteen_oscillators.toml")
    branches = results["fig6-sixteen-oscillators"].tables["branches"]
    branches["beta"], branches["stable"], branches["Re W (cluster 1)"]

    model = clusterfold.Model("stuart-landau", units=16, parameters={"c2": 2.0, "alpha": 1.12})
    state = model.solve([12, 4], [0.82, 0.24, 1.10, -0.22])
    model.stability(state)["unstable"]

Every result file the CLI writes is read back as it is on disk: `results[name].directory`
holds the files themselves. Errors are `ClusterfoldError`, with the CLI's message.
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import ClusterfoldError

__all__ = [
    "ClusterfoldError",
    "AnalysisResult",
    "Model",
    "ClusterState",
    "run",
    "read_results",
    "read_table",
    "models",
    "plot",
    "__version__",
]

__version__ = _native.version()


def models() -> List[str]:
    """The names of the built-in models (`stuart-landau`, `ginzburg-landau`)."""
    return list(_native.models())


def plot(
    directory: Union[str, os.PathLike],
    coordinate: Optional[str] = None,
    format: str = "png",
    output: Optional[Union[str, os.PathLike]] = None,
    only: Optional[str] = None,
) -> List[Path]:
    """Redraws the diagrams of a finished analysis from its saved files, as `clusterfold
    plot` does, and returns the files written: the bifurcation diagram of a `continuation` or
    `atlas` from its branch tables, the diagrams saved with their data (`curves`,
    `exponents`, `sweep`, `windows`, `branch`, each from its `<name>_diagram.csv`), a scan's
    `map`, a `spectrum`, and a simulation's `trajectory`, `field` and `snapshots` (from
    `trajectory.npy`; a streamed run's from the samples and units it drew, read row by row).

    `directory` is an analysis's directory or a run's (every diagram in it is redrawn);
    `coordinate` is what a bifurcation diagram plots against the parameter (`"norm"`,
    `"|W| (cluster 2)"`, `"Re W (cluster 1)"`, `"range |W|"` for max - min over a cycle; the
    diagram's default when None); `format` is
    `"png"`, `"svg"` or `"pdf"`; `output` a file for one plot (default
    `<directory>/<plot>.<format>`); `only` the name of the one plot to redraw.
    """
    written = _native.plot(
        os.fspath(directory),
        coordinate,
        format,
        None if output is None else os.fspath(output),
        only,
    )
    return [Path(p) for p in written]


def read_table(path: Union[str, os.PathLike]) -> Dict[str, np.ndarray]:
    """A CSV file clusterfold wrote, as one array per column, in the header's order.

    A column of integers is int64, a column of numbers float64 (an empty cell is NaN), any
    other column an array of strings. Numbers are read from their shortest round-trip text,
    so they are the bits the run computed.
    """
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    if not rows:
        raise ClusterfoldError(f"{path}: empty table (no header)")
    header, body = rows[0], rows[1:]
    columns: Dict[str, np.ndarray] = {}
    for index, name in enumerate(header):
        cells = [row[index] if index < len(row) else "" for row in body]
        columns[name] = _column(cells)
    return columns


def _column(cells: Sequence[str]) -> np.ndarray:
    try:
        return np.array([int(c) for c in cells], dtype=np.int64)
    except ValueError:
        pass
    try:
        return np.array([float(c) if c != "" else np.nan for c in cells], dtype=np.float64)
    except ValueError:
        return np.array(cells, dtype=str)


@dataclass
class AnalysisResult:
    """One analysis of a run: its record and every table and array it wrote.

    `tables` maps a CSV file's stem (`branches`, `special_points`, `grid`, `sweep`, ...) to
    its columns (see `read_table`); `arrays` maps an NPY file's stem (`trajectory`, `times`,
    ...) to its array; `record` is `record.json` (status, parameters, details, files).
    """

    name: str
    kind: str
    status: str
    summary: str
    directory: Path
    record: Dict[str, Any] = field(default_factory=dict)
    tables: Dict[str, Dict[str, np.ndarray]] = field(default_factory=dict)
    arrays: Dict[str, np.ndarray] = field(default_factory=dict)
    extra: Dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, key: str) -> Any:
        """A table or an array by stem: `result["branches"]`, `result["trajectory"]`."""
        if key in self.tables:
            return self.tables[key]
        if key in self.arrays:
            return self.arrays[key]
        if key in self.extra:
            return self.extra[key]
        raise KeyError(
            f"{key!r}: this {self.kind} analysis wrote "
            f"{sorted([*self.tables, *self.arrays, *self.extra])}"
        )


def read_results(directory: Union[str, os.PathLike]) -> AnalysisResult:
    """The files of one finished analysis directory (with its `record.json`) read back."""
    directory = Path(directory)
    try:
        record = json.loads((directory / "record.json").read_text())
    except FileNotFoundError:
        raise ClusterfoldError(f"{directory}: no record.json (not an analysis directory)") from None
    result = AnalysisResult(
        name=record.get("analysis", directory.name),
        kind=record.get("kind", ""),
        status=record.get("status", ""),
        summary="",
        directory=directory,
        record=record,
    )
    for path in sorted(directory.iterdir()):
        if path.name.startswith("."):
            continue
        if path.suffix == ".csv":
            result.tables[path.stem] = read_table(path)
        elif path.suffix == ".npy":
            result.arrays[path.stem] = np.load(path)
        elif path.suffix == ".json" and path.name != "record.json":
            result.extra[path.stem] = json.loads(path.read_text())
    return result


def run(
    config: Union[str, os.PathLike],
    out: Optional[Union[str, os.PathLike]] = None,
    *,
    overrides: Iterable[str] = (),
    resume: bool = False,
    progress: bool = False,
) -> Dict[str, AnalysisResult]:
    """Runs every analysis of a config, as `clusterfold run` does, and reads the results.

    `config` is a path to a TOML file, or TOML text (anything with a newline); `out` is the
    output directory (default: the config's `[output] directory`, else a new temporary
    directory). `overrides` are `--set` arguments (`"model.parameters.beta=-1.9"`);
    `resume` continues a killed or interrupted scan, sweep, atlas or windows run. Returns
    the results by analysis name, in the config's order. Ctrl-C stops the run (the running
    analysis saves what it has) and raises KeyboardInterrupt.
    """
    text, file = _config_text(config)
    if out is None:
        out = _configured_directory(text) or tempfile.mkdtemp(prefix="clusterfold-")
    reports = _native.run(text, str(file), str(out), list(overrides), resume, progress)
    results: Dict[str, AnalysisResult] = {}
    for report in reports:
        result = read_results(report["directory"])
        result.name = report["name"]
        result.kind = report["kind"]
        result.status = report["status"]
        result.summary = report["summary"]
        results[report["name"]] = result
    return results


def _config_text(config: Union[str, os.PathLike]) -> Tuple[str, Path]:
    if isinstance(config, os.PathLike) or (isinstance(config, str) and "\n" not in config):
        path = Path(config)
        try:
            return path.read_text(), path
        except OSError as error:
            raise ClusterfoldError(f"{path}: cannot read the config: {error.strerror}") from None
    return str(config), Path("<config>.toml")


def _configured_directory(text: str) -> Optional[Path]:
    try:
        import tomllib  # Python >= 3.11
    except ImportError:  # pragma: no cover - older Pythons take a temporary directory
        return None
    try:
        directory = tomllib.loads(text).get("output", {}).get("directory")
    except tomllib.TOMLDecodeError:
        return None  # the run reports the error with its place
    # Relative to the working directory, as for the CLI (not to the config file).
    return None if directory is None else Path(directory)


@dataclass
class ClusterState:
    """A cluster state: one unit state per cluster (`clusters`, k d numbers) of a partition
    of the units into clusters of `partition` sizes, its rotation `frequency` (a relative
    equilibrium) or None, and the residual of its equations."""

    partition: List[int]
    clusters: np.ndarray
    frequency: Optional[float]
    residual: float

    @classmethod
    def _from_json(cls, text: str) -> "ClusterState":
        state = json.loads(text)
        return cls(
            partition=list(state["partition"]),
            clusters=np.array(state["clusters"], dtype=np.float64),
            frequency=state["frequency"],
            residual=state["residual"],
        )

    def _to_json(self) -> str:
        return json.dumps(
            {
                "partition": [int(n) for n in self.partition],
                "clusters": [float(v) for v in np.asarray(self.clusters).ravel()],
                "frequency": None if self.frequency is None else float(self.frequency),
                "residual": float(self.residual),
            }
        )


class Model:
    """A model of the built-in registry, or of a plugin library, with parameter values.

    `Model("stuart-landau", units=16, parameters={"c2": 2.0})`, or
    `Model(plugin="target/release/libmy_model.so", units=4)`; `options` are the model's
    `[model.options]` as a dict (`{"dimension": 1, "points": 256}`).
    """

    def __init__(
        self,
        name: Optional[str] = None,
        *,
        plugin: Optional[Union[str, os.PathLike]] = None,
        units: Optional[int] = None,
        options: Optional[Mapping[str, Any]] = None,
        parameters: Optional[Mapping[str, float]] = None,
    ) -> None:
        self._native = _native.NativeModel(
            name,
            None if plugin is None else str(plugin),
            units,
            _toml_table(options or {}),
            [(key, float(value)) for key, value in (parameters or {}).items()],
        )

    @property
    def name(self) -> str:
        """The model's registry name."""
        return self._native.name

    @property
    def dimension(self) -> int:
        """n, the length of a state."""
        return self._native.dimension

    @property
    def units(self) -> int:
        """The number of units N."""
        return self._native.layout[0]

    @property
    def unit_dimension(self) -> int:
        """Coordinates per unit d."""
        return self._native.layout[1]

    @property
    def components(self) -> List[str]:
        """The names of a unit's coordinates (`Re W`, `Im W`)."""
        return list(self._native.layout[2])

    @property
    def parameters(self) -> Dict[str, float]:
        """The parameter values, in the model's order."""
        return dict(self._native.parameters)

    def set_parameters(self, **values: float) -> "Model":
        """Sets parameters by name; returns the model."""
        for key, value in values.items():
            self._native.set_parameter(key, float(value))
        return self

    def named_states(self) -> Dict[str, str]:
        """The states the model can guess, with a description of each."""
        return dict(self._native.named_states())

    def eval(self, x: Sequence[float]) -> np.ndarray:
        """f(x; p) at the current parameters."""
        return self._native.eval(np.ascontiguousarray(x, dtype=np.float64))

    def jacobian(self, x: Sequence[float]) -> np.ndarray:
        """The n x n Jacobian df/dx at x."""
        return self._native.jacobian(np.ascontiguousarray(x, dtype=np.float64))

    def guess(self, name: str) -> ClusterState:
        """The model's guess of the named state (`sync`, ...), not yet solved."""
        return ClusterState._from_json(self._native.named_guess(name))

    def solve(
        self,
        partition: Union[Sequence[int], ClusterState, str],
        guess: Optional[Sequence[float]] = None,
        frequency: Optional[float] = None,
    ) -> ClusterState:
        """Solves for a cluster state: from cluster sizes and a guess (one unit state per
        cluster), from a `ClusterState`, or from a named state's guess (`"sync"`)."""
        if isinstance(partition, str):
            partition = self.guess(partition)
        if isinstance(partition, ClusterState):
            guess = partition.clusters if guess is None else guess
            frequency = partition.frequency if frequency is None else frequency
            partition = partition.partition
        if guess is None:
            raise ClusterfoldError("a guess is needed: one unit state per cluster")
        text = self._native.solve(
            [int(n) for n in partition],
            [float(v) for v in np.asarray(guess, dtype=np.float64).ravel()],
            None if frequency is None else float(frequency),
        )
        return ClusterState._from_json(text)

    def stability(self, state: ClusterState) -> Dict[str, Any]:
        """Its full stability: `system_orbit` and `neutral` eigenvalues (as [re, im] pairs),
        the `integrity` exponents of each cluster, and the unstable counts."""
        return json.loads(self._native.stability(state._to_json()))

    def continue_branch(
        self,
        state: ClusterState,
        parameter: str,
        bounds: Tuple[float, float],
        *,
        direction: float = 1.0,
        step: Optional[float] = None,
        max_step: Optional[float] = None,
        max_points: Optional[int] = None,
    ) -> Dict[str, Any]:
        """The branch of `state` (solved at the current parameters) in `parameter` over
        `bounds`, towards increasing values for `direction` > 0. Returns `parameter`,
        `clusters` (one row per point), `frequency`, `unstable` (counts per point), the
        `special` points (kind, parameter, state) and `stop`."""
        branch = json.loads(
            self._native.continue_branch(
                state._to_json(),
                parameter,
                (float(bounds[0]), float(bounds[1])),
                float(direction),
                step,
                max_step,
                max_points,
            )
        )
        points = branch["points"]
        return {
            "parameter": np.array([p["parameter"] for p in points], dtype=np.float64),
            "clusters": np.array([p["state"]["clusters"] for p in points], dtype=np.float64),
            "frequency": np.array(
                [np.nan if p["state"]["frequency"] is None else p["state"]["frequency"] for p in points],
                dtype=np.float64,
            ),
            "unstable": np.array([p["unstable"] for p in points], dtype=np.int64),
            "special": branch["special"],
            "stop": branch["stop"],
        }


def _toml_table(options: Mapping[str, Any]) -> str:
    """`[model.options]` as TOML text, from a dict of numbers, strings, booleans and lists."""

    def value(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, np.integer)):
            return str(int(v))
        if isinstance(v, (float, np.floating)):
            return repr(float(v))
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, (list, tuple, np.ndarray)):
            return "[" + ", ".join(value(x) for x in v) + "]"
        raise ClusterfoldError(f"model option value {v!r}: not a number, string, boolean or list")

    return "\n".join(f"{json.dumps(str(key))} = {value(v)}" for key, v in options.items())
