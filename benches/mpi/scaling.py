#!/usr/bin/env python3
"""MPI scaling of distributed runs (issue: reaching researchers, item 2).

Times, in turn and one of each per round, the same config run by one process with one
thread, one process with every core's thread (rayon), and `mpirun -np 2` (one thread per
rank: OpenMPI binds each rank to a core), checks that the distributed run's tables equal the
single process's byte for byte, and prints medians and ratios.

    cargo build --features mpi          # target/debug/clusterfold, optimised (see Cargo.toml)
    python3 benches/mpi/scaling.py [ROUNDS] [BINARY]

Needs OpenMPI's mpirun (apt-get install openmpi-bin libopenmpi-dev).
"""

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
ROUNDS = int(sys.argv[1]) if len(sys.argv) > 1 else 5
BINARY = sys.argv[2] if len(sys.argv) > 2 else str(ROOT / "target" / "debug" / "clusterfold")
CONFIGS = [
    ("launch.toml", "launch", "final_state.csv"),
    ("scan_mixed.toml", "mixed", "grid.csv"),
    ("sweep_paths.toml", "paths", "sweep.csv"),
]
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


def timed(command, env):
    start = time.perf_counter()
    subprocess.run(command, check=True, env={**os.environ, **env}, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main():
    scratch = Path(tempfile.mkdtemp(prefix="clusterfold-mpi-scaling-"))
    print(f"{ROUNDS} rounds, {os.cpu_count()} cores, binary {BINARY}")
    for config, name, table in CONFIGS:
        file = str(HERE / config)
        ways = {
            "1 process, 1 thread": ([], {"RAYON_NUM_THREADS": "1"}),
            f"1 process, {os.cpu_count()} threads": ([], {}),
            "mpirun -np 2": (["mpirun", "--oversubscribe", "-np", "2"], MPI_ENV),
        }
        times = {way: [] for way in ways}
        for _ in range(ROUNDS):
            for way, (prefix, env) in ways.items():
                out = scratch / way.replace(" ", "_").replace(",", "")
                shutil.rmtree(out, ignore_errors=True)
                command = prefix + [BINARY, "run", "--quiet", "--out", str(out), file]
                times[way].append(timed(command, env))
        tables = [(scratch / w.replace(" ", "_").replace(",", "") / name / table).read_bytes() for w in ways]
        same = all(t == tables[0] for t in tables)
        print(f"\n{config} ({name}/{table} identical in all three: {same})")
        base = statistics.median(times["1 process, 1 thread"])
        for way, values in times.items():
            median = statistics.median(values)
            print(f"  {way:24s} median {median:7.3f} s  (min {min(values):.3f}, max {max(values):.3f})"
                  f"  speed-up over one thread {base / median:5.2f}x")
        if not same:
            sys.exit("the distributed run's table differs")
    shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
