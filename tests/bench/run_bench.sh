#!/bin/bash
# run_bench.sh: build bench_simplify (Release), make the large part if needed, run it and
# write the results (JSON from Google Benchmark, plus a side-by-side table).
#
#   usage: tests/bench/run_bench.sh [extra Google Benchmark flags, e.g. --benchmark_filter=fandisk]
#   env:   BUILD_DIR          build tree (default: build/ under the source root; must be a
#                             Release tree if it exists already)
#          FEAPREP_LARGE_PART the 1.76M-face part; default: ../shared/data/bracket_large.stl,
#                             else BUILD_DIR/bracket_large.stl, made with
#                             ../shared/data/make_large.sh (gmsh, 1-3 min) when
#                             ../shared/data exists
#          NO_LARGE=1         do not make the large part (its benchmarks are then skipped)
#          FEAPREP_BENCH_REPS, FEAPREP_BENCH_THREADS: see bench_simplify.cpp
#          JOBS               build parallelism (default: nproc)
# Output: BUILD_DIR/bench-results/bench_simplify-<date>.json and .md (machine, commit, table).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${BUILD_DIR:-$root/build}"
jobs="${JOBS:-$(nproc)}"
shared="$root/../shared/data"

# Never switch an existing tree to another build type behind its owner's back.
if [[ -f "$build/CMakeCache.txt" ]]; then
  type="$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build/CMakeCache.txt")"
  if [[ -n "$type" && "$type" != "Release" ]]; then
    echo "run_bench.sh: $build is a $type tree; use BUILD_DIR=<another dir> for a Release build" >&2
    exit 1
  fi
fi

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DFEAPREP_BUILD_TESTS=ON \
  -DFEAPREP_BUILD_BENCH=ON >/dev/null
targets="$(cmake --build "$build" --target help)"
if ! grep -qw bench_simplify <<<"$targets"; then
  echo "run_bench.sh: no bench_simplify target in $build: tests/CMakeLists.txt must" \
    "add_subdirectory(bench) when FEAPREP_BUILD_BENCH is ON" >&2
  exit 1
fi
cmake --build "$build" --target bench_simplify -j "$jobs"
exe="$build/tests/bench/bench_simplify"
[[ -x "$exe" ]] || exe="$(find "$build" -name bench_simplify -type f -perm -u+x | head -n 1)"
[[ -n "$exe" ]] || { echo "run_bench.sh: bench_simplify not built" >&2; exit 1; }

# The large part: given, stored, or made once into the build tree.
if [[ -z "${FEAPREP_LARGE_PART:-}" ]]; then
  if [[ -f "$shared/bracket_large.stl" ]]; then
    FEAPREP_LARGE_PART="$shared/bracket_large.stl"
  elif [[ -f "$build/bracket_large.stl" ]]; then
    FEAPREP_LARGE_PART="$build/bracket_large.stl"
  elif [[ -x "$shared/make_large.sh" && -z "${NO_LARGE:-}" ]]; then
    echo "run_bench.sh: making the large part (gmsh, 1-3 min) ..."
    "$shared/make_large.sh" "$build/bracket_large.stl.tmp.stl"
    mv "$build/bracket_large.stl.tmp.stl" "$build/bracket_large.stl"
    FEAPREP_LARGE_PART="$build/bracket_large.stl"
  else
    FEAPREP_LARGE_PART="$build/bracket_large.stl"  # absent: the benchmark skips it
  fi
fi
export FEAPREP_LARGE_PART

out="$build/bench-results"
mkdir -p "$out"
stamp="$(date +%Y%m%d-%H%M%S)"
json="$out/bench_simplify-$stamp.json"
md="$out/bench_simplify-$stamp.md"

# Another process on one of a few cores distorts the multi-threaded runs most (an earlier
# OpenMP build of ours was 10-15x slower with a busy second core; our threads no longer spin,
# and neither does the bench's own zone check). Say so in the results.
load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
if awk -v l="${load_before%% *}" 'BEGIN { exit !(l > 0.5) }'; then
  echo "run_bench.sh: warning: load average $load_before before the run: timings may be disturbed" >&2
fi
"$exe" --benchmark_out="$json" --benchmark_out_format=json "$@"
load_after="$(cut -d' ' -f1-3 /proc/loadavg)"

commit="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo "no commit")"
dirty="$(git -C "$root" status --porcelain 2>/dev/null | grep -c . || true)"
cpu="$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1)"
{
  echo "# bench_simplify, $(date -u +%Y-%m-%dT%H:%MZ)"
  echo
  echo "- machine: $cpu, $(nproc) cores, $(uname -sr)"
  echo "- commit: $commit ($dirty files changed or untracked)"
  echo "- load average: $load_before before, $load_after after the run"
  echo "- ours: CPU backend with threads ${FEAPREP_BENCH_THREADS:-0} (0 = all) and with 1, OpenCL backend on device ${FEAPREP_BENCH_DEVICE:--1} (-1 = the first GPU with fp64, else the first), OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-unset}; zone 1.3% of the bounding-box diagonal"
  echo "- large part: $FEAPREP_LARGE_PART$([[ -f $FEAPREP_LARGE_PART ]] || echo ' (absent: skipped)')"
  echo "- raw: $(basename "$json")"
  echo
  python3 "$here/bench_table.py" "$json" --markdown
} >"$md"
echo
python3 "$here/bench_table.py" "$json"
echo
echo "run_bench.sh: results in $md and $json"
