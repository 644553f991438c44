#!/usr/bin/env bash
# A run killed at any moment (SIGKILL) or stopped (SIGTERM, SIGINT) and then resumed
# with `polydem resume DIR` ends with a pullout.csv byte-identical to a run never
# stopped, whatever the thread counts of the pieces.
# Usage: test_resume_after_kill.sh PATH/TO/polydem
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"

# The short tiny job with a longer pull, so that there is time to kill it during the
# pull: 10000 + 10000 steps of deposition, 2000 of relaxation, 40000 of pull (dt = 5 us,
# a few microseconds each with 54 grains); a checkpoint every 1000 steps
# (output.checkpoint_interval counts from t = 0, deposition included).
JOB=("${SHORT[@]}" --set pull.duration=0.2)

# resume_and_compare DIR WHAT [--threads N]: polydem resume DIR finishes the run and
# its pullout.csv is the reference's.
resume_and_compare() {
  local dir=$1 what=$2
  shift 2
  local newest
  newest=$(compgen -G "$dir/checkpoints/checkpoint-*.pdc" | LC_ALL=C sort | tail -1)
  polydem resume "$dir" "$@"
  expect_status 0 "$what: resume"
  # Before its first progress line the resume says which checkpoint it continues from.
  expect_stderr "polydem: resuming $dir from checkpoints/${newest##*/}: step $((10#$(basename "$newest" .pdc | sed 's/checkpoint-//'))), t = " \
    "$what: resume names its checkpoint and step"
  local said progress
  said=$(grep -n -m1 '^polydem: resuming' "$WORK/last.err" | cut -d: -f1)
  progress=$(grep -n -m1 '^\[' "$WORK/last.err" | cut -d: -f1)
  check "$what: ... before any progress line (line ${said:-none}, progress from ${progress:-none})" \
    test "${said:-1000001}" -le "${progress:-1000000}"
  check "$what: resumed pullout.csv is byte-identical to the uninterrupted run's" \
    cmp runs/reference/pullout.csv "$dir/pullout.csv"
  check "$what: resumed boxes.csv is byte-identical to the uninterrupted run's" \
    cmp runs/reference/boxes.csv "$dir/boxes.csv"
  check "$what: summary.json says finished" grep -qE '"finished": *true' "$dir/summary.json"
  check "$what: same number of steps as the uninterrupted run" \
    test "$(grep -E '"steps"' "$dir/summary.json")" == "$(grep -E '"steps"' runs/reference/summary.json)"
  check "$what: run.toml unchanged by the resume" cmp runs/reference/run.toml "$dir/run.toml"
}

# --- the reference: one thread, never stopped --------------------------------------
note "reference run (1 thread)"
POLYDEM_CACHE="$WORK/cache-reference" polydem run "${JOB[@]}" --threads 1 --out runs/reference
expect_status 0 "reference run"
rows=$(csv_rows runs/reference/pullout.csv)
check "reference pullout.csv has the 81 rows of 0.2 s of pull (has $rows)" test "$rows" -eq 81
if [[ $RC -ne 0 ]]; then finish; fi

# --- A: SIGKILL early, during the first deposition ---------------------------------
note "A: SIGKILL after the first checkpoint (deposition below the plate), 1 thread"
POLYDEM_CACHE="$WORK/cache-A" start runs/A run "${JOB[@]}" --threads 1 --out runs/A
if stop_when runs/A "$PID" 1000 0.003 KILL; then
  check "A: killed by SIGKILL (status $STOP_RC)" test "$STOP_RC" -eq 137
  check "A: summary.json not claiming a finished run" test ! -e runs/A/summary.json
  expect_prefix runs/A/pullout.csv runs/reference/pullout.csv "A: after the kill"
  cp -r runs/A runs/F  # for F below: the same killed state
  POLYDEM_CACHE="$WORK/cache-A" resume_and_compare runs/A "A" --threads 1
