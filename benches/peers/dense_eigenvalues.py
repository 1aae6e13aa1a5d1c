#!/usr/bin/env python3
"""numpy peer for dense eigenvalues: numpy.linalg.eigvals against faer and nalgebra.

All three get the same matrices, entry (i, j) = sin(i + 2 j + 1) + 3 [i = j]; each size is
timed by its median over REPEATS calls, clusterfold's in one run of its example.

    python3 benches/peers/dense_eigenvalues.py [REPEATS] [N ...]
"""
import json
import subprocess
import sys
import time

import numpy as np


def matrix(n):
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    return np.sin(i + 2 * j + 1.0) + 3.0 * np.eye(n)


def median_time(repeats, f):
    f()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        samples.append(time.perf_counter() - start)
    return float(np.median(samples))


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 7
    sizes = [int(s) for s in sys.argv[2:]] or [16, 32, 64, 128, 256, 1024]
    ours = json.loads(subprocess.run(
        ["cargo", "run", "--release", "--quiet", "--example", "dense_eigenvalues", "--",
         str(repeats)] + [str(n) for n in sizes], check=True, capture_output=True,
        text=True).stdout)
    print(f"{'n':>6} {'nalgebra s':>12} {'faer s':>12} {'numpy s':>12} "
          f"{'nalgebra/faer':>14} {'numpy/faer':>11}")
    for row in ours:
        n = row["n"]
        a = matrix(n)
        numpy_t = median_time(repeats, lambda: np.linalg.eigvals(a))
        nalgebra = row["nalgebra"]
        if nalgebra is None:
            nalgebra_cells = f"{'failed':>12}"
            ratio = f"{'-':>14}"
        else:
            nalgebra_cells = f"{nalgebra:>12.3e}"
            ratio = f"{nalgebra / row['faer']:>14.2f}"
        print(f"{n:>6} {nalgebra_cells} {row['faer']:>12.3e} {numpy_t:>12.3e} "
              f"{ratio} {numpy_t / row['faer']:>11.2f}")


if __name__ == "__main__":
    main()
