#!/usr/bin/env bash
# Runs clang-tidy-19 with the checks in .clang-tidy over mimic's C++ sources.
#   bash scripts/tidy.sh [build-dir] [file...]
# With no files, checks the files changed against main (git diff --name-only main...HEAD plus the
# working tree); MIMIC_TIDY_ALL=1 checks every translation unit in the build's compile_commands.json.
# The build directory must have been built once: module interfaces (.pcm) are read from it.
# Not part of scripts/test.sh: clang-tidy costs ~5 CPU-seconds per file with modules (~30 CPU-minutes
# for the tree), too much for every test run; run it before landing a change.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
[[ -f "$build/compile_commands.json" ]] || { echo "tidy: $build/compile_commands.json not found (configure and build first)" >&2; exit 2; }
if (($#)); then
  files=("$@")
elif [[ "${MIMIC_TIDY_ALL:-0}" == 1 ]]; then
  mapfile -t files < <(python3 -c "import json,sys,os; [print(os.path.relpath(e['file'])) for e in json.load(open(sys.argv[1])) if '/_deps/' not in e['file']]" "$build/compile_commands.json")
else
  mapfile -t files < <({ git diff --name-only main...HEAD; git diff --name-only HEAD; } | sort -u | grep -E '\.(cpp|cppm)$' || true)
fi
((${#files[@]})) || { echo "tidy: no C++ files to check"; exit 0; }
status=0
for f in "${files[@]}"; do
  [[ -f "$f" ]] || continue
  clang-tidy-19 -p "$build" --quiet "$f" 2>/dev/null || { echo "tidy: $f has findings (above)"; status=1; }
done
exit $status
