#!/usr/bin/env bash
# Golden pullout: a short tiny job, on 1 and on 2 threads, must
# write pullout.csv and boxes.csv byte for byte as committed in tests/golden/pullout_tiny/,
# recorded for the kEngineRevision in that folder's engine_revision file.
# POLYDEM_REGENERATE_GOLDEN=1 rewrites the folder from the 1-thread run (the 2-thread run
# must still agree with it); tests/golden/README.md says when that is allowed.
# Usage: test_golden_pullout.sh PATH/TO/polydem PATH/TO/tests/golden PATH/TO/src/world/world.hpp
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"

GOLDEN=$(cd "$2" && pwd)/pullout_tiny
REVISION=$(sed -n 's/.*constexpr std::uint32_t kEngineRevision = \([0-9]*\);.*/\1/p' "$3")
FILES=(pullout.csv boxes.csv)
# The job, spelled out here rather than taken from cli_common.sh's SHORT so that the
# golden changes only with the code: 20 + 40 grains, 0.05 s per deposition stage
# (unsettled, allowed), 0.01 s relaxation, 0.02 s of pull (9 records). A few seconds.
GOLDEN_JOB=(--preset tiny
  --set pull.duration=0.02
  --set deposition.max_settle_time=0.05
  --set deposition.allow_unsettled=true
  --set deposition.grains_below=20
  --set deposition.grains_above=40)
if [[ -z $REVISION ]]; then
  fail "no kEngineRevision found in $3"
  finish
fi

for threads in 1 2; do
  note "short tiny run on $threads thread(s)"
  polydem run "${GOLDEN_JOB[@]}" --threads $threads --out runs/t$threads
  expect_status 0 "short run on $threads thread(s)"
done

if [[ ${POLYDEM_REGENERATE_GOLDEN:-} == 1 ]]; then
  mkdir -p "$GOLDEN"
  for f in "${FILES[@]}"; do cp runs/t1/$f "$GOLDEN/$f"; done
  echo "$REVISION" >"$GOLDEN/engine_revision"
  note "golden regenerated: $GOLDEN (kEngineRevision $REVISION)"
else
  check "the golden was recorded for kEngineRevision $REVISION (tests/golden/README.md)" \
    test "$(cat "$GOLDEN/engine_revision" 2>/dev/null)" = "$REVISION"
fi

for threads in 1 2; do
  for f in "${FILES[@]}"; do
    if cmp -s runs/t$threads/$f "$GOLDEN/$f"; then
      pass
    else
      fail "$f on $threads thread(s) differs from $GOLDEN/$f (tests/golden/README.md); first lines that differ:"
      diff "$GOLDEN/$f" runs/t$threads/$f 2>&1 | head -8 | sed 's/^/    /' >&2
    fi
  done
done

finish
