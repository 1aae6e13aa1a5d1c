#!/usr/bin/env python3
"""Interleaved timing of two or more clusterfold builds on the same configurations.

    python3 benches/interleaved.py ROUNDS BINARY... [-- CONFIG...]

Each round runs every configuration with every binary in turn (`BINARY run CONFIG --out ...`
into a scratch directory), so slow and fast periods of a noisy machine fall on all builds
alike; the medians over the rounds are printed per configuration and for the sum, in wall time
and in the CPU time (user + system) the runs took. Without
configurations: the two periodic-orbit peer runs of benches/peers/orbits_vs_auto.py. A copy of
each build (`cp target/release/clusterfold /somewhere/clusterfold-before`) is what to compare.
"""
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ORBITS = ["benches/peers/orbits_brusselator.toml", "examples/paper/fig3_periodic_orbits.toml"]


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit(__doc__)
    rounds, rest = int(args[0]), args[1:]
    if "--" in rest:
        at = rest.index("--")
        binaries, configs = rest[:at], rest[at + 1:]
    else:
        binaries, configs = rest, ORBITS
    times = {(b, c): [] for b in binaries for c in configs}
    cpu = {(b, c): [] for b in binaries for c in configs}
    with tempfile.TemporaryDirectory(prefix="interleaved-") as scratch:
        for _ in range(rounds):
            for b in binaries:
                for c in configs:
                    out = os.path.join(scratch, f"{len(times)}")
                    before = resource.getrusage(resource.RUSAGE_CHILDREN)
                    start = time.perf_counter()
                    done = subprocess.run([b, "run", c, "--out", out], cwd=ROOT,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
                    elapsed = time.perf_counter() - start
                    after = resource.getrusage(resource.RUSAGE_CHILDREN)
                    cpu[(b, c)].append(after.ru_utime + after.ru_stime
                                       - before.ru_utime - before.ru_stime)
                    if done.returncode != 0:
                        sys.exit(f"{b} run {c} failed:\n{done.stderr.decode()}")
                    times[(b, c)].append(elapsed)
    for b in binaries:
        parts = [f"{os.path.basename(c)} {statistics.median(times[(b, c)]):.3f} s" for c in configs]
        total = statistics.median(sum(times[(b, c)][r] for c in configs) for r in range(rounds))
        used = statistics.median(sum(cpu[(b, c)][r] for c in configs) for r in range(rounds))
        print(f"{b}: {', '.join(parts)}; all {total:.3f} s wall, {used:.3f} s CPU "
              f"(medians of {rounds} rounds)")


if __name__ == "__main__":
    main()
