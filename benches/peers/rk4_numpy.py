#!/usr/bin/env python3
"""numpy peer for the RK4 benchmarks: the same Stuart-Landau RK4 step, vectorised.

Times one RK4 step of N = 1e6 oscillators and 10,000 steps of N = 100 in numpy, runs
clusterfold's timing example in the same run, and prints the medians and ratios.

    python3 benches/peers/rk4_numpy.py [REPEATS]
"""
import json
import subprocess
import sys
import time

import numpy as np

C2, ALPHA, BETA = 2.0, 1.12, -2.0
KAPPA = ALPHA + 1j * BETA


def field(w):
    """dW/dt of the mean-coupled ensemble, complex vectorised."""
    return w - (1 + 1j * C2) * (w.real**2 + w.imag**2) * w + KAPPA * (w.mean() - w)


def rk4_step(w, h):
    k1 = field(w)
    k2 = field(w + 0.5 * h * k1)
    k3 = field(w + 0.5 * h * k2)
    k4 = field(w + h * k3)
    return w + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def median_time(repeats, f):
    f()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        samples.append(time.perf_counter() - start)
    return float(np.median(samples))


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 15
    rng = np.random.default_rng(1)
    big = rng.uniform(-1, 1, 1_000_000) + 1j * rng.uniform(-1, 1, 1_000_000)
    numpy_big = median_time(repeats, lambda: rk4_step(big, 1e-4))

    small0 = rng.uniform(-1, 1, 100) + 1j * rng.uniform(-1, 1, 100)

    def small_run():
        w = small0
        for _ in range(10_000):
            w = rk4_step(w, 1e-3)
        return w

    numpy_small = median_time(max(3, repeats // 5), small_run)

    rust = subprocess.run(
        ["cargo", "run", "--release", "--quiet", "--example", "rk4_timing", "--", str(repeats)],
        check=True,
        capture_output=True,
        text=True,
    )
    ours = json.loads(rust.stdout.strip().splitlines()[-1])
    step = ours["rk4_step_n1e6_s"]
    run = ours["rk4_10000_steps_n100_s"]
    print(f"numpy {np.__version__}, median of {repeats} runs")
    print(f"RK4 step, N = 1e6:        numpy {numpy_big*1e3:8.2f} ms   clusterfold {step*1e3:8.2f} ms   ratio {numpy_big/step:6.1f}x")
    print(f"10,000 RK4 steps, N = 100: numpy {numpy_small*1e3:8.1f} ms   clusterfold {run*1e3:8.2f} ms   ratio {numpy_small/run:6.1f}x")
    # The fused RK4 step reads the 16 MB state four times and writes it once (5 passes of
    # 16 MB), counted as the triad counts its traffic.
    state_bytes = 2 * 1_000_000 * 8
    minimum_bytes = 5 * state_bytes
    bandwidth = ours["triad_bandwidth_bytes_per_s"]
    print(
        f"memory traffic of one step: {minimum_bytes/1e6:.0f} MB; at the triad bandwidth "
        f"{bandwidth/1e9:.1f} GB/s (one thread) that takes {minimum_bytes/bandwidth*1e3:.2f} ms, "
        f"{minimum_bytes/bandwidth/step*100:.0f}% of the measured step (two threads)"
    )


if __name__ == "__main__":
    main()
