#!/usr/bin/env bash
# Deposition must settle before the pull: a bed that does not meet the settle criterion
# within deposition.max_settle_time stops the run before the pull (status 1, checkpoint
# kept, the ways to go on named), unless deposition.allow_unsettled is set; `resume --set`
# of either key goes on. Every run's summary.json and run.log report the bed (height,
# depth, height fraction, packing, whether it settled), also for a bed from the cache.
# Usage: test_settling.sh PATH/TO/polydem
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"

# 20 + 40 grains: a stage needs most of a second to come to rest, 0.05 s is too short.
QUICK=(--preset tiny --threads 1
  --set pull.duration=0.02
  --set deposition.grains_below=20
  --set deposition.grains_above=40
  --set output.checkpoint_interval=0.005)

# summary_has DIR PYTHON_CONDITION DESCRIPTION: the condition holds on summary.json (`s`).
summary_has() {
  if python3 - "$1/summary.json" "$2" <<'PY'; then pass; else fail "$3"; fi
import json, sys
s = json.load(open(sys.argv[1]))
assert eval("(" + sys.argv[2] + ")"), s
PY
}

note "a stage that does not settle stops the run before the pull"
polydem run "${QUICK[@]}" --set deposition.max_settle_time=0.05 --out runs/short
expect_status 1 "unsettled deposition"
expect_stderr "stopped before the pull: deposition did not settle" "message"
expect_stderr "first stage" "the message names the stage"
expect_stderr "--set deposition.max_settle_time=" "the message gives the longer settling"
expect_stderr "--set deposition.allow_unsettled=true" "the message gives the way to pull anyway"
check "no record of a pull" test "$(csv_rows runs/short/pullout.csv)" -eq 0
check "a checkpoint is kept" test -n "$(ls runs/short/checkpoints/)"
check "run.log says why" grep -q "stopped before the pull: deposition did not settle" runs/short/run.log
summary_has runs/short 's["finished"] is False and s["records"] == 0' "summary.json: not finished"

note "resume --set deposition.allow_unsettled=true pulls the bed as it is"
cp -r runs/short runs/allowed
polydem resume runs/allowed --set deposition.allow_unsettled=true
expect_status 0 "resume with unsettled beds allowed"
expect_stderr "NOT settled" "the log says the bed did not settle"
check "run.toml records the change" grep -q "^allow_unsettled = true" runs/allowed/run.toml
summary_has runs/allowed 's["finished"] is True and s["bed_settled"] is False and s["records"] > 0' \
  "summary.json: finished, bed not settled"

note "resume --set deposition.max_settle_time settles longer: the same run as that limit from the start"
cp -r runs/short runs/longer
polydem resume runs/longer --set deposition.max_settle_time=1.5
expect_status 0 "resume with a longer settling"
POLYDEM_CACHE="$WORK/cache-straight" polydem run "${QUICK[@]}" --set deposition.max_settle_time=1.5 --out runs/straight
expect_status 0 "run with that limit from the start"
check "same pullout.csv" cmp runs/longer/pullout.csv runs/straight/pullout.csv
summary_has runs/straight 's["bed_settled"] is True and s["settle_energy_ratio"][0] < 1e-4 and
  s["settle_energy_ratio"][1] < 1e-4' "summary.json: settled, both stages below the criterion"
summary_has runs/straight '0.7 < s["packing_fraction"] < 0.9 and 0 < s["plate_height_fraction"] < 1 and
  abs(s["plate_depth_m"] - s["bed_height_m"] * (1 - s["plate_height_fraction"])) < 1e-9 and
  s["bed_grains"] == s["grains"]' "summary.json: the bed's geometry"
check "run.log reports the bed" grep -q "packing fraction" runs/straight/run.log

note "a bed from the cache reports the same bed"
polydem run "${QUICK[@]}" --set deposition.max_settle_time=1.5 --set contact.mu=0.2 --out runs/cached
expect_status 0 "run from the cached bed"
check "the bed came from the cache" grep -q "deposited bed loaded from the cache" runs/cached/run.log
check "run.log reports the cached bed" grep -q "deposit (cached bed):.*settled" runs/cached/run.log
if python3 - runs/straight/summary.json runs/cached/summary.json <<'PY'; then pass; else fail "same bed keys"; fi
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for k in ("bed_height_m", "plate_depth_m", "plate_height_fraction", "packing_fraction", "bed_grains", "bed_settled"):
    assert a[k] == b[k], (k, a[k], b[k])
PY

note "a cached bed that did not settle is not pulled unless allowed"
polydem run "${QUICK[@]}" --set deposition.max_settle_time=0.05 --set deposition.allow_unsettled=true \
  --out runs/unsettled-first
expect_status 0 "unsettled bed deposited and cached"
polydem run "${QUICK[@]}" --set deposition.max_settle_time=0.05 --out runs/unsettled-cached
expect_status 1 "the cached unsettled bed stops the run"
expect_stderr "the deposited bed did not settle" "message for the cached bed"

note "bad values"
expect_user_error "allow_unsettled must be a boolean" "deposition.allow_unsettled" "true or false" -- \
  run --preset tiny --set deposition.allow_unsettled=1 --out runs/bad
expect_user_error "unknown grain shape" "grains.shape" "ellipse" -- \
  run --preset tiny --set grains.shape=circle --out runs/bad
expect_user_error "resume cannot change the grains" "grains.shape" "cannot change on resume" -- \
  resume runs/short --set grains.shape=random-angles

finish
