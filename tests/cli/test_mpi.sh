#!/usr/bin/env bash
# `mpirun -np R polydem ...` writes the bytes of one process (world/domain_decomposition.hpp):
# the tiny job's tables and world states for R = 1..4, a pull of the default preset (the
# paper's contact law and time step) for R = 1..4, an example scene's tables for R = 1..4,
# and a run held on 2 ranks and resumed on 3 (and by one process) against the
# same on one process.
# Usage: test_mpi.sh PATH/TO/polydem PATH/TO/mpirun EXAMPLES_FOLDER
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"
MPIRUN=$2
EXAMPLES=$3

# ranks R ARGS...: mpirun -np R polydem ARGS (oversubscribed: the test machine may have
# fewer cores than ranks), output captured as polydem() does.
ranks() {
  local r=$1
  shift
  "$MPIRUN" --oversubscribe --allow-run-as-root -np "$r" "$POLYDEM" "$@" >"$WORK/last.out" 2>"$WORK/last.err"
  RC=$?
}

# same_outputs REFERENCE DIR WHAT: every table and world state of REFERENCE is in DIR,
# byte for byte, and DIR has no other.
same_outputs() {
  local reference=$1 dir=$2 what=$3 file relative
  for file in "$reference"/*.csv "$reference"/snapshots/state-*.pdw; do
    [[ -e $file ]] || continue
    relative=${file#"$reference"/}
    check "$what: $relative byte-identical to one process's" cmp -s "$file" "$dir/$relative"
  done
  check "$what: the same world states" test "$(ls "$reference"/snapshots/state-*.pdw 2>/dev/null | wc -l)" \
    -eq "$(ls "$dir"/snapshots/state-*.pdw 2>/dev/null | wc -l)"
}

# says_ranks DIR R WHAT [T]: summary.json and run.log count R ranks of T threads (1).
says_ranks() {
  local threads=${4:-1}
  check "$3: summary.json says mpi_ranks $2" grep -qE "\"mpi_ranks\": *$2," "$1/summary.json"
  check "$3: summary.json says threads_per_rank $threads" grep -qE "\"threads_per_rank\": *$threads," "$1/summary.json"
  check "$3: run.log says mpi_ranks $2, threads_per_rank $threads" \
    grep -q "mpi_ranks $2, threads_per_rank $threads" "$1/run.log"
}

# The tiny job cut to ~1800 steps: 30 + 50 grains, 500 steps per deposition (unsettled,
# allowed), 200 of relaxation, 600 of pull with a record every 100; a world state every
# 400 steps.
JOB=(--preset tiny
  --set deposition.grains_below=30
  --set deposition.grains_above=50
  --set deposition.max_settle_time=0.0025
  --set deposition.allow_unsettled=true
  --set deposition.relax_time=0.001
  --set pull.duration=0.003
  --set pull.record_interval=0.0005
  --set output.checkpoint_interval=0.002
  --set output.snapshot_interval=0.002)

note "tiny: one process, then mpirun -np 1..4"
POLYDEM_CACHE="$WORK/cache-1" polydem run "${JOB[@]}" --threads 1 --out runs/tiny
expect_status 0 "tiny on one process"
check "tiny: the pull has rows" test "$(csv_rows runs/tiny/pullout.csv)" -ge 5
for r in 1 2 3 4; do
  POLYDEM_CACHE="$WORK/cache-np$r" ranks "$r" run "${JOB[@]}" --threads 1 --out "runs/tiny-np$r"
  expect_status 0 "tiny on $r ranks"
  same_outputs runs/tiny "runs/tiny-np$r" "tiny, $r ranks"
  says_ranks "runs/tiny-np$r" "$r" "tiny, $r ranks"
done

POLYDEM_CACHE="$WORK/cache-np2t2" ranks 2 run "${JOB[@]}" --threads 2 --out runs/tiny-np2-t2
expect_status 0 "tiny on 2 ranks of 2 threads"
same_outputs runs/tiny runs/tiny-np2-t2 "tiny, 2 ranks of 2 threads"
says_ranks runs/tiny-np2-t2 2 "tiny, 2 ranks of 2 threads" 2

note "default: 400 steps of pull from one cached bed, one process and mpirun -np 1..4"
# The default preset's 480 grains with the paper's contact law, deposited briefly (1000
# steps a stage, unsettled, allowed) by a first one-process run into a cache the others load
# (so that every run below starts at the same step):
# 100 steps of relaxation, 400 of pull with a record every 100, a world state every 200.
DEFAULT=(--preset default
  --set deposition.max_settle_time=0.0025
  --set deposition.allow_unsettled=true
  --set deposition.relax_time=0.00025
  --set pull.duration=0.001
  --set pull.record_interval=0.00025
  --set output.checkpoint_interval=0.0005
  --set output.snapshot_interval=0.0005
  --set output.report=false)
POLYDEM_CACHE="$WORK/cache-default" polydem run "${DEFAULT[@]}" --threads 1 --out runs/default-bed
expect_status 0 "default on one process, depositing the bed"
POLYDEM_CACHE="$WORK/cache-default" polydem run "${DEFAULT[@]}" --threads 1 --out runs/default
expect_status 0 "default on one process, from the cached bed"
check "default: the bed came from the cache" grep -q "deposited bed loaded from the cache" runs/default/run.log
check "default: the pull has rows" test "$(csv_rows runs/default/pullout.csv)" -ge 4
for r in 1 2 3 4; do
  POLYDEM_CACHE="$WORK/cache-default" ranks "$r" run "${DEFAULT[@]}" --threads 1 --out "runs/default-np$r"
  expect_status 0 "default on $r ranks"
  same_outputs runs/default "runs/default-np$r" "default, $r ranks"
done

note "scene: examples/settled_column.toml, 0.015 s, one process and mpirun -np 1..4"
SCENE=("$EXAMPLES/settled_column.toml" --set scene.duration=0.015)
polydem run "${SCENE[@]}" --threads 1 --out runs/scene
expect_status 0 "scene on one process"
for r in 1 2 3 4; do
  ranks "$r" run "${SCENE[@]}" --threads 1 --out "runs/scene-np$r"
  expect_status 0 "scene on $r ranks"
  same_outputs runs/scene "runs/scene-np$r" "scene, $r ranks"
  says_ranks "runs/scene-np$r" "$r" "scene, $r ranks"
done

note "resume: held at the first deposit's limit, resumed with unsettled beds allowed"
HELD=("${JOB[@]}" --set deposition.allow_unsettled=false)
POLYDEM_CACHE="$WORK/cache-held-1" polydem run "${HELD[@]}" --threads 1 --out runs/held-1
expect_status 1 "held on one process"
POLYDEM_CACHE="$WORK/cache-held-1" polydem resume runs/held-1 --threads 1 --set deposition.allow_unsettled=true
expect_status 0 "resumed on one process"
POLYDEM_CACHE="$WORK/cache-held-2" ranks 2 run "${HELD[@]}" --threads 1 --out runs/held-2
expect_status 1 "held on 2 ranks"
check "held on 2 ranks: a checkpoint" test -n "$(compgen -G 'runs/held-2/checkpoints/checkpoint-*.pdc')"
cp -r runs/held-2 runs/held-2-alone
POLYDEM_CACHE="$WORK/cache-held-2" ranks 3 resume runs/held-2 --threads 1 --set deposition.allow_unsettled=true
expect_status 0 "resumed on 3 ranks"
same_outputs runs/held-1 runs/held-2 "held on 2 ranks, resumed on 3"
check "resumed on 3 ranks: run.log says so" grep -q "mpi_ranks 3, threads_per_rank 1" runs/held-2/run.log
POLYDEM_CACHE="$WORK/cache-held-2" polydem resume runs/held-2-alone --threads 2 --set deposition.allow_unsettled=true
expect_status 0 "held on 2 ranks, resumed by one process"
same_outputs runs/held-1 runs/held-2-alone "held on 2 ranks, resumed by one process of 2 threads"

finish
