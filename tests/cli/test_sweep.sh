#!/usr/bin/env bash
# polydem sweep: one run directory per point sharing the deposited bed, one table; a
# sweep killed (SIGKILL) mid-way and run again ends with the same sweep.csv as one never
# stopped; --part 1/2 and 2/2 together make the whole; bad input is refused with nothing
# written. polydem compare --label.
# Usage: test_sweep.sh PATH/TO/polydem
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"

# The short tiny job (cli_common.sh) at two values of mu.
SWEEP=(sweep "${SHORT[@]}" --set contact.mu=0.25,0.5 --threads 1)

# --- the whole sweep ------------------------------------------------------------------
note "sweep over contact.mu = 0.25, 0.5"
POLYDEM_CACHE="$WORK/cache-whole" polydem "${SWEEP[@]}" --out whole
expect_status 0 "sweep"
check "a run directory per point" test -d whole/mu=0.25 -a -d whole/mu=0.5
for point in mu=0.25 mu=0.5; do
  check "$point finished" grep -qE '"finished": *true' "whole/$point/summary.json"
done
check "mu=0.25's run.toml has its mu" grep -qE '^mu = 0.25( |$)' whole/mu=0.25/run.toml
check "mu=0.5's run.toml has its mu" grep -qE '^mu = 0.5( |$)' whole/mu=0.5/run.toml
check "the first run deposited and cached the bed" grep -q "deposited bed cached as" whole/mu=0.25/run.log
check "the second run took the bed from the cache" grep -q "deposited bed loaded from the cache" whole/mu=0.5/run.log
check "the second run deposited nothing" bash -c '! grep -q "deposited bed cached as" whole/mu=0.5/run.log'
check "one bed in the cache" test "$(find cache-whole -name 'pullout-bed-*.pdc' | wc -l)" -eq 1
check "sweep.csv: header and two rows" test "$(csv_rows whole/sweep.csv)" -eq 2
header=$(head -1 whole/sweep.csv)
for column in point contact.mu status peak_force_N peak_dh_m dh_1_to_2_m dh_2_to_3_m fit_slope_N_per_m \
  fit_slope_error_N_per_m fit_intercept_N fit_intercept_error_N alpha_stable_deg; do
  check "sweep.csv has column $column" grep -qE "(^|,)$column(,|$)" <<<"$header"
done
check "sweep.csv rows are the two points, finished" \
  test "$(tail -n +2 whole/sweep.csv | cut -d, -f1-3 | tr '\n' ' ')" == "mu=0.25,0.25,finished mu=0.5,0.5,finished "
peak=$(grep -oE '"peak_force_N": [^,]*' whole/mu=0.5/summary.json | cut -d' ' -f2)
check "sweep.csv's peak of mu=0.5 is its summary.json's ($peak)" \
  test "$(grep '^mu=0.5,' whole/sweep.csv | cut -d, -f4)" == "$peak"
check "sweep.md has the runs and the spread across them" \
  bash -c 'grep -q "| mu=0.25 | 0.25 | finished |" whole/sweep.md && grep -q "## Across the runs" whole/sweep.md && grep -q "+-" whole/sweep.md'
for figure in force_displacement alpha d_force coordination_box_1 coordination_box_c; do
  check "figures/$figure.png" test -s "whole/figures/$figure.png"
  check "figures/$figure.pdf and .svg" test -s "whole/figures/$figure.pdf" -a -s "whole/figures/$figure.svg"
done

note "the same sweep again: every point is finished, nothing is run"
before=$(tree_digest whole | grep -v -e sweep.csv -e sweep.md -e figures/)
POLYDEM_CACHE="$WORK/cache-whole" polydem "${SWEEP[@]}" --out whole
expect_status 0 "sweep again"
check "the second sweep says the points are finished" grep -q "mu=0.5: finished already" last.out
check "the runs are untouched" test "$before" == "$(tree_digest whole | grep -v -e sweep.csv -e sweep.md -e figures/)"

