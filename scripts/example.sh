#!/usr/bin/env bash
# The main job on the bundled example: the adaptive loop on the L-bracket
# (examples/bracket/bracket.toml: bolted to a wall through its two holes, 1000 N on the end of
# its arm, a 10% error target). Each iteration simplifies the original 19,440-face part under
# error zones, meshes it with TetGen, solves, estimates the error and fits the next radii;
# --reference then solves the original part too, as evidence that the removed details did not
# matter. Output in out/bracket_run/: open surface.pvd and volume.pvd in ParaView (one step per
# iteration), convergence.svg, convergence.csv, report.json. docs/loop.md explains it all.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
feaprep="${BUILD_DIR:-$here/build}/loop/feaprep"
mkdir -p "$here/out"
"$feaprep" run "$here/examples/bracket/bracket.toml" -o "$here/out/bracket_run" --reference
