#!/usr/bin/env python3
"""AUTO-07p peer for periodic orbits (issue 16).

Two problems, each computed by both tools in one invocation of this script:

- two mean-coupled Brusselators (benches/peers/orbits_brusselator.toml; AUTO problem
  bru2): the Hopf points of the synchronized state and the periodic branches born
  there, with their fold of cycles (AUTO LP, clusterfold LPC) and the period doublings
  of the in-step orbits across the synchronous direction (AUTO PD in the full system;
  clusterfold T, an integrity multiplier at -1, of the one-cluster orbit);
- two Stuart-Landau oscillators, paper Fig. 3c (examples/paper/fig3_periodic_orbits.toml;
  AUTO problem sl2c in polar coordinates): the Hopf point of the balanced state and its
  relative periodic orbits up to period 60, near the homoclinic orbit.

    python3 benches/peers/orbits_vs_auto.py [REPEATS]

REPEATS (default 5) timed runs of each tool; times are medians. One AUTO run is the whole
driver (benches/peers/auto/orbits.auto: compiling both equation files, 6 continuations)
in a fresh scratch directory. One clusterfold run is the two CLI runs of the release
binary (target/release/clusterfold, and the Brusselator plugin library
target/release/libclusterfold_brusselator_plugin.so: `cargo build --release -p clusterfold
-p clusterfold-brusselator-plugin`), after one untimed warm-up. Every point AUTO reports
must have a clusterfold partner of the same meaning within 1e-6 in the parameter, or the
script exits with status 1. The parameter where the Fig. 3c orbits reach period 60 is
printed too (clusterfold's by linear interpolation between the two orbits around it).
"""
import os
import statistics
import sys
import tempfile

from auto_peer import (ROOT, auto_core_seconds, read_csv, require_binary, run_auto,
                       run_clusterfold)

TOLERANCE = 1e-6
AUTO_FILES = ("bru2.f90", "c.bru2", "sl2c.f90", "c.sl2c", "orbits.auto")
BRUSSELATOR = (os.path.join("benches", "peers", "orbits_brusselator.toml"), "brusselator-orbits", "b")
FIG3 = (os.path.join("examples", "paper", "fig3_periodic_orbits.toml"), "fig3-periodic-orbits", "beta")
PLUGIN = os.path.join(ROOT, "target", "release", "libclusterfold_brusselator_plugin.so")


def clusterfold_points(out, analysis, parameter):
    """clusterfold's special points as (kind, where, parameter): HB and oscillatory T of
    the equilibria ('equilibrium'), and LPC, PD, NS, T of the orbits, with the
    origin and partition of their branch ('T 1-1', 'HB 2', ...)."""
    directory = os.path.join(out, analysis)
    points = []
    for row in read_csv(os.path.join(directory, "special_points.csv")):
        if row["kind"] in ("HB", "T"):
            points.append((row["kind"], "equilibrium", float(row[parameter])))
    branches = {}
    for row in read_csv(os.path.join(directory, "orbits.csv")):
        branches[row["orbit_branch"]] = f'{row["born_at"]} {row["partition"]}'
    for row in read_csv(os.path.join(directory, "orbit_special_points.csv")):
        points.append((row["kind"], branches[row["orbit_branch"]], float(row[parameter])))
    return points


def period_crossing(out, analysis, parameter, period):
    """The parameter where the period of the orbits first reaches `period`, interpolated
    linearly between the two orbits around it; None if it is not reached."""
    rows = read_csv(os.path.join(out, analysis, "orbits.csv"))
    for before, after in zip(rows, rows[1:]):
        t0, t1 = float(before["period"]), float(after["period"])
        if before["orbit_branch"] == after["orbit_branch"] and t0 < period <= t1:
            p0, p1 = float(before[parameter]), float(after[parameter])
            return p0 + (p1 - p0) * (period - t0) / (t1 - t0)
    return None


