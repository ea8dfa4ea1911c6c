#!/usr/bin/env python3
"""bench_table.py: side-by-side table from bench_simplify's --benchmark_format=json output.

    bench_table.py RESULTS.json [--markdown]

One row per (part, method) from the median aggregate: wall time (and its coefficient of
variation over the repetitions), faces out, original vertices
outside the zone, largest distance / zone, and the wall time divided by that of meshoptimizer
and of vtkDecimatePro on the same part (x 1.00 = as fast; above 1 = slower). A second table
gives our phase times (seconds, medians), a third the OpenCL backend against the CPU reference,
from the medians and from the paired rounds of <part>/ocl_vs_cpu (each round runs both, one
right after the other, so the machine's drift cancels in the ratio), a fourth ours against
meshoptimizer in the paired rounds of <part>/vs_meshopt. Skipped benchmarks are listed with
their message.
"""
import json
import sys

METHOD_ORDER = ["ours", "ours_1t", "ours_ocl", "meshopt", "openmesh", "vtk"]
METHOD_NAME = {
    "ours": "feaprep (ours), CPU, all threads",
    "ours_1t": "feaprep (ours), CPU, 1 thread",
    "ours_ocl": "feaprep (ours), OpenCL",
    "meshopt": "meshoptimizer meshopt_simplify",
    "openmesh": "OpenMesh Decimater (Quadric+Hausdorff+NormalFlipping)",
    "vtk": "vtkDecimatePro",
}
PHASES = ["t_select", "t_gather", "t_kernels", "t_apply", "t_general", "t_total"]


