#!/bin/bash
# instructions.sh: the instructions that our simplification and meshopt_simplify execute on
# one part, counted by valgrind (callgrind's Ir), and their ratio.
#
# A time on this project's shared 2-core machines moves by 10-40 % with the load of its
# neighbours, even in the medians of run_bench.sh; an instruction count does not (the same
# binary and part give the same count to 0.01 %, run after run). So the work a change saves
# can be seen here to a fraction of a percent, where run_bench.sh could not tell. It is not a
# time (fewer instructions are not always less time: docs/performance.md, ninth session), and
# the issues' figures stay the times of run_bench.sh. The count on 1 thread and on 2 differs
# by 0.1 % (the work does not depend on the thread count), so it is taken on 1.
#
#   usage: tests/bench/instructions.sh [PART]      (default: tests/data/parts/fandisk.obj)
#   env:   BUILD_DIR  a Release tree with feaprep and bench_simplify built (default: build/)
#          ZONE, VOLUME_TOL  the options of both runs (default 1.3% and 100%, as run_bench.sh)
# Output: the two counts and the ratio on stdout, and the same in
# BUILD_DIR/bench-results/instructions-<date>.md.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${BUILD_DIR:-$root/build}"
part="$(realpath -m "${1:-$root/tests/data/parts/fandisk.obj}")"
zone="${ZONE:-1.3%}"
tol="${VOLUME_TOL:-100%}"

if ! command -v valgrind >/dev/null; then
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    apt-get install -y -qq valgrind >/dev/null
  else
    echo "instructions.sh: valgrind is not installed (Debian: apt-get install valgrind)" >&2
    exit 1
  fi
fi
feaprep="$build/loop/feaprep"
bench="$build/tests/bench/bench_simplify"
for exe in "$feaprep" "$bench"; do
  [[ -x "$exe" ]] || { echo "instructions.sh: $exe is not built (cmake --build $build)" >&2; exit 1; }
done
[[ -f "$part" ]] || { echo "instructions.sh: no part at $part" >&2; exit 1; }

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# Ir collected inside the named function only (and what it calls): callgrind's "Collected".
count() {
  local fn="$1"
  shift
  valgrind --tool=callgrind --toggle-collect="$fn" --callgrind-out-file="$tmp/cg.out" "$@" \
    >"$tmp/run.log" 2>&1 || { cat "$tmp/run.log" >&2; exit 1; }
  sed -n 's/^==[0-9]*== Collected : \([0-9]*\)$/\1/p' "$tmp/run.log"
}

ours="$(count 'feaprep::simplify(*' "$feaprep" simplify "$part" "$tmp/out.obj" --zone "$zone" \
  --volume-tol "$tol" --threads 1)"
faces_ours="$("$feaprep" simplify "$part" "$tmp/out.obj" --zone "$zone" --volume-tol "$tol" --threads 1 --json |
  python3 -c 'import json, sys; print(json.load(sys.stdin)["faces_out"])')"
# meshopt_simplify, called once (one repetition of one iteration) on the same part; the
# benchmark converts the zone into meshoptimizer's relative error the same way
[[ "$zone" == "1.3%" ]] || echo "instructions.sh: note: bench_simplify's meshopt runs at its own 1.3% zone" >&2
meshopt="$(FEAPREP_FANDISK="$part" FEAPREP_BENCH_REPS=1 count 'meshopt_simplify' "$bench" \
  --benchmark_filter='^fandisk/meshopt/')"
[[ -n "$ours" && -n "$meshopt" && "$meshopt" -gt 0 ]] || { echo "instructions.sh: no count" >&2; exit 1; }

commit="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
dirty="$(git -C "$root" status --porcelain --untracked-files=no 2>/dev/null | head -n 1)"
[[ -z "$dirty" ]] || commit="$commit (with uncommitted changes)"
table="$(python3 - "$ours" "$meshopt" "$faces_ours" <<'EOF'
import sys
ours, meshopt, faces = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
print("| method | instructions | faces out |")
print("| --- | --- | --- |")
print(f"| ours (feaprep::simplify, 1 thread) | {ours:,} | {faces} |")
print(f"| meshopt_simplify | {meshopt:,} | |")
print()
print(f"ours / meshopt: {ours / meshopt:.2f}")
EOF
)"
echo "$table"
mkdir -p "$build/bench-results"
out="$build/bench-results/instructions-$(date -u +%Y%m%dT%H%M%SZ).md"
{
  echo "# Instructions (callgrind Ir): $(basename "$part"), zone $zone, volume tolerance $tol"
  echo
  echo "commit $commit, $(date -u +%Y-%m-%dT%H:%MZ), $(valgrind --version)"
  echo
  echo "$table"
} >"$out.tmp"
mv "$out.tmp" "$out"
echo "written: $out"
