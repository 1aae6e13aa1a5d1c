#!/usr/bin/env python3
"""ARPACK peer for the matrix-free leading spectrum: the ring's uniform state, shift-invert.

The operator is the same on both sides: the co-rotating Jacobian of the diffusively coupled
Stuart-Landau ring at W = 1 (framework::testing::models::StuartLandauRing, length 2 pi,
D = 0.5 + 0.4i, c2 = 1), its phase mode deflated by Wielandt to -(1e6 + sigma), inverted at
sigma = 0.5 by GMRES(60) to relative residual INNER_TOLERANCE with the FFT preconditioner
(D Laplacian - shift - 1)^-1. scipy.sparse.linalg.eigs (ARPACK) gets it as OPinv, clusterfold's
Krylov-Schur as ShiftInvert; both look for the COUNT eigenvalues nearest sigma with 30 basis
vectors and relative tolerance TOLERANCE. Each side runs in its own process, which reports its
peak memory.

The defaults, 1e-6 and 1e-7, are tolerances scipy's GMRES reaches on this operator at 65,536
units. It checks the true residual b - A x at every restart, and rounding floors that at about
eps |A| |x| / |b|, with |A| growing as the square of the units (the diffusion is scaled to a
fixed length): on 1024 units, with ARPACK at 1e-12, inner 1e-11 took 51 solves, none stalled
(0.53 s); 1e-12 stalled 6 of 51 at 4e-12 to 8e-12 after their 100 restarts (32 s); clusterfold's
defaults, 1e-12 and 1e-13, stalled 28 (157 s). On 16,384 units 1e-11 stalled. An inner solve
that stalls raises, so a timing never hides one.

    python3 benches/peers/eigs_arpack.py [UNITS] [COUNT] [REPEATS] [TOLERANCE] [INNER_TOLERANCE]
"""
import json
import resource
import subprocess
import sys
import time

import numpy as np

SIGMA, C2, NEUTRAL_OFFSET = 0.5, 1.0, 1e6


def scipy_side(units, count, repeats, tolerance, inner_tolerance):
    import scipy.sparse.linalg as sla

    scale = (units / (2 * np.pi)) ** 2
    d = (0.5 + 0.4j) * scale
    kappa = -4.0 * np.sin(np.pi * np.arange(units) / units) ** 2
    # frame shift: sigma + i omega with omega = -c2
    inverse_symbol = 1.0 / (d * kappa - (SIGMA - 1j * C2) - 1.0)
    mode = np.zeros(2 * units)
    mode[1::2] = 1.0 / np.sqrt(units)  # T x = i W at W = 1, normalised
    moved_to = -NEUTRAL_OFFSET - SIGMA

    def complex_of(x):
        return x[0::2] + 1j * x[1::2]

    def real_of(w):
        out = np.empty(2 * w.size)
        out[0::2], out[1::2] = w.real, w.imag
        return out

    def jacobian(x):
        v = complex_of(x)
        lap = np.roll(v, -1) - 2 * v + np.roll(v, 1)
        jv = v - (1 + 1j * C2) * (2 * v + np.conj(v)) + d * lap + 1j * C2 * v
        return real_of(jv) + moved_to * (mode @ x) * mode

    def shifted(x):
        return jacobian(x) - SIGMA * x

    def preconditioner(x):
        return real_of(np.fft.ifft(np.fft.fft(complex_of(x)) * inverse_symbol))

    n = 2 * units
    a = sla.LinearOperator((n, n), matvec=jacobian, dtype=float)
    shifted_op = sla.LinearOperator((n, n), matvec=shifted, dtype=float)
    precond = sla.LinearOperator((n, n), matvec=preconditioner, dtype=float)
    solves = [0]

    def solve(b):
        solves[0] += 1
        x, info = sla.gmres(shifted_op, b, M=precond, rtol=inner_tolerance, atol=0.0, restart=60,
                           maxiter=100)
        if info != 0:
            raise RuntimeError(f"gmres info {info}")
        return x

    opinv = sla.LinearOperator((n, n), matvec=solve, dtype=float)
    rng = np.random.default_rng(1)
    v0 = rng.uniform(-1, 1, n)
    samples = []
    for _ in range(repeats):
        solves[0] = 0
        start = time.perf_counter()
        values = sla.eigs(a, k=count, sigma=SIGMA, OPinv=opinv, ncv=30, tol=tolerance, v0=v0,
                          return_eigenvectors=False)
        samples.append(time.perf_counter() - start)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    values = sorted(values, key=lambda z: -z.real)
    print(json.dumps({"seconds": samples, "median": float(np.median(samples)), "solves": solves[0],
                      "peak_bytes": peak, "values": [[z.real, z.imag] for z in values]}))


