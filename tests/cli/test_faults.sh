#!/usr/bin/env bash
# Faults during a run: SIGTERM, SIGINT, SIGHUP and SIGKILL in the middle of a checkpoint,
# snapshot or pullout.csv write; a full disk (ENOSPC) and a file-size limit (ulimit -f,
# EFBIG) at a checkpoint or snapshot; a second polydem on a run directory in use. Each
# leaves a run that `polydem resume` finishes with the same pullout.csv, boxes.csv and
# snapshot states as a run never disturbed, no half-written file where a reader looks
# (temporaries are never taken for files, and resume removes them), and, for the
# failures, a clear message naming the file and the intact last checkpoint.
#
# The faults are injected at exact writes by a small write(2) wrapper preloaded into
# polydem (fault_injection.cpp, tests only), so no test depends on timing.
# Usage: test_faults.sh PATH/TO/polydem PATH/TO/libpolydem_fault_injection.so
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"
FAULTS=$(cd "$(dirname "$2")" && pwd)/$(basename "$2")
[[ -f $FAULTS ]] || { echo "usage: $0 PATH/TO/polydem PATH/TO/fault_injection.so" >&2; exit 2; }
if [[ $SANITIZER == thread ]]; then
  echo "test_faults: skipped: the fault-injection wrapper cannot reach write(2) under the thread sanitizer"
  exit $SKIPPED
fi

JOB=("${SHORT[@]}" --threads 1)
FAULTS_TRIED=0
# Under a sanitizer (every run is slow) one fault of each kind: a signal and a kill in a
# checkpoint write, a full disk, a file-size limit, a busy run directory.
ALL_FAULTS=1
[[ -n $SANITIZER ]] && ALL_FAULTS=0

# faulty DIR PATTERN SKIP ACTION [polydem arguments...]: polydem with the fault
# injected at the write after SKIP writes to files matching PATTERN; sets RC.
faulty() {
  local pattern=$2 skip=$3 action=$4
  shift 4
  FAULTS_TRIED=$((FAULTS_TRIED + 1))
  LD_PRELOAD="$FAULTS" POLYDEM_FAULT_PATH="$pattern" POLYDEM_FAULT_SKIP="$skip" POLYDEM_FAULT_ACTION="$action" \
    "$POLYDEM" "$@" >"$WORK/last.out" 2>"$WORK/last.err"
  RC=$?
}

newest_checkpoint() { compgen -G "$1/checkpoints/checkpoint-*.pdc" | LC_ALL=C sort | tail -1; }
temporaries() { find "$1" -name '*.tmp' | wc -l; }

# resumed_as_reference DIR WHAT: polydem resume DIR finishes and its results are the
# undisturbed run's, byte for byte; no temporaries are left.
resumed_as_reference() {
  local dir=$1 what=$2 state
  polydem resume "$dir" --threads 1
  expect_status 0 "$what: resume"
  check "$what: pullout.csv as the undisturbed run's" cmp runs/reference/pullout.csv "$dir/pullout.csv"
  check "$what: boxes.csv as the undisturbed run's" cmp runs/reference/boxes.csv "$dir/boxes.csv"
  for state in runs/reference/snapshots/state-*.pdw; do
    check "$what: snapshot $(basename "$state") as the undisturbed run's" \
      cmp "$state" "$dir/snapshots/$(basename "$state")"
  done
  check "$what: summary.json says finished" grep -qE '"finished": *true' "$dir/summary.json"
  check "$what: no temporary left after the resume" test "$(temporaries "$dir")" -eq 0
}

note "reference run, undisturbed"
POLYDEM_CACHE="$WORK/cache-reference" polydem run "${JOB[@]}" --out runs/reference
expect_status 0 "reference run"
[[ $RC -eq 0 ]] || finish

# --- signals in the middle of a write ---------------------------------------------------
note "SIGTERM in the middle of the 6th checkpoint write (deposition)"
POLYDEM_CACHE="$WORK/cache-1" faulty runs/term /checkpoints/checkpoint- 5 signal:15 run "${JOB[@]}" --out runs/term
check "SIGTERM: exit status 143 (got $RC)" test "$RC" -eq 143
check "SIGTERM: stopped at step 5000, after that checkpoint was written whole" \
  grep -q "stopped by signal 15 at step 5000; checkpoint written" runs/term/run.log
check "SIGTERM: the checkpoint being written is the newest, whole" \
  test "$(newest_checkpoint runs/term)" == runs/term/checkpoints/checkpoint-000000005000.pdc
