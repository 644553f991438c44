#!/usr/bin/env bash
# Installs what is missing, builds polydem and runs it. With no arguments it runs the
# default job (polydem run --preset default --out out/default); otherwise the arguments
# go to the polydem command line as they are.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh

cmake --preset release >/dev/null
cmake --build --preset release --target polydem -j "$(nproc 2>/dev/null || echo 2)" >&2
if [ $# -eq 0 ]; then
  set -- run --preset default --out out/default
fi
exec build/release/apps/polydem/polydem "$@"
