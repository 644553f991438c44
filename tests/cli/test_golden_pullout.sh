#!/usr/bin/env bash
# Golden pullout: a short tiny job on a settled bed, on 1 and on 2 threads, must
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
# golden changes only with the code: 20 + 40 grains deposited until they settle (each
# stage settles in about 1 s of its 1.5 s limit, and an unsettled bed is not allowed: the
# golden pins the pull of a bed at rest, not of grains still falling), 0.01 s
# relaxation, 0.02 s of pull (9 records): 408000 steps, the pull from step 404000 on.
# About 3 s of CPU per run.
GOLDEN_JOB=(--preset tiny
  --set pull.duration=0.02
  --set deposition.max_settle_time=1.5
  --set deposition.allow_unsettled=false
  --set deposition.grains_below=20
  --set deposition.grains_above=40)
if [[ -z $REVISION ]]; then
  fail "no kEngineRevision found in $3"
  finish
fi

# settled_bed DIR: both deposition stages of the run in DIR settled, and its bed is
# reported settled (a cached bed carries its report).
settled_bed() {
  grep -q '"bed_settled": true' "$1/summary.json" &&
    { [[ $(grep -c 'deposit: settled after' "$1/run.log") -eq 2 ]] || grep -q 'deposit (cached bed):.*; settled$' "$1/run.log"; }
}

for threads in 1 2; do
  note "short tiny run on $threads thread(s)"
  polydem run "${GOLDEN_JOB[@]}" --threads $threads --out runs/t$threads
  expect_status 0 "short run on $threads thread(s)"
  check "the bed of the run on $threads thread(s) settled" settled_bed runs/t$threads
done

if [[ ${POLYDEM_REGENERATE_GOLDEN:-} == 1 ]]; then
  if ! settled_bed runs/t1; then
    fail "not regenerated: the golden job's bed did not settle (see runs/t1/run.log)"
    finish
  fi
  mkdir -p "$GOLDEN"
  for f in "${FILES[@]}"; do cp runs/t1/$f "$GOLDEN/$f"; done
  echo "$REVISION" >"$GOLDEN/engine_revision"
  note "golden regenerated: $GOLDEN (kEngineRevision $REVISION)"
else
  check "the golden was recorded for kEngineRevision $REVISION (tests/golden/README.md)" \
    test "$(cat "$GOLDEN/engine_revision" 2>/dev/null)" = "$REVISION"
fi

# The same job as a scene file (`polydem scene`): its protocol run by the scene machinery
# writes the same bytes; and resumed from its older kept checkpoint, in the pull, too.
note "the job as a scene file, run, then resumed from the middle of the pull"
polydem scene "${GOLDEN_JOB[@]}"
expect_status 0 "polydem scene"
cp "$WORK/last.out" tiny-scene.toml
check "the scene file has the pullout's protocol" grep -q 'kind = "level_and_place"' tiny-scene.toml
polydem run tiny-scene.toml --set output.checkpoint_period=0.005 --threads 1 --out runs/scene
expect_status 0 "the scene file runs"
cp -r runs/scene runs/scene-resumed
for c in runs/scene-resumed/checkpoints/checkpoint-*.pdc; do
  step=$(basename "$c" .pdc | sed 's/checkpoint-0*//')
  [[ $step -gt 407000 ]] && rm "$c"
done
polydem resume runs/scene-resumed --threads 2
expect_status 0 "the scene resumed from step 407000 (of 408000)"
check "the resume began in the pull" grep -q "checkpoint-000000407000" runs/scene-resumed/run.log
check "the scene's bed settled in both deposits" test "$(grep -c 'deposit: settled after' runs/scene/run.log)" -eq 2
check "the scene file refers to the plate by name" grep -q '^body = "plate" ' tiny-scene.toml
check "the scene run has the pullout's force figure" test -s runs/scene/figures/force_displacement.png
polydem analyze runs/scene
expect_status 0 "analyze of the scene's run"
check "analyze of the scene's run: summary.json has the force curve" grep -q '"force_curve"' runs/scene/summary.json

for run in t1 t2 scene scene-resumed; do
  for f in "${FILES[@]}"; do
    if cmp -s runs/$run/$f "$GOLDEN/$f"; then
      pass
    else
      fail "$f of runs/$run differs from $GOLDEN/$f (tests/golden/README.md); first lines that differ:"
      diff "$GOLDEN/$f" runs/$run/$f 2>&1 | head -8 | sed 's/^/    /' >&2
    fi
  done
done

finish
