#!/usr/bin/env bash
# Prints the markdown table of docs/bad-input.md: the exit code and message feaprep gives for
# every file of the bad-input catalogue. Usage: scripts/bad_input_table.sh [path/to/feaprep]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
feaprep="${1:-$here/build/loop/feaprep}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cd "$here/tests/bad_input/files"
grep -v '^#' ../catalogue.tsv | while IFS=$'\t' read -r file reason element index description; do
  [ "$reason" = "-" ] && continue
  set +e
  msg="$("$feaprep" simplify "$file" "$out/out.stl" 2>&1 >/dev/null)"
  code=$?
  set -e
  printf '| %s | %s | `%s` |\n' "$file" "$code" "$msg"
done
