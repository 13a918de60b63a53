#!/usr/bin/env bash
# The tree conforms to .clang-format (Google style, 120 columns): every tracked C/C++ source is
# checked with clang-format-19, the version setup.sh installs. Prints the offending files and
# fails; `clang-format-19 -i FILE` fixes one.
set -euo pipefail
cd "$(dirname "$0")/.."
if git rev-parse --git-dir >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.cppm' '*.h' '*.hpp' '*.c')
else
  mapfile -t files < <(find . -path ./build -prune -o \( -name '*.cpp' -o -name '*.cppm' -o -name '*.h' -o -name '*.hpp' -o -name '*.c' \) -print)
fi
bad=$(printf '%s\0' "${files[@]}" | xargs -0 clang-format-19 --dry-run --Werror 2>&1 | grep -oE '^[^:]+:[0-9]+:[0-9]+: error' | cut -d: -f1 | sort -u || true)
if [ -n "$bad" ]; then
  echo "format: these files differ from .clang-format (fix with clang-format-19 -i FILE):"
  printf '  %s\n' $bad
  exit 1
fi
echo "format: ok (${#files[@]} files)"