else
  fail "A: the run ended (status $STOP_RC) before SIGKILL (checkpoint of step 1000)"
fi

# --- B: SIGKILL during the second deposition with 2 threads, and its resume killed
#        again later ----------------------------------------------------------------
note "B: SIGKILL in the deposition above the plate (2 threads), resume killed again in the pull"
POLYDEM_CACHE="$WORK/cache-B" start runs/B run "${JOB[@]}" --threads 2 --out runs/B
if stop_when runs/B "$PID" 13000 0.017 KILL; then
  check "B: killed by SIGKILL (status $STOP_RC)" test "$STOP_RC" -eq 137
  expect_prefix runs/B/pullout.csv runs/reference/pullout.csv "B: after the first kill"
  first=$STOP_STEP
  POLYDEM_CACHE="$WORK/cache-B" start runs/B-resume resume runs/B --threads 2
  if stop_when runs/B "$PID" $((first > 28000 ? first + 2000 : 30000)) 0.011 KILL; then
    check "B: resume killed by SIGKILL (status $STOP_RC)" test "$STOP_RC" -eq 137
    check "B: killed in the pull (checkpoint $STOP_STEP)" test "$STOP_STEP" -ge 22000
    check "B: pull rows written before the second kill" test "$(csv_rows runs/B/pullout.csv)" -ge 1
    expect_prefix runs/B/pullout.csv runs/reference/pullout.csv "B: after the second kill"
  else
    fail "B: the resumed run ended (status $STOP_RC) before it could be killed again"
  fi
  POLYDEM_CACHE="$WORK/cache-B" resume_and_compare runs/B "B" --threads 1
else
  fail "B: the run ended (status $STOP_RC) before SIGKILL (checkpoint of step 13000)"
fi

# --- C: SIGKILL in the pull of a run that starts from the cached bed ----------------
note "C: SIGKILL in the pull, bed loaded from the reference's cache, 1 thread"
POLYDEM_CACHE="$WORK/cache-reference" start runs/C run "${JOB[@]}" --threads 1 --out runs/C
if stop_when runs/C "$PID" 30000 0.029 KILL; then
  check "C: killed by SIGKILL (status $STOP_RC)" test "$STOP_RC" -eq 137
  check "C: the run started from the cached bed" grep -q "loaded from the cache" runs/C/run.log
  expect_prefix runs/C/pullout.csv runs/reference/pullout.csv "C: after the kill"
  POLYDEM_CACHE="$WORK/cache-reference" resume_and_compare runs/C "C"
else
  fail "C: the run ended (status $STOP_RC) before SIGKILL (checkpoint of step 30000)"
fi

# --- D: SIGTERM: a clean stop with a checkpoint, then resume with another thread count
note "D: SIGTERM during deposition (2 threads), resume with 1 thread"
POLYDEM_CACHE="$WORK/cache-D" start runs/D run "${JOB[@]}" --threads 2 --out runs/D
if stop_when runs/D "$PID" 6000 0.008 TERM; then
  check "D: SIGTERM exits with status 143 (got $STOP_RC)" test "$STOP_RC" -eq 143
  stopped=$(grep -oE 'stopped by signal 15 at step [0-9]+; checkpoint written' runs/D/run.log | grep -oE '[0-9]+;' | tr -d ';')
  check "D: run.log tells the stop and its step" test -n "$stopped"
  if [[ -n $stopped ]]; then
    check "D: the checkpoint of the stop step is there" \
      test -s "runs/D/checkpoints/$(printf 'checkpoint-%012d.pdc' "$stopped")"
    check "D: the stop's checkpoint is the newest" test "$(newest_step runs/D)" -eq "$stopped"
    check "D: stopped after the checkpoint seen before the signal" test "$stopped" -ge "$STOP_STEP"
  fi
  check "D: summary.json written, not finished" grep -qE '"finished": *false' runs/D/summary.json
  check "D: the message tells how to continue" grep -q "polydem resume runs/D" runs/D.stderr
  expect_prefix runs/D/pullout.csv runs/reference/pullout.csv "D: after SIGTERM"
  POLYDEM_CACHE="$WORK/cache-D" resume_and_compare runs/D "D" --threads 1
