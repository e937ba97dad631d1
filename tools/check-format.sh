#!/usr/bin/env bash
# Checks that every C++ source of the repository is formatted by .clang-format
# (clang-format --dry-run --Werror). Run by CTest (test "format.ClangFormat") and CI.
# Fix a failure with: bash tools/check-format.sh --fix
set -euo pipefail
cd "$(dirname "$0")/.."
fmt=""
for c in clang-format clang-format-14 clang-format-15; do
  if command -v "$c" >/dev/null 2>&1; then fmt="$c"; break; fi
done
if [ -z "$fmt" ]; then
  echo "check-format: clang-format not found (tools/install-deps.sh installs it)" >&2
  exit 1
fi
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files -- '*.cpp' '*.hpp' '*.h' '*.cc')
else
  mapfile -t files < <(find lib tools tests bench -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.cc' | sort)
fi
if [ "${1:-}" = "--fix" ]; then
  "$fmt" -i --style=file "${files[@]}"
  echo "check-format: formatted ${#files[@]} files with $("$fmt" --version)"
  exit 0
fi
if ! "$fmt" --dry-run --Werror --style=file "${files[@]}" 2>/tmp/check-format.$$; then
  grep -E '^[^ ].*(warning|error):' /tmp/check-format.$$ | sed -E 's/:[0-9]+:[0-9]+: .*//' | sort -u | head -50 >&2
  n=$(grep -cE '(warning|error):' /tmp/check-format.$$ || true)
  rm -f /tmp/check-format.$$
  echo "check-format: $n places in the files above differ from .clang-format (fix: bash tools/check-format.sh --fix)" >&2
  exit 1
fi
rm -f /tmp/check-format.$$
echo "check-format: ${#files[@]} files match .clang-format ($("$fmt" --version))"
