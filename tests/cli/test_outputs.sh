#!/usr/bin/env bash
# What the outputs mean: the rotation field is measured from the pull's start, the
# snapshots are on the pull's clock (with the pull's first and last states), every CSV
# has a header, `analyze DIR` titles, cleans and records what it does, and
# `analyze --force-csv` honours or refuses every option.
# Usage: test_outputs.sh PATH/TO/polydem
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"

# abs_max FILE COLUMN: the largest |value| of a CSV column (by header name).
abs_max() {
  python3 - "$1" "$2" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print(max(abs(float(r[sys.argv[2]])) for r in rows) if rows else "none")
EOF
}
# png_size FILE: "WIDTH HEIGHT" of a PNG (from its IHDR), nothing when it is not a PNG.
png_size() {
  python3 - "$1" <<'EOF'
import struct, sys
data = open(sys.argv[1], "rb").read(32)
if data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR":
    print(*struct.unpack(">II", data[16:24]))
EOF
}
# check_png DESCRIPTION FILE WIDTH [HEIGHT]: a non-empty PNG of that size.
check_png() {
  local size
  size=$(png_size "$2" 2>/dev/null)
  if [[ -n "${4:-}" ]]; then
    check "$1 ($2: ${size:-not a PNG})" test "$size" = "$3 $4"
  else
    check "$1 ($2: ${size:-not a PNG})" test "${size%% *}" = "$3"
  fi
}
# check_png_tall DESCRIPTION FILE WIDTH MIN_HEIGHT: a PNG of that width and at least that
# height (a legend below the axes adds rows, as many as its entries need at the font's widths).
check_png_tall() {
  local size
  size=$(png_size "$2" 2>/dev/null)
  check "$1 ($2: ${size:-not a PNG})" test -n "$size" -a "${size%% *}" = "$3" -a "${size##* }" -ge "$4"
}
# check_vector_beside DESCRIPTION FILE.png: FILE.pdf is a PDF and FILE.svg an SVG in pt.
check_vector_beside() {
  check "$1: ${2%.png}.pdf is a PDF" bash -c "head -c 5 '${2%.png}.pdf' | grep -q '%PDF-'"
  check "$1: ${2%.png}.svg is an SVG sized in pt" python3 -c "
import sys, xml.etree.ElementTree as E
r = E.parse(sys.argv[1]).getroot()
sys.exit(0 if r.tag.endswith('svg') and r.get('width', '').endswith('pt') and r.get('height', '').endswith('pt') else 1)" "${2%.png}.svg"
}
# less_than A B: A < B as numbers.
less_than() { python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < float(sys.argv[2]) else 1)" "$1" "$2"; }
# close A B [TOL]: |A - B| <= TOL * max(1, |B|).
close() { python3 -c "import sys; a, b, t = map(float, sys.argv[1:4]); sys.exit(0 if abs(a - b) <= t * max(1, abs(b)) else 1)" "$1" "$2" "${3:-1e-9}"; }

# The short job: 0.02 s of pull at 0.02 m/s, dh = 4e-4 m at the end. Step I at the
# second record (dh = 5e-5 m); step II at the last record, which is also the pull's
# final snapshot (the periodic snapshots, every 0.05 s, fall outside the pull's end).
D=runs/r
note "short tiny run with field steps at 1e-9 m and 3.99e-4 m"
polydem run "${SHORT[@]}" --set 'analysis.field_steps_dh=[1e-9, 3.99e-4]' --threads 1 --out $D
expect_status 0 "short run"

# --- 1. rotation since the pull started --------------------------------------------
# At step I the grains have turned for one record interval (2.5 ms): a small angle,
# while their absolute angles (placement angle, spin while falling) reach radians.
theta=$(abs_max $D/fields/step-I-grains.csv rotation_rad)
check "rotation at step I is small (max |theta| = $theta rad)" less_than "$theta" 0.5
check "fields/steps.csv lists the steps with the dh of their state" \
  grep -qx 'II,0.000399,0.0004,0.02' $D/fields/steps.csv
check "the VTK files carry the absolute angle besides the rotation" grep -q 'Name="angle"' \
  "$(ls $D/snapshots/grains-*.vtp | tail -1)"

