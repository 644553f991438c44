#!/usr/bin/env bash
# Every tracked C++ file is laid out as .clang-format says (clang-format --dry-run).
# Usage: scripts/check_format.sh   (non-zero on a file that clang-format would change;
# `git ls-files '*.cpp' '*.hpp' | xargs clang-format -i` fixes them)
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' 2>/dev/null || find src apps tests bench fuzz -name '*.[ch]pp')
if ! clang-format --dry-run --Werror "${files[@]}"; then
  echo "check_format: the files above are not clang-format clean; run: git ls-files '*.cpp' '*.hpp' | xargs clang-format -i" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files clang-format clean"
