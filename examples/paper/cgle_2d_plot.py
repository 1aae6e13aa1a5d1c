"""Figure of examples/paper/cgle_2d.toml (docs/paper.md): |W| of the two stable 2D states.

    cargo run --release -- run examples/paper/cgle_2d.toml --out clusterfold-out/cgle-2d
    python3 examples/paper/cgle_2d_plot.py clusterfold-out/cgle-2d

Reads `stripes-state/state.npy` and `disc-state/state.npy` (shape (n_y, n_x, 2)) and the
leading eigenvalues in their `relative_equilibrium.json`; writes
docs/figures/cgle_2d_states.png (numpy and matplotlib).
"""

import json
import sys
from pathlib import Path

import numpy as np


def main():
    root = Path(sys.argv[1] if len(sys.argv) > 1 else "clusterfold-out/cgle-2d")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 4.2))
    for ax, name in zip(axes, ["stripes-state", "disc-state"]):
        w = np.load(root / name / "state.npy")
        r = np.hypot(w[..., 0], w[..., 1])
        record = json.load(open(root / name / "relative_equilibrium.json"))
        frequency = record["frozen"][0]["rate"]
        leading = record["leading_eigenvalues"][0][0]
        image = ax.imshow(r, origin="lower", extent=(0, 1, 0, 1), cmap="viridis")
        ax.set_title(f"{name}: omega = {frequency:.5f}, leading {leading:.4f}", fontsize=9)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        fig.colorbar(image, ax=ax, label="|W|", shrink=0.8)
    fig.tight_layout()
    out = Path(__file__).resolve().parents[2] / "docs" / "figures" / "cgle_2d_states.png"
    fig.savefig(out, dpi=90)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
