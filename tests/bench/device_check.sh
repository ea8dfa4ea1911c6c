#!/bin/bash
# device_check.sh: the CTest test device_bundle_runs. Packs a bundle without the large part
# (device_bundle.sh, NO_LARGE=1) from the build tree given, and runs device_run.sh on it here
# in an empty environment, one repetition of fandisk: the bench must run through the bundle's
# own loader and libraries, and its table must show our row with at most 120 faces and no vertex outside its
# zone, and meshoptimizer's row.
#   usage: tests/bench/device_check.sh BUILD_DIR
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$(cd "$1" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
NO_LARGE=1 BUILD_DIR="$build" "$here/device_bundle.sh" "$tmp/bundle"
env -i PATH=/usr/bin:/bin HOME="$tmp" BUNDLE="$tmp/bundle" OUT="$tmp/out" FEAPREP_BENCH_REPS=1 \
  bash "$here/device_run.sh" --benchmark_filter='fandisk/(ours|meshopt)/' >"$tmp/run.log" 2>&1 ||
  { cat "$tmp/run.log"; echo "device_check.sh: device_run.sh failed" >&2; exit 1; }
fail=0
for f in machine.txt bench.json bench.log table.md table.txt; do
  [[ -s "$tmp/out/$f" ]] || { echo "device_check.sh: $f missing or empty" >&2; fail=1; }
done
grep -q '^OpenCL driver: ' "$tmp/out/machine.txt" || { echo "device_check.sh: machine.txt names no driver line" >&2; fail=1; }
# the row of ours: at most 120 faces out (issue 2's bound), none outside its zone (bench_table.py's
# columns: wall, cv, faces out, outside zone)
ours_row="$(grep -E '^fandisk +feaprep \(ours\), CPU, all threads +[0-9.]+ ms +[-0-9.%]+ +[0-9]+ +0 ' "$tmp/out/table.txt" || true)"
ours_faces="$(sed -E 's/.* ms +[-0-9.%]+ +([0-9]+) +0 .*/\1/' <<<"$ours_row")"
[[ -n "$ours_row" && "$ours_faces" -le 120 ]] ||
  { echo "device_check.sh: no row of ours with at most 120 faces and 0 outside" >&2; fail=1; }
grep -Eq '^fandisk +meshoptimizer' "$tmp/out/table.txt" || { echo "device_check.sh: no meshoptimizer row" >&2; fail=1; }
(( fail == 0 )) || { cat "$tmp/out/table.txt"; exit 1; }
echo "device_check.sh: the bundle ran (bundle $(du -m "$tmp/bundle/bundle.tar.xz" | cut -f1) MiB)"