check "SIGTERM: no temporary left" test "$(temporaries runs/term)" -eq 0
POLYDEM_CACHE="$WORK/cache-1" resumed_as_reference runs/term "SIGTERM mid-checkpoint"

if [[ $ALL_FAULTS == 1 ]]; then
  note "SIGINT in the middle of the first snapshot write"
  POLYDEM_CACHE="$WORK/cache-2" faulty runs/int /snapshots/state- 0 signal:2 run "${JOB[@]}" --out runs/int
  check "SIGINT: exit status 130 (got $RC)" test "$RC" -eq 130
  check "SIGINT: the snapshot state was written whole" cmp runs/reference/snapshots/state-000000010000.pdw \
    runs/int/snapshots/state-000000010000.pdw
  check "SIGINT: no temporary left" test "$(temporaries runs/int)" -eq 0
  POLYDEM_CACHE="$WORK/cache-2" resumed_as_reference runs/int "SIGINT mid-snapshot"
  check "SIGINT mid-snapshot: the ParaView indexes as the undisturbed run's" \
    cmp runs/reference/snapshots/grains.pvd runs/int/snapshots/grains.pvd

  note "SIGHUP (a closed terminal) in the middle of a checkpoint write in the pull"
  POLYDEM_CACHE="$WORK/cache-3" faulty runs/hup /checkpoints/checkpoint- 23 signal:1 run "${JOB[@]}" --out runs/hup
  check "SIGHUP: exit status 129 (got $RC)" test "$RC" -eq 129
  check "SIGHUP: the stop is logged" grep -q "stopped by signal 1 at step" runs/hup/run.log
  POLYDEM_CACHE="$WORK/cache-3" resumed_as_reference runs/hup "SIGHUP"
fi

note "SIGKILL in the middle of the 6th checkpoint write"
POLYDEM_CACHE="$WORK/cache-4" faulty runs/kill /checkpoints/checkpoint- 5 kill run "${JOB[@]}" --out runs/kill
check "SIGKILL: exit status 137 (got $RC)" test "$RC" -eq 137
check "SIGKILL: the half-written checkpoint is a temporary" \
  test -n "$(compgen -G 'runs/kill/checkpoints/checkpoint-000000005000.pdc.*.tmp')"
check "SIGKILL: the newest checkpoint is the one before, whole" \
  test "$(newest_checkpoint runs/kill)" == runs/kill/checkpoints/checkpoint-000000004000.pdc
POLYDEM_CACHE="$WORK/cache-4" resumed_as_reference runs/kill "SIGKILL mid-checkpoint"
check "SIGKILL mid-checkpoint: the resume logged the removed temporary" grep -q "removed 1 temporary" runs/kill/run.log

if [[ $ALL_FAULTS == 1 ]]; then
  note "SIGKILL in the middle of the second snapshot write"
  POLYDEM_CACHE="$WORK/cache-5" faulty runs/kill-snap /snapshots/state- 1 kill run "${JOB[@]}" --out runs/kill-snap
  check "SIGKILL mid-snapshot: exit status 137 (got $RC)" test "$RC" -eq 137
  check "SIGKILL mid-snapshot: the half-written state is a temporary" \
    test -n "$(compgen -G 'runs/kill-snap/snapshots/state-000000020000.pdw.*.tmp')" -a \
    ! -e runs/kill-snap/snapshots/state-000000020000.pdw
  POLYDEM_CACHE="$WORK/cache-5" resumed_as_reference runs/kill-snap "SIGKILL mid-snapshot"

  note "SIGKILL in the middle of appending to pullout.csv"
  POLYDEM_CACHE="$WORK/cache-6" faulty runs/kill-csv /pullout.csv 4 kill run "${JOB[@]}" --out runs/kill-csv
  check "SIGKILL mid-append: exit status 137 (got $RC)" test "$RC" -eq 137
  check "SIGKILL mid-append: pullout.csv ends in a cut row" test "$(tail -c 1 runs/kill-csv/pullout.csv | od -An -c | tr -d ' ')" != '\n'
  POLYDEM_CACHE="$WORK/cache-6" resumed_as_reference runs/kill-csv "SIGKILL mid-append (the cut row is rewritten)"
fi

