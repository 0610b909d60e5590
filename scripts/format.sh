#!/usr/bin/env bash
# Formats every C++ source with the repository's .clang-format (clang-format 14, Debian 12).
#   bash scripts/format.sh           rewrite the files in place
#   bash scripts/format.sh --check   list what is not formatted and exit 1 (CI)
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h')
if [ "${1:-}" = "--check" ]; then
  clang-format --dry-run --Werror "${files[@]}"
else
  clang-format -i "${files[@]}"
fi
