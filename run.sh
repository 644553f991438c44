#!/usr/bin/env bash
# Installs what is missing, builds polydem and runs it. With no arguments it says what
# it runs and runs the default job (polydem run --preset default --out out/default);
# otherwise the arguments go to the polydem command line as they are.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh

cmake --preset release >/dev/null
cmake --build --preset release --target polydem -j "$(nproc 2>/dev/null || echo 2)" >&2
if [ $# -eq 0 ]; then
  cat >&2 <<'MESSAGE'
polydem: running the default job: 480 grains, the paper's physics with the geometry
scaled by 1/5 (a smoke test of the whole pipeline, too small for the paper's phases),
about 1.5 minutes on 2 cores. Results go to out/default (figures in out/default/figures,
the page out/default/report.html). `./run.sh presets` lists the presets; `./run.sh run
--preset half` is the smallest bed that shows the paper's phases.
MESSAGE
  set -- run --preset default --out out/default
fi
exec build/release/apps/polydem/polydem "$@"
