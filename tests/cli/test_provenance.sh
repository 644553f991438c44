#!/usr/bin/env bash
# Provenance: `polydem --version`, and the version and commit in everything a run writes
# that is not golden: run.log's first line, run.toml's first (comment) line, which loads
# back to the same file, summary.json, and every PNG figure (a tEXt chunk "Software",
# with a valid CRC). pullout.csv and boxes.csv carry none. A source tree outside git
# (a release tarball) says "unknown" (cmake/PolydemVersion.cmake run on a copy).
# Usage: test_provenance.sh PATH/TO/polydem PATH/TO/cmake SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"
CMAKE=$2
SOURCE=$3

note "polydem --version"
polydem --version
expect_status 0 "--version"
VERSION_LINE=$(head -n 1 "$WORK/last.out")
check "--version prints 'polydem X.Y.Z (commit ...)' ($VERSION_LINE)" \
  bash -c "[[ '$VERSION_LINE' =~ ^polydem\ [0-9]+\.[0-9]+\.[0-9]+\ \(commit\ [^\)]+\)$ ]]"
VERSION=$(sed -E 's/^polydem ([^ ]+) .*/\1/' <<<"$VERSION_LINE")
COMMIT=$(sed -E 's/.*\(commit (.*)\)$/\1/' <<<"$VERSION_LINE")
check "the version is CMakeLists.txt's project(VERSION)" \
  grep -qE "project\(polydem VERSION $VERSION[ )]" "$SOURCE/CMakeLists.txt"
if git -C "$SOURCE" rev-parse --show-toplevel >/dev/null 2>&1; then
  # Without -dirty: editing a file after the build does not make the binary's commit wrong.
  check "the commit is git describe's of the source tree ($COMMIT)" \
    test "${COMMIT%-dirty}" = "$(git -C "$SOURCE" describe --always)"
fi

note "a short run"
D=runs/p
polydem run "${SHORT[@]}" --threads 1 --out $D
expect_status 0 "short run"
check "run.log's first line is the version line" test "$(head -n 1 $D/run.log)" = "$VERSION_LINE"
check "run.toml's first line is a comment with the version line" \
  test "$(head -n 1 $D/run.toml)" = "# written by $VERSION_LINE"
check "summary.json: polydem_version" grep -qF "\"polydem_version\": \"$VERSION\"," $D/summary.json
check "summary.json: polydem_commit" grep -qF "\"polydem_commit\": \"$COMMIT\"," $D/summary.json
check "no version in pullout.csv or boxes.csv" bash -c "! grep -q polydem $D/pullout.csv $D/boxes.csv"

note "run.toml loads back: the run it reproduces writes the same run.toml"
polydem run $D/run.toml --threads 1 --out runs/again
expect_status 0 "run from run.toml"
check "run.toml identical" cmp $D/run.toml runs/again/run.toml
check "pullout.csv identical" cmp $D/pullout.csv runs/again/pullout.csv

note "every figure carries the version in a valid tEXt chunk"
pngs=$(find $D/figures -name '*.png' | wc -l)
check "the run drew figures ($pngs)" test "$pngs" -gt 0
check_text() {
  if python3 - "$1" "$VERSION_LINE" <<'PY'; then pass; else fail "$1: no valid tEXt Software = the version line"; fi
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n"
at, found = 8, []
while at < len(data):
    (length,) = struct.unpack(">I", data[at:at + 4])
    kind, body = data[at + 4:at + 8], data[at + 8:at + 8 + length]
    (crc,) = struct.unpack(">I", data[at + 8 + length:at + 12 + length])
    assert zlib.crc32(kind + body) == crc, kind
    if kind == b"tEXt":
        found.append(body)
    at += 12 + length
assert found == [b"Software\0" + sys.argv[2].encode()], found
PY
}
for png in $(find $D/figures -name '*.png'); do check_text "$png"; done

note "a source tree without git says unknown"
mkdir -p tarball/polydem && cp "$SOURCE/CMakeLists.txt" tarball/polydem/
"$CMAKE" -DSOURCE_DIR="$WORK/tarball/polydem" -DOUTPUT="$WORK/version.cpp" -DVERSION=9.8.7 \
  -DGIT="$(command -v git || true)" -P "$SOURCE/cmake/PolydemVersion.cmake"
check "version.cpp written" test -s version.cpp
check "its commit is unknown" grep -qF 'polydemCommit() { return "unknown"; }' version.cpp
check "its version is the one given" grep -qF 'polydemVersion() { return "9.8.7"; }' version.cpp
before=$(stat -c %Y version.cpp)
sleep 1.1
"$CMAKE" -DSOURCE_DIR="$WORK/tarball/polydem" -DOUTPUT="$WORK/version.cpp" -DVERSION=9.8.7 \
  -DGIT="$(command -v git || true)" -P "$SOURCE/cmake/PolydemVersion.cmake"
check "an unchanged version leaves version.cpp untouched (nothing recompiles)" test "$(stat -c %Y version.cpp)" = "$before"

finish
