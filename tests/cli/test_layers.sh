#!/usr/bin/env bash
# scripts/check_layers.sh passes on this tree and refuses an include that runs upward.
# Usage: test_layers.sh PATH/TO/SOURCE_ROOT
set -uo pipefail
root=$1
failures=0
check() {
  local what=$1
  shift
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; failures=$((failures + 1)); fi
}
check "this tree's includes run downward" "$root/scripts/check_layers.sh" "$root"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$scratch/src/geometry" "$scratch/src/world"
printf '#include "geometry/b.hpp"\n#include <vector>\n' >"$scratch/src/geometry/a.hpp"
printf '#include "geometry/a.hpp"\n' >"$scratch/src/world/w.hpp"
check "a downward include passes" "$root/scripts/check_layers.sh" "$scratch"
printf '#include "world/w.hpp"\n' >>"$scratch/src/geometry/a.hpp"
"$root/scripts/check_layers.sh" "$scratch" 2>"$scratch/err"
check "an upward include fails" test $? -ne 0
check "the message names the file, line and layers" grep -q "src/geometry/a.hpp:3: layer 'geometry' includes 'world/'" "$scratch/err"
mkdir -p "$scratch/src/gui"
printf '#include "geometry/a.hpp"\n' >"$scratch/src/gui/g.hpp"
sed -i '$d' "$scratch/src/geometry/a.hpp"
"$root/scripts/check_layers.sh" "$scratch" 2>"$scratch/err"
check "an unknown layer fails" test $? -ne 0
check "its message says where to add it" grep -q "not a known layer" "$scratch/err"
echo "test_layers: $failures failed"
exit $((failures > 0))
