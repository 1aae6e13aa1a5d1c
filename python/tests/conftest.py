"""Where the tests find the CLI binary and a plugin library: the workspace's debug build
(what `cargo test --workspace` leaves), built here with cargo when it is missing."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _built(path: Path, *cargo_args: str) -> Path:
    if not path.exists():
        subprocess.run(["cargo", "build", "--quiet", *cargo_args], cwd=ROOT, check=True)
    assert path.exists(), f"{path} was not built"
    return path


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `clusterfold` binary (CLUSTERFOLD_BIN, else target/debug/clusterfold)."""
    if "CLUSTERFOLD_BIN" in os.environ:
        return Path(os.environ["CLUSTERFOLD_BIN"])
    return _built(ROOT / "target/debug/clusterfold", "-p", "clusterfold")


@pytest.fixture(scope="session")
def stuart_landau_library() -> Path:
    """The Stuart-Landau model as a plugin library, as the Rust plugin tests build it."""
    target = ROOT / "target/plugins"
    return _built(
        target / "debug/libclusterfold_stuart_landau_plugin.so",
        "-p",
        "clusterfold-stuart-landau-library",
        "--target-dir",
        str(target),
    )
