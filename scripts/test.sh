#!/usr/bin/env bash
# Installs, builds and runs the whole test suite (CTest). Parts in ../shared/data are used
# when present (extra checks); the suite passes without them.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
start=$SECONDS
"$here/scripts/setup.sh"
echo "[test] install and build done at $((SECONDS - start)) s"
cd "${BUILD_DIR:-$here/build}"
# setup has installed PoCL: the OpenCL tests must find a device, not skip
export FEAPREP_REQUIRE_OPENCL=1
ctest --output-on-failure -j"$(nproc)" "$@"
