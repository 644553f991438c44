#!/usr/bin/env bash
# A run on 2 ranks under mpirun that loses a rank (SIGKILL of rank 1) stops as a whole,
# no rank left waiting, with its checkpoints intact; SIGTERM and SIGINT to mpirun stop
# every rank with a checkpoint of the stop's step and rank 0's message. The killed run and
# the one stopped by SIGTERM are resumed by one process to a pullout.csv byte-identical
# to a run never stopped. SIGTERM to a sweep over 2 groups of ranks stops both groups'
# points with their checkpoints.
# Open MPI's mpirun exits with 1 after a signal, whatever the ranks return
# (ARCHITECTURE.md, "Domain decomposition").
# Usage: test_mpi_stop.sh PATH/TO/polydem PATH/TO/mpirun
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"
MPIRUN=$2

# The tiny job of 20 + 40 grains, 4000 steps per deposition (unsettled, allowed), 200 of
# relaxation and 900000 of pull, a checkpoint every 1000 steps, no report. Each stop
# comes after a checkpoint of step 2000 or 3000, and the steps after it are the margin on
# a fast machine: mpirun hands a signal on to the ranks odls_base_sigkill_timeout seconds
# after it got it, and the job must still be running then however fast the machine (at
# 1 us per step, 0.9 s; at the few us per step of two ranks exchanging their ghosts
# every step, several seconds).
JOB=(run --preset tiny
  --set deposition.grains_below=20
  --set deposition.grains_above=40
  --set deposition.max_settle_time=0.02
  --set deposition.allow_unsettled=true
  --set deposition.relax_time=0.001
  --set pull.duration=4.5
  --set output.checkpoint_interval=0.005
  --set output.report=false
  --threads 1)

# mpirun's SIGTERM comes this many seconds after the signal, its SIGKILL as long after
# that: the ranks' time to end their chunk and write the stop's checkpoint (1 s by
# default, which a machine loaded by other builds may not keep).
export OMPI_MCA_odls_base_sigkill_timeout=3

# start_ranks DIR ARGS...: mpirun -np 2 polydem ARGS in the background; PID is mpirun's.
start_ranks() {
  local log=$1.stderr
  shift
  "$MPIRUN" --oversubscribe --allow-run-as-root -np 2 "$POLYDEM" "$@" >/dev/null 2>"$log" &
  PID=$!
}

# wait_for_checkpoint DIR MIN_STEP: until DIR holds a checkpoint of MIN_STEP or later
# (1 when mpirun ended first or after 120 s).
wait_for_checkpoint() {
  local deadline=$((SECONDS + 120))
  until [[ $(newest_step "$1") -ge $2 ]]; do
    if ! kill -0 "$PID" 2>/dev/null || [[ $SECONDS -ge $deadline ]]; then return 1; fi
    sleep 0.01
  done
}

# wait_bounded SECONDS: waits for mpirun; RC its status, 124 (and every rank killed)
# when it was still running after SECONDS: a rank waiting forever.
wait_bounded() {
  local deadline=$((SECONDS + $1))
  while kill -0 "$PID" 2>/dev/null && [[ $SECONDS -lt $deadline ]]; do sleep 0.05; done
  if kill -0 "$PID" 2>/dev/null; then
    kill -KILL "$PID" 2>/dev/null
    pkill -KILL -P "$PID" 2>/dev/null
    wait "$PID" 2>/dev/null
    RC=124
  else
    wait "$PID" 2>/dev/null
    RC=$?
  fi
}

# rank_pid N: the process id of rank N of the mpirun PID.
rank_pid() {
  local child
  for child in $(pgrep -P "$PID"); do
    if tr '\0' '\n' <"/proc/$child/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=$1"; then
      echo "$child"
      return 0
    fi
  done
  return 1
}

# resumed_like_reference DIR WHAT [THREADS]: polydem resume DIR (one process of THREADS
# threads, 1 by default) ends with the reference's pullout.csv and boxes.csv.
resumed_like_reference() {
  local dir=$1 what=$2
  polydem resume "$dir" --threads "${3:-1}"
  expect_status 0 "$what: resume"
  check "$what: resumed pullout.csv byte-identical to the uninterrupted run's" \
    cmp runs/reference/pullout.csv "$dir/pullout.csv"
  check "$what: resumed boxes.csv byte-identical to the uninterrupted run's" \
    cmp runs/reference/boxes.csv "$dir/boxes.csv"
}

note "reference: one process, never stopped"
POLYDEM_CACHE="$WORK/cache-reference" polydem "${JOB[@]}" --out runs/reference
expect_status 0 "reference run"
if [[ $RC -ne 0 ]]; then finish; fi

