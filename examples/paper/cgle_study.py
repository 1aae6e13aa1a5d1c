#!/usr/bin/env python3
"""Cluster-fraction selection in the 1D globally coupled complex Ginzburg-Landau equation.

    dW/dt = W - (1 + i c2)|W|^2 W + d Lap W + (alpha + i beta)(<W> - W),   L = 1, periodic.

Usage:  python3 study.py /path/to/clusterfold [--jobs 2] [--root clusterfold-out/cgle-study] [--stage all]

Stages (run in this order by --stage all):
  runs      generate configs/initial files and run every selection run (T = 2000; runs whose
            last 20 % is not flat are continued from their final state to T = 10000)
  velocity  short runs (T = 100, dense samples) of 2-wall states for the wall velocity
  collect   write results.csv and wall_velocity.csv
  plots     write selection.png and wall_velocity.png

Everything is deterministic (seeded noise).  Needs numpy and matplotlib.

Measures (own, computed from trajectory.npy, because the tool's default cluster detection
flickers between 1, 2 and 3 clusters on converged fields with smooth walls):
  fraction  share of the domain where |W| > (max|W| + min|W|)/2, with linear interpolation of
            the crossing between grid points (so it is continuous as a wall moves); this is
            the share of the larger-amplitude plateau.
  walls     number of crossings of that threshold around the ring.
  uniform   if max_x |W - <W>| < 1e-3: fraction 1, walls 0, 1 cluster.
  plateau_share  share of points within 5 % of the amplitude range of max|W| or min|W|
            (about 0.7 for a two-plateau state, about 0.3 for a smooth sinusoidal profile).
The tool's own clusters.csv is also recorded (with clusters = {tolerance = 5e-4,
min_fraction = 0.05}, which gave stable detection on two-plateau states).
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time
import zlib
from concurrent.futures import ThreadPoolExecutor

import numpy as np

C2, ALPHA = 2.0, 1.12
BETAS = [-1.9, -1.7, -1.5]
DABS = [1e-4, 1e-3, 1e-2]
F0S = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]
WALLS = [2, 4, 8]
PLATEAUS = {"A": (1.0 + 0.0j, 0.3 - 0.7j), "B": (0.8 - 0.4j, 0.9 + 0.2j)}
COMPLEX_BETA = -1.7
T_MAIN, T_EXT = 2000.0, 10000.0
DT = 0.05
DETECT = "clusters = { tolerance = 5e-4, min_fraction = 0.05 }"


# ----------------------------------------------------------------------------- run list
def run_list():
    runs = []

    def add(group, beta, dre, dim, n, f0, walls, plateaus="A", dt=DT, detect=True, t_end=None):
        dtag = f"{dre:.0e}" if float(f"{dre:.0e}") == dre else f"{dre:.1e}"
        name = (f"{group}_b{beta:+.1f}_dre{dtag}_dim{dim:+.1e}_n{n}_f{f0:.2f}_w{walls}"
                f"_{plateaus}" + ("" if dt == DT else f"_dt{dt}") + ("" if detect else "_defdet"))
        runs.append(dict(name=name, group=group, beta=beta, d_re=dre, d_im=dim, n=n, f0=f0,
                         walls0=walls, plateaus=plateaus, dt=dt, detect=detect))
        if t_end:
            runs[-1].update(name=name + f"_T{t_end:g}", t_end=t_end)

    for beta in BETAS:                      # real d, full grid
        for d in DABS:
            for w in WALLS:
                for f0 in F0S:
                    add("main", beta, d, 0.0, 512, f0, w)
    for d in DABS:                          # complex d at one beta
        for s in (+0.5, -0.5):
            for w in WALLS:
                for f0 in F0S:
                    add("complex", COMPLEX_BETA, d, s * d, 512, f0, w)
    for f0 in (0.2, 0.5, 0.8):              # resolution check n = 1024 at |d| = 1e-4
        for w in (2, 8):
            add("n1024", -1.7, 1e-4, 0.0, 1024, f0, w)
    add("dt", -1.7, 1e-4, 0.0, 512, 0.3, 2, dt=0.025)   # time-step check
    for beta in BETAS:                      # other plateau pair
        for f0 in (0.2, 0.5, 0.8):
            add("plateauB", beta, 1e-4, 0.0, 512, f0, 2, plateaus="B")
        add("plateauB", beta, 1e-4, 0.0, 512, 0.5, 8, plateaus="B")
        add("plateauB", beta, 1e-3, 0.0, 512, 0.5, 2, plateaus="B")
    for f0 in (0.2, 0.5, 0.8):              # the tool's default cluster detection
        add("defdet", -1.7, 1e-4, 0.0, 512, f0, 2, detect=False)
    for beta in BETAS:                      # do 4-wall states coarsen on longer times?
        for f0 in (0.3, 0.6):
            add("long", beta, 1e-4, 0.0, 512, f0, 4, t_end=20000.0)
        add("long", beta, 1e-4, 0.0, 512, 0.5, 2, t_end=20000.0)
    for beta in BETAS:                      # finer d dependence of the 2-wall fraction
        for d in (2.5e-5, 5e-5, 2e-4, 5e-4):
            for f0 in (0.3, 0.7):
                add("dscan", beta, d, 0.0, 1024 if d < 1e-4 else 512, f0, 2)
    return runs


def velocity_list():
    runs = []
    for beta in BETAS:
        for d in (1e-4, 1e-3):
            for f0 in np.round(np.arange(0.05, 0.951, 0.05), 2):
                runs.append(dict(name=f"vel_b{beta:+.1f}_dre{d:.0e}_f{f0:.2f}", group="vel",
                                 beta=beta, d_re=d, d_im=0.0, n=512, f0=float(f0), walls0=2,
                                 plateaus="A", dt=DT, detect=True))
    return runs


# ----------------------------------------------------------------------------- files
def initial_state(n, f0, walls, W1, W2, noise=1e-3, seed=0):
    """Plateau 1 (value W1) covers the share f0 in walls/2 equal blocks equally spaced around
    the ring; the rest is W2; Gaussian noise of std `noise` on every component."""
    x = (np.arange(n) + 0.5) / n
    blocks = walls // 2
    inside = np.zeros(n, bool)
    for b in range(blocks):
        inside |= ((x - b / blocks) % 1.0) < f0 / blocks
    W = np.where(inside, W1, W2).astype(complex)
    rng = np.random.default_rng(seed)
    W = W + noise * (rng.standard_normal(n) + 1j * rng.standard_normal(n))
    a = np.empty(2 * n)
    a[0::2], a[1::2] = W.real, W.imag
    return a


def write_config(path, r, init_path, t_start, t_end, samples):
    lines = [
        "[model]",
        'plugin = "ginzburg-landau"',
        f"parameters = {{ c2 = {C2}, alpha = {ALPHA}, beta = {r['beta']}, "
        f"d_re = {r['d_re']!r}, d_im = {r['d_im']!r} }}",
        f"options = {{ dimension = 1, points = {r['n']}, length = 1.0 }}",
        "",
        "[[analysis]]",
        'kind = "simulate"',
        'name = "run"',
        f"t_start = {t_start}",
        f"t_end = {t_end}",
        'method = "etdrk4"',
        f"dt = {r['dt']}",
        f"samples = {samples}",
        f'initial = {{ kind = "file", path = "{init_path}" }}',
    ]
    if r["detect"]:
        lines.append(DETECT)
    lines += ["", "[output]", "plots = false", ""]
    with open(path, "w") as fh:
        fh.write("\n".join(lines))


# ----------------------------------------------------------------------------- measures
def measure(W):
    a = np.abs(W)
    n = len(a)
    spread = np.abs(W - W.mean()).max()
    if spread < 1e-3:
        return 1.0, 0, spread, 1.0, a.max(), a.min()
    thr = 0.5 * (a.max() + a.min())
    s = a - thr
    s1 = np.roll(s, -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        length = np.where((s > 0) & (s1 > 0), 1.0,
                          np.where((s <= 0) & (s1 <= 0), 0.0,
                                   np.where(s > 0, s / (s - s1), s1 / (s1 - s))))
    walls = int(((s > 0) != (s1 > 0)).sum())
    rng = a.max() - a.min()
    share = ((a > a.max() - 0.05 * rng) | (a < a.min() + 0.05 * rng)).mean()
    return length.sum() / n, walls, spread, share, a.max(), a.min()


def measure_run(outdir, keep=False):
    tr = np.load(os.path.join(outdir, "trajectory.npy"))
    t = np.load(os.path.join(outdir, "times.npy"))
    W = tr[..., 0] + 1j * tr[..., 1]
    m = np.array([measure(w) for w in W])
    with open(os.path.join(outdir, "measures.csv"), "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["t", "fraction", "walls", "spread", "plateau_share", "amp_max", "amp_min"])
        for ti, row in zip(t, m):
            wr.writerow([ti, *row])
    if not keep:
        os.remove(os.path.join(outdir, "trajectory.npy"))
    return t, m


def read_measures(outdir):
    d = np.genfromtxt(os.path.join(outdir, "measures.csv"), delimiter=",", names=True)
    return d


def flat(t, f, t_end, tol=0.005):
    """Last 20 % of [0, t_end] within tol of the final value."""
    sel = t >= 0.8 * t_end
    return np.abs(f[sel] - f[-1]).max() < tol


def settle_time(t, f, tol=0.005):
    bad = np.nonzero(np.abs(f - f[-1]) >= tol)[0]
    return float(t[0]) if len(bad) == 0 else float(t[min(bad[-1] + 1, len(t) - 1)])


# ----------------------------------------------------------------------------- running
def execute(binary, cfg, out):
    t0 = time.time()
    p = subprocess.run([binary, "run", cfg, "--out", out, "--quiet"],
                       capture_output=True, text=True)
    with open(out + ".log", "w") as fh:
        fh.write(p.stdout + p.stderr)
    rec = os.path.join(out, "run", "record.json")
    status = json.load(open(rec))["status"] if os.path.exists(rec) else "missing"
    if p.returncode != 0 or status != "completed":
        print(f"FAILED {cfg}: rc={p.returncode} status={status}\n{p.stdout}{p.stderr}",
              file=sys.stderr)
    return time.time() - t0


def do_run(binary, root, r, t_end=T_MAIN, samples=None, keep=False):
    cfgdir, inidir, rundir = (os.path.join(root, x) for x in ("configs", "initials", "runs"))
    name = r["name"]
    out = os.path.join(rundir, name)
    done = os.path.join(out, "done.json")
    if os.path.exists(done):
        return json.load(open(done))
    W1, W2 = PLATEAUS[r["plateaus"]]
    seed = zlib.crc32(name.encode())
    init = os.path.join(inidir, name + ".npy")
    np.save(init, initial_state(r["n"], r["f0"], r["walls0"], W1, W2, seed=seed))
    cfg = os.path.join(cfgdir, name + ".toml")
    t_end = r.get("t_end", t_end)
    samples = samples or min(int(t_end) + 1, 2001)
    write_config(cfg, r, init, 0.0, t_end, samples)
    wall = execute(binary, cfg, os.path.join(out, "seg1"))
    t, m = measure_run(os.path.join(out, "seg1", "run"), keep)
    info = dict(r, t_end=t_end, segments=1, wall_seconds=wall)
    if r["group"] != "vel" and t_end < T_EXT and not flat(t, m[:, 0], t_end):
        # continue from the final state to T_EXT
        cfg2 = os.path.join(cfgdir, name + "_ext.toml")
        r2 = dict(r)
        write_config(cfg2, r2, os.path.join(out, "seg1", "run", "final_state.csv"),
                     t_end, T_EXT, int((T_EXT - t_end) / 2) + 1)
        info["wall_seconds"] += execute(binary, cfg2, os.path.join(out, "seg2"))
        measure_run(os.path.join(out, "seg2", "run"), keep)
        info.update(t_end=T_EXT, segments=2)
    json.dump(info, open(done, "w"))
    return info


def run_all(binary, root, runs, jobs, **kw):
    for x in ("configs", "initials", "runs"):
        os.makedirs(os.path.join(root, x), exist_ok=True)
    t0 = time.time()
    with ThreadPoolExecutor(jobs) as ex:
        infos = list(ex.map(lambda r: do_run(binary, root, r, **kw), runs))
    print(f"{len(runs)} runs, elapsed {time.time() - t0:.0f} s, "
          f"summed run time {sum(i['wall_seconds'] for i in infos):.0f} s")
    return infos


# ----------------------------------------------------------------------------- collect
def series(root, name):
    out = os.path.join(root, "runs", name)
    info = json.load(open(os.path.join(out, "done.json")))
    segs = [os.path.join(out, f"seg{k}", "run") for k in range(1, info["segments"] + 1)]
    ms = [read_measures(s) for s in segs]
    m = np.concatenate(ms) if len(ms) == 1 else np.concatenate([ms[0], ms[1][1:]])
    tool = [np.genfromtxt(os.path.join(s, "clusters.csv"), delimiter=",", names=True)
            for s in segs]
    return info, m, tool


COLS = ["group", "beta", "d_re", "d_im", "n", "dt", "plateaus", "f0", "walls0",
        "final_fraction_1", "final_clusters", "final_walls", "state", "settled_time",
        "t_end", "plateau_share", "amp_hi", "amp_lo", "fraction_1_at_t20",
        "tool_fraction_1", "tool_clusters", "tool_walls", "tool_fraction_1_flat_last20pct",
        "drift_last20pct", "note", "wall_seconds"]


def note(state, walls, r):
    if walls >= 4 and r["d_re"] <= 1e-4:
        return ("quasi-stationary multi-wall state: flat to 0.005 but drifting; the T = 20000 "
                "'long' runs show 4-wall states coarsen to 2 walls after t ~ 3000-19000")
    if state == "smooth-modulated":
        return "no flat plateaus: smooth profile; fraction = share above mid-amplitude"
    if state == "uniform":
        return "walls annihilated: spatially uniform (synchronized) state"
    return ""


def collect(root):
    rows = []
    for r in run_list():
        info, m, tool = series(root, r["name"])
        t, f = m["t"], m["fraction"]
        last = m[-1]
        if last["spread"] < 1e-3:
            state, ncl = "uniform", 1
        elif last["plateau_share"] > 0.5:
            state, ncl = "two-plateau", 2
        else:
            state, ncl = "smooth-modulated", 2
        settled = flat(t, f, info["t_end"])
        tl = tool[-1]
        tt = np.concatenate([x["t"] for x in tool])
        tf = np.concatenate([x["fraction_1"] for x in tool])
        tool_flat = bool(np.nanmax(np.abs(tf[tt >= 0.8 * info["t_end"]] - tf[-1])) < 0.005)
        rows.append(dict(
            group=r["group"], beta=r["beta"], d_re=r["d_re"], d_im=r["d_im"], n=r["n"],
            dt=r["dt"], plateaus=r["plateaus"], f0=r["f0"], walls0=r["walls0"],
            final_fraction_1=round(float(last["fraction"]), 5), final_clusters=ncl,
            final_walls=int(last["walls"]), state=state,
            settled_time=(settle_time(t, f) if settled else "not settled"),
            t_end=info["t_end"], plateau_share=round(float(last["plateau_share"]), 3),
            amp_hi=round(float(last["amp_max"]), 4), amp_lo=round(float(last["amp_min"]), 4),
            fraction_1_at_t20=round(float(f[np.searchsorted(t, 20.0)]), 4),
            tool_fraction_1=float(tl["fraction_1"][-1]), tool_clusters=int(tl["clusters"][-1]),
            tool_walls=float(tl["walls"][-1]), tool_fraction_1_flat_last20pct=tool_flat,
            drift_last20pct=round(float(f[-1] - f[np.searchsorted(t, 0.8 * info["t_end"])]), 5),
            note=note(state, int(last["walls"]), r),
            wall_seconds=round(info["wall_seconds"], 2)))
    with open(os.path.join(root, "results.csv"), "w", newline="") as fh:
        wr = csv.DictWriter(fh, COLS)
        wr.writeheader()
        wr.writerows(rows)

    vrows = []
    for r in velocity_list():
        info, m, _ = series(root, r["name"])
        t, f, w = m["t"], m["fraction"], m["walls"]
        for a in np.arange(20.0, 100.0, 10.0):
            sel = (t >= a) & (t <= a + 10.0)
            if sel.sum() < 3 or np.any(w[sel] != 2):
                continue
            slope = np.polyfit(t[sel], f[sel], 1)[0]
            vrows.append(dict(beta=r["beta"], d_re=r["d_re"], f0=r["f0"], t_from=a,
                              t_to=a + 10.0, fraction_1=round(float(f[sel].mean()), 5),
                              dfdt=float(slope), wall_velocity=float(slope) / 2.0))
        # the brief's single estimate over [20, 100]
        sel = (t >= 20.0) & (t <= 100.0)
        if np.all(w[sel] == 2):
            slope = np.polyfit(t[sel], f[sel], 1)[0]
            vrows.append(dict(beta=r["beta"], d_re=r["d_re"], f0=r["f0"], t_from=20.0,
                              t_to=100.0, fraction_1=round(float(f[sel].mean()), 5),
                              dfdt=float(slope), wall_velocity=float(slope) / 2.0))
    with open(os.path.join(root, "wall_velocity.csv"), "w", newline="") as fh:
        wr = csv.DictWriter(fh, ["beta", "d_re", "f0", "t_from", "t_to", "fraction_1", "dfdt",
                                 "wall_velocity"])
        wr.writeheader()
        wr.writerows(vrows)
    return rows, vrows


def zero_crossing(fr, v):
    """Fraction where df/dt changes sign: linear fit of df/dt vs fraction to the points
    nearest the sign change (the 3 on each side)."""
    o = np.argsort(fr)
    fr, v = np.asarray(fr)[o], np.asarray(v)[o]
    pos, neg = fr[v > 0], fr[v < 0]
    if len(pos) == 0 or len(neg) == 0:
        return np.nan
    guess = 0.5 * (pos.max() + neg.min())
    idx = np.argsort(np.abs(fr - guess))[:8]
    p = np.polyfit(fr[idx], v[idx], 1)
    return -p[1] / p[0]


# ----------------------------------------------------------------------------- plots
def plots(root):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    res = list(csv.DictReader(open(os.path.join(root, "results.csv"))))
    colors = {1e-4: "tab:blue", 1e-3: "tab:orange", 1e-2: "tab:green"}
    markers = {2: "o", 4: "s", 8: "^"}
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), sharey=True)
    for ax, beta in zip(axes, BETAS):
        for r in res:
            if float(r["beta"]) != beta or r["group"] not in ("main", "complex", "plateauB",
                                                              "n1024"):
                continue
            d, dim, w = float(r["d_re"]), float(r["d_im"]), int(r["walls0"])
            f0, ff = float(r["f0"]), float(r["final_fraction_1"])
            jit = {2: -0.012, 4: 0.0, 8: 0.012}[w]
            if r["group"] == "main":
                face = colors[d] if r["settled_time"] != "not settled" else "white"
                ax.scatter(f0 + jit, ff, c=face, edgecolors=colors[d], marker=markers[w],
                           s=36, zorder=3)
            elif r["group"] == "complex":
                ax.scatter(f0 + jit + (0.02 if dim > 0 else -0.02), ff, marker=markers[w],
                           facecolors="none", edgecolors=colors[d], s=20,
                           linewidths=0.8, linestyle="--" if dim < 0 else "-", zorder=2)
            elif r["group"] == "plateauB":
                ax.scatter(f0 + jit, ff, marker="x", c=colors[d], s=50, zorder=4)
            elif r["group"] == "n1024":
                ax.scatter(f0 + jit, ff, marker="+", c="k", s=60, zorder=4)
        ax.plot([0, 1], [0, 1], ":", c="grey", lw=0.8)
        ax.set_title(f"beta = {beta}")
        ax.set_xlabel("initial fraction f0 of plateau 1 (W1)")
        ax.set_xlim(0, 1)
        ax.set_ylim(-0.02, 1.05)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("final fraction of the larger-|W| plateau")
    from matplotlib.lines import Line2D
    h = [Line2D([], [], ls="", marker="o", c=c, label=f"d = {d:g} (real)")
         for d, c in colors.items()]
    h += [Line2D([], [], ls="", marker=m, c="k", mfc="none", label=f"{w} walls initially")
          for w, m in markers.items()]
    h += [Line2D([], [], ls="", marker="o", mfc="none", c="grey",
                 label=f"small open: complex d (beta={COMPLEX_BETA}), d_im = +-d_re/2"),
          Line2D([], [], ls="", marker="x", c="k", label="other plateau pair (B)"),
          Line2D([], [], ls="", marker="+", c="k", label="n = 1024")]
    fig.legend(handles=h, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle("Final fraction vs initial fraction (fraction = 1 means uniform state)")
    fig.tight_layout(rect=(0, 0.1, 1, 0.95))
    fig.savefig(os.path.join(root, "selection.png"), dpi=130)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4.5))
    cb = {-1.9: "tab:red", -1.7: "tab:purple", -1.5: "tab:cyan"}
    for beta in BETAS:
        pts = sorted((float(r["d_re"]), float(r["final_fraction_1"]), float(r["tool_fraction_1"]))
                     for r in res if r["group"] in ("main", "dscan") and float(r["beta"]) == beta
                     and float(r["d_im"]) == 0.0 and r["walls0"] == "2"
                     and r["state"] != "uniform")
        d = np.array([p[0] for p in pts])
        ax.plot(np.sqrt(d), [p[1] for p in pts], "o-", c=cb[beta], label=f"beta={beta} (|W| midpoint)")
        ax.plot(np.sqrt(d), [p[2] for p in pts], "x--", c=cb[beta], label=f"beta={beta} (tool fraction_1)")
    ax.set_xlabel("sqrt(d)")
    ax.set_ylabel("selected fraction (2-wall runs)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(root, "fraction_vs_d.png"), dpi=130)
    plt.close(fig)

    vel = list(csv.DictReader(open(os.path.join(root, "wall_velocity.csv"))))
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    cb = {-1.9: "tab:red", -1.7: "tab:purple", -1.5: "tab:cyan"}
    for ax, d in zip(axes, (1e-4, 1e-3)):
        for beta in BETAS:
            pts = [v for v in vel if float(v["beta"]) == beta and float(v["d_re"]) == d
                   and float(v["t_to"]) - float(v["t_from"]) < 50]
            if not pts:
                continue
            fr = np.array([float(v["fraction_1"]) for v in pts])
            dv = np.array([float(v["dfdt"]) for v in pts])
            z = zero_crossing(fr, dv)
            ax.scatter(fr, dv, s=10, c=cb[beta], label=f"beta={beta}: zero at {z:.3f}")
            sel = [float(r["final_fraction_1"]) for r in res if r["group"] == "main"
                   and float(r["beta"]) == beta and float(r["d_re"]) == d
                   and r["state"] != "uniform"]
            if sel:
                ax.axvline(np.median(sel), c=cb[beta], ls="--", lw=0.8)
        ax.axhline(0, c="k", lw=0.6)
        ax.set_xlabel("fraction of the larger-|W| plateau")
        ax.set_ylabel("d(fraction)/dt  (= 2 v_wall / L, 2 walls)")
        ax.set_title(f"d = {d:g}: 10-unit windows in t = 20..100; dashed = median "
                     "selected fraction", fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(root, "wall_velocity.png"), dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("--root", default=os.path.dirname(os.path.abspath(__file__)))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--stage", default="all", choices=["all", "runs", "velocity", "collect",
                                                       "plots"])
    ap.add_argument("--only", default=None, help="run only names containing this string")
    a = ap.parse_args()
    binary = os.path.abspath(a.binary)
    if a.stage in ("all", "runs"):
        runs = [r for r in run_list() if a.only is None or a.only in r["name"]]
        run_all(binary, a.root, runs, a.jobs)
    if a.stage in ("all", "velocity"):
        run_all(binary, a.root, velocity_list(), a.jobs, t_end=100.0, samples=201)
    if a.stage in ("all", "collect"):
        collect(a.root)
    if a.stage in ("all", "plots"):
        plots(a.root)


if __name__ == "__main__":
    main()
