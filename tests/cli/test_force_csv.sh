#!/usr/bin/env bash
# `analyze --force-csv` on load-cell files: a header with units is required, --columns
# picks two columns of a wider file, the delimiter comes from the header, a decimal comma
# is named, the peak is quoted in the file's units, and --help quotes the smoothing
# window and fit range the code uses. No simulation: a few seconds.
# Usage: test_force_csv.sh PATH/TO/polydem
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"

# The curves: a peak, then a slow drop and a line; dh in mm and force in kN with few
# digits, so that the peak quoted back in the file's units is exact.
python3 - <<'EOF_PY'
import math
rows = []
for i in range(501):
    dh_mm = i * 0.5
    x = dh_mm / 1000
    rows.append((i * 0.01, dh_mm, round(0.3 * x / 0.02 * math.exp(1 - x / 0.02) + 0.05 * x + 0.003, 4)))
with open("bare.csv", "w") as f:
    f.writelines("%g,%.4f\n" % (dh, force) for _, dh, force in rows)
with open("three.csv", "w") as f:
    f.write("time_s,dh_mm,force_kN\n")
    f.writelines("%g,%g,%.4f\n" % row for row in rows)
with open("semicolon.csv", "w") as f:
    f.write("dh_mm;force_kN\n")
    f.writelines("%g;%.4f\n" % (dh, force) for _, dh, force in rows)
with open("decimal_comma.csv", "w") as f:
    f.write("dh_mm;force_kN\n")
    f.writelines(("%g;%.4f\n" % (dh, force)).replace(".", ",") for _, dh, force in rows)
with open("curve_m.csv", "w") as f:
    f.write("dh_m,force_N\n")
    f.writelines("%g,%.4f\n" % (dh / 1000, force * 1000) for _, dh, force in rows)
peak = max(rows, key=lambda r: r[2])
with open("peak.txt", "w") as f:
    f.write("peak %g kN at dh = %g mm" % (peak[2], peak[1]))
EOF_PY
PEAK=$(cat peak.txt)
mkdir -p figs

# --- A header with units is required -----------------------------------------------
expect_user_error "a file without a header" "bare.csv:1: no header" "write a header" "dh_mm,force_kN" \
  "dh in m, cm, mm or um; force in N, kN or mN" -- analyze --force-csv bare.csv --out figs

# --- --columns -------------------------------------------------------------------------
expect_user_error "a three-column file without --columns" "three.csv:1: the header has 3 columns" \
  "(time_s, dh_mm, force_kN)" "--columns DH,FORCE" -- analyze --force-csv three.csv --out figs
polydem analyze --force-csv three.csv --columns dh_mm,force_kN --out figs
expect_status 0 "--columns dh_mm,force_kN on a three-column file"
expect_stderr "501 samples of dh_mm and force_kN; $PEAK;" "the peak is quoted in the file's units"
check "the JSON's smoothed peak is in metres" python3 - <<'EOF_PY'
import json, sys
peak = json.load(open("last.out"))["phases"]["smoothed_peak_dh_m"]
sys.exit(0 if 0.015 < peak < 0.025 else 1)
EOF_PY
expect_user_error "--columns with a name not in the header" "three.csv:1: --columns names 'dh'" \
  "its 3 columns: time_s, dh_mm, force_kN" -- analyze --force-csv three.csv --columns dh,force_kN --out figs
expect_user_error "--columns with one name" "--columns dh_mm: give the header names" -- \
  analyze --force-csv three.csv --columns dh_mm --out figs
expect_user_error "--columns on a time column" "'time_s' is in 's', a unit polydem does not know" -- \
  analyze --force-csv three.csv --columns time_s,force_kN --out figs
expect_user_error "--columns with a run directory" "--columns applies only with --force-csv" -- \
  analyze some_run --columns dh_mm,force_kN

# --- Delimiters and decimal commas --------------------------------------------------
polydem analyze --force-csv semicolon.csv --out figs
expect_status 0 "a semicolon file"
expect_stderr "$PEAK;" "a semicolon file gives the same peak"
expect_user_error "a decimal comma" "decimal_comma.csv:2: force_kN \"0,0030\" has a decimal comma" "write 0.0030" -- \
  analyze --force-csv decimal_comma.csv --out figs

# --- --help quotes the constants the code uses ----------------------------------------
# The window and fit range read from the help must be the ones the analysis reports.
polydem analyze --help
expect_status 0 "analyze --help"
cp last.out help.txt
polydem analyze --force-csv curve_m.csv --plate-width 0.2 --out figs
expect_status 0 "a curve in m and N with --plate-width 0.2"
check "--help's window and fit range are the analysis's" python3 - <<'EOF_PY'
import json, re, sys
help_text = " ".join(open("help.txt").read().split())
fit = re.search(r"fit range \[([\d.]+), ([\d.]+)\] m x w/([\d.]+)", help_text)
window = re.search(r"smoothing window \(([\d.]+) dh within \[w/([\d.]+), w/([\d.]+)\]\)", help_text)
if not fit or not window:
    sys.exit("--help gives no fit range or window: " + help_text)
report = json.load(open("last.out"))
phases, linear = report["phases"], report["linear_fit"]
w = 0.2
lo, hi, paper_w = map(float, fit.groups())
growth, narrowest, widest = map(float, window.groups())
want = {"dh_lo_m": (linear["dh_lo_m"], lo * w / paper_w), "dh_hi_m": (linear["dh_hi_m"], hi * w / paper_w),
        "smoothing_window_growth": (phases["smoothing_window_growth"], growth),
        "smoothing_window_m": (phases["smoothing_window_m"], w / narrowest),
        "smoothing_window_max_m": (phases["smoothing_window_max_m"], w / widest)}
bad = {k: v for k, v in want.items() if abs(v[0] - v[1]) > 1e-9 * abs(v[1])}
sys.exit("help and analysis differ (reported, from help): %s" % bad if bad else 0)
EOF_PY

echo "$TEST_NAME: $CHECKS checks, $FAILURES failed"
[[ $FAILURES -eq 0 ]]