# What an AUTO point is called in clusterfold: (AUTO problem, run, kind) -> (kinds, where).
# AUTO's first Hopf point of bru2 is clusterfold's oscillatory transverse point of sync.
MEANING = {
    ("bru2", "bru_eq", "HB"): (("HB", "T"), "equilibrium"),
    ("bru2", "bru_anti", "LP"): (("LPC",), "T 1-1"),
    ("bru2", "bru_sync", "PD"): (("T", "PD"), "HB 2"),
    ("sl2c", "sl_eq", "HB"): (("HB",), "equilibrium"),
}


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    require_binary()
    if not os.path.exists(PLUGIN):
        sys.exit(f"{PLUGIN} not found: cargo build --release -p clusterfold-brusselator-plugin")

    with tempfile.TemporaryDirectory(prefix="orbits-vs-auto-") as scratch:
        auto_times = []
        for _ in range(repeats):
            elapsed, auto, log = run_auto(scratch, AUTO_FILES, "orbits.auto", "points.csv")
            auto_times.append(elapsed)
        core = auto_core_seconds(log)

        out = os.path.join(scratch, "clusterfold")

        def ours_once():
            return sum(run_clusterfold(config, out) for config, _, _ in (BRUSSELATOR, FIG3))

        ours_once()  # warm-up (page cache), untimed
        ours_times = [ours_once() for _ in range(repeats)]
        ours = {"bru2": clusterfold_points(out, *BRUSSELATOR[1:]),
                "sl2c": clusterfold_points(out, *FIG3[1:])}
        crossing = period_crossing(out, FIG3[1], FIG3[2], 60.0)

    failures = []
    rows = []
    matched = set()
    for point in auto:
        problem, run, kind = point["problem"], point["run"], point["kind"]
        value = float(point["parameter"])
        if kind == "period-60":
            continue
        if (problem, run, kind) not in MEANING:
            failures.append(f"AUTO {kind} in {problem}/{run} at {value:.10f}: no clusterfold counterpart defined")
            continue
        kinds, where = MEANING[(problem, run, kind)]
        candidates = [p for p in ours[problem] if p[0] in kinds and p[1] == where]
        if not candidates:
            failures.append(f"AUTO {kind} in {problem}/{run} at {value:.10f}: clusterfold has no {kinds} on {where}")
            rows.append((problem, run, kind, value, None, None))
            continue
        best = min(candidates, key=lambda p: abs(p[2] - value))
        matched.add((problem, best))
        diff = value - best[2]
        rows.append((problem, run, kind, value, best, diff))
        if abs(diff) > TOLERANCE:
            failures.append(f"{problem}/{run} {kind} at {value:.10f} (AUTO) vs {best[2]:.10f} "
                            f"(clusterfold {best[0]} on {best[1]}): |diff| {abs(diff):.2e} > {TOLERANCE:g}")

    print(f"periodic orbits against AUTO-07p; median of {repeats} runs")
    print(f"{'problem':>7}  {'AUTO run':>9}  {'AUTO':>4}  {'AUTO parameter':>15}  "
          f"{'clusterfold':>18}  {'parameter':>15}  {'AUTO - clusterfold':>18}")
    for problem, run, kind, value, best, diff in rows:
        if best is None:
            print(f"{problem:>7}  {run:>9}  {kind:>4}  {value:15.10f}  {'-':>18}  {'-':>15}  {'missing':>18}")
        else:
            flag = "" if abs(diff) <= TOLERANCE else "  <-- exceeds 1e-6"
            label = f"{best[0]} on {best[1]}"
            print(f"{problem:>7}  {run:>9}  {kind:>4}  {value:15.10f}  {label:>18}  {best[2]:15.10f}  {diff:18.2e}{flag}")
    others = [(problem, p) for problem, points in ours.items() for p in points
              if (problem, p) not in matched]
    for problem, (kind, where, value) in others:
        print(f"  clusterfold also: {problem} {kind} on {where} at {value:.10f}")
    auto_60 = next((float(p["parameter"]) for p in auto if p["kind"] == "period-60"), None)
    if auto_60 is not None and crossing is not None:
        print(f"Fig. 3c orbits reach period 60 at beta = {auto_60:.10f} (AUTO), {crossing:.10f} "
              f"(clusterfold, interpolated): difference {auto_60 - crossing:.2e}")
    auto_time = statistics.median(auto_times)
    ours_time = statistics.median(ours_times)
    print(f"AUTO-07p (compile + 6 continuations, `auto-07p orbits.auto`): {auto_time:.3f} s "
          f"(runs: {', '.join(f'{t:.3f}' for t in auto_times)})")
    print(f"  of which AUTO's own continuation time (sum of its 'Total Time' over {len(core)} runs): "
          f"{sum(core):.3f} s")
    print(f"clusterfold (two whole CLI runs, CSVs, NPY profiles, records and plots): {ours_time:.3f} s "
          f"(runs: {', '.join(f'{t:.3f}' for t in ours_times)})")
    print(f"ratio AUTO / clusterfold: {auto_time / ours_time:.2f}x; "
          f"AUTO's continuation time alone / clusterfold: {sum(core) / ours_time:.2f}x")
    if failures:
        print("FAILED:")
        for message in failures:
            print(f"  {message}")
        sys.exit(1)
    print(f"all {len(rows)} AUTO points agree to {TOLERANCE:g}")


if __name__ == "__main__":
    main()
