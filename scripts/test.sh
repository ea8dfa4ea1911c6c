#!/usr/bin/env bash
# Installs, builds and runs the whole test suite (CTest). Parts in ../shared/data are used
# when present (extra checks); the suite passes without them.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
cd "${BUILD_DIR:-$here/build}"
ctest --output-on-failure -j"$(nproc)" "$@"
