#!/usr/bin/env bash
# The layers of src/ and what each may include (ARCHITECTURE.md, "Layers"); an #include
# of a higher layer fails. An entry may also be one file of a layer (formats may include
# io/files.hpp, io's atomic files, and nothing else of io). apps/, tests/, bench/ and fuzz/ sit above every layer.
# Usage: scripts/check_layers.sh [ROOT]   (ROOT: the tree to check, default this one;
# non-zero on a violation)
set -euo pipefail
cd "${1:-$(dirname "$0")/..}"

declare -A allowed=(
  [geometry]="geometry polydem"
  [broadphase]="broadphase geometry polydem"
  [contact]="contact geometry polydem"
  [parallel]="parallel polydem"
  [world]="world broadphase contact geometry parallel polydem"
  [analysis]="analysis world broadphase contact geometry parallel polydem"
  [scenario]="scenario world broadphase contact geometry parallel polydem"
  [version]="version"
  # The output formats: the engine's and the scenarios' data types in, files out through
  # io's atomic files (io/files.hpp, a target of its own below formats), no other part of io.
  [formats]="formats io/files.hpp scenario version world broadphase contact geometry parallel polydem"
  [io]="io formats scenario analysis version world broadphase contact geometry parallel polydem"
  [measure]="measure io formats scenario analysis version world broadphase contact geometry parallel polydem"
  [run]="run measure io formats scenario analysis version world broadphase contact geometry parallel polydem"
  # Plain data in, files out: of the layers below, only io's atomic files and XML escaping
  # and the version, never the engine.
  [figures]="figures io version polydem"
)

status=0
for dir in src/*/; do
  layer=$(basename "$dir")
  if [[ -z ${allowed[$layer]+set} ]]; then
    echo "check_layers: $dir is not a known layer; add it to scripts/check_layers.sh and ARCHITECTURE.md" >&2
    status=1
    continue
  fi
  while IFS=: read -r file line text; do
    target=$(sed -E 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"([^/"]+)\/.*/\1/' <<<"$text")
    [[ $target == "$text" ]] && continue  # an include without a folder (same directory)
    # An allowed entry is a layer (a folder) or one file of one ("io/files.hpp").
    path=$(sed -E 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"([^"]+)".*/\1/' <<<"$text")
    if [[ " ${allowed[$layer]} " != *" $target "* && " ${allowed[$layer]} " != *" $path "* ]]; then
      echo "check_layers: $file:$line: layer '$layer' includes '$target/', a layer above it or beside it" >&2
      echo "  (allowed for $layer: ${allowed[$layer]})" >&2
      status=1
    fi
  done < <(grep -nE '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$dir"*.{hpp,cpp} 2>/dev/null || true)
done
if [[ $status -eq 0 ]]; then echo "check_layers: every include of src/ runs downward"; fi
exit $status
