#!/usr/bin/env bash
# `polydem bench` on a small bed: the CSV header and its one row (counts, memory report,
# stage times with --profile), the LAMMPS data file of --write-lammps, the world state
# of --write-state, and bad combinations of options refused with status 2. Nothing is
# timed against a limit.
# Usage: test_bench.sh PATH/TO/polydem
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"

HEADER='grains,threads,steps,contacts_per_grain,wall_s,particle_steps_per_s,ns_per_particle_step,candidates_per_grain,list_builds,plate,peak_rss_bytes,baseline_rss_bytes,bytes_per_grain,kick_drift_ns,world_vertices_ns,list_check_ns,list_rebuild_ns,pair_forces_ns,gather_ns,kick_ns,mpi_ranks'
# A 40-grain base bed (deposited into this test's cache in a second or two), two copies.
SMALL=(--base-grains 40 --grains 80 --warmup 10 --threads 1)

# check_row FILE PYTHON_CONDITION DESCRIPTION: the CSV in FILE has the header and one
# row, and the condition holds on that row (a dict `r` of floats, empty fields as None).
check_row() {
  if python3 - "$1" "$2" <<'EOF'; then pass; else fail "$3"; fi
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 1, rows
r = {k: (float(v) if v != "" else None) for k, v in rows[0].items()}
assert eval("(" + sys.argv[2] + ")"), r
EOF
}

note "plain run"
polydem bench "${SMALL[@]}" --steps 20
expect_status 0 "polydem bench"
check "header" test "$(head -n 1 "$WORK/last.out")" = "$HEADER"
check_row "$WORK/last.out" 'r["steps"] == 20 and r["threads"] == 1 and r["plate"] == 1 and 0 < r["grains"] < 80' \
  "row counts (grains less the plate's room)"
check_row "$WORK/last.out" 'r["peak_rss_bytes"] >= r["baseline_rss_bytes"] > 0 and
  abs(r["bytes_per_grain"] - r["peak_rss_bytes"] / r["grains"]) <= 1' "memory report"
check_row "$WORK/last.out" 'r["particle_steps_per_s"] > 0 and
  abs(r["ns_per_particle_step"] * r["particle_steps_per_s"] - 1e9) < 1e6' "rate and ns per particle-step agree"
check_row "$WORK/last.out" 'all(r[k] is None for k in ("kick_drift_ns", "pair_forces_ns", "gather_ns"))' \
  "no stage times without --profile"

note "--profile, --no-plate, --write-lammps"
polydem bench "${SMALL[@]}" --steps 20 --profile --no-plate --write-lammps bed.data
expect_status 0 "polydem bench --profile --no-plate --write-lammps"
check_row "$WORK/last.out" 'r["plate"] == 0 and r["grains"] == 80' "without the plate every grain stays"
check_row "$WORK/last.out" 'all(r[k] is not None and r[k] >= 0 for k in
  ("kick_drift_ns", "world_vertices_ns", "list_check_ns", "list_rebuild_ns", "pair_forces_ns", "gather_ns", "kick_ns"))
  and r["pair_forces_ns"] > 0' "stage times with --profile"
check_row "$WORK/last.out" 'sum(r[k] for k in ("kick_drift_ns", "world_vertices_ns", "list_check_ns",
  "list_rebuild_ns", "pair_forces_ns", "gather_ns", "kick_ns")) <= r["ns_per_particle_step"] * 1.0001 + 0.01' \
  "the stages lie within the timed steps"
check "bed.data exists" test -s bed.data
check "bed.data: 80 atoms and 80 bodies" bash -c "grep -qx '80 atoms' bed.data && grep -qx '80 bodies' bed.data"
check "bed.data: one Bodies entry per atom" test "$(grep -cE '^[0-9]+ 1 [0-9]+$' bed.data)" -eq 80

note "--write-state"
polydem bench "${SMALL[@]}" --steps 20 --write-state bed.pdw
expect_status 0 "polydem bench --write-state"
check "bed.pdw is a world state" bash -c "head -c 8 bed.pdw | grep -q POLYDEMW"

note "--seconds"
polydem bench "${SMALL[@]}" --seconds 0.05
expect_status 0 "polydem bench --seconds"
check_row "$WORK/last.out" 'r["steps"] >= 10' "--seconds runs at least 10 steps"

note "--preset: the job a user runs, timed phase by phase"
# The tiny preset's bed is deposited first (this test's own cache), then its settle stage
# and 2000 steps of its pull, with everything the preset writes.
polydem bench --preset tiny --threads 1 --steps 2000 --profile
expect_status 0 "polydem bench --preset tiny"
check "header (--preset)" test "$(head -n 1 "$WORK/last.out")" = "$HEADER"
check_row "$WORK/last.out" 'r["steps"] == 2000 and r["threads"] == 1 and r["plate"] == 1 and r["grains"] > 100 and
  r["wall_s"] > 0 and r["pair_forces_ns"] > 0' "the pull's row, with the step's stages"
expect_stderr "where the time went" "the profile follows the run"
expect_stderr "pull: 2000 steps" "the pull's steps"
expect_stderr "deposit" "the missing bed was deposited first, as its own stage"
expect_stderr "body records and measurements" "the records' share"
expect_stderr "the whole pull" "the whole pull priced"
TEMPORARY=$(sed -n 's/.* in \(.*\) (removed at the end)$/\1/p' "$WORK/last.err")
check "the temporary run directory was named" test -n "$TEMPORARY"
check "and removed" test ! -e "$TEMPORARY"
polydem bench --preset tiny --threads 1 --steps 400 --out kept
expect_status 0 "polydem bench --preset tiny --out kept"
check "--out keeps the run directory" test -s kept/pullout.csv
check_row "$WORK/last.out" 'r["steps"] == 400 and r["kick_drift_ns"] is None' "no stage times without --profile"
polydem bench --preset nosuch
expect_status 2 "--preset of an unknown preset"
expect_stderr "unknown preset 'nosuch'" "--preset of an unknown preset"
polydem bench --preset tiny --grains 100
expect_status 2 "--preset with --grains"
polydem bench --out somewhere
expect_status 2 "--out without --preset"

note "bad combinations"
polydem bench "${SMALL[@]}" --write-lammps refused.data
expect_status 2 "--write-lammps without --no-plate"
expect_stderr "--write-lammps needs --no-plate" "--write-lammps without --no-plate"
check "nothing written for a refused --write-lammps" test ! -e refused.data
polydem bench "${SMALL[@]}" --steps 5 --seconds 1
expect_status 2 "--steps with --seconds"
polydem bench --base-grains 40 --grains 80 --threads 1 --seconds 1 --warmup 2
expect_status 2 "--seconds with too short a warm-up"
expect_stderr "--seconds needs --warmup" "--seconds with too short a warm-up"
polydem bench "${SMALL[@]}" --no-plate --write-lammps no/such/folder/bed.data
expect_status 2 "--write-lammps into a missing folder"

finish
