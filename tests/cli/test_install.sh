#!/usr/bin/env bash
# `cmake --install BUILD --prefix DIR` (docs/building.md, "Installing"): the binary, the examples,
# the documentation and the licence land where they should, and the installed binary
# runs and prints the same version line as the build tree's; the HDF5 exporter is
# installed beside it.
# Usage: test_install.sh PATH/TO/polydem PATH/TO/cmake BUILD_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"
CMAKE=$2
BUILD=$3
SOURCE=$4
PREFIX=$WORK/prefix

note "cmake --install into a scratch prefix"
if "$CMAKE" --install "$BUILD" --prefix "$PREFIX" >install.log 2>&1; then pass; else
  fail "cmake --install failed:"; sed 's/^/    /' install.log >&2
fi
for file in bin/polydem share/doc/polydem/README.md share/doc/polydem/ARCHITECTURE.md share/doc/polydem/LICENSE \
  share/doc/polydem/docs/scenes.md share/polydem/examples/two_grain_impact.toml \
  share/polydem/examples/column_grains.csv; do
  check "installed: $file" test -s "$PREFIX/$file"
done
check "bin/polydem is executable" test -x "$PREFIX/bin/polydem"
check "bin/polydem-export-hdf5 (run by polydem export --hdf5) is executable" test -x "$PREFIX/bin/polydem-export-hdf5"
for example in "$SOURCE"/examples/*; do  # examples/python is a folder of them
  check "installed: example $(basename "$example")" diff -r "$example" "$PREFIX/share/polydem/examples/$(basename "$example")"
done
check "the licence is MIT" grep -q "MIT License" "$PREFIX/share/doc/polydem/LICENSE"

note "the installed binary runs"
"$PREFIX/bin/polydem" --version >installed.out 2>&1
check "installed polydem --version exits 0" test $? -eq 0
polydem --version
check "same version line as the build tree's ($(head -n 1 installed.out))" cmp installed.out "$WORK/last.out"
check "installed polydem lists the presets" bash -c "'$PREFIX/bin/polydem' presets | grep -q '^paper'"

finish
