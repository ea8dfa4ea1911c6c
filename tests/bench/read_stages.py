#!/usr/bin/env python3
"""read_stages.py: how long `feaprep simplify` takes to read, validate and build a part, before
any simplification, and optionally the same against another build of feaprep, run alternately.

Each run is `feaprep simplify PART OUT --max-passes 1 --json` in a process of its own; the
summary's `time.read` (the prescans of simplify/text_prescan.cpp and ply_prescan.cpp, then
OpenMesh's reader), `time.validate` and `time.build` are collected (docs/simplify.md lists them).

  usage: tests/bench/read_stages.py PART [PART ...] [--rounds 3] [--exe build/loop/feaprep]
                                    [--base OTHER_FEAPREP]
Prints per part and build the median of each stage and its range; with --base, also the median
over the rounds of base read / this read (above 1: this build reads faster). Every run of a part
must give the same faces and vertices in as the first, else it stops with an error.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

STAGES = ("read", "validate", "build")


def run_once(exe, part, out):
    cmd = [exe, "simplify", part, out, "--max-passes", "1", "--json"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"read_stages: {' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    return json.loads(p.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("parts", nargs="+")
    ap.add_argument("--rounds", type=int, default=3)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--exe", default=os.path.join(root, "build", "loop", "feaprep"))
    ap.add_argument("--base", help="another feaprep to compare against, run alternately")
    a = ap.parse_args()
    if a.rounds < 1:
        sys.exit("read_stages: --rounds must be at least 1")
    builds = [("this", a.exe)] + ([("base", a.base)] if a.base else [])
    for exe in [e for _, e in builds]:
        if not os.access(exe, os.X_OK):
            sys.exit(f"read_stages: {exe} is not an executable (build it first)")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.ply")
        for part in a.parts:
            times = {name: [] for name, _ in builds}
            first = None
            for r in range(a.rounds):
                order = builds if r % 2 == 0 else builds[::-1]
                for name, exe in order:
                    s = run_once(exe, part, out)
                    key = (s["faces_in"], s["vertices_in"])
                    if first is None:
                        first = key
                    elif key != first:
                        sys.exit(f"read_stages: {part}: {name} read {key} (faces, vertices), the first run {first}")
                    times[name].append(s["time"])
            print(f"{part}: {first[0]} faces, {first[1]} vertices, {a.rounds} rounds")
            for name, exe in builds:
                cells = []
                for st in STAGES:
                    v = [t[st] for t in times[name]]
                    cells.append(f"{st} {statistics.median(v):.3f} s ({min(v):.3f}-{max(v):.3f})")
                print(f"  {name:4} {exe}: " + ", ".join(cells))
            if a.base:
                ratio = [b["read"] / t["read"] for b, t in zip(times["base"], times["this"])]
                print(f"  base read / this read: x {statistics.median(ratio):.2f} ({min(ratio):.2f}-{max(ratio):.2f})")


if __name__ == "__main__":
    main()
