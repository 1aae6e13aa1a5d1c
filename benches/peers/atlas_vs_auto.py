#!/usr/bin/env python3
"""AUTO-07p peer for the N = 16 two-cluster atlas (issue 4).

AUTO computes the two-cluster branches of 16 Stuart-Landau oscillators (c2 = 2,
alpha = 1.12, beta in [-4, -0.8]) by branch switching from the synchronized state
and locates their folds (benches/peers/auto/, see its README.md); clusterfold runs
examples/paper/fig6_sixteen_oscillators.toml (atlas: the same branches, their folds
and transverse points, plus stability, CSVs and a plot). Both run in one invocation
here; the script times them, matches every AUTO fold to the nearest clusterfold fold
of the same partition, prints the differences and the time ratio AUTO / clusterfold.

    python3 benches/peers/atlas_vs_auto.py [REPEATS]

REPEATS (default 5) is the number of timed runs of each tool; the times are medians.
One AUTO run is the whole driver in a fresh scratch directory: compiling sl2c.f90
against AUTO's libraries plus all 24 continuations (`auto-07p sl2c.auto`). One
clusterfold run is the whole CLI run of the already built release binary
(target/release/clusterfold; this script does not build it), after one untimed
warm-up run. Needs AUTO-07p (`auto-07p` on PATH, or the command in $AUTO_07P; on
Debian: apt-get install auto-07p gfortran make).

Exits with status 1 if a fold differs by more than 1e-6 in beta, if a fold of one
tool has no partner in the other, or if a run fails.
"""
import os
import statistics
import sys
import tempfile

from auto_peer import auto_core_seconds, read_csv, require_binary, run_auto, run_clusterfold

TOLERANCE = 1e-6
AUTO_FILES = ("sl2c.f90", "c.sl2c", "sl2c.auto")
CONFIG = os.path.join("examples", "paper", "fig6_sixteen_oscillators.toml")
ANALYSIS = "fig6-sixteen-oscillators"


def clusterfold_folds(out):
    return [(row["partition"], int(row["branch"]), float(row["beta"]))
            for row in read_csv(os.path.join(out, ANALYSIS, "special_points.csv"))
            if row["kind"] == "LP"]


def partition_key(partition):
    return [-int(p) for p in partition.split("-")]


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    require_binary()

    with tempfile.TemporaryDirectory(prefix="atlas-vs-auto-") as scratch:
        auto_times = []
        for _ in range(repeats):
            elapsed, rows, log = run_auto(scratch, AUTO_FILES, "sl2c.auto", "folds.csv")
            auto_times.append(elapsed)
        auto = [(row["partition"], row["half"], float(row["beta"])) for row in rows]
        driver_line = next((l.strip() for l in log.splitlines() if l.startswith("sl2c.auto:")), "")
        core = auto_core_seconds(log)

        out = os.path.join(scratch, "clusterfold")
        run_clusterfold(CONFIG, out)  # warm-up (page cache), untimed
        ours_times = [run_clusterfold(CONFIG, out) for _ in range(repeats)]
        ours = clusterfold_folds(out)

    auto_time = statistics.median(auto_times)
    ours_time = statistics.median(ours_times)

    # match every AUTO fold to the nearest clusterfold fold of the same partition
    failures = []
    used = {}
    rows = []
    for partition, half, beta in sorted(auto, key=lambda f: (partition_key(f[0]), f[2])):
        candidates = [f for f in ours if f[0] == partition]
        if not candidates:
            rows.append((partition, half, beta, None, None, None))
            failures.append(f"AUTO fold {partition} beta = {beta:.10f} has no clusterfold fold in its partition")
            continue
        best = min(candidates, key=lambda f: abs(f[2] - beta))
        diff = beta - best[2]
        rows.append((partition, half, beta, best[1], best[2], diff))
        if abs(diff) > TOLERANCE:
            failures.append(f"{partition} fold at beta = {beta:.10f} (AUTO) vs {best[2]:.10f} (clusterfold): "
                            f"|diff| = {abs(diff):.2e} > {TOLERANCE:g}")
        if best in used:
            failures.append(f"{partition}: AUTO folds at {used[best]:.10f} and {beta:.10f} both match "
                            f"clusterfold's {best[2]:.10f}")
        used[best] = beta
    for fold in ours:
        if fold not in used:
            failures.append(f"clusterfold fold {fold[0]} (branch {fold[1]}) beta = {fold[2]:.10f} has no AUTO fold")

    print(f"N = 16 two-cluster folds, c2 = 2, alpha = 1.12, beta in [-4, -0.8]; median of {repeats} runs")
    print(f"{'partition':>9}  {'AUTO half':>9}  {'AUTO beta':>15}  {'branch':>6}  {'clusterfold beta':>16}  {'AUTO - clusterfold':>18}")
    for partition, half, beta, branch, theirs, diff in rows:
        if theirs is None:
            print(f"{partition:>9}  {half:>9}  {beta:15.10f}  {'-':>6}  {'-':>16}  {'missing':>18}")
        else:
            flag = "" if abs(diff) <= TOLERANCE else "  <-- exceeds 1e-6"
            print(f"{partition:>9}  {half:>9}  {beta:15.10f}  {branch:>6}  {theirs:16.10f}  {diff:18.2e}{flag}")
    diffs = [abs(r[5]) for r in rows if r[5] is not None]
    print(f"folds: {len(auto)} from AUTO, {len(ours)} from clusterfold; "
          f"max |difference| = {max(diffs) if diffs else float('nan'):.2e} (tolerance {TOLERANCE:g})")
    print(f"AUTO-07p (compile + 24 continuations, `auto-07p sl2c.auto`): {auto_time:.3f} s "
          f"(runs: {', '.join(f'{t:.3f}' for t in auto_times)})")
    if driver_line:
        print(f"  last AUTO run, as timed inside the driver: {driver_line[len('sl2c.auto: '):]}")
    print(f"  of which AUTO's own continuation time (sum of its 'Total Time' over {len(core)} runs): "
          f"{sum(core):.3f} s; the rest is compiling, AUTO's Python front end and process start-up")
    print(f"clusterfold atlas (whole CLI run, writes CSVs, record and plot): {ours_time:.3f} s "
          f"(runs: {', '.join(f'{t:.3f}' for t in ours_times)})")
    print(f"ratio AUTO / clusterfold: {auto_time / ours_time:.2f}x")
    if failures:
        print("FAILED:")
        for message in failures:
            print(f"  {message}")
        sys.exit(1)
    print(f"all {len(auto)} folds agree to {TOLERANCE:g}")


if __name__ == "__main__":
    main()
