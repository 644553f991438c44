#!/usr/bin/env bash
# Numerical blow-ups provoked through the configuration stop the run with exit status 1
# and a report of the step, the grain tags, the values and the setting most likely at
# fault; no checkpoint of the blown-up state is written, the last good one is kept,
# and the run goes on from it once the setting is changed (`polydem resume --set` for
# the time step, the contact law and the limits; a new run for the plate and the box),
# with nothing lost: the results are those of a run that never blew up.
# Also: resume with another time step keeps the records on their times.
# Usage: test_blow_up.sh PATH/TO/polydem PATH/TO/libpolydem_fault_injection.so
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"
FAULTS=$(cd "$(dirname "$2")" && pwd)/$(basename "$2")
export POLYDEM_CACHE="$WORK/cache"  # one bed cache: the runs below share the reference's bed
JOB=("${SHORT[@]}" --threads 1)
PROVOKED=0

newest_checkpoint() { compgen -G "$1/checkpoints/checkpoint-*.pdc" | LC_ALL=C sort | tail -1; }
step_of() { local name=${1##*/checkpoint-}; echo $((10#${name%.pdc})); }

# expect_blow_up DIR WHAT SETTING TEXT...: the last polydem stopped with a blow-up report
# naming SETTING and every TEXT; the newest checkpoint is from before the blow-up.
expect_blow_up() {
  local dir=$1 what=$2 setting=$3
  shift 3
  PROVOKED=$((PROVOKED + 1))
  expect_status 1 "$what"
  expect_stderr "polydem: numerical blow-up, run stopped at step " "$what"
  expect_stderr "most likely at fault: $setting = " "$what: names the setting"
  local text
  for text in "$@"; do expect_stderr "$text" "$what"; done
  local stopped newest
  stopped=$(grep -oE 'run stopped at step [0-9]+' "$WORK/last.err" | grep -oE '[0-9]+$')
  newest=$(newest_checkpoint "$dir")
  expect_stderr "last good checkpoint, kept: $newest" "$what: names the kept checkpoint"
  check "$what: the kept checkpoint is from before the blow-up (step $(step_of "$newest") < $stopped)" \
    test "$(step_of "$newest")" -lt "$stopped"
  check "$what: summary.json says not finished" grep -qE '"finished": *false' "$dir/summary.json"
  check "$what: run.log has the report" grep -q "numerical blow-up: .*most likely at fault: $setting" "$dir/run.log"
}

note "reference run"
polydem run "${JOB[@]}" --out runs/reference
expect_status 0 "reference run"
[[ $RC -eq 0 ]] || finish

# --- an overlap above health.max_overlap_fraction -----------------------------------
note "overlap limit below a settled bed's overlaps"
polydem run "${JOB[@]}" --set health.max_overlap_fraction=1e-5 --out runs/limit
expect_blow_up runs/limit "overlap above the limit" health.max_overlap_fraction \
  "what: step " " overlap by " "% of the smaller one's area (limit 0.001 %)" \
  "to go on: polydem resume runs/limit --set health.max_overlap_fraction=0.2"
cp -r runs/limit runs/limit-dt
before=$(tree_digest runs/limit)
polydem resume runs/limit --set grains.density=2000
expect_status 2 "resume --set of a key that shapes the bed"
expect_stderr "cannot change on resume" "resume --set of a key that shapes the bed"
polydem resume runs/limit --set time.dt=1e-3
expect_status 2 "resume --set of a time step above the stable bound"
expect_stderr "stable bound" "resume --set of a time step above the stable bound"
polydem resume runs/limit --set health.max_overlap_fracton=0.2
expect_status 2 "resume --set of an unknown key"
expect_stderr "did you mean 'health.max_overlap_fraction'" "resume --set of an unknown key"
check "the refused resumes changed nothing" test "$before" == "$(tree_digest runs/limit)"
polydem resume runs/limit --set health.max_overlap_fraction=0.2
expect_status 0 "resume with the limit raised"
check "resumed: pullout.csv as the reference's (nothing lost)" cmp runs/reference/pullout.csv runs/limit/pullout.csv
check "resumed: boxes.csv as the reference's" cmp runs/reference/boxes.csv runs/limit/boxes.csv
check "resumed: run.toml has the new limit" grep -qE '^max_overlap_fraction = 0\.2(0000000000000001)? ' runs/limit/run.toml
check "resumed: run.toml otherwise the reference's" \
  test "$(grep -v max_overlap runs/limit/run.toml)" == "$(grep -v max_overlap runs/reference/run.toml)"
check "resumed: run.log tells the change" grep -q "resume --set health.max_overlap_fraction=0.2: run.toml updated" \
  runs/limit/run.log

note "the same, resumed with half the time step: the records keep their times"
polydem resume runs/limit-dt --set health.max_overlap_fraction=0.2 --set time.dt=2.5e-6
expect_status 0 "resume with a smaller time step"
check "smaller dt: as many rows as the reference" \
  test "$(csv_rows runs/limit-dt/pullout.csv)" -eq "$(csv_rows runs/reference/pullout.csv)"
check "smaller dt: the rows are 2.5 ms apart from 0" \
  awk -F, 'NR > 1 { t = (NR - 2) * 0.0025; if ($1 < t - 1e-9 || $1 > t + 1e-9) bad = 1 } END { exit bad }' \
  runs/limit-dt/pullout.csv
check "smaller dt: the plate moved as far as in the reference" \
  test "$(tail -1 runs/limit-dt/pullout.csv | cut -d, -f2)" == "$(tail -1 runs/reference/pullout.csv | cut -d, -f2)"
check "smaller dt: run.log tells the change of the time step" \
  grep -q "time step changed from 5e-06 s to 2.5e-06 s" runs/limit-dt/run.log

# The run starts from the cached bed at step 20000 and pulls from step 22000 on.
if [[ $SANITIZER != thread ]]; then  # (the stop is injected: see cli_common.sh)
  note "stopped in the pull (SIGTERM in a checkpoint write), resumed with a third of the time step"
  LD_PRELOAD="$FAULTS" POLYDEM_FAULT_PATH=/checkpoints/checkpoint- POLYDEM_FAULT_SKIP=3 POLYDEM_FAULT_ACTION=signal:15 \
    "$POLYDEM" run "${JOB[@]}" --out runs/pull-dt >/dev/null 2>&1
  check "stopped by SIGTERM in the pull" grep -q "stopped by signal 15 at step 23000" runs/pull-dt/run.log
  rows=$(csv_rows runs/pull-dt/pullout.csv)
  check "some rows before the stop ($rows)" test "$rows" -ge 1 -a "$rows" -lt 9
  polydem resume runs/pull-dt --set time.dt=1.6666666666666667e-6
  expect_status 0 "resume in the pull with a smaller time step"
  check "pull dt: the rows before the stop are kept" cmp -n "$(head -n $((rows + 1)) runs/pull-dt/pullout.csv | wc -c)" \
    runs/reference/pullout.csv runs/pull-dt/pullout.csv
  check "pull dt: as many rows as the reference" test "$(csv_rows runs/pull-dt/pullout.csv)" -eq 9
  check "pull dt: the rows are 2.5 ms apart from 0" \
    awk -F, 'NR > 1 { t = (NR - 2) * 0.0025; if ($1 < t - 1e-9 || $1 > t + 1e-9) bad = 1 } END { exit bad }' \
    runs/pull-dt/pullout.csv
  check "pull dt: the plate moved 0.4 mm (to 0.1 um)" \
    awk -F, 'END { exit !($2 > 0.0004 - 1e-7 && $2 < 0.0004 + 1e-7) }' runs/pull-dt/pullout.csv
fi

# --- a plate pulled too fast --------------------------------------------------------------
note "plate pulled at 500 m/s"
polydem run "${JOB[@]}" --set plate.velocity=500 --out runs/fast
expect_blow_up runs/fast "plate too fast" plate.velocity "left the box at" "with velocity" \
  "to go on: polydem run runs/fast/run.toml --set plate.velocity=0.01 --out NEW_DIRECTORY"
# The advice with the reference's speed: a new run from the cached bed, the same results.
polydem run runs/fast/run.toml --set plate.velocity=0.02 --out runs/fast-again
expect_status 0 "the advised new run"
check "the advised run: pullout.csv as the reference's" cmp runs/reference/pullout.csv runs/fast-again/pullout.csv

# --- walls too thin to hold the grains ---------------------------------------------------
note "walls of 1 nm"
polydem run "${JOB[@]}" --set box.wall_thickness=1e-9 --out runs/thin
expect_blow_up runs/thin "walls too thin" box.wall_thickness "left the box at" \
  "--set box.wall_thickness=0.02 --out NEW_DIRECTORY"

# --- the time step, after a change of the contact law on resume ---------------------------
# A resume may change the contact law; a much stiffer one under the same time step is
# refused up front by the stable-bound check, so blow-ups from dt are provoked in the
# unit tests (test_blow_up.cpp) with a grain thrown into the floor.
note "resume --set contact.youngs_modulus beyond the stable bound of the time step"
cp -r runs/limit-dt runs/stiff
rm runs/stiff/summary.json
polydem resume runs/stiff --set contact.youngs_modulus=1e12
expect_status 2 "resume --set of a stiffness beyond the time step's bound"
expect_stderr "'time.dt'" "resume --set of a stiffness beyond the time step's bound: names time.dt"

echo "blow-ups provoked: $PROVOKED"
finish
