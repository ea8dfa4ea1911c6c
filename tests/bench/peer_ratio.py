#!/usr/bin/env python3
"""peer_ratio.py: our time over a peer's on one part, run after run, as issue 2 states its
target (fandisk: at most 4 x meshoptimizer's time).

One run of run_bench.sh gives one ratio, and on this project's shared 2-core machines that
ratio moves by a third with the neighbours' load (docs/performance.md: x 3.69 and x 4.84 in two
full runs five minutes apart). Here bench_simplify runs the two benchmarks alone, in a random
order within each run (--benchmark_enable_random_interleaving), RUNS times one after the other,
each run a process of its own and each figure bench_simplify's median of its repetitions; the
ratio of each run is taken, and their median, quartiles and range, and how many runs were at
most the target, are printed. Runs in series of SERIES (default 7) also give each series'
median, the spread a reader sees from one sitting to the next.
  usage: tests/bench/peer_ratio.py [--build build] [--runs 70] [--series 7]
                                   [--ours fandisk/ours/] [--peer fandisk/meshopt/] [--target 4]
Exits non-zero when a run fails or gives no figure.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys


def median_ms(out, name):
    # "fandisk/ours/iterations:1/repeats:5/real_time_median   17.4 ms ..." (or us, s)
    for line in out.splitlines():
        if line.startswith(name) and "_median" in line:
            m = re.search(r"_median\s+([0-9.]+) (ns|us|ms|s)\b", line)
            if m:
                scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[m.group(2)]
                return float(m.group(1)) * scale
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--runs", type=int, default=70)
    ap.add_argument("--series", type=int, default=7)
    ap.add_argument("--ours", default="fandisk/ours/")
    ap.add_argument("--peer", default="fandisk/meshopt/")
    ap.add_argument("--target", type=float, default=4.0)
    a = ap.parse_args()
    exe = os.path.join(a.build, "tests", "bench", "bench_simplify")
    if not os.access(exe, os.X_OK):
        sys.exit(f"peer_ratio.py: no bench_simplify at {exe}")
    pattern = "^(" + re.escape(a.ours) + "|" + re.escape(a.peer) + ")"
    ours, peer, ratio = [], [], []
    for r in range(a.runs):
        out = subprocess.run([exe, f"--benchmark_filter={pattern}", "--benchmark_enable_random_interleaving=true"],
                             capture_output=True, text=True)
        o, p = median_ms(out.stdout, a.ours), median_ms(out.stdout, a.peer)
        if out.returncode != 0 or o is None or p is None:
            sys.exit(f"peer_ratio.py: run {r + 1} failed or gave no figure:\n{out.stdout[-2000:]}{out.stderr[-2000:]}")
        ours.append(o)
        peer.append(p)
        ratio.append(o / p)
        print(f"run {r + 1}: ours {o:.2f} ms, peer {p:.2f} ms, ours / peer x {o / p:.2f}", flush=True)
    series = [statistics.median(ratio[i:i + a.series]) for i in range(0, len(ratio), a.series)
              if len(ratio[i:i + a.series]) == a.series]
    q = statistics.quantiles(ratio, n=4) if len(ratio) > 1 else [ratio[0]] * 3
    print(f"ours ({a.ours}): median {statistics.median(ours):.2f} ms (range {min(ours):.2f}-{max(ours):.2f})")
    print(f"peer ({a.peer}): median {statistics.median(peer):.2f} ms (range {min(peer):.2f}-{max(peer):.2f})")
    print(f"ours / peer over {len(ratio)} runs: median x {statistics.median(ratio):.2f} "
          f"(quartiles {q[0]:.2f}-{q[2]:.2f}, range {min(ratio):.2f}-{max(ratio):.2f}); "
          f"at most x {a.target:g} in {sum(x <= a.target for x in ratio)} of {len(ratio)}")
    if series:
        print(f"medians of the {len(series)} series of {a.series}: " + ", ".join(f"{s:.2f}" for s in series) +
              f"; their median x {statistics.median(series):.2f}, at most x {a.target:g} in "
              f"{sum(s <= a.target for s in series)} of {len(series)}")


if __name__ == "__main__":
    main()