def main():
    args = [a for a in sys.argv[1:] if a != "--scipy"]
    units = int(args[0]) if args else 65536
    count = int(args[1]) if len(args) > 1 else 10
    repeats = int(args[2]) if len(args) > 2 else 5
    tolerance = float(args[3]) if len(args) > 3 else 1e-6
    inner_tolerance = float(args[4]) if len(args) > 4 else 1e-7
    tolerances = [str(tolerance), str(inner_tolerance)]
    if "--scipy" in sys.argv:
        scipy_side(units, count, repeats, tolerance, inner_tolerance)
        return
    subprocess.run(["cargo", "build", "--release", "--quiet", "--example", "leading_eigenvalues"],
                   check=True)
    rounds = []
    for _ in range(repeats):
        ours = json.loads(subprocess.run(
            ["cargo", "run", "--release", "--quiet", "--example", "leading_eigenvalues", "--",
             str(units), str(count), "1"] + tolerances, check=True, capture_output=True,
            text=True).stdout)
        peer = json.loads(subprocess.run(
            [sys.executable, __file__, "--scipy", str(units), str(count), "1"] + tolerances,
            check=True, capture_output=True, text=True).stdout)
        rounds.append((ours, peer))
    ours_t = [r[0]["median"] for r in rounds]
    peer_t = [r[1]["median"] for r in rounds]
    ratios = [p / o for o, p in zip(ours_t, peer_t)]
    ours, peer = rounds[-1]
    ours_v = [complex(*z) for z in ours["values"]]
    peer_v = [complex(*z) for z in peer["values"]]
    # The operator is real, so its spectrum is closed under conjugation: where COUNT cuts a
    # pair, the two solvers may each keep a different member of it.
    agreement = max(min(min(abs(z - w), abs(z - w.conjugate())) for w in peer_v)
                    for z in ours_v)
    print(f"ring of {units} units ({2 * units} unknowns), {count} eigenvalues nearest {SIGMA}, "
          f"{repeats} alternated rounds, tolerance {tolerance:g}, inner {inner_tolerance:g}")
    print(f"clusterfold: median {np.median(ours_t):.3f} s  ({ours['solves']} inner solves, "
          f"peak {ours['peak_bytes'] / 2**20:.0f} MiB)")
    print(f"scipy ARPACK: median {np.median(peer_t):.3f} s  ({peer['solves']} inner solves, "
          f"peak {peer['peak_bytes'] / 2**20:.0f} MiB)")
    print(f"ratio (ARPACK / clusterfold) per round: " + ", ".join(f"{r:.2f}" for r in ratios)
          + f"; median {np.median(ratios):.2f}x")
    print(f"largest distance from one of ours to the nearest ARPACK eigenvalue or its conjugate: "
          f"{agreement:.2e}")
    print("clusterfold:", ", ".join(f"{z.real:.10f}{z.imag:+.10f}i" for z in ours_v))
    print("ARPACK:     ", ", ".join(f"{z.real:.10f}{z.imag:+.10f}i" for z in peer_v))


if __name__ == "__main__":
    main()