note "A: rank 1 killed (SIGKILL) after the first checkpoints"
POLYDEM_CACHE="$WORK/cache-A" start_ranks runs/A "${JOB[@]}" --out runs/A
if wait_for_checkpoint runs/A 2000 && victim=$(rank_pid 1); then
  kill -KILL "$victim"
  wait_bounded 60
  check "A: mpirun ended within 60 s (no rank left waiting in a collective; status $RC)" test "$RC" -ne 124
  check "A: mpirun reports the failure (status $RC)" test "$RC" -ne 0
  check "A: no rank left" test -z "$(pgrep -P "$PID")"
  check "A: summary.json not claiming a finished run" bash -c '! grep -qE "\"finished\": *true" runs/A/summary.json 2>/dev/null'
  # A checkpoint is written whole or not at all (a temporary, then a rename): the
  # resume below refuses a damaged newest one.
  POLYDEM_CACHE="$WORK/cache-A" resumed_like_reference runs/A "A, resumed by one process"
else
  fail "A: the run ended (or no rank 1 was found) before a checkpoint of step 2000"
  wait_bounded 60
fi

note "B: SIGTERM to mpirun, resumed by one process"
POLYDEM_CACHE="$WORK/cache-B" start_ranks runs/B "${JOB[@]}" --out runs/B
if wait_for_checkpoint runs/B 3000; then
  seen=$(newest_step runs/B)
  kill -TERM "$PID"
  wait_bounded 60
  check "B: mpirun's status after SIGTERM is Open MPI's 1 (got $RC)" test "$RC" -eq 1
  stopped=$(grep -oE 'stopped by signal 15 at step [0-9]+; checkpoint written' runs/B/run.log | grep -oE '[0-9]+;' | tr -d ';')
  check "B: run.log tells the stop and its step" test -n "$stopped"
  if [[ -n $stopped ]]; then
    check "B: the checkpoint of the stop step is there" \
      test -s "runs/B/checkpoints/$(printf 'checkpoint-%012d.pdc' "$stopped")"
    check "B: the stop's checkpoint is the newest" test "$(newest_step runs/B)" -eq "$stopped"
    check "B: stopped after the checkpoint seen before the signal" test "$stopped" -ge "$seen"
  fi
  check "B: summary.json written, not finished" grep -qE '"finished": *false' runs/B/summary.json
  check "B: rank 0's message tells how to continue" \
    grep -q "polydem: stopped by SIGTERM; checkpoint written. Continue with: polydem resume runs/B" runs/B.stderr
  POLYDEM_CACHE="$WORK/cache-B" resumed_like_reference runs/B "B, resumed by one process of 2 threads" 2
else
  fail "B: the run ended before a checkpoint of step 3000"
  wait_bounded 60
fi

note "C: SIGINT to mpirun"
POLYDEM_CACHE="$WORK/cache-C" start_ranks runs/C "${JOB[@]}" --out runs/C
if wait_for_checkpoint runs/C 2000; then
  kill -INT "$PID"
  wait_bounded 60
  check "C: mpirun's status after SIGINT is Open MPI's 1 (got $RC)" test "$RC" -eq 1
  # mpirun hands SIGINT on to the ranks as SIGTERM.
  stopped=$(grep -oE 'stopped by signal (2|15) at step [0-9]+; checkpoint written' runs/C/run.log | grep -oE '[0-9]+;' | tr -d ';')
  check "C: run.log tells the stop and its step" test -n "$stopped"
  if [[ -n $stopped ]]; then
    check "C: the stop's checkpoint is the newest" test "$(newest_step runs/C)" -eq "$stopped"
  fi
  check "C: summary.json written, not finished" grep -qE '"finished": *false' runs/C/summary.json
  check "C: rank 0's message tells how to continue" grep -q "Continue with: polydem resume runs/C" runs/C.stderr
else
  fail "C: the run ended before a checkpoint of step 2000"
  wait_bounded 60
fi

note "D: SIGTERM to mpirun running a sweep in 2 groups of 1 rank"
# A pull of 6 10^6 steps: each point is one process here, many times faster than two
# ranks, and must still be running when mpirun hands the signal on (the points are
# stopped, never run to their end).
SWEEP=(sweep "${JOB[@]:1}" --set pull.duration=30 --set contact.mu=0.5,0.25 --ranks-per-run 1 --out sweep)
POLYDEM_CACHE="$WORK/cache-D" start_ranks sweep "${SWEEP[@]}"
if wait_for_checkpoint sweep/mu=0.5 2000 && wait_for_checkpoint sweep/mu=0.25 2000; then
  kill -TERM "$PID"
  wait_bounded 60
  check "D: mpirun's status after SIGTERM is Open MPI's 1 (got $RC)" test "$RC" -eq 1
  for point in mu=0.5 mu=0.25; do
    check "D: $point stopped with a checkpoint" grep -q "stopped by signal 15 at step" "sweep/$point/run.log"
    check "D: $point: summary.json written, not finished" grep -qE '"finished": *false' "sweep/$point/summary.json"
  done
  check "D: each group says its sweep stopped" test "$(grep -c '^polydem: sweep stopped at point' sweep.stderr)" -eq 2
  check "D: sweep.csv written by rank 0, both points stopped" \
    test "$(tail -n +2 sweep/sweep.csv | cut -d, -f1,3 | tr '\n' ' ')" == "mu=0.5,stopped mu=0.25,stopped "
else
  fail "D: the sweep ended before both points had a checkpoint of step 2000"
  wait_bounded 60
fi

finish
