"""What the AUTO-07p comparisons share: one AUTO driver run in a fresh scratch copy of
its files, one timed clusterfold CLI run, and reading the CSVs both write.

Used by atlas_vs_auto.py (equilibrium branches and folds) and orbits_vs_auto.py
(periodic orbits); not a script of its own."""
import csv
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
AUTO_DIR = os.path.join(HERE, "auto")
BINARY = os.path.join(ROOT, "target", "release", "clusterfold")


def auto_command():
    """The AUTO-07p command ($AUTO_07P, else `auto-07p`); exits if it is missing."""
    command = os.environ.get("AUTO_07P", "auto-07p")
    if shutil.which(command) is None:
        sys.exit("auto-07p not found (apt-get install auto-07p gfortran make, or set $AUTO_07P)")
    return command


def require_binary():
    """Exits unless the release binary is built (these scripts do not build it)."""
    if not os.access(BINARY, os.X_OK):
        sys.exit(f"{BINARY} not found: build it first (cargo build --release)")


def run_auto(scratch, files, driver, result):
    """One AUTO run of `driver` (one of `files`, copied from benches/peers/auto into a
    fresh directory under `scratch`); returns (wall seconds, rows of the CSV `result` the
    driver writes, as dicts, and the log). Compiling the equations is part of the run."""
    work = tempfile.mkdtemp(prefix="auto-", dir=scratch)
    for name in files:
        shutil.copy(os.path.join(AUTO_DIR, name), work)
    start = time.perf_counter()
    proc = subprocess.run([auto_command(), driver], cwd=work, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    log = proc.stdout + proc.stderr
    path = os.path.join(work, result)
    if proc.returncode != 0 or not os.path.exists(path):
        sys.stdout.write(log[-4000:])
        sys.exit(f"AUTO run failed (exit status {proc.returncode}) in {work}")
    return elapsed, read_csv(path), log


def auto_core_seconds(log):
    """The sum of the 'Total Time' AUTO's executable prints per continuation: its own
    computing time, without compiling, Python or process start-up."""
    return [float(l.split()[2]) for l in log.splitlines() if l.strip().startswith("Total Time")]


def run_clusterfold(config, out):
    """One clusterfold CLI run of `config` (relative to the repository root) into `out`;
    returns wall seconds."""
    start = time.perf_counter()
    proc = subprocess.run([BINARY, "run", "--quiet", "--out", out, config], cwd=ROOT,
                          capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    if proc.returncode != 0:
        sys.stdout.write(proc.stdout + proc.stderr)
        sys.exit(f"clusterfold run of {config} failed (exit status {proc.returncode})")
    return elapsed


def read_csv(path):
    """The rows of a CSV file as dicts keyed by its header."""
    with open(path) as f:
        return list(csv.DictReader(f))
