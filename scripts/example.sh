#!/usr/bin/env bash
# The main job on the bundled example: simplify examples/bracket/bracket_20k.stl with 1.3%
# error zones and a 0.1% volume tolerance (out/bracket_simplified.stl and .vtp: point array
# "radius", cell array "region"), then mesh and solve the bracket study
# (examples/bracket/bracket.toml) on the part: out/bracket_result.vtu, for ParaView.
# (Solving the simplified part, with its regions carried over, is the adaptive loop's job.)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
feaprep="${BUILD_DIR:-$here/build}/loop/feaprep"
mkdir -p "$here/out"
part="$here/examples/bracket/bracket_20k.stl"
fixed="fixed=plane:0,0,0,1,0,0"                 # the wall's back face x = 0
load="load=box:90,-1,7.9,99,61,8.1"             # the arm's top strip where the load goes
"$feaprep" simplify "$part" "$here/out/bracket_simplified.vtp" --zone 1.3% --volume-tol 0.1% \
  --region "$fixed" --region "$load" --quiet
"$feaprep" simplify "$part" "$here/out/bracket_simplified.stl" --zone 1.3% --volume-tol 0.1% \
  --region "$fixed" --region "$load"
"$feaprep" solve "$here/examples/bracket/bracket.toml" -o "$here/out/bracket_result.vtu"