# --- a full disk and a file-size limit ----------------------------------------------------
# expect_write_failure DIR WHAT REASON FILE: exit 1, the message names FILE, REASON and
# the newest checkpoint as intact; no temporary left; nothing half-written to read.
expect_write_failure() {
  local dir=$1 what=$2 reason=$3 file=$4 newest
  newest=$(newest_checkpoint "$dir")
  check "$what: exit status 1 (got $RC)" test "$RC" -eq 1
  expect_stderr "$file" "$what: names the file"
  expect_stderr "$reason" "$what: says why"
  expect_stderr "the last checkpoint is intact: $newest" "$what: names the intact checkpoint"
  expect_stderr "polydem resume $dir" "$what: says how to continue"
  check "$what: no temporary left" test "$(temporaries "$dir")" -eq 0
  check "$what: run.log tells the stop" grep -q "stopped: .*$reason" "$dir/run.log"
}

note "a full disk (ENOSPC) at the 12th checkpoint"
POLYDEM_CACHE="$WORK/cache-7" faulty runs/full /checkpoints/checkpoint- 11 enospc run "${JOB[@]}" --out runs/full
expect_write_failure runs/full "ENOSPC at a checkpoint" "No space left on device" \
  runs/full/checkpoints/checkpoint-000000011000.pdc
check "ENOSPC: the newest checkpoint is the one before the failed write" \
  test "$(newest_checkpoint runs/full)" == runs/full/checkpoints/checkpoint-000000010000.pdc
POLYDEM_CACHE="$WORK/cache-7" resumed_as_reference runs/full "ENOSPC at a checkpoint"

if [[ $ALL_FAULTS == 1 ]]; then
  note "a full disk (ENOSPC) at a snapshot"
  POLYDEM_CACHE="$WORK/cache-8" faulty runs/full-snap /snapshots/ 0 enospc run "${JOB[@]}" --out runs/full-snap
  expect_write_failure runs/full-snap "ENOSPC at a snapshot" "No space left on device" \
    runs/full-snap/snapshots/state-000000010000.pdw
  POLYDEM_CACHE="$WORK/cache-8" resumed_as_reference runs/full-snap "ENOSPC at a snapshot"
fi

# The checkpoints of this job grow from 11 to 40 kB (more grains, then records); a
# limit of 20 KiB stops it at the first snapshot (29 kB), one of 36 KiB in the pull.
limits=(36)
[[ $ALL_FAULTS == 1 ]] && limits=(20 36)
for limit in "${limits[@]}"; do
  note "a file-size limit (ulimit -f $limit KiB): write fails with EFBIG, SIGXFSZ ignored"
  dir=runs/ulimit-$limit
  FAULTS_TRIED=$((FAULTS_TRIED + 1))
  (ulimit -f "$limit" && POLYDEM_CACHE="$WORK/cache-u$limit" exec "$POLYDEM" run "${JOB[@]}" --out "$dir") \
    >"$WORK/last.out" 2>"$WORK/last.err"
  RC=$?
  expect_write_failure "$dir" "ulimit -f $limit" "File too large" "$dir/"
  POLYDEM_CACHE="$WORK/cache-u$limit" resumed_as_reference "$dir" "ulimit -f $limit"
done

# --- one process per run directory ---------------------------------------------------------
note "a second polydem on a run directory in use is refused"
POLYDEM_CACHE="$WORK/cache-9" LD_PRELOAD="$FAULTS" POLYDEM_FAULT_PATH=/checkpoints/checkpoint- \
  POLYDEM_FAULT_SKIP=3 POLYDEM_FAULT_ACTION=stop "$POLYDEM" run "${JOB[@]}" --out runs/busy >/dev/null 2>&1 &
busy=$!
FAULTS_TRIED=$((FAULTS_TRIED + 1))
# Wait for it to stop itself in the middle of its 4th checkpoint write (state T).
for _ in $(seq 3000); do
  [[ $(awk '{print $3}' "/proc/$busy/stat" 2>/dev/null) == T ]] && break
  kill -0 "$busy" 2>/dev/null || break
  sleep 0.01
done
check "the first process stopped mid-write" test "$(awk '{print $3}' "/proc/$busy/stat" 2>/dev/null)" == T
before=$(tree_stat runs/busy)
polydem resume runs/busy
expect_status 2 "resume of a run directory in use"
expect_stderr "another polydem process is working in this run directory" "resume of a run directory in use"
polydem analyze runs/busy
expect_status 2 "analyze of a run directory in use"
polydem run "${JOB[@]}" --force --out runs/busy
expect_status 2 "run --force into a run directory in use"
check "the refused commands changed nothing" test "$before" == "$(tree_stat runs/busy)"
kill -TERM "$busy"
kill -CONT "$busy"
wait "$busy"
check "the first process then stops cleanly on SIGTERM (status $?)" test $? -eq 143
POLYDEM_CACHE="$WORK/cache-9" resumed_as_reference runs/busy "after the busy run"

echo "faults provoked: $FAULTS_TRIED"
finish
