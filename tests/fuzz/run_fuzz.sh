#!/usr/bin/env bash
# Builds the libFuzzer targets with clang, AddressSanitizer and UndefinedBehaviorSanitizer
# (into build-fuzz/, override with FUZZ_BUILD_DIR) and runs each for a bounded time.
#   tests/fuzz/run_fuzz.sh [SECONDS_PER_TARGET=60] [TARGET...]
# Targets: read_obj read_off read_stl read_ply study simplify. Each starts from its seeds/
# and regressions/ inputs and from the corpus left by earlier runs (build-fuzz/corpus/).
# A finding lands in build-fuzz/findings/TARGET/ and makes the script exit 1: fix it, then
# copy the input to tests/fuzz/regressions/TARGET/ so that CTest replays it from then on.
# Prints one line per target: seconds, executions, executions per second, findings.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${FUZZ_BUILD_DIR:-$here/build-fuzz}"
seconds="${1:-60}"
shift || true
targets=("$@")
((${#targets[@]})) || targets=(read_obj read_off read_stl read_ply study simplify)

# clang and its sanitizer/libFuzzer runtime, beside the packages of the normal build
FEAPREP_EXTRA_PACKAGES="clang libclang-rt-14-dev" FEAPREP_SETUP_INSTALL_ONLY=1 "$here/scripts/setup.sh"
CC=clang CXX=clang++ cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DFEAPREP_SANITIZE=address,undefined,fuzzer-no-link -DFEAPREP_BUILD_FUZZ=ON \
  -DFEAPREP_BUILD_TESTS=OFF -DFEAPREP_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target $(printf 'fuzz_%s ' "${targets[@]}")

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:symbolize=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
printf '%-10s %8s %12s %10s %9s\n' target seconds executions "exec/s" findings
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t" findings="$build/findings/$t"
  mkdir -p "$corpus" "$findings"
  inputs=("$here/tests/fuzz/seeds/$t")
  [ -d "$here/tests/fuzz/regressions/$t" ] && inputs+=("$here/tests/fuzz/regressions/$t")
  log="$build/fuzz_$t.log"
  stamp="$build/findings/.start_$t"
  touch "$stamp"
  max_len=65536
  [ "$t" = simplify ] && max_len=2700   # 5 option bytes + 2 per vertex of the finest sphere
  set +e
  "$build/tests/fuzz/fuzz_$t" "$corpus" "${inputs[@]}" -max_total_time="$seconds" -max_len="$max_len" \
    -rss_limit_mb=2048 -timeout=20 -print_final_stats=1 -artifact_prefix="$findings/" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -oP 'stat::number_of_executed_units:\s*\K[0-9]+' "$log" | tail -1 || true)
  rate=$(grep -oP 'stat::average_exec_per_sec:\s*\K[0-9]+' "$log" | tail -1 || true)
  # this run's findings only; libFuzzer's slow-unit-* files are reports, not failures
  found=$(find "$findings" -type f -newer "$stamp" ! -name "slow-unit-*" | wc -l)
  printf '%-10s %8s %12s %10s %9s\n' "$t" "$seconds" "${execs:-?}" "${rate:-?}" "$found"
  if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then
    echo "  finding (exit $rc): see $log and $findings/" >&2
    status=1
  fi
done
exit $status
