#!/usr/bin/env bash
# `mpirun -np N polydem sweep ... --ranks-per-run K` (run/sweep_groups.hpp): the ranks in
# N/K groups, each running its share of the points on its K ranks, with every point's
# tables and world states byte-identical to the one-process sweep's, and sweep.csv
# written once; a rerun finds every point finished, in the group it ran in, and a --part
# share is cut into the groups; a K that does not divide N, and bad input, refused once
# with nothing written.
# Usage: test_mpi_sweep.sh PATH/TO/polydem PATH/TO/mpirun
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"
MPIRUN=$2

# ranks R ARGS...: mpirun -np R polydem ARGS, output captured as polydem() does.
ranks() {
  local r=$1
  shift
  "$MPIRUN" --oversubscribe --allow-run-as-root -np "$r" "$POLYDEM" "$@" >"$WORK/last.out" 2>"$WORK/last.err"
  RC=$?
}

# same_point REFERENCE DIR WHAT: the tables and world states of REFERENCE, byte for byte.
same_point() {
  local reference=$1 dir=$2 what=$3 file relative
  for file in "$reference"/*.csv "$reference"/snapshots/state-*.pdw; do
    [[ -e $file ]] || continue
    relative=${file#"$reference"/}
    check "$what: $relative byte-identical to the one-process sweep's" cmp -s "$file" "$dir/$relative"
  done
  check "$what: finished" grep -qE '"finished": *true' "$dir/summary.json"
}

# The tiny job cut to ~4000 steps (20 + 40 grains, 1000 steps per deposition, unsettled
# and allowed, 200 of relaxation, 2000 of pull), a world state every 1000 steps, no
# report, at two values of mu.
SWEEP=(sweep --preset tiny
  --set deposition.grains_below=20
  --set deposition.grains_above=40
  --set deposition.max_settle_time=0.005
  --set deposition.allow_unsettled=true
  --set deposition.relax_time=0.001
  --set pull.duration=0.01
  --set pull.record_interval=0.001
  --set output.checkpoint_interval=0.005
  --set output.snapshot_interval=0.005
  --set output.report=false
  --set contact.mu=0.25,0.5 --threads 1)
POINTS=(mu=0.25 mu=0.5)

note "reference: the sweep in one process"
POLYDEM_CACHE="$WORK/cache-serial" polydem "${SWEEP[@]}" --out serial
expect_status 0 "one-process sweep"

for k in 1 2; do
  note "mpirun -np 2, --ranks-per-run $k"
  POLYDEM_CACHE="$WORK/cache-k$k" ranks 2 "${SWEEP[@]}" --ranks-per-run "$k" --out "np2-k$k"
  expect_status 0 "-np 2 --ranks-per-run $k"
  for point in "${POINTS[@]}"; do
    same_point "serial/$point" "np2-k$k/$point" "-np 2 --ranks-per-run $k, $point"
    check "-np 2 --ranks-per-run $k, $point: summary.json says mpi_ranks $k" \
      grep -qE "\"mpi_ranks\": *$k," "np2-k$k/$point/summary.json"
    check "-np 2 --ranks-per-run $k, $point: run.log says mpi_ranks $k" \
      grep -q "mpi_ranks $k, threads_per_rank 1" "np2-k$k/$point/run.log"
  done
  check "-np 2 --ranks-per-run $k: sweep.csv byte-identical to the one-process sweep's" \
    cmp -s serial/sweep.csv "np2-k$k/sweep.csv"
  check "-np 2 --ranks-per-run $k: sweep.md byte-identical to the one-process sweep's" \
    cmp -s serial/sweep.md "np2-k$k/sweep.md"
  check "-np 2 --ranks-per-run $k: the table written once" \
    test "$(grep -c '^sweep: 2 of 2 runs finished' last.out)" -eq 1
done

note "the same sweep again: every point is finished, each said by its group"
before=$(tree_digest np2-k1 | grep -v -e sweep.csv -e sweep.md -e figures/)
POLYDEM_CACHE="$WORK/cache-k1" ranks 2 "${SWEEP[@]}" --ranks-per-run 1 --out np2-k1
expect_status 0 "the rerun"
check "the rerun: mu=0.25 finished, in group 1" grep -q "mu=0.25 (group 1 of 2): finished already" last.out
check "the rerun: mu=0.5 finished, in group 2" grep -q "mu=0.5 (group 2 of 2): finished already" last.out
check "the rerun: the runs untouched" \
  test "$before" == "$(tree_digest np2-k1 | grep -v -e sweep.csv -e sweep.md -e figures/)"
POLYDEM_CACHE="$WORK/cache-k1" ranks 2 "${SWEEP[@]}" --part 2/2 --ranks-per-run 1 --out np2-k1
expect_status 0 "the rerun of share 2/2"
check "share 2/2: its one point in group 1" grep -q "mu=0.5 (share 2/2, group 1 of 2): finished already" last.out
check "share 2/2: group 2 holds none" grep -q "sweep: share 2/2, group 2 of 2 holds none of the 2 points" last.out
check "share 2/2: the runs untouched" \
  test "$before" == "$(tree_digest np2-k1 | grep -v -e sweep.csv -e sweep.md -e figures/)"

note "refused: groups that do not divide the ranks, none, bad input"
digest() { tree_digest "$WORK" | grep -v -e './last.out' -e './last.err'; }
before=$(digest)
ranks 2 "${SWEEP[@]}" --ranks-per-run 3 --out refused
expect_status 2 "--ranks-per-run 3 of 2 ranks"
expect_stderr "sweep --ranks-per-run 3: it does not divide the 2 ranks of mpirun" "--ranks-per-run 3 of 2 ranks"
check "--ranks-per-run 3 of 2 ranks: said once" test "$(grep -c 'does not divide' last.err)" -eq 1
ranks 2 "${SWEEP[@]}" --ranks-per-run 0 --out refused
expect_status 2 "--ranks-per-run 0"
expect_stderr "sweep --ranks-per-run 0: a run needs at least one rank" "--ranks-per-run 0"
ranks 2 "${SWEEP[@]}" --set contact.mu=0.25,-1 --ranks-per-run 1 --out refused
expect_status 2 "a bad point under groups"
check "a bad point under groups: said once" test "$(grep -c '^polydem: error: ' last.err)" -eq 1
polydem "${SWEEP[@]}" --ranks-per-run 2 --out refused
expect_status 2 "--ranks-per-run 2 without mpirun"
expect_stderr "this process is one rank; start the sweep with mpirun -np N" "--ranks-per-run 2 without mpirun"
check "the refusals wrote nothing" test "$before" == "$(digest)"

finish
