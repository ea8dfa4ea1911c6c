#!/usr/bin/env bash
# Writes docs/bad-input.md: the exit code and the message feaprep gives for every file of the
# bad-input catalogues (tests/bad_input: catalogue.tsv, catalogue_mesh.tsv, studies.tsv), run
# the way bad_input_test.cpp runs them. Usage: scripts/bad_input_table.sh [path/to/feaprep]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
feaprep="$(realpath "${1:-$here/build/loop/feaprep}")"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
doc="$here/docs/bad-input.md"
tmp="$doc.tmp"

# one table row per catalogue row: file, command, exit code, message
rows() {  # catalogue folder command out-extension
  local tsv="$1" dir="$2" cmd="$3" ext="$4"
  grep -v '^#' "$tsv" | while IFS=$'\t' read -r file reason rest; do
    [ "$reason" = "-" ] && continue
    (
      cd "$dir"
      if [[ "$file" =~ ^zeros_([0-9]+)mb\. ]]; then
        head -c "$((BASH_REMATCH[1] * 1048576))" /dev/zero >"$work/$file"
        cd "$work"
      fi
      set +e
      msg="$("$feaprep" "$cmd" "$file" "$work/out.$ext" 2>&1 >/dev/null)"
      code=$?
      set -e
      printf '| %s | %s | `%s` |\n' "$file" "$code" "${msg//|/\\|}"
    )
  done
}

study_rows() {
  cp -r "$here/tests/bad_input/studies" "$work/studies"
  grep -v '^#' "$here/tests/bad_input/studies.tsv" | while IFS=$'\t' read -r file reason rest; do
    [ "$reason" = "-" ] && continue
    set +e
    msg="$(cd "$work/studies" && "$feaprep" solve "$file" 2>&1 >/dev/null)"
    code=$?
    set -e
    printf '| %s | %s | `%s` |\n' "$file" "$code" "${msg//|/\\|}"
  done
}

{
  cat <<'EOF'
# Bad input: what each rejected file gets

Every file here is run by `tests/bad_input/bad_input_test.cpp`, which checks the contract:
exit code 1, exactly one line on stderr of the form `stage: FILE: [element N: ]reason` (the
element a face, a vertex or a line, counted from 0 for faces and vertices and from 1 for
lines), and nothing written (no output, no temporary). The catalogues give the reason each
defect is the first one found: `tests/bad_input/catalogue.tsv` (mesh files, for every
command), `catalogue_mesh.tsv` (what only the volume stages refuse) and `studies.tsv` (study
files). This page is written by `scripts/bad_input_table.sh` from the binary.

## Exit codes

| code | meaning |
|---|---|
| 0 | success (`run`: converged) |
| 1 | a stage failed: bad input, a refused mesh, a singular system, a write error (the message names the stage) |
| 2 | the command line is wrong (unknown option, a value that is not a number, a bad `--max-time`) |
| 3 | `run` stopped at its iteration limit; the outputs are complete |
| 4 | `run` or `solve` stopped by `--max-time` or `--max-memory` |
| 130, 143 | stopped by SIGINT or SIGTERM |

After 1, 3, 4, 130 or 143 during `feaprep run`, the iterations `report.json` lists are complete
on disk and `feaprep run --resume` continues (docs/loop.md, "Faults and stops").

## How the readers check a file

OpenMesh does the reading. Before it does, `simplify/text_prescan.cpp` and
`simplify/ply_prescan.cpp` check each file strictly enough that OpenMesh only sees well-formed
records: fuzzing (tests/fuzz) found OpenMesh's readers aborting, crashing or allocating without
bound on malformed OBJ, OFF and PLY files. In particular:

- OBJ: every face corner is `v`, `v/t`, `v/t/n` or `v//n` with non-zero integer indices; vertex
  indices must refer to vertices defined before the face, texture and normal indices must exist.
- OFF: ASCII only (`OFF BINARY` is refused); the keyword `[ST][C][N][4][n]OFF`; the counts
  (vertices, faces and optionally edges, nothing else) on a line of their own after it; no
  `#` comments after the first line (OpenMesh's reader takes them for data); exactly the
  declared number of vertex and face lines; face records `k i1 .. ik` with k >= 3 and
  nothing after the indices (no face colours: OpenMesh would take them for the next count).
- PLY: the header line by line (`format`, `element`, `property`, `comment`, `obj_info`,
  `end_header`), a `vertex` element with x, y, z and a `face` element with a `vertex_indices`
  list; the data, ASCII or binary, walked against the header (counts, list lengths, indices
  in range, no bytes left over).
- STL: a binary file's size must be 84 + 50 × its triangle count.

Then validation (`simplify/validate.cpp`), in this order: no faces; coordinates finite; per
face: index in range, no repeated vertex, not of zero area; duplicate faces; per edge: at most
two faces, consistently oriented; per vertex: one fan; a closed surface oriented outward.
Messages quote at most 40 characters of the file's content.

EOF
  echo "## Mesh files (\`feaprep simplify FILE OUT.stl\`; every command reads them the same way)"
  echo
  echo "| file | exit | message |"
  echo "|---|---|---|"
  rows "$here/tests/bad_input/catalogue.tsv" "$here/tests/bad_input/files" simplify stl
  echo
  echo "The \`zeros_16mb\` files are 16 MiB of zero bytes, made by the test."
  echo
  echo "## Solids the volume stages refuse (\`feaprep mesh FILE OUT.vtu\`; also \`solve\` and \`run\`)"
  echo
  echo "| file | exit | message |"
  echo "|---|---|---|"
  rows "$here/tests/bad_input/catalogue_mesh.tsv" "$here/tests/bad_input/files_mesh" mesh vtu
  echo
  echo "## Study files (\`feaprep solve STUDY\`; \`feaprep run\` reads them the same way)"
  echo
  echo "Each is \`studies/good_beam.toml\` with one defect (\`tests/bad_input/make_studies.py\`)."
  echo
  echo "| file | exit | message |"
  echo "|---|---|---|"
  study_rows
} >"$tmp"
mv "$tmp" "$doc"
echo "wrote $doc"
