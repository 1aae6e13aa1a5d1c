#!/usr/bin/env python3
"""numpy peer of the paper's Fig. 7 protocol, timed side by side with clusterfold.

The protocol (examples/paper/fig7_hysteresis_sixteen.toml, analysis `fig7-fixed`): N = 16
mean-coupled Stuart-Landau oscillators, c2 = 2, alpha = 1.12, beta from -3 to -0.8 and back
in steps of 0.02 (222 points), at each point Gaussian noise of 1e-5 added to every component
and 600 time units of fourth-order Adams-Bashforth-Moulton (PECE, RK4 start) at dt = 0.01,
then the clusters detected. The numpy peer does the same integration, vectorised over the
oscillators, and groups the final state by distance. It runs K points (default 6; the whole
protocol takes minutes in numpy); clusterfold runs the same K points and the whole protocol in
the same script. Ratios are per point, median of REPEATS runs.

    python3 benches/peers/sweep_numpy.py [K] [REPEATS]
"""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

C2, ALPHA = 2.0, 1.12
N, DT, SETTLE, NOISE = 16, 0.01, 600.0, 1e-5


def field(w, beta):
    return w - (1 + 1j * C2) * (w.real**2 + w.imag**2) * w + (ALPHA + 1j * beta) * (w.mean() - w)


def settle(w, beta):
    """600 time units of ABM4 PECE (three RK4 steps to start), as clusterfold integrates."""
    h = DT
    f = [field(w, beta)]
    for _ in range(3):
        k1 = f[-1]
        k2 = field(w + 0.5 * h * k1, beta)
        k3 = field(w + 0.5 * h * k2, beta)
        k4 = field(w + h * k3, beta)
        w = w + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        f.append(field(w, beta))
    f0, f1, f2, f3 = f[3], f[2], f[1], f[0]
    for _ in range(int(round(SETTLE / h)) - 3):
        p = w + (h / 24.0) * (55 * f0 - 59 * f1 + 37 * f2 - 9 * f3)
        w = w + (h / 24.0) * (9 * field(p, beta) + 19 * f0 - 5 * f1 + f2)
        f3, f2, f1, f0 = f2, f1, f0, field(w, beta)
    return w


def clusters(w, tolerance=1e-2):
    """Sizes of the groups of oscillators closer than tolerance x spread, largest first."""
    spread = max(np.abs(w - w.mean()).max(), np.sqrt(np.mean(np.abs(w) ** 2)))
    labels = -np.ones(len(w), dtype=int)
    for i in range(len(w)):
        if labels[i] < 0:
            labels[np.abs(w - w[i]) < tolerance * spread] = labels.max() + 1
    return sorted(np.bincount(labels).tolist(), reverse=True)


def numpy_sweep(betas, seed=0):
    rng = np.random.default_rng(seed)
    w = np.ones(N, dtype=complex)
    partitions = []
    for beta in betas:
        w = w + NOISE * (rng.standard_normal(N) + 1j * rng.standard_normal(N))
        w = settle(w, beta)
        partitions.append(clusters(w))
    return partitions


def clusterfold_run(binary, config_text, directory):
    path = os.path.join(directory, "run.toml")
    with open(path, "w") as f:
        f.write(config_text)
    subprocess.run(
        [binary, "run", "--quiet", "--out", directory, path], check=True, capture_output=True
    )
    with open(os.path.join(directory, "sweep", "record.json")) as f:
        return json.load(f)["wall_time_seconds"]


def config(points, direction):
    high = -3.0 + 0.02 * (points - 1)
    return (
        f'[model]\nplugin = "stuart-landau"\nunits = {N}\nparameters = {{ c2 = {C2}, alpha = {ALPHA} }}\n'
        "[output]\nplots = false\n"
        f'[[analysis]]\nkind = "sweep"\nparameter = "beta"\nrange = [-3.0, {high:.2f}]\nstep = 0.02\n'
        f'direction = "{direction}"\nsettle = {SETTLE}\nnoise = {NOISE}\nmethod = "adams-bashforth-moulton"\n'
        f'dt = {DT}\ninitial = {{ kind = "sync" }}\n'
    )


def main():
    k = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    subprocess.run(["cargo", "build", "--release", "--quiet"], check=True)
    binary = os.path.join(os.path.dirname(__file__), "..", "..", "target", "release", "clusterfold")
    betas = [-3.0 + 0.02 * i for i in range(k)]
    numpy_times, ours_k, ours_full = [], [], []
    with tempfile.TemporaryDirectory() as directory:
        for _ in range(repeats):
            start = time.perf_counter()
            partitions = numpy_sweep(betas)
            numpy_times.append(time.perf_counter() - start)
            ours_k.append(clusterfold_run(binary, config(k, "up"), directory))
            ours_full.append(clusterfold_run(binary, config(111, "up-down"), directory))
    numpy_point = float(np.median(numpy_times)) / k
    ours_point = float(np.median(ours_k)) / k
    full = float(np.median(ours_full))
    print(f"numpy {np.__version__}; {k} points of the Fig. 7 protocol, median of {repeats} runs")
    print(f"per point: numpy {numpy_point:.3f} s, clusterfold {ours_point*1e3:.2f} ms "
          f"(with refinement and stability), ratio {numpy_point/ours_point:.0f}x")
    print(f"whole protocol (222 points): clusterfold {full:.2f} s; numpy, from its per-point "
          f"time, {numpy_point*222:.0f} s: ratio {numpy_point*222/full:.0f}x")
    print(f"numpy partitions at the first points: {['-'.join(map(str, p)) for p in partitions]}")


if __name__ == "__main__":
    main()
