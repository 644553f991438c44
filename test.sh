#!/usr/bin/env bash
# Installs what is missing, checks the layout and the layers of the source, builds, and
# runs the whole test suite: the optimised build,
# then the address + undefined-behaviour sanitizer build, then a short fuzz run of the
# file readers (clang, libFuzzer; about a minute per target, the three side by side).
# POLYDEM_TEST_TSAN=1 adds the thread-sanitizer build (slow; not part of CI).
# Non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh

# The source's own rules first (seconds): clang-format layout, and includes that run
# only downward through the layers of src/.
scripts/check_format.sh
scripts/check_layers.sh

jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
ctest --preset release

cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs"
ctest --preset asan

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$jobs"
ctest --preset fuzz

if [[ ${POLYDEM_TEST_TSAN:-0} == 1 ]]; then
  cmake --preset tsan >/dev/null
  cmake --build --preset tsan -j "$jobs"
  ctest --preset tsan
fi
echo "polydem: all tests passed (release, address+undefined sanitizers, fuzzing${POLYDEM_TEST_TSAN:+, thread sanitizer})"
