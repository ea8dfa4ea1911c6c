#!/usr/bin/env python3
"""Time and memory against input size (issue 7: "memory and time stay proportional to the
input, no quadratic blow-up on 1e6 faces").

    tests/bench/scaling.py [BUILD_DIR=build] [RUNS=3]

Writes bumpy spheres (icosahedra subdivided 5 to 8 times: 20,480 to 1,310,720 faces, every
vertex moved radially by a smooth bump field, so that the surface is curved everywhere and the
simplifier works on all of it) as binary STL, runs `feaprep simplify` on each (reading,
validation, simplification, writing: the whole command a user runs) RUNS times, and reports the
median wall time and peak resident memory (wait4), per face, and the exponent between
successive sizes: log(t2/t1) / log(n2/n1) is 1 for linear growth, 2 for quadratic. The machine
is shared: the medians of several runs are what counts."""
import math
import os
import statistics
import struct
import subprocess
import sys
import tempfile
import time


def icosphere(level):
    t = (1 + 5 ** 0.5) / 2
    pts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
           (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
             (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11),
             (6, 2, 10), (8, 6, 7), (9, 8, 1)]

    def unit(p):
        n = math.sqrt(p[0] ** 2 + p[1] ** 2 + p[2] ** 2)
        return (p[0] / n, p[1] / n, p[2] / n)

    pts = [unit(p) for p in pts]
    for _ in range(level):
        mid = {}

        def m(a, b):
            k = (a, b) if a < b else (b, a)
            if k not in mid:
                pa, pb = pts[a], pts[b]
                pts.append(unit((pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2])))
                mid[k] = len(pts) - 1
            return mid[k]

        nxt = []
        for a, b, c in faces:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            nxt += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = nxt
    return pts, faces


def write_bumpy_stl(path, level):
    pts, faces = icosphere(level)
    # radius 50 with smooth bumps of +-2 (a few wavelengths around the sphere)
    r = [50 + 2 * math.sin(5 * x) * math.cos(4 * y) * math.sin(3 * z + 1) for x, y, z in pts]
    P = [(p[0] * s, p[1] * s, p[2] * s) for p, s in zip(pts, r)]
    with open(path, "wb") as f:
        f.write(b"bumpy sphere for tests/bench/scaling.py".ljust(80, b" "))
        f.write(struct.pack("<I", len(faces)))
        for a, b, c in faces:
            f.write(struct.pack("<12fH", 0, 0, 0, *P[a], *P[b], *P[c], 0))
    return len(faces)


def run(cmd):
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    err = proc.stderr.read().decode()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{err}")
    return wall, usage.ru_maxrss * 1024  # ru_maxrss is in KiB on Linux


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    exe = os.path.join(build, "loop", "feaprep")
    rows = []
    with tempfile.TemporaryDirectory() as d:
        for level in (5, 6, 7, 8):
            part = os.path.join(d, f"bumpy_{level}.stl")
            n = write_bumpy_stl(part, level)
            walls, mems = [], []
            for _ in range(runs):
                w, m = run([exe, "simplify", part, os.path.join(d, "out.stl"), "--zone", "1.3%"])
                walls.append(w)
                mems.append(m)
            rows.append((n, statistics.median(walls), statistics.median(mems)))
            os.remove(part)
    print(f"feaprep simplify (read, validate, simplify, write), bumpy spheres, median of {runs} runs")
    print("| faces | wall (s) | peak memory (MiB) | µs per face | bytes per face | time exponent | memory exponent |")
    print("|---|---|---|---|---|---|---|")
    for i, (n, w, m) in enumerate(rows):
        te = me = "—"
        if i > 0:
            n0, w0, m0 = rows[i - 1]
            te = f"{math.log(w / w0) / math.log(n / n0):.2f}"
            me = f"{math.log(m / m0) / math.log(n / n0):.2f}"
        print(f"| {n:,} | {w:.2f} | {m / 2**20:.0f} | {1e6 * w / n:.2f} | {m / n:.0f} | {te} | {me} |")


if __name__ == "__main__":
    main()
