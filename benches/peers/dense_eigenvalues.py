#!/usr/bin/env python3
"""numpy peer for dense eigenvalues: numpy.linalg.eigvals against faer and nalgebra
(nalgebra is timed up to n = 512 and where its Schur iteration converges; "-" otherwise).

All get the same matrices, entry (i, j) = sin(i + 2 j + 1) + 3 [i = j]; each size is timed by
its median over REPEATS calls. The example runs twice, faer on rayon's default pool and on one
thread (RAYON_NUM_THREADS=1), and also times LU with partial pivoting, against
scipy.linalg.lu_factor: the measurements behind linalg::FAER_FROM. The ratios are against
the faster faer.

    python3 benches/peers/dense_eigenvalues.py [REPEATS] [N ...]
"""
import json
import os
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


def run_example(repeats, sizes, threads):
    env = dict(os.environ)
    if threads is not None:
        env["RAYON_NUM_THREADS"] = str(threads)
    out = subprocess.run(
        ["cargo", "run", "--release", "--quiet", "--example", "dense_eigenvalues", "--",
         str(repeats)] + [str(n) for n in sizes], check=True, capture_output=True,
        text=True, env=env).stdout
    return {row["n"]: row for row in json.loads(out)}


def cell(value):
    return f"{'-':>10}" if value is None else f"{value:>10.3e}"


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 7
    sizes = [int(s) for s in sys.argv[2:]] or [16, 32, 64, 128, 256, 1024]
    try:
        import scipy.linalg
        lu_factor = scipy.linalg.lu_factor
    except ImportError:  # the eigenvalue columns still run
        lu_factor = None
    parallel = run_example(repeats, sizes, None)
    sequential = run_example(repeats, sizes, 1)
    print(f"seconds, medians of {repeats}; faer par = rayon's default pool, seq = 1 thread; "
          "numpy and scipy with their BLAS's default threads")
    print("eigenvalues:")
    print(f"{'n':>6} {'nalgebra':>10} {'faer seq':>10} {'faer par':>10} {'numpy':>10} "
          f"{'numpy/faer':>11} {'nalg/faer':>10}")
    for n in sizes:
        a = matrix(n)
        numpy_t = median_time(repeats, lambda: np.linalg.eigvals(a))
        faer = min(parallel[n]["faer"], sequential[n]["faer"])
        nalgebra = parallel[n]["nalgebra"]
        versus = "-" if nalgebra is None else f"{nalgebra / faer:.2f}"
        print(f"{n:>6} {cell(nalgebra)} {cell(sequential[n]['faer'])} {cell(parallel[n]['faer'])} "
              f"{cell(numpy_t)} {numpy_t / faer:>11.2f} {versus:>10}")
    print("LU with partial pivoting:")
    print(f"{'n':>6} {'nalgebra':>10} {'faer seq':>10} {'faer par':>10} {'scipy':>10} "
          f"{'scipy/faer':>11} {'nalg/faer':>10}")
    for n in sizes:
        a = matrix(n)
        scipy_t = None if lu_factor is None else median_time(repeats, lambda: lu_factor(a))
        faer = min(parallel[n]["lu_faer"], sequential[n]["lu_faer"])
        versus_scipy = "-" if scipy_t is None else f"{scipy_t / faer:.2f}"
        print(f"{n:>6} {cell(parallel[n]['lu_nalgebra'])} {cell(sequential[n]['lu_faer'])} "
              f"{cell(parallel[n]['lu_faer'])} {cell(scipy_t)} {versus_scipy:>11} "
              f"{parallel[n]['lu_nalgebra'] / faer:>10.2f}")


if __name__ == "__main__":
    main()
