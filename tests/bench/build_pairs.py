#!/usr/bin/env python3
"""build_pairs.py: one benchmark of bench_simplify from two builds (two commits, or a change and
its base), in rounds, the order alternating from round to round, each run a process of its own.

A change that saves 2-3% of fandisk's time is invisible in one run of run_bench.sh on this
project's shared machines (their noise is 10-40%), and so are two runs taken minutes apart. Runs
of the two builds side by side, round after round, meet the same noise: the ratio per round, and
its median over the rounds, shows the change (twenty-fifth session: 16 rounds put the session's
first four commits at x 0.970, as the instruction count said; 30 rounds showed a trial 2.6%
slower at a quiet moment). Each figure is bench_simplify's median of its repetitions.
  usage: tests/bench/build_pairs.py BUILD_A BUILD_B [--rounds 16] [--filter 'fandisk/ours/']
  BUILD_A, BUILD_B: build trees (or any folders) holding tests/bench/bench_simplify
Prints each round's two times, then per build the median and range, and the median over the
rounds of B / A (below 1: B faster) with its range and the rounds in which B was faster.
Exits non-zero when a run fails or gives no figure.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys


def run_once(build, bench_filter):
    exe = os.path.join(build, "tests", "bench", "bench_simplify")
    if not os.access(exe, os.X_OK):
        sys.exit(f"build_pairs.py: no bench_simplify at {exe}")
    out = subprocess.run([exe, f"--benchmark_filter={bench_filter}"], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"build_pairs.py: {exe} failed (exit {out.returncode}):\n{out.stderr[-2000:]}")
    times = []
    for line in out.stdout.splitlines():
        # "fandisk/ours/iterations:1/repeats:5/real_time_median   21.2 ms   21.1 ms   5 ..."
        m = re.match(r"^(\S+)_median\s+([0-9.]+) (ns|us|ms|s)\b", line)
        if m:
            scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[m.group(3)]
            times.append(float(m.group(2)) * scale)
    if len(times) != 1:
        sys.exit(f"build_pairs.py: the filter '{bench_filter}' gave {len(times)} medians in {exe}; it must select one benchmark")
    return times[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("build_a")
    ap.add_argument("build_b")
    ap.add_argument("--rounds", type=int, default=16)
    ap.add_argument("--filter", default="fandisk/ours/")
    args = ap.parse_args()
    if args.rounds < 1:
        sys.exit("build_pairs.py: --rounds must be at least 1")
    a, b = [], []
    for r in range(args.rounds):
        # alternate which build goes first: a drift in the machine's speed then favours neither
        if r % 2 == 0:
            ta = run_once(args.build_a, args.filter)
            tb = run_once(args.build_b, args.filter)
        else:
            tb = run_once(args.build_b, args.filter)
            ta = run_once(args.build_a, args.filter)
        a.append(ta)
        b.append(tb)
        print(f"round {r + 1}: A {ta * 1e3:.2f} ms, B {tb * 1e3:.2f} ms, B / A {tb / ta:.3f}", flush=True)
    ratios = [y / x for x, y in zip(a, b)]
    for name, t in (("A", a), ("B", b)):
        print(f"{name} ({args.build_a if name == 'A' else args.build_b}): median {statistics.median(t) * 1e3:.2f} ms "
              f"(range {min(t) * 1e3:.2f}-{max(t) * 1e3:.2f})")
    faster = sum(1 for x in ratios if x < 1)
    print(f"B / A per round: median x {statistics.median(ratios):.3f} (range {min(ratios):.3f}-{max(ratios):.3f}); "
          f"B faster in {faster} of {len(ratios)} rounds")


if __name__ == "__main__":
    main()
