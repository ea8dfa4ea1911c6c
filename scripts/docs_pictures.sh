#!/usr/bin/env bash
# Regenerates the pictures of docs/loop.md: runs `feaprep run` on both examples (with
# --reference) and renders, offscreen with VTK under Xvfb, the radii on the surface, the
# simplified surface and von Mises on the volume of the last iteration, plus each run's
# convergence plot (convergence.svg, written by feaprep itself). Output: docs/images/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
missing=()
command -v xvfb-run >/dev/null || missing+=(xvfb xauth)
/usr/bin/python3 -c "import vtk" 2>/dev/null || missing+=(python3-vtk9)
if ((${#missing[@]})); then
  sudo_=""; [[ $(id -u) -ne 0 ]] && sudo_="sudo"
  $sudo_ apt-get install -y -q "${missing[@]}"
fi
feaprep="${BUILD_DIR:-$here/build}/loop/feaprep"
out="$here/out/docs_runs"
img="$here/docs/images"
mkdir -p "$out" "$img"
render() { xvfb-run -a -s "-screen 0 1280x1024x24" /usr/bin/python3 "$here/scripts/render_pictures.py" "$@"; }
"$feaprep" run "$here/examples/bracket/bracket.toml" -o "$out/bracket" --reference | tee "$out/bracket.log"
render "$out/bracket" "$img/bracket"
cp "$out/bracket/convergence.svg" "$img/bracket_convergence.svg"
"$feaprep" run "$here/examples/plate_hole/plate_hole.toml" -o "$out/plate_hole" --reference | tee "$out/plate_hole.log"
render "$out/plate_hole" "$img/plate_hole" --view 0.35,-0.6,1 --up 0,1,0
cp "$out/plate_hole/convergence.svg" "$img/plate_hole_convergence.svg"
