#!/usr/bin/env python3
"""numpy and pyfftw peers for the ETDRK4 benchmark: one step of the globally coupled
Ginzburg-Landau equation, the same scheme (Cox-Matthews, Kassam-Trefethen coefficients on the
full circle, coupling and diffusion in the linear part), 2D 256 x 256 and 1D n = 4096.

Runs clusterfold's timing example in the same run and prints medians and ratios. pyfftw uses
planned FFTW transforms (FFTW_MEASURE) with as many threads as clusterfold's rayon pool.

    python3 benches/peers/etdrk4_peers.py [REPEATS]
"""
import json
import os
import subprocess
import sys
import time

import numpy as np

try:
    import pyfftw
except ImportError:  # the numpy peer still runs
    pyfftw = None

C2, ALPHA, BETA, D = 2.0, 1.12, -1.6, 1e-3 + 5e-4j
KAPPA = ALPHA + 1j * BETA
DT, L, M = 0.05, 1.0, 64


def wavenumbers(n):
    return 2 * np.pi * np.fft.fftfreq(n, d=L / n)


def symbol(k2):
    lam = 1 - D * k2 - KAPPA
    lam.flat[0] = 1.0  # the mean coupling vanishes on the uniform mode
    return lam


def coefficients(lam):
    z = DT * lam
    r = np.exp(2j * np.pi * (np.arange(M) + 0.5) / M)
    w = z[..., None] + r
    ew = np.exp(w)
    mean = lambda a: a.mean(axis=-1)
    q = DT * mean((np.exp(w / 2) - 1) / w)
    f1 = DT * mean((-4 - w + ew * (4 - 3 * w + w**2)) / w**3)
    f2 = DT * mean((2 + w + ew * (w - 2)) / w**3)
    f3 = DT * mean((-4 - 3 * w - w**2 + ew * (4 - w)) / w**3)
    return np.exp(z), np.exp(z / 2), q, f1, f2, f3


def initial(n, dim):
    x = np.arange(n) * L / n
    if dim == 1:
        xx, yy = x, 0.0
    else:
        yy, xx = np.meshgrid(x, x, indexing="ij")
    return 0.8 + 0.3 * np.cos(2 * np.pi * xx) + 0.2j * np.sin(2 * np.pi * (xx + 2 * yy))


def make_step(coef, fft, ifft):
    e, e2, q, f1, f2, f3 = coef

    def n_hat(v):
        u = ifft(v)
        return fft(-(1 + 1j * C2) * (u.real**2 + u.imag**2) * u)

    def step(v):
        nv = n_hat(v)
        a = e2 * v + q * nv
        na = n_hat(a)
        b = e2 * v + q * na
        nb = n_hat(b)
        c = e2 * a + q * (2 * nb - nv)
        nc = n_hat(c)
        return e * v + f1 * nv + 2 * f2 * (na + nb) + f3 * nc

    return step


def median_time(repeats, steps, step, v0):
    v = v0
    for _ in range(steps):
        v = step(v)
    check = v
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            v = step(v)
        samples.append((time.perf_counter() - start) / steps)
    return float(np.median(samples)), check


def peer(dim, n, steps, repeats, library, threads):
    k = wavenumbers(n)
    k2 = k**2 if dim == 1 else k[:, None] ** 2 + k[None, :] ** 2
    coef = coefficients(symbol(k2))
    if library == "numpy":
        fft, ifft = (np.fft.fft, np.fft.ifft) if dim == 1 else (np.fft.fft2, np.fft.ifft2)
    else:
        shape = (n,) if dim == 1 else (n, n)
        a = pyfftw.empty_aligned(shape, dtype="complex128")
        builder = pyfftw.builders.fft if dim == 1 else pyfftw.builders.fft2
        inverse = pyfftw.builders.ifft if dim == 1 else pyfftw.builders.ifft2
        forward_plan = builder(a, threads=threads, planner_effort="FFTW_MEASURE")
        inverse_plan = inverse(a, threads=threads, planner_effort="FFTW_MEASURE")
        fft = lambda x: forward_plan(x).copy()
        ifft = lambda x: inverse_plan(x).copy()
    v0 = (np.fft.fft if dim == 1 else np.fft.fft2)(initial(n, dim))
    t, v = median_time(repeats, steps, make_step(coef, fft, ifft), v0)
    u = (np.fft.ifft if dim == 1 else np.fft.ifft2)(v)
    return t, complex(u.flat[0])


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 9
    rust = subprocess.run(
        ["cargo", "run", "--release", "--quiet", "--example", "etdrk4_timing", "--", str(repeats)],
        check=True,
        capture_output=True,
        text=True,
        cwd=os.path.join(os.path.dirname(__file__), "..", ".."),
    )
    ours = json.loads(rust.stdout)
    threads = ours["threads"]
    rows = []
    for dim, n, steps, key, check in [
        (2, 256, 20, "step_2d_256", ours["check_2d"]),
        (1, 4096, 200, "step_1d_4096", ours["check_1d"]),
    ]:
        for library in ["numpy"] + (["pyfftw"] if pyfftw else []):
            t, w = peer(dim, n, steps, repeats, library, threads)
            agree = abs(w - complex(*check))
            rows.append((f"{dim}D n={n}", library, t, ours[key], agree))
    print(f"clusterfold threads: {threads}; repeats: {repeats}")
    print(f"{'case':<12} {'peer':<7} {'peer s/step':>12} {'clusterfold':>12} {'ratio':>7} {'|dW| first point':>17}")
    for case, library, t, mine, agree in rows:
        print(f"{case:<12} {library:<7} {t:12.3e} {mine:12.3e} {t / mine:7.2f} {agree:17.2e}")


if __name__ == "__main__":
    main()