# --- killed mid-way, run again ------------------------------------------------------
# A longer pull, to kill the second point in its pull (it starts from the first's bed
# at step ~22000; 40000 steps of pull).
LONG=(sweep "${SHORT[@]}" --set pull.duration=0.2 --set contact.mu=0.25,0.5 --threads 1)
note "reference: the longer sweep, never stopped"
POLYDEM_CACHE="$WORK/cache-long-ref" polydem "${LONG[@]}" --out long-ref
expect_status 0 "reference sweep"
note "the same sweep killed with SIGKILL in its second point, then run again"
POLYDEM_CACHE="$WORK/cache-long" start long "${LONG[@]}" --out long
if stop_when long/mu=0.5 "$PID" 30000 0.01 KILL; then
  check "killed by SIGKILL (status $STOP_RC)" test "$STOP_RC" -eq 137
  check "no sweep.csv after the kill" test ! -e long/sweep.csv
  POLYDEM_CACHE="$WORK/cache-long" polydem "${LONG[@]}" --out long
  expect_status 0 "sweep run again"
  check "the finished point is skipped" grep -q "mu=0.25: finished already" last.out
  check "the killed point is resumed" grep -q "mu=0.5: resuming" last.out
  check "... from its checkpoint, as polydem resume does" grep -q "polydem resume from checkpoint-" long/mu=0.5/run.log
  check "sweep.csv is byte-identical to the uninterrupted sweep's" cmp long-ref/sweep.csv long/sweep.csv
  check "the resumed point's pullout.csv is the uninterrupted one's" cmp long-ref/mu=0.5/pullout.csv long/mu=0.5/pullout.csv
else
  fail "the sweep ended (status $STOP_RC) before SIGKILL (checkpoint of step 30000 of mu=0.5)"
fi

note "the same sweep stopped with SIGTERM in its first point, then run again"
POLYDEM_CACHE="$WORK/cache-term" start term "${LONG[@]}" --out term
if stop_when term/mu=0.25 "$PID" 30000 0.01 TERM; then
  check "SIGTERM stops the sweep with status 143 (got $STOP_RC)" test "$STOP_RC" -eq 143
  check "the stopped sweep's table: first point stopped, second pending" \
    test "$(tail -n +2 term/sweep.csv | cut -d, -f1,3 | tr '\n' ' ')" == "mu=0.25,stopped mu=0.5,pending "
  check "the message says how to go on" grep -q "run the same command again" term.stderr
  POLYDEM_CACHE="$WORK/cache-term" polydem "${LONG[@]}" --out term
  expect_status 0 "sweep run again after SIGTERM"
  check "sweep.csv after SIGTERM and a second sweep is the uninterrupted one's" cmp long-ref/sweep.csv term/sweep.csv
else
  fail "the sweep ended (status $STOP_RC) before SIGTERM (checkpoint of step 30000 of mu=0.25)"
fi

# --- --part K/N -------------------------------------------------------------------
note "--part 1/2 and --part 2/2 into one folder"
POLYDEM_CACHE="$WORK/cache-parts" polydem "${SWEEP[@]}" --out parts --part 1/2
expect_status 0 "part 1/2"
check "part 1/2 ran the first point only" test -d parts/mu=0.25 -a ! -e parts/mu=0.5
check "part 1/2's table has the other point pending" grep -q '^mu=0.5,0.5,pending' parts/sweep.csv
POLYDEM_CACHE="$WORK/cache-parts" polydem "${SWEEP[@]}" --out parts --part 2/2
expect_status 0 "part 2/2"
check "the parts made the same run directories as the whole" \
  test "$(cd parts && ls -d mu=*)" == "$(cd whole && ls -d mu=*)"
for point in mu=0.25 mu=0.5; do
  check "$point: pullout.csv as in the whole sweep" cmp "whole/$point/pullout.csv" "parts/$point/pullout.csv"
  check "$point: run.toml as in the whole sweep" cmp "whole/$point/run.toml" "parts/$point/run.toml"