# --- 2. time bases -----------------------------------------------------------------
T=$D/snapshots/times.csv
check "times.csv has a header" test "$(head -1 $T)" = "step,time_s,pull_time_s,dh_m"
pull_rows=$(awk -F, 'NR > 1 && $3 != ""' $T | wc -l)
check "times.csv: the pull's start and end have pull times ($pull_rows rows)" test "$pull_rows" -ge 2
check "times.csv: a snapshot at the pull's start, dh = 0" awk -F, 'NR > 1 && $3 == "0" && $4 == "0" {found = 1} END {exit !found}' $T
last_step=$(tail -1 $T | cut -d, -f1)
last_pull_time=$(tail -1 $T | cut -d, -f3)
last_dh=$(tail -1 $T | cut -d, -f4)
check "the final state has a snapshot (pull time $last_pull_time s)" close "$last_pull_time" 0.02
check "the final snapshot's dh is pullout.csv's last" close "$last_dh" "$(tail -1 $D/pullout.csv | cut -d, -f2)" 1e-6
check "the final snapshot's state file" test -s "$(printf '%s/snapshots/state-%012d.pdw' $D "$last_step")"
check "grains.pvd: timestep 0 at the pull's start" grep -q 'timestep="0" ' $D/snapshots/grains.pvd
check "grains.pvd: timestep 0.02 at the pull's end" grep -q 'timestep="0.02" ' $D/snapshots/grains.pvd
check "grains.pvd: deposition before the pull has negative times" grep -q 'timestep="-' $D/snapshots/grains.pvd
for csv in $(find $D -name '*.csv'); do
  check "$csv has a header row" bash -c "head -1 '$csv' | grep -q '[A-Za-z]'"
done

# --- 2b. the figures of the boxes and of the force curve ---------------------------
check "fields: the boxes' rose vectors at the pull's start" test -s $D/fields/step-0-box-forces.csv
check "fields: the boxes' rose vectors at step II" test -s $D/fields/step-II-box-forces.csv
for box in 1 2 3 c b; do
  # Steps 0, I and II of this run: one row of three panels, 3 x 164 pt wide and 164 pt + the
  # title's 16 pt high, at 300 dpi.
  check_png "rose of box $box: steps 0, I, II in one figure" $D/figures/rose_box_$box.png 2050 750
  check_vector_beside "rose of box $box" $D/figures/rose_box_$box.png
done
check "no single-step rose files any more" bash -c "! ls $D/figures/rose_box_*_step_* 2>/dev/null | grep -q ."
# One journal column (85 mm = 241 pt, 1004 px) for the line plots, two (174 mm = 493 pt,
# 2054 px) for the bed; heights in px of the axes' part, legends below add to them.
check_png_tall "direction evolution (phi, e, long axis)" $D/figures/direction_evolution.png 1004 1750
check_png "box locations on the bed" $D/figures/box_locations.png 2054
check_png_tall "force curve" $D/figures/force_displacement.png 1004 708
check_png_tall "down-flow" $D/figures/downflow.png 1004 708
check_png "steps I and II side by side" $D/figures/fields_steps.png 2054
for figure in direction_evolution box_locations force_displacement downflow velocity_step_II fields_steps; do
  check_vector_beside "$figure" $D/figures/$figure.png
done

# --- 3. analyze DIR ----------------------------------------------------------------
mkdir -p $D/reanalysis/fields $D/reanalysis/figures
touch $D/reanalysis/fields/step-IX-grains.csv $D/reanalysis/figures/rotation_step_IX.png \
  $D/reanalysis/fields/step-IX-box-forces.csv $D/reanalysis/figures/rose_box_q.png \
  $D/reanalysis/figures/rotation_step_IX.svg $D/reanalysis/figures/rose_box_q.pdf
echo mine > $D/reanalysis/fields/notes.txt
polydem analyze $D --set analysis.smoothing_window_fraction=0.25
expect_status 0 "analyze"
R=$D/reanalysis
check "analyze removed the step files of an earlier analysis" test ! -e $R/fields/step-IX-grains.csv -a ! -e $R/figures/rotation_step_IX.png \
  -a ! -e $R/fields/step-IX-box-forces.csv -a ! -e $R/figures/rose_box_q.png
check "analyze removed the PDF and SVG of an earlier analysis' step figures" \
  test ! -e $R/figures/rotation_step_IX.svg -a ! -e $R/figures/rose_box_q.pdf
check "analyze left a file of the user's alone" grep -qx mine $R/fields/notes.txt
for box in 1 2 3 c b; do
  check_png "analyze: rose of box $box" $D/figures/rose_box_$box.png 2050 750
  check_png "re-analysis: rose of box $box" $R/figures/rose_box_$box.png 2050 750
done
check_png_tall "analyze: direction evolution" $D/figures/direction_evolution.png 1004 1750
check_png "re-analysis: box locations from the pull's first snapshot" $R/figures/box_locations.png 2054
check "re-analysis: the boxes' rose vectors at the pull's start" test -s $R/fields/step-0-box-forces.csv
check "analyze wrote step II" test -s $R/fields/step-II-grains.csv -a -s $R/figures/rotation_step_II.png
# Step II of the re-analysis is the final snapshot: the state of the last record.
check "re-analysis and run measure the same rotation field at the same state" \
  cmp -s $R/fields/step-II-grains.csv $D/fields/step-II-grains.csv
