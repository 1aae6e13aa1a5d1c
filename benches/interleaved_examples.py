#!/usr/bin/env python3
"""Interleaved timing of two or more builds of a timing example (rk4_timing, plugin_boundary).

    python3 benches/interleaved_examples.py ROUNDS COMMAND [COMMAND...]

Each COMMAND is one shell-quoted string, for example
"target/release/examples/rk4_timing 7" for one build and a copy of another build's example for
the other. Each round runs every command once, in turn, so slow and fast periods of a noisy
machine fall on all builds alike. A command prints one line of figures: a JSON object (as
rk4_timing does), or `name value` pairs (as plugin_boundary does: `static 4.2 ms`). The medians
of each figure over the rounds are printed per command, with the ratio of each later command's
median to the first's.
"""
import json
import re
import shlex
import statistics
import subprocess
import sys

PAIR = re.compile(r"([A-Za-z_][A-Za-z0-9_]*) ([0-9][0-9.eE+-]*)")


def figures(line):
    """The named figures of one output line."""
    try:
        return {k: float(v) for k, v in json.loads(line).items()}
    except (ValueError, AttributeError):
        return {name: float(value) for name, value in PAIR.findall(line)}


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    rounds, commands = int(sys.argv[1]), sys.argv[2:]
    seen = {c: [] for c in commands}
    for _ in range(rounds):
        for c in commands:
            done = subprocess.run(shlex.split(c), capture_output=True, text=True)
            if done.returncode != 0:
                sys.exit(f"{c} failed:\n{done.stderr}")
            lines = done.stdout.strip().splitlines()
            if not lines:
                sys.exit(f"{c} printed nothing")
            seen[c].append(figures(lines[-1]))
    medians = {c: {k: statistics.median(run[k] for run in runs) for k in runs[0]}
               for c, runs in seen.items()}
    first = medians[commands[0]]
    for c in commands:
        parts = []
        for k, v in medians[c].items():
            ratio = f" ({v / first[k]:.3f} of the first)" if c != commands[0] and first.get(k) else ""
            parts.append(f"{k} {v:.6g}{ratio}")
        print(f"{c}: {', '.join(parts)} (medians of {rounds} rounds)")


if __name__ == "__main__":
    main()
