#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite twice: the optimised
# build, then the address + undefined-behaviour sanitizer build. Non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh

jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
ctest --preset release

cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs"
ctest --preset asan
echo "polydem: all tests passed (release and address+undefined sanitizers)"