else
  fail "D: the run ended (status $STOP_RC) before SIGTERM (checkpoint of step 6000)"
fi

# --- E: SIGINT (Ctrl-C) in the pull ---------------------------------------------------
note "E: SIGINT in the pull (1 thread), resume with 2 threads"
POLYDEM_CACHE="$WORK/cache-E" start runs/E run "${JOB[@]}" --threads 1 --out runs/E
if stop_when runs/E "$PID" 40000 0.005 INT; then
  check "E: SIGINT exits with status 130 (got $STOP_RC)" test "$STOP_RC" -eq 130
  check "E: run.log tells the stop" grep -q "stopped by signal 2 at step" runs/E/run.log
  check "E: summary.json written, not finished" grep -qE '"finished": *false' runs/E/summary.json
  expect_prefix runs/E/pullout.csv runs/reference/pullout.csv "E: after SIGINT"
  POLYDEM_CACHE="$WORK/cache-E" resume_and_compare runs/E "E" --threads 2
else
  fail "E: the run ended (status $STOP_RC) before SIGINT (checkpoint of step 40000)"
fi

# --- F: a damaged newest checkpoint ------------------------------------------------
# Refused with status 2 naming the file, nothing changed; without it, resume continues
# from the one before (two are kept) and still ends with the same bytes.
if [[ -d runs/F ]]; then
  note "F: damaged newest checkpoint"
  damaged=$(compgen -G "runs/F/checkpoints/checkpoint-*.pdc" | LC_ALL=C sort | tail -1)
  count=$(compgen -G "runs/F/checkpoints/checkpoint-*.pdc" | wc -l)
  # Two are kept; a kill between writing a new checkpoint and removing the oldest
  # leaves three for a moment, which is as good for this check.
  check "F: at least two checkpoints kept (has $count)" test "$count" -ge 2
  truncate -s $(($(stat -c %s "$damaged") / 2)) "$damaged"
  before=$(tree_digest runs/F)
  POLYDEM_CACHE="$WORK/cache-A" polydem resume runs/F
  expect_status 2 "F: resume from a truncated checkpoint"
  expect_stderr "$damaged" "F: resume from a truncated checkpoint"
  check "F: the refused resume changed nothing" test "$before" == "$(tree_digest runs/F)"
  rm "$damaged"
  POLYDEM_CACHE="$WORK/cache-A" resume_and_compare runs/F "F (from the older checkpoint)"
fi

# --- G: killed after the last checkpoint, before summary.json -----------------------
# The final checkpoint (stage Done) is written before summary.json; a kill between the
# two leaves a finished checkpoint and no summary. Resume completes the outputs.
note "G: finished checkpoint without summary.json"
cp -r runs/reference runs/G
rm runs/G/summary.json
polydem resume runs/G
expect_status 0 "G: resume of a finished checkpoint without summary.json"
check "G: summary.json written, finished" grep -qE '"finished": *true' runs/G/summary.json
check "G: summary.json has the reference's peak" \
  test "$(grep -E '"peak_(force_N|dh_m)"' runs/G/summary.json)" == "$(grep -E '"peak_(force_N|dh_m)"' runs/reference/summary.json)"
check "G: same steps as the reference" \
  test "$(grep -E '"steps"' runs/G/summary.json)" == "$(grep -E '"steps"' runs/reference/summary.json)"
check "G: pullout.csv unchanged" cmp runs/reference/pullout.csv runs/G/pullout.csv
before=$(tree_digest runs/G)
polydem resume runs/G
expect_status 0 "G: second resume"
check "G: a second resume changes nothing" test "$before" == "$(tree_digest runs/G)"

finish