re_dh=$(awk -F, '$1 == "II" {print $3}' $R/fields/steps.csv)
check "re-analysis titles step II with its state's dh ($re_dh m), not the nominal" close "$re_dh" "$last_dh" 1e-9
check "analyze --set is recorded in run.toml" grep -qE '^smoothing_window_fraction = 0\.25' $D/run.toml
check "analyze --set is recorded in run.log" grep -qF 'polydem analyze --set analysis.smoothing_window_fraction=0.25' $D/run.log
check "re-analysis alpha.csv: the pull's start at time 0" test "$(sed -n 2p $R/alpha.csv | cut -d, -f1,2)" = "0,0"
expect_user_error "analyze DIR --plate-width" "--plate-width applies only with --force-csv" -- analyze $D --plate-width 0.1
expect_user_error "analyze DIR --fit-range" "--fit-range applies only with --force-csv" -- analyze $D --fit-range 0:1

# --- 4. analyze --force-csv --------------------------------------------------------
python3 - <<'EOF'
import math
for name, scale in (("curve_m.csv", 1.0), ("curve_mm.csv", 1000.0)):
    with open(name, "w") as f:
        f.write("dh_m,force_N\n" if scale == 1.0 else "dh_mm,force_N\n")
        for i in range(400):
            x = i * 0.25 / 399
            f.write("%.9g,%.9g\n" % (x * scale, 300 * x * math.exp(-x / 0.02) + 50 * x + 3))
EOF
mkdir -p fig_m fig_mm
polydem analyze --force-csv curve_m.csv --out fig_m
expect_status 0 "analyze --force-csv (m)"
cp $WORK/last.out fit_m.json
polydem analyze --force-csv curve_mm.csv --out fig_mm
expect_status 0 "analyze --force-csv (mm)"
cp $WORK/last.out fit_mm.json
check "a dh_mm file gives the fit of the dh_m file" python3 - <<'EOF'
import json, sys
a, b = (json.load(open(n))["linear_fit"] for n in ("fit_m.json", "fit_mm.json"))
ok = a["points"] == b["points"] == 192 and all(abs(a[k] - b[k]) <= 1e-7 * abs(a[k]) for k in ("slope_N_per_m", "intercept_N"))
sys.exit(0 if ok else 1)
EOF
check "force_displacement.png drawn" bash -c "head -c 8 fig_mm/force_displacement.png | od -An -tx1 | grep -q '89 50 4e 47'"
polydem analyze --force-csv curve_m.csv --out fig_m --set analysis.smoothing_window_fraction=0.3
check "--set analysis.smoothing_window_fraction is honoured" grep -q '"smoothing_window_m": 0.075' $WORK/last.out
polydem analyze --force-csv curve_m.csv --out fig_m --fit-range 0.1:0.15
check "--fit-range is honoured" grep -q '"dh_lo_m": 0.1,' $WORK/last.out
polydem analyze --force-csv curve_m.csv --out fig_m --fit-range 0.24:0.25
expect_status 0 "a fit on few points"
expect_stderr "rests on 16 samples (fewer than 20)" "a fit on few points warns"
sed '1s/.*/dh_in,force_N/' curve_m.csv > curve_in.csv
expect_user_error "unknown dh unit" "dh_in" "a unit polydem does not know" -- analyze --force-csv curve_in.csv --out fig_m
expect_user_error "--fit-range LO >= HI" "--fit-range 0.2:0.1" "LO must be smaller than HI" -- \
  analyze --force-csv curve_m.csv --out fig_m --fit-range 0.2:0.1
expect_user_error "--fit-range not numbers" "--fit-range 0.1:x" "not a number" -- \
  analyze --force-csv curve_m.csv --out fig_m --fit-range 0.1:x
expect_user_error "--fit-range without a colon" "give LO:HI in metres" -- analyze --force-csv curve_m.csv --fit-range 0.1
expect_user_error "--fit-range with --plate-width" "either --fit-range or --plate-width" -- \
  analyze --force-csv curve_m.csv --fit-range 0.1:0.2 --plate-width 0.2
expect_user_error "--force-csv --set of a physics key" "--set contact.mu=0.2" "only analysis.smoothing_window_fraction" -- \
  analyze --force-csv curve_m.csv --set contact.mu=0.2
expect_user_error "--force-csv --set of a field key" "only analysis.smoothing_window_fraction" -- \
  analyze --force-csv curve_m.csv --set 'analysis.field_steps_dh=[0.1]'
expect_user_error "--force-csv --set out of range" "smoothing_window_fraction" -- \
  analyze --force-csv curve_m.csv --set analysis.smoothing_window_fraction=2

echo "$TEST_NAME: $CHECKS checks, $FAILURES failed"
[[ $FAILURES -eq 0 ]]
