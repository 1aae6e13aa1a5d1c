"""Figure and table of examples/paper/cgle_two_cluster.toml (docs/paper.md).

Run the config first, then this script on its output directory:

    cargo run --release -- run examples/paper/cgle_two_cluster.toml --out clusterfold-out/cgle-two-cluster
    python3 examples/paper/cgle_two_cluster_plot.py clusterfold-out/cgle-two-cluster

It reads each branch's `branch.csv` and `branch_states.npy`, measures the fraction the way the
selection study does (the share of the ring where |W| lies above the midpoint of its range,
wall positions interpolated between grid points), prints the table of docs/paper.md and
writes docs/figures/cgle_two_cluster_branches.png (numpy and matplotlib).
"""

import csv
import math
import sys
from pathlib import Path

import numpy as np

C2, ALPHA, BETA = 2.0, 1.12, -1.7

# The fractions the direct simulations selected (two walls, d = 1e-4, every initial
# fraction): the selection study's table in docs/paper.md.
SIMULATED = {-1.9: 0.356, -1.7: 0.448, -1.5: 0.571}


def read_branch(directory):
    with open(directory / "branch.csv") as f:
        rows = list(csv.DictReader(f))
    states = np.load(directory / "branch_states.npy")
    return rows, states


def fraction_above_midpoint(state):
    """Share of the ring where |W| exceeds the midpoint of its range, walls interpolated."""
    r = np.hypot(state[:, 0], state[:, 1])
    mid = 0.5 * (r.max() + r.min())
    n = len(r)
    above = 0.0
    for j in range(n):
        a, b = r[j] - mid, r[(j + 1) % n] - mid
        if a >= 0 and b >= 0:
            above += 1.0
        elif a > 0 or b > 0:
            # One end above: the crossing's share of the interval [j, j + 1].
            t = a / (a - b)
            above += t if a > 0 else 1.0 - t
    return above / n


def contrast(state):
    r = np.hypot(state[:, 0], state[:, 1])
    return r.max() - r.min()


def mode_threshold(m):
    """d at which the uniform state's mode k = 2 pi m stabilises (L = 1)."""
    root = math.sqrt(1 - BETA**2 - 2 * BETA * C2)
    return (root - 1 - ALPHA) / (2 * math.pi * m) ** 2


def main():
    root = Path(sys.argv[1] if len(sys.argv) > 1 else "clusterfold-out/cgle-two-cluster")
    rows, states = read_branch(root / "two-wall-beta")
    beta = np.array([float(r["beta"]) for r in rows])
    fraction = np.array([fraction_above_midpoint(s) for s in states])
    leading = np.array([float(r["re_1"]) for r in rows])
    print("| beta | fraction on the branch | selected by simulation | leading eigenvalue |")
    print("| --- | --- | --- | --- |")
    for b, simulated in SIMULATED.items():
        f = np.interp(b, beta, fraction)
        lam = np.interp(b, beta, leading)
        print(f"| {b} | {f:.3f} | {simulated} | {lam:.4f} |")
    events = {}
    for name in ["two-wall-diffusion", "four-wall-diffusion"]:
        with open(root / name / "events.csv") as f:
            events[name] = list(csv.DictReader(f))
        for e in events[name]:
            print(f"{name}: {e['kind']} at d_re = {float(e['d_re']):.10g}")
    print(f"analytic: mode 1 stabilises at d = {mode_threshold(1):.10g}, mode 2 at {mode_threshold(2):.10g}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    left.plot(beta, fraction, "-", color="C0", label="two-wall branch (continuation)")
    left.plot(list(SIMULATED), list(SIMULATED.values()), "o", color="C3",
              label="selected by simulation (every initial fraction)")
    left.set_xlabel("beta")
    left.set_ylabel("fraction of the high-amplitude plateau")
    left.set_title("d = 1e-4: the selected fraction is one stable branch")
    left.legend(fontsize=8)
    for name, colour, label, m in [("two-wall-diffusion", "C0", "two walls", 1),
                                   ("four-wall-diffusion", "C2", "four walls (unstable)", 2)]:
        rows, states = read_branch(root / name)
        d = np.array([float(r["d_re"]) for r in rows])
        right.plot(d, [contrast(s) for s in states], "o-", ms=3, color=colour, label=label)
        right.axvline(mode_threshold(m), color=colour, ls=":", lw=1)
    right.set_xscale("log")
    right.set_xlabel("d_re")
    right.set_ylabel("max |W| - min |W|")
    right.set_title("branches end on the uniform state where its mode m stabilises (dotted)")
    right.title.set_fontsize(9)
    right.legend(fontsize=8)
    fig.tight_layout()
    out = Path(__file__).resolve().parents[2] / "docs" / "figures" / "cgle_two_cluster_branches.png"
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
