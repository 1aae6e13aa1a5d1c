"""Redraws the paper's Fig. 6 (every two-cluster branch of 16 Stuart-Landau oscillators in
beta, with their saddle nodes and transverse points) from `clusterfold.run`.

    python3 python/examples/fig6.py [fig6.png]      (from the repository root)
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import clusterfold

ROOT = Path(__file__).resolve().parents[2]
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("fig6.png")

results = clusterfold.run(
    ROOT / "examples/paper/fig6_sixteen_oscillators.toml", overrides=["output.plots=false"]
)
atlas = results["fig6-sixteen-oscillators"]
branches, special = atlas["branches"], atlas["special_points"]
radius = np.hypot(branches["Re W (cluster 1)"], branches["Im W (cluster 1)"])

fig, ax = plt.subplots(figsize=(8, 5))
colors = plt.colormaps["viridis"]
for number in np.unique(branches["branch"]):
    on = branches["branch"] == number
    partition = branches["partition"][on][0]
    x = int(partition.split("-")[1]) if "-" in partition else 0
    beta, r, stable = branches["beta"][on], radius[on], branches["stable"][on] == 1
    color = "black" if x == 0 else colors(x / 8)
    # Stable stretches solid, unstable dashed: split where stability changes.
    for change in np.split(np.arange(len(beta)), np.flatnonzero(np.diff(stable)) + 1):
        piece = np.r_[change, change[-1] + 1] if change[-1] + 1 < len(beta) else change
        ax.plot(beta[piece], r[piece], color=color, lw=1.2, ls="-" if stable[change[0]] else "--")
for kind, marker in (("LP", "o"), ("T", "s")):
    on = special["kind"] == kind
    r = np.hypot(special["Re W (cluster 1)"][on], special["Im W (cluster 1)"][on])
    ax.plot(special["beta"][on], r, marker, ms=3, color="crimson", label=kind)
ax.set_xlabel("beta")
ax.set_ylabel("|W| of cluster 1")
ax.set_title("16 Stuart-Landau oscillators: (16 - x, x) branches (solid stable, dashed unstable)")
ax.legend(loc="lower right")
fig.tight_layout()
fig.savefig(out, dpi=150)
print(f"{len(np.unique(branches['branch']))} branches, {len(special['kind'])} special points -> {out}")
