#!/usr/bin/env python3
"""cli_pairs.py: `feaprep simplify` with two or more configurations, each run in a process of its
own, in rounds (the order rotated from round to round), as a user runs the command.

bench_simplify's <part>/ocl_vs_cpu pairs the backends inside one long-lived process (as the
adaptive loop uses them); this measures the command instead: every run starts cold (its own
buffers, its own helper threads, PoCL's program cache on disk). The simplification's time is
the summary's `time.total` (reading, validating and writing excluded, as in bench_simplify).

  usage: tests/bench/cli_pairs.py PART [--rounds 7] [--exe build/loop/feaprep]
                                  [--config NAME=ARGS ...] [-- extra simplify arguments]
  default configurations: cpu (--backend cpu, all threads), ocl (--backend opencl),
  cpu1 (--backend cpu --threads 1); default simplify arguments: --zone 1.3% --volume-tol 100%.

In ARGS, words of the form NAME=VALUE with an upper-case NAME are set in the run's environment
(`--config host0="FEAPREP_OPENCL_HOST_BELOW=0 --backend opencl"`).

Prints per configuration the median of each phase and of the total, the faces out, and for each
configuration after the first the median over the rounds of t_first / t_config (above 1: that
configuration faster) with its range, a 95% bootstrap interval of that median, and the rounds in
which the configuration was faster. Every run must give the same faces out as the first
configuration's first run (the backends give the same mesh), else it stops with an error;
--any-faces allows configurations that give different meshes (--parts 2 against --parts 4).
"""
import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile

PHASES = ("select", "gather", "kernels", "apply", "total")


def run_once(exe, part, args, out):
    env = dict(os.environ)
    words = []
    for w in args:
        name, eq, value = w.partition("=")
        if eq and name.isupper() and not name.startswith("-"):
            env[name] = value
        else:
            words.append(w)
    cmd = [exe, "simplify", part, out, "--json"] + words
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        sys.exit(f"cli_pairs: {' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    s = json.loads(p.stdout)
    if s.get("backend_notice"):
        sys.exit(f"cli_pairs: {' '.join(cmd)}: {s['backend_notice']}")
    return s


def median_interval(values, resamples=2000, seed=1):
    """A 95% interval for the median of `values`: the percentile bootstrap (the rounds drawn
    again with replacement, `resamples` times, from a fixed seed, so the same rounds give the
    same interval). With a handful of rounds it is wide: that width is the point. An interval
    that holds 1 means the rounds cannot tell the two configurations apart."""
    rng = random.Random(seed)
    n = len(values)
    medians = sorted(statistics.median(rng.choice(values) for _ in range(n)) for _ in range(resamples))
    return medians[int(0.025 * resamples)], medians[int(0.975 * resamples) - 1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("part")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--exe", default=os.path.join(os.path.dirname(__file__), "../../build/loop/feaprep"))
    ap.add_argument("--config", action="append", default=[], help="NAME=ARGS (repeatable)")
    ap.add_argument("--any-faces", action="store_true", help="configurations may give different meshes")
    ap.add_argument("extra", nargs="*", help="simplify arguments (after --)")
    a = ap.parse_args()
    configs = [c.split("=", 1) for c in a.config] or [
        ["cpu", "--backend cpu"], ["ocl", "--backend opencl"], ["cpu1", "--backend cpu --threads 1"]]
    extra = a.extra or ["--zone", "1.3%", "--volume-tol", "100%"]
    times = {name: {ph: [] for ph in PHASES} for name, _ in configs}
    faces = None
    faces_of = {}
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.ply")
        for r in range(a.rounds):
            k = r % len(configs)
            for name, args in configs[k:] + configs[:k]:
                s = run_once(a.exe, a.part, args.split() + extra, out)
                if faces is None:
                    faces = s["faces_out"]
                faces_of[name] = s["faces_out"]
                if s["faces_out"] != faces and not a.any_faces:
                    sys.exit(f"cli_pairs: {name} gave {s['faces_out']} faces, the first run {faces}")
                for ph in PHASES:
                    times[name][ph].append(s["time"][ph])
            print(f"round {r + 1}: " + ", ".join(f"{n} {times[n]['total'][-1]:.3f} s" for n, _ in configs),
                  file=sys.stderr)
    print(f"part {a.part}: {faces} faces out; {a.rounds} rounds, each configuration in its own process")
    print("| configuration | faces | " + " | ".join(PHASES) + " |")
    print("| --- | --- |" + " --- |" * len(PHASES))
    for name, args in configs:
        med = [statistics.median(times[name][ph]) for ph in PHASES]
        print(f"| {name} (`{args}`) | {faces_of[name]} | " + " | ".join(f"{m:.4f} s" for m in med) + " |")
    first = configs[0][0]
    for name, _ in configs[1:]:
        ratio = [x / y for x, y in zip(times[first]["total"], times[name]["total"])]
        lo, hi = median_interval(ratio)
        above = sum(1 for q in ratio if q > 1)
        print(f"{first} / {name}, per round: median x {statistics.median(ratio):.3f} "
              f"(range {min(ratio):.3f}-{max(ratio):.3f}; 95% interval of the median "
              f"{lo:.3f}-{hi:.3f}; {name} faster in {above} of {len(ratio)} rounds)")


if __name__ == "__main__":
    main()
