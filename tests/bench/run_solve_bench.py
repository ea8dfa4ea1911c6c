#!/usr/bin/env python3
"""Our P2 solve against CalculiX (ccx) on the same cantilever meshes, in one run.

For each size: `bench_solve prepare` meshes the 10x1x1 cantilever and writes the ccx deck;
`bench_solve solve` runs REPEATS times (median wall time, peak memory from wait4); ccx runs
once on the deck (OMP_NUM_THREADS=2, SPOOLES, the Debian build) with a time limit; the nodal
displacements are compared. Prints a Markdown table and writes it to OUT/solve_bench.md.

usage: run_solve_bench.py BUILD_DIR OUT_DIR [--sizes 0.001,0.00033,0.000085] [--repeats 3]
                          [--ccx-limit 900] [--no-ccx-above DOFS]
"""
import argparse, json, os, statistics, struct, subprocess, sys, time


def run_measured(cmd, cwd=None, limit=None, env=None):
    t0 = time.monotonic()
    pid = os.fork()
    if pid == 0:
        if cwd:
            os.chdir(cwd)
        fd = os.open(os.path.join(cwd or ".", "run.log"), os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        os.execvpe(cmd[0], cmd, env or os.environ)
    timed_out = False
    while True:
        wpid, status, ru = os.wait4(pid, os.WNOHANG)
        if wpid == pid:
            break
        if limit and time.monotonic() - t0 > limit:
            os.kill(pid, 9)
            _, status, ru = os.wait4(pid, 0)
            timed_out = True
            break
        time.sleep(0.05)
    wall = time.monotonic() - t0
    with open(os.path.join(cwd or ".", "run.log")) as f:
        out = f.read()
    return wall, ru.ru_maxrss / 1024.0, out, timed_out, os.waitstatus_to_exitcode(status) if not timed_out else None


def read_ccx(path, nodes):
    u = [None] * nodes
    block = False
    with open(path) as f:
        for line in f:
            if "displacements" in line:
                block = True
                continue
            if not block:
                continue
            parts = line.split()
            if len(parts) == 4:
                u[int(parts[0]) - 1] = tuple(float(x) for x in parts[1:])
    return u


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("out")
    ap.add_argument("--sizes", default="0.001,0.00033,0.000085")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ccx-limit", type=float, default=900)
    ap.add_argument("--no-ccx-above", type=int, default=10**9)
    a = ap.parse_args()
    bench = os.path.abspath(os.path.join(a.build, "tests", "bench", "bench_solve"))
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for size in a.sizes.split(","):
        d = os.path.abspath(os.path.join(a.out, "solve_" + size))
        os.makedirs(d, exist_ok=True)
        prep = json.loads(subprocess.check_output([bench, "prepare", d, size]).decode().strip().splitlines()[-1])
        dofs, nodes = prep["dofs"], prep["nodes"]
        ours = []
        for _ in range(a.repeats):
            wall, mb, out, to, rc = run_measured([bench, "solve", d], cwd=d)
            if rc != 0:
                sys.exit("bench_solve failed:\n" + out)
            ours.append((wall, mb, json.loads(out.strip().splitlines()[-1])))
        with open(os.path.join(d, "u.bin"), "rb") as f:
            u = struct.unpack("%dd" % (3 * nodes), f.read())
        row = {"dofs": dofs, "ours_s": statistics.median(w for w, _, _ in ours),
               "ours_mb": max(m for _, m, _ in ours), "method": ours[0][2]["method"],
               "iterations": ours[0][2]["iterations"], "ours_runs": [round(w, 2) for w, _, _ in ours]}
        if dofs <= a.no_ccx_above:
            env = dict(os.environ, OMP_NUM_THREADS="2")
            wall, mb, out, to, rc = run_measured(["ccx", "-i", "job"], cwd=d, limit=a.ccx_limit, env=env)
            row.update({"ccx_s": wall, "ccx_mb": mb, "ccx_timed_out": to})
            if not to and rc == 0:
                uc = read_ccx(os.path.join(d, "job.dat"), nodes)
                umax = max(abs(x) for x in u)
                diff = max(abs(u[3 * i + k] - uc[i][k]) for i in range(nodes) for k in range(3))
                row["rel_diff"] = diff / umax
        rows.append(row)
        print(json.dumps(row), flush=True)
    lines = ["| DOFs | ours (median of %d) | our peak memory | solver | ccx | ccx peak memory | ccx / ours | max abs(u - u_ccx) / max abs(u) |" % a.repeats,
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "ccx_s" in r and not r["ccx_timed_out"]:
            ccx = "%.1f s" % r["ccx_s"]
            ratio = "%.1f x" % (r["ccx_s"] / r["ours_s"])
            mem = "%.2f GB" % (r["ccx_mb"] / 1024)
        elif "ccx_s" in r:
            ccx, ratio, mem = "did not finish in %.0f s" % a.ccx_limit, "-", "-"
        else:
            ccx, ratio, mem = "not run", "-", "-"
        diff = "%.1e" % r["rel_diff"] if "rel_diff" in r else "-"
        lines.append("| %d | %.2f s | %.2f GB | %s (%d it.) | %s | %s | %s | %s |" % (
            r["dofs"], r["ours_s"], r["ours_mb"] / 1024, r["method"], r["iterations"], ccx, mem, ratio, diff))
    table = "\n".join(lines)
    print(table)
    with open(os.path.join(a.out, "solve_bench.md"), "w") as f:
        f.write(table + "\n")


if __name__ == "__main__":
    main()