def to_seconds(value, unit):
    return value * {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[unit]


def fmt_time(s):
    return f"{s:.3f} s" if s >= 1 else f"{s * 1e3:.1f} ms"


def load(path):
    with open(path) as f:
        data = json.load(f)
    rows, errors, cv = {}, [], {}
    for b in data.get("benchmarks", []):
        part, method = b["run_name"].split("/")[:2]
        if b.get("error_occurred"):
            errors.append((part, method, b.get("error_message", "")))
            continue
        # Median aggregate; a single repetition (--benchmark_repetitions=1 via
        # FEAPREP_BENCH_REPS=1) reports the iteration itself.
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "cv":
            cv[(part, method)] = b["real_time"]  # a fraction
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        r = dict(b)
        r["wall_s"] = to_seconds(b["real_time"], b.get("time_unit", "ns"))
        rows[(part, method)] = r
    for key, value in cv.items():
        if key in rows:
            rows[key]["cv"] = value
    return data.get("context", {}), rows, errors


def table(context, rows, errors, markdown):
    out = []
    load = context.get("load_avg")
    if load:
        out += [f"load average at start: {', '.join(f'{x:.2f}' for x in load)} "
                f"({context.get('num_cpus', '?')} CPUs)", ""]
    if context.get("opencl_devices"):
        out += [f"OpenCL devices: {context['opencl_devices']}", ""]
    parts = []
    for part, _ in rows:
        if part not in parts:
            parts.append(part)
    head = ["part", "method", "wall (median)", "cv", "faces out", "outside zone", "max dist/zone",
            "/ meshopt", "/ vtk"]
    body = []
    for part in parts:
        ref = {m: rows.get((part, m), {}).get("wall_s") for m in ("meshopt", "vtk")}
        for m in METHOD_ORDER:
            r = rows.get((part, m))
            if r is None:
                continue
            ratios = [f"x {r['wall_s'] / ref[k]:.2f}" if ref[k] else "-" for k in ("meshopt", "vtk")]
            body.append([part, METHOD_NAME.get(m, m), fmt_time(r["wall_s"]),
                         f"{100 * r['cv']:.1f}%" if "cv" in r else "-",
                         f"{int(round(r.get('faces_out', -1))):,}",
                         f"{int(round(r.get('outside_zone', -1))):,}",
                         f"{r.get('max_zone_ratio', float('nan')):.3f}"] + ratios)
    out += render(head, body, markdown)

    ours = [(p, m, rows[(p, m)]) for p in parts for m in ("ours", "ours_1t", "ours_ocl") if (p, m) in rows]
    if ours:
        out.append("")
        head2 = ["part", "method", "passes", "threads"] + PHASES + ["max_zone_use (own)"]
        body2 = [[p, m, f"{int(round(r.get('passes', -1)))}", f"{int(round(r.get('threads_used', -1)))}"]
                 + [f"{r.get(k, float('nan')):.4f}" for k in PHASES]
                 + [f"{r.get('max_zone_use', float('nan')):.3f}"] for p, m, r in ours]
        out += render(head2, body2, markdown)
        # the OpenCL backend against the CPU reference, on each part (issue 6's ratios)
        ratios = []
        for p in parts:
            r1, rn, rc = (rows.get((p, m), {}).get("wall_s") for m in ("ours_1t", "ours", "ours_ocl"))
            if rc:
                ratios.append([p, f"x {r1 / rc:.2f}" if r1 else "-", f"x {rn / rc:.2f}" if rn else "-"])
        if ratios:
            out.append("")
            out += render(["part", "OpenCL speed-up over CPU 1 thread", "over CPU all threads"], ratios, markdown)
    paired = [(p, rows[(p, "ocl_vs_cpu")]) for p in parts if (p, "ocl_vs_cpu") in rows]
    if paired:
        out.append("")
        head3 = ["part", "pairs", "OpenCL speed-up over CPU all threads (median of pairs)", "min", "max",
                 "CPU all threads (median)", "OpenCL (median)"]
        body3 = [[p, f"{int(round(r.get('rounds', 0)))}", f"x {r.get('cpu_over_ocl', float('nan')):.3f}",
                  f"x {r.get('cpu_over_ocl_min', float('nan')):.3f}", f"x {r.get('cpu_over_ocl_max', float('nan')):.3f}",
                  fmt_time(r.get("t_cpu", float("nan"))), fmt_time(r.get("t_ocl", float("nan")))] for p, r in paired]
        out += render(head3, body3, markdown)
    vs_peer = [(p, rows[(p, "vs_meshopt")]) for p in parts if (p, "vs_meshopt") in rows]
    if vs_peer:
        out.append("")
        head4 = ["part", "pairs", "ours / meshopt (median of pairs)", "quartiles", "min", "max", "pairs at most x 4",
                 "ours, all threads (median)", "meshopt (median)"]
        nan = float("nan")
        body4 = [[p, f"{int(round(r.get('rounds', 0)))}", f"x {r.get('ours_over_meshopt', nan):.3f}",
                  f"x {r.get('ours_over_meshopt_q1', nan):.3f} - {r.get('ours_over_meshopt_q3', nan):.3f}",
                  f"x {r.get('ours_over_meshopt_min', nan):.3f}", f"x {r.get('ours_over_meshopt_max', nan):.3f}",
                  f"{int(round(r.get('at_most_4', 0)))}", fmt_time(r.get("t_ours", nan)),
                  fmt_time(r.get("t_meshopt", nan))] for p, r in vs_peer]
        out += render(head4, body4, markdown)
    if errors:
        out.append("")
        for part, m, msg in errors:
            out.append(f"skipped {part}/{m}: {msg}")
    return out


def render(head, body, markdown):
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "|".join(" --- " for _ in head) + "|"]
        lines += ["| " + " | ".join(row) + " |" for row in body]
        return lines
    width = [max(len(x) for x in col) for col in zip(head, *body)]
    line = lambda row: "  ".join(x.ljust(w) for x, w in zip(row, width)).rstrip()
    return [line(head), line(["-" * w for w in width])] + [line(row) for row in body]


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    context, rows, errors = load(argv[1])
    print("\n".join(table(context, rows, errors, "--markdown" in argv[2:])))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
