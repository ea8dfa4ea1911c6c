#!/bin/bash
# contention.sh: how much more CPU time each function of the simplification takes on 2 threads
# than on 1, from perf's cpu-clock samples of `feaprep simplify` on one part.
#
# The same work on two threads takes the same CPU time in each function, unless the threads get
# in each other's way: two threads writing to one cache line (false sharing), one waiting on a
# lock, or both on memory that neither can keep. So a function whose CPU time grows well beyond
# x 1 on 2 threads is where to look. This is what showed the thirteenth session's false sharing
# (docs/performance.md): the two halves of a split pass took 1.9-2.8 x the CPU time of one
# thread in the collapse and the grid's inserts. The ratio is a property of the code more than of
# the moment: a neighbour's load moves both runs alike (though memory contention from outside
# raises every ratio a little). It needs only a software clock (no hardware counters, which
# this project's virtual machines do not have).
#
#   usage: tests/bench/contention.sh [PART] [ROWS]   (default: the large part if built, else
#          fandisk; 30 rows)
#   env:   BUILD_DIR  a Release tree with feaprep built (default: build/)
#          FEAPREP    the feaprep binary to profile (default: BUILD_DIR/loop/feaprep; another
#                     build's, to compare)
#          ZONE, VOLUME_TOL  (default 1.3% and 100%, as run_bench.sh)
# Output: per function the samples on 1 thread, on 2 threads and their ratio (functions with
# the most samples on 2 threads first; the helpers' waiting, LoopPool, is only on 2), on
# stdout and in BUILD_DIR/bench-results/contention-<date>.md. Only feaprep's own code is
# counted (not the C library's or OpenMesh's), and reading, validation and the building of the
# mesh are left out (they run before the simplification, on one thread).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${BUILD_DIR:-$root/build}"
default_part="$root/tests/data/parts/fandisk.obj"
[[ -f "$build/bracket_large.stl" ]] && default_part="$build/bracket_large.stl"
part="$(realpath -m "${1:-$default_part}")"
rows="${2:-30}"
zone="${ZONE:-1.3%}"
tol="${VOLUME_TOL:-100%}"

if ! command -v perf >/dev/null; then
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    apt-get install -y -qq linux-perf >/dev/null
  else
    echo "contention.sh: perf is not installed (Debian: apt-get install linux-perf)" >&2
    exit 1
  fi
fi
feaprep="${FEAPREP:-$build/loop/feaprep}"
[[ -x "$feaprep" ]] || { echo "contention.sh: $feaprep is not built (cmake --build $build)" >&2; exit 1; }
[[ -f "$part" ]] || { echo "contention.sh: no part at $part" >&2; exit 1; }

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# fandisk takes 40 ms: repeat it so that each run has a few thousand samples
repeat=1
[[ $(stat -c %s "$part") -lt 5000000 ]] && repeat=40
for t in 1 2; do
  for ((i = 0; i < repeat; ++i)); do echo "$feaprep simplify $part $tmp/out.obj --zone $zone --volume-tol $tol --threads $t --quiet"; done >"$tmp/run$t.sh"
  perf record -q -e cpu-clock -F 4000 -o "$tmp/t$t.data" bash "$tmp/run$t.sh" >/dev/null 2>"$tmp/perf$t.log" ||
    { cat "$tmp/perf$t.log" >&2; exit 1; }
done

commit="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
dirty="$(git -C "$root" status --porcelain --untracked-files=no 2>/dev/null | head -n 1)"
[[ -z "$dirty" ]] || commit="$commit (with uncommitted changes)"
table="$(python3 - "$tmp/t1.data" "$tmp/t2.data" "$rows" "$(basename "$feaprep")" <<'EOF'
import re, subprocess, sys

def samples(path):
    # the feaprep binary's own functions only (not the dynamic loader's start-up of each run)
    out = subprocess.run(["perf", "report", "-i", path, "--no-children", "--dsos", sys.argv[4], "--sort", "symbol",
                          "-n", "--stdio"],
                         capture_output=True, text=True, check=True).stdout
    d = {}
    for line in out.splitlines():
        # (perf pads the name and may add empty IPC columns: "  -      -")
        m = re.match(r"\s+[\d.]+%\s+(\d+)\s+\[.\]\s+(.*?)(\s+-\s+-)?\s*$", line)
        if m:
            name = m.group(2).strip()[:110]
            d[name] = d.get(name, 0) + int(m.group(1))
    return d

# the stages before the simplification (one thread, the same on both runs)
before = ("Rb_tree", "build_surface", "validate_soup", "STLReader", "OBJReader", "add_face", "istream",
          "filebuf", "streambuf", "SoupImporter", "read_soup", "new_edge")
one, two = samples(sys.argv[1]), samples(sys.argv[2])
keys = [k for k in sorted(set(one) | set(two), key=lambda k: -two.get(k, 0)) if not any(b in k for b in before)]
print("| 1 thread | 2 threads | ratio | function |")
print("| --- | --- | --- | --- |")
for k in keys[: int(sys.argv[3])]:
    a, b = one.get(k, 0), two.get(k, 0)
    ratio = f"x {b / a:.2f}" if a else "-"
    print(f"| {a} | {b} | {ratio} | `{k}` |")
EOF
)"
echo "$table"
mkdir -p "$build/bench-results"
out="$build/bench-results/contention-$(date -u +%Y%m%dT%H%M%SZ).md"
{
  echo "# CPU time per function, 2 threads against 1 (perf cpu-clock samples at 4 kHz): $(basename "$part") x $repeat, zone $zone, volume tolerance $tol"
  echo
  echo "commit $commit, binary $feaprep, $(date -u +%Y-%m-%dT%H:%MZ), load average $(cut -d' ' -f1-3 /proc/loadavg)"
  echo
  echo "$table"
} >"$out.tmp"
mv "$out.tmp" "$out"
echo "written: $out"
