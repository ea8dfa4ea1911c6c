#!/usr/bin/env bash
# Installs, builds and runs the whole test suite (CTest). Parts in ../shared/data are used
# when present (extra checks); the suite passes without them.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
cd "${BUILD_DIR:-$here/build}"
# setup has installed PoCL: the OpenCL tests must find a device, not skip
export FEAPREP_REQUIRE_OPENCL=1
ctest --output-on-failure -j"$(nproc)" "$@"
