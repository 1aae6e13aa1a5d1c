#!/usr/bin/env python3
"""numpy peer for the 400 x 400 scan of the balanced two-cluster state at c2 = 2.

numpy evaluates the (corrected) closed form of Appendix A on the grid, builds the
co-rotating Jacobian of the two-oscillator system at every point and takes batched
eigenvalues; clusterfold runs `benches/peers/scan_400.toml` (generic Newton from the model's
guess, the reduction's Jacobian, unstable counts, grid.csv) as a whole CLI run. The machine is
noisy, so the three are timed in turn, one of each per round: numpy; clusterfold into a new
output directory; clusterfold into the same directory every time, replacing the previous
grid.csv (13.5 MB). Prints medians and ratios, and checks that both find the state at the
same grid points with the same unstable counts.

    python3 benches/peers/scan_numpy.py [REPEATS]
"""
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

C2 = 2.0
BETA = np.linspace(-2.6, -1.0, 400)
ALPHA = np.linspace(0.9, 1.5, 400)


def balanced(c2, alpha, beta):
    """Appendix A with the coupling halved; the valid root of smaller gamma (u_1)."""
    a, b = alpha / 2.0, beta / 2.0
    one = 1.0 - a
    disc = one**2 * (1 + c2**2) ** 2 - 8 * b**2 * (1 - c2**2) + 8 * a * c2 * (3 * b - 2 * a * c2 - b * c2**2)
    den = 2 * b - 4 * a * c2 - 2 * b * c2**2
    root = np.sqrt(np.where(disc >= 0, disc, np.nan))
    best = None
    for sign in (1.0, -1.0):
        gamma = (one * (3 * b - 4 * a * c2 - b * c2**2) + sign * b * root) / den
        rho2 = 2 * (a**2 + b**2) / (b**2 - c2 * a * b) * (one - gamma) * gamma + gamma**2
        ok = (gamma > 0) & (rho2 > 0) & (rho2 < gamma**2)
        gamma = np.where(ok, gamma, np.nan)
        best = gamma if best is None else np.where(np.isnan(best) | (gamma < best), gamma, best)
    gamma = best
    rho2 = 2 * (a**2 + b**2) / (b**2 - c2 * a * b) * (one - gamma) * gamma + gamma**2
    rho = np.sqrt(rho2)
    prod = np.sqrt(gamma**2 - rho2)
    cos = (-(one - gamma) * gamma / a - (gamma**2 - rho2) / (2 * a)) / prod
    sin = -(one - gamma) * rho / b / prod
    psi = -np.arctan2(sin, cos)
    r1, r2 = np.sqrt((gamma + rho) / 2), np.sqrt((gamma - rho) / 2)
    return r1, r2, psi


def field(w1, w2, alpha, beta):
    k = alpha + 1j * beta
    m = 0.5 * (w1 + w2)
    f = lambda w: w - (1 + 1j * C2) * np.abs(w) ** 2 * w + k * (m - w)
    return f(w1), f(w2)


def stability_counts(alpha, beta):
    r1, r2, psi = balanced(C2, alpha, beta)
    exists = ~np.isnan(r1)
    a, b = alpha[exists], beta[exists]
    w1 = r1[exists] + 0j
    w2 = r2[exists] * np.exp(1j * psi[exists])
    f1, _ = field(w1, w2, a, b)
    omega = (f1 / w1).imag
    n = len(a)
    jac = np.zeros((n, 4, 4))
    for k, w in enumerate((w1, w2)):
        u, v = w.real, w.imag
        r2_ = u * u + v * v
        local = np.array(
            [[1 - r2_ - 2 * u * u + 2 * C2 * u * v, C2 * r2_ - 2 * u * v + 2 * C2 * v * v],
             [-C2 * r2_ - 2 * u * v - 2 * C2 * u * u, 1 - r2_ - 2 * v * v - 2 * C2 * u * v]]
        ).transpose(2, 0, 1)
        jac[:, 2 * k:2 * k + 2, 2 * k:2 * k + 2] += local
    kappa = np.array([[a, -b], [b, a]]).transpose(2, 0, 1)
    for k in range(2):
        for l in range(2):
            jac[:, 2 * k:2 * k + 2, 2 * l:2 * l + 2] += kappa * (0.5 - (k == l))
    rotation = np.array([[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 0, -1], [0, 0, 1, 0]], float)
    jac -= omega[:, None, None] * rotation
    eig = np.linalg.eigvals(jac)
    neutral = np.argmin(np.abs(eig), axis=1)
    real = eig.real.copy()
    real[np.arange(n), neutral] = -np.inf
    counts = np.full(alpha.shape, -1)
    counts[exists] = (real > 1e-8).sum(axis=1)
    return counts


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 7
    beta, alpha = np.meshgrid(BETA, ALPHA)
    alpha, beta = alpha.ravel(), beta.ravel()

    here = os.path.dirname(os.path.abspath(__file__))
    config = os.path.join(here, "scan_400.toml")
    subprocess.run(["cargo", "build", "--release", "--quiet"], check=True)
    binary = os.path.join(here, "..", "..", "target", "release", "clusterfold")

    def scan(directory):
        start = time.perf_counter()
        subprocess.run([binary, "run", "--quiet", "--out", directory, config], check=True, capture_output=True)
        return time.perf_counter() - start

    times = {"numpy": [], "fresh": [], "rerun": []}
    with tempfile.TemporaryDirectory() as out:
        rerun = os.path.join(out, "rerun")
        counts = stability_counts(alpha, beta)  # warm-up
        scan(rerun)  # warm-up, and the table the first rerun replaces
        for k in range(repeats):
            # Untimed first: the first numpy call after a subprocess runs slower (measured 0.35 s
            # against 0.25 s; the fork touches the interpreter's memory), and numpy's own speed is
            # that of repeated calls.
            stability_counts(alpha, beta)
            start = time.perf_counter()
            stability_counts(alpha, beta)
            times["numpy"].append(time.perf_counter() - start)
            fresh = os.path.join(out, f"fresh-{k}")
            times["fresh"].append(scan(fresh))
            shutil.rmtree(fresh)
            times["rerun"].append(scan(rerun))
        grid = np.genfromtxt(os.path.join(rerun, "balanced-400", "grid.csv"), delimiter=",", skip_header=1)
    median = {name: float(np.median(samples)) for name, samples in times.items()}
    exists_ours = grid[:, 2] == 1
    exists_numpy = counts >= 0
    agree = np.mean(exists_ours == exists_numpy)
    same_count = np.mean(grid[exists_ours & exists_numpy, 5] == counts[exists_ours & exists_numpy])
    print(f"numpy {np.__version__}; median of {repeats} rounds; 400 x 400 grid, c2 = 2")
    print(f"numpy closed form + batched eigvals:                  {median['numpy']:.3f} s")
    print(f"clusterfold scan into a new directory:                {median['fresh']:.3f} s"
          f"  ratio {median['numpy'] / median['fresh']:.2f}x")
    print(f"clusterfold scan replacing the previous grid.csv:     {median['rerun']:.3f} s"
          f"  ratio {median['numpy'] / median['rerun']:.2f}x")
    print("(whole CLI runs, 2 threads, each writing grid.csv)")
    print(f"existence agrees at {agree * 100:.3f}% of points; unstable counts agree at {same_count * 100:.3f}% of common points")


if __name__ == "__main__":
    main()
