#!/usr/bin/env bash
# Builds feaprep with sanitizers and runs the test suite under them (issue 7; CI runs it after
# the plain suite, see .ci/run):
#   scripts/sanitize.sh [address|thread|all|ci]     (default: all)
#   address  AddressSanitizer + UndefinedBehaviorSanitizer, the whole suite   (build-asan/)
#   thread   ThreadSanitizer, the unit and property tests: the threaded parts
#            (simplifier passes, assembly, recovery, the PCG)                 (build-tsan/)
#   all      both
#   ci       both, bounded for CI (.ci/run): under ASan + UBSan every test but the longest
#            loop runs (the two examples, the plate's with its kill-and-resume comparison: 2 to
#            13 minutes each under ASan, and the same code as the fault and loop tests that do
#            run) and the SIGTERM stop (SIGINT's handler and stop, 80 s under ASan; the SIGINT
#            test runs); under TSan the unit and property
#            tests but the four longest FE checks (the cantilever and plate convergence, P2
#            effectivity, the adapted L-bracket: 100 s to 26 minutes each under TSan;
#            Solver.SameResultWithOneAndTwoThreads covers the threaded assembly)
# Any report fails the test that caused it (the sanitizers abort on the first finding). The
# libraries from Debian (OpenMesh, VTK, TetGen, CHOLMOD) are not instrumented; their inline
# header code is. tests/sanitizers/ holds the suppressions for findings inside them.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
which="${1:-all}"
FEAPREP_SETUP_INSTALL_ONLY=1 "$here/scripts/setup.sh"
jobs="$(nproc)"
start=$SECONDS
step_done() { echo "[sanitize] $1 done at $((SECONDS - start)) s"; }

# clang, not GCC: the same sources under address,undefined build in 0.66 x the time (the whole
# tree 610 -> 402 s on 2 cores, measured 2026-12-23; CLI11's header-only code is half of that
# in every file that includes it), and the suite gives the same results. -O1, as the
# sanitizers' own documentation suggests (GCC at -O3 took twice as long), NDEBUG as in the
# shipped build (the six test files that only drive the command at -O0: tests/CMakeLists.txt).
# The CGAL checker is the plain build's when there is an up-to-date one (it is uninstrumented
# in these builds anyway; tests/check/CMakeLists.txt).
# targets: empty = all.
check_exe="$here/build/tests/check/feaprep_check"
if [ ! -x "$check_exe" ] || [ "$here/tests/check/cgal_check.cpp" -nt "$check_exe" ]; then check_exe=""; fi
build() {  # dir sanitizers [targets...]
  local dir="$1" san="$2"
  shift 2
  cmake -S "$here" -B "$dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS="-g1" \
    -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" -DFEAPREP_SANITIZE="$san" -DFEAPREP_BUILD_BENCH=OFF \
    -DFEAPREP_CHECK_EXE="$check_exe" >/dev/null
  if [ $# -gt 0 ]; then
    cmake --build "$dir" -j"$jobs" --target "$@"
  else
    cmake --build "$dir" -j"$jobs"
  fi
}

supp="$here/tests/sanitizers"
asan_exclude="^$"   # nothing
# Under TSan the OpenCL backend cannot start: PoCL maps libopenblas a second time, and TSan then
# refuses the called_from_lib suppression that CHOLMOD's OpenBLAS needs (it matches two
# libraries). PoCL is not instrumented anyway; ASan runs the OpenCL tests.
tsan_exclude="OpenCl"
if [ "$which" = ci ]; then
  # (SIGTERM: the same handler and stop as SIGINT, which runs; a minute under ASan)
  asan_exclude='LoopExamples\.|CliStop\.Sigterm'
  tsan_exclude='OpenCl|Estimator\.(AdaptedMeshes|EffectivityP2)|Solver\.(PlateWithHole|CantileverConverges)'
fi
if [ "$which" = address ] || [ "$which" = all ] || [ "$which" = ci ]; then
  build "$here/build-asan" address,undefined
  step_done "ASan + UBSan build"
  export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"
  (cd "$here/build-asan" && ctest --output-on-failure -j"$jobs" -E "$asan_exclude|OpenCl")
  # The OpenCL tests without leak detection: LeakSanitizer's exit-time stop-the-world crashed on
  # one of PoCL's worker threads ("Tracer caught signal 11"); the rest of ASan and UBSan stay on.
  (cd "$here/build-asan" && ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" \
    ctest --output-on-failure -j"$jobs" -R "OpenCl" -E "$asan_exclude")
  step_done "ASan + UBSan tests"
fi
if [ "$which" = thread ] || [ "$which" = all ] || [ "$which" = ci ]; then
  # only what the unit and property tests need (tests/CMakeLists.txt: feaprep_threaded_tests)
  build "$here/build-tsan" thread feaprep_threaded_tests
  step_done "TSan build"
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp"
  # the threaded parts: the simplifier (unit and invariant tests run it with 1 and 2 threads),
  # the FE assembly, recovery and PCG (fea tests), the loop's solver calls
  (cd "$here/build-tsan" && ctest --output-on-failure -j"$jobs" -L "unit|property" -E "$tsan_exclude")
  step_done "TSan tests"
fi
