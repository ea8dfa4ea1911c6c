#!/usr/bin/env python3
"""opencl_stream.py: the OpenCL backend with its passes streamed against the default, in
rotated rounds on one part (issue 6: "host gathering overlapped with kernel execution where it
pays").

Streamed (FEAPREP_OPENCL_STREAM=N), the gather hands each pass to the device in stretches of N
candidates as it fills them, through the backend's own buffers, and the device starts on the
first stretch while the host fills the next (docs/opencl.md). The default on a device in host
memory (PoCL) is the layout in place, with nothing copied; on a GPU it is streaming. This runs
both on the first OpenCL device, alternately (the default first in even rounds), and prints the
medians of gather, kernels, gather + kernels and the whole simplification, and the median of the
paired ratios of the totals (above 1: streaming faster).

  usage: tests/bench/opencl_stream.py [PART] [ROUNDS]   (default: the large part if built,
         else fandisk; 7 rounds)
  env:   BUILD_DIR (default build/), STREAM (candidates per stretch, default 16384),
         THREADS (default 0: all), ZONE and VOLUME_TOL (default 1.3% and 100%, as run_bench.sh)
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
build = os.environ.get("BUILD_DIR", os.path.join(root, "build"))
exe = os.path.join(build, "loop", "feaprep")
large = os.path.join(build, "bracket_large.stl")
part = sys.argv[1] if len(sys.argv) > 1 else (large if os.path.exists(large) else
                                                os.path.join(root, "tests/data/parts/fandisk.obj"))
rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 7
stream = os.environ.get("STREAM", "16384")
if not os.access(exe, os.X_OK):
    sys.exit(f"opencl_stream.py: {exe} is not built")
if not os.path.exists(part):
    sys.exit(f"opencl_stream.py: no part {part}")

def simplify(streamed, out):
    env = dict(os.environ)
    env.pop("FEAPREP_OPENCL_STREAM", None)
    if streamed:
        env["FEAPREP_OPENCL_STREAM"] = stream
    cmd = [exe, "simplify", part, out, "--zone", os.environ.get("ZONE", "1.3%"), "--volume-tol",
           os.environ.get("VOLUME_TOL", "100%"), "--backend", "opencl", "--threads",
           os.environ.get("THREADS", "0"), "--json"]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    if r.stderr.strip():
        sys.exit(f"opencl_stream.py: a notice, so not OpenCL: {r.stderr.strip()}")
    j = json.loads(r.stdout)
    if streamed and j["passes_streamed"] == 0:
        sys.exit("opencl_stream.py: no pass was streamed (a part with fewer candidates than STREAM?)")
    return j

runs = {False: [], True: []}
with tempfile.TemporaryDirectory() as tmp:
    meshes = {}
    for r in range(rounds):
        for streamed in ([False, True] if r % 2 == 0 else [True, False]):
            out = os.path.join(tmp, f"out{int(streamed)}.ply")
            runs[streamed].append(simplify(streamed, out))
            with open(out, "rb") as f:
                meshes[streamed] = f.read()
        if meshes[False] != meshes[True]:
            sys.exit("opencl_stream.py: the streamed mesh differs from the default's")

def med(streamed, key):
    return statistics.median(j["time"][key] if key != "gk" else j["time"]["gather"] + j["time"]["kernels"]
                             for j in runs[streamed])

dev = runs[False][0]["device"]
print(f"part {os.path.basename(part)}, device {dev}, {rounds} rounds, stretches of {stream}, "
      f"{runs[True][0]['passes_streamed']} of {runs[True][0]['passes']} passes streamed; the same mesh")
print("| | gather | kernels | gather + kernels | total |")
print("| --- | --- | --- | --- | --- |")
for streamed, name in ((False, "default (in place on PoCL)"), (True, "streamed")):
    print(f"| {name} | " + " | ".join(f"{med(streamed, k):.3f} s" for k in ("gather", "kernels", "gk", "total")) + " |")
ratio = statistics.median(a["time"]["total"] / b["time"]["total"] for a, b in zip(runs[False], runs[True]))
print(f"paired default / streamed (total): x {ratio:.3f}")