done
check "the last part's sweep.csv is the whole sweep's" cmp whole/sweep.csv parts/sweep.csv
POLYDEM_CACHE="$WORK/cache-parts" polydem "${SWEEP[@]}" --out parts-wide --part 3/3
expect_status 0 "a share with no point"
check "a share with no point says so" grep -q "holds none of the 2 points" last.out

# --- a grid with seeds ----------------------------------------------------------------
note "--seeds: a grid mu x seed, named mu=..._seed=..."
POLYDEM_CACHE="$WORK/cache-seeds" polydem sweep "${SHORT[@]}" --set contact.mu=0.25,0.5 --seeds 1,2 --threads 1 \
  --out seeds --part 1/2
expect_status 0 "sweep with seeds, first share"
check "share 1/2 of 4 points: the first and third" \
  test "$(cd seeds && ls -d mu=* | tr '\n' ' ')" == "mu=0.25_seed=1 mu=0.5_seed=1 "
check "the seed axis sets run.seed" grep -qE '^seed = 1( |$)' seeds/mu=0.5_seed=1/run.toml
check "sweep.csv has four rows, two pending" test "$(grep -c ',pending,' seeds/sweep.csv)" -eq 2

# --- bad input: exit 2, a message naming the option and why, nothing written ----------
note "bad input"
expect_user_error "unknown key" "--set" "unknown key 'contact.muu'" "did you mean 'contact.mu'" -- \
  sweep --preset tiny --set contact.muu=0.1,0.2 --out bad
expect_user_error "empty list" "--set" "empty list" -- sweep --preset tiny --set contact.mu= --out bad
expect_user_error "empty value in a list" "--set" "value 2 of the list is empty" -- \
  sweep --preset tiny --set contact.mu=0.1,,0.2 --out bad
expect_user_error "a value twice" "--set" "given twice" -- sweep --preset tiny --set contact.mu=0.1,0.1 --out bad
expect_user_error "a value out of range" "sweep point mu=-1" "contact.mu" -- \
  sweep --preset tiny --set contact.mu=0.1,-1 --out bad
expect_user_error "empty --seeds" "--seeds" "empty list" -- sweep --preset tiny --set contact.mu=0.1,0.2 --seeds "" --out bad
expect_user_error "--seeds and --set run.seed" "run.seed" "given twice" -- \
  sweep --preset tiny --set run.seed=1,2 --seeds 3,4 --out bad
expect_user_error "nothing to sweep" "nothing to sweep" -- sweep --preset tiny --set contact.mu=0.1 --out bad
for part in 0/2 3/2 1/0 a/b 1 1/2/3 -1/2; do
  expect_user_error "--part $part" "--part $part" -- sweep --preset tiny --set contact.mu=0.1,0.2 --out bad --part "$part"
done
expect_user_error "unknown preset" "unknown preset" -- sweep --preset nosuch --set contact.mu=0.1,0.2 --out bad
expect_user_error "no --out" "--out" -- sweep --preset tiny --set contact.mu=0.1,0.2
# A point folder that holds a run of other settings is refused before anything runs.
expect_user_error "a point folder with another run" "whole/mu=0.25" "holds a run with other settings" \
  "plate.velocity" -- sweep "${SHORT[@]}" --set plate.velocity=0.03 --set contact.mu=0.25,0.5 --out whole

# --- compare --label ------------------------------------------------------------------
note "compare --label"
polydem compare whole/mu=0.25 whole/mu=0.5 --label contact.mu --out compared
expect_status 0 "compare --label contact.mu"
check "compare labels the runs by contact.mu" grep -q "contact.mu = 0.25" last.out
for figure in force_displacement alpha d_force coordination_box_1 coordination_box_c; do
  check "compare wrote $figure.png" test -s "compared/$figure.png"
  check "compare wrote $figure.pdf and $figure.svg" test -s "compared/$figure.pdf" -a -s "compared/$figure.svg"
done
expect_user_error "compare --label of an unknown key" "--label" "unknown key 'contact.muu'" -- \
  compare whole/mu=0.25 whole/mu=0.5 --label contact.muu --out compared-bad

finish
