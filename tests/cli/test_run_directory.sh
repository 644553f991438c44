#!/usr/bin/env bash
# A short tiny run produces the run directory of docs/outputs.md, and its run.toml
# reproduces the run exactly. Usage: test_run_directory.sh PATH/TO/polydem
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"

# --- polydem presets --------------------------------------------------------------
polydem presets
expect_status 0 "polydem presets"
for name in tiny default paper; do
  check "polydem presets lists $name" grep -qE "^$name( |$)" "$WORK/last.out"
done

# --- a short run ------------------------------------------------------------------
note "short tiny run into runs/first"
polydem run "${SHORT[@]}" --threads 1 --out runs/first
expect_status 0 "short tiny run"
D=runs/first
for file in run.toml pullout.csv summary.json run.log; do
  check "$D/$file exists and is not empty" test -s "$D/$file"
done
check "$D/checkpoints holds a checkpoint" test -n "$(compgen -G "$D/checkpoints/checkpoint-*.pdc")"
check "$D/snapshots is not empty" test -n "$(ls -A "$D/snapshots" 2>/dev/null)"
check "no temporary files left" test -z "$(find "$D" -name '*.tmp')"
check "$D/snapshots has ParaView indexes" test -s "$D/snapshots/grains.pvd" -a -s "$D/snapshots/contacts.pvd"
check "$D/boxes.csv has a header and five rows per record" \
  test "$(($(wc -l < "$D/boxes.csv") - 1))" -eq "$((5 * ($(wc -l < "$D/pullout.csv") - 1)))"
for figure in force_displacement alpha d_force coordination mu_eff downflow porosity_step_I velocity_step_I rotation_step_I \
  rose_box_c direction_evolution box_locations fields_steps; do
  check "$D/figures/$figure.png is a PNG" bash -c "head -c 8 '$D/figures/$figure.png' | od -An -tx1 | grep -q '89 50 4e 47'"
  check "$D/figures/$figure.pdf is a PDF" bash -c "head -c 5 '$D/figures/$figure.pdf' | grep -q '%PDF-'"
  check "$D/figures/$figure.svg is an SVG" grep -q '<svg' "$D/figures/$figure.svg"
done
for kind in porosity grains chains box-forces; do
  check "$D/fields/step-I-$kind.csv exists (dh passed step I)" test -s "$D/fields/step-I-$kind.csv"
done

# pullout.csv: the header, then rows of as many fields, increasing time and dh.
check "pullout.csv header starts with the contract's columns" \
  test "$(head -1 "$D/pullout.csv" | cut -c1-${#PULLOUT_HEADER})" == "$PULLOUT_HEADER"
check "pullout.csv header is the contract's, whole" test "$(head -1 "$D/pullout.csv")" == "$PULLOUT_HEADER"
check "pullout.csv alpha and wall cells are numbers or empty" \
  awk -F, 'NR > 1 { for (i = 7; i <= NF; ++i) if ($i != "" && $i !~ /^-?[0-9.]+(e[-+]?[0-9]+)?$/) exit 1 }' "$D/pullout.csv"
rows=$(csv_rows "$D/pullout.csv")
check "pullout.csv has at least 2 rows (has $rows)" test "$rows" -ge 2
# 0.02 s of pull recorded every 0.0025 s, both ends included.
check "pullout.csv has the 9 rows of 0.02 s every 0.0025 s (has $rows)" test "$rows" -eq 9
check "pullout.csv rows have the header's field count" \
  awk -F, 'NR == 1 { n = NF } NR > 1 && NF != n { exit 1 }' "$D/pullout.csv"
check "pullout.csv time and dh start at 0 and increase" \
  awk -F, 'NR == 2 && ($1 != 0 || $2 != 0) { exit 1 }
           NR > 2 && !($1 > t && $2 > h) { exit 1 }
           NR > 1 { t = $1; h = $2 }' "$D/pullout.csv"
check "pullout.csv ends after 0.02 s of pull" \
  awk -F, 'END { if ($1 < 0.0199 || $1 > 0.0201) exit 1 }' "$D/pullout.csv"
check "pullout.csv values are numbers" \
  awk -F, 'NR > 1 { for (i = 1; i <= 6; ++i) if ($i !~ /^-?[0-9.]+(e[-+]?[0-9]+)?$/) exit 1 }' "$D/pullout.csv"

# summary.json
for key in peak_force_N peak_dh_m grains steps wall_seconds particle_steps_per_second; do
  check "summary.json has \"$key\"" grep -qE "\"$key\": *[-0-9.eE+]+" "$D/summary.json"
done
check "summary.json says finished" grep -qE '"finished": *true' "$D/summary.json"
check "summary.json counts the csv rows" grep -qE "\"records\": *$rows[,}]?" "$D/summary.json"
if command -v python3 >/dev/null; then
  check "summary.json is valid JSON with sensible values" python3 - "$D/summary.json" "$D/pullout.csv" <<'EOF'
import csv, json, sys
s = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
peak = max(rows, key=lambda r: float(r["force_y_N"]))
assert 0 < s["grains"] <= 60, s
assert s["steps"] > 0 and s["wall_seconds"] > 0 and s["particle_steps_per_second"] > 0, s
assert abs(s["peak_force_N"] - float(peak["force_y_N"])) <= 1e-6 * abs(float(peak["force_y_N"])) + 1e-9, s
assert abs(s["peak_dh_m"] - float(peak["dh_m"])) <= 1e-9, s
fit = s["force_curve"]["linear_fit"]
assert fit["fit_error_method"].startswith("newey-west bartlett") or fit["fit_error_method"] == "none", fit
for key in ("slope_error_ols_N_per_m", "intercept_error_ols_N", "residual_lag1_autocorrelation", "effective_samples"):
    assert key in fit, (key, fit)
# The stable cone angle: over dh >= 0.05 m scaled by plate width / 0.4 m; null when no
# record there has a finite alpha, else the mean of those records' alpha.
def num(x):
    return float(x) if x != "" else float("nan")
for key in ("alpha_stable_deg", "alpha_stable_std_deg", "alpha_stable_sem_deg", "alpha_edge_stable_deg",
            "alpha_plate_stable_deg", "alpha_stable_from_dh_m"):
    assert key in s, (key, s)
# The side walls are only ever pushed outward (contacts push; their normals are
# horizontal), and their change is measured from the first record.
for r in rows:
    for side in ("left", "right"):
        assert num(r[f"wall_{side}_fx_N"]) >= 0.0, r
        change = num(r[f"wall_{side}_fx_N"]) - num(rows[0][f"wall_{side}_fx_N"])
        assert abs(num(r[f"wall_{side}_dfx_N"]) - change) <= 1e-6 * (1 + abs(change)), r
assert num(rows[0]["wall_left_dfx_N"]) == 0.0 and num(rows[0]["wall_right_dfx_N"]) == 0.0, rows[0]
# The mean of the two sides is alpha wherever both sides have a line.
for r in rows:
    if r["alpha_deg"] != "":
        assert abs(num(r["alpha_deg"]) - 0.5 * (num(r["alpha_left_deg"]) + num(r["alpha_right_deg"]))) <= 1e-4 * (
            1 + abs(num(r["alpha_deg"]))), r
for column, key in (("alpha_deg", "alpha_stable_deg"), ("alpha_edge_deg", "alpha_edge_stable_deg"),
                    ("alpha_plate_deg", "alpha_plate_stable_deg")):
    stable = [num(r[column]) for r in rows if float(r["dh_m"]) >= s["alpha_stable_from_dh_m"]]
    stable = [a for a in stable if a == a]
    if stable:
        # pullout.csv holds 6 significant digits
        assert abs(s[key] - sum(stable) / len(stable)) <= 1e-5 * (1 + max(map(abs, stable))), (key, s[key], stable)
    else:
        assert s[key] is None, (key, s[key])
EOF
  # boxes.csv: a grain count in every row, no always-zero mean force columns, an
  # undefined elongation as an empty cell; one run.log warning per box that held fewer
  # than 20 grains, with its smallest and largest count.
  check "boxes.csv has grain counts, empty undefined elongations, few-grain warnings in run.log" \
    python3 - "$D/boxes.csv" "$D/run.log" <<'EOF'
import csv, re, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert rows, "no rows"
header = list(rows[0].keys())
assert header == ["time_s", "dh_m", "box", "grains", "grains_counted", "coordination_number", "porosity",
                  "contacts", "phi_deg", "elongation", "major_axis_N", "mu_eff", "downflow_m_s"], header
grains = {}
for r in rows:
    grains.setdefault(r["box"], []).append(int(r["grains"]))
    assert r["elongation"] == "" or float(r["elongation"]) >= 1.0, r
    # Coulomb caps |F_T| at mu F_N: mu_eff in [0, 1] (empty without a loaded contact);
    # the down-flow is a sum of speeds, never negative, and 0 in an empty box.
    assert r["mu_eff"] == "" or 0.0 <= float(r["mu_eff"]) <= 1.0 + 1e-9, r
    assert float(r["downflow_m_s"]) >= 0.0, r
    assert int(r["grains"]) > 0 or float(r["downflow_m_s"]) == 0.0, r
log = open(sys.argv[2]).read().splitlines()
warnings = [l for l in log if "sampling box" in l]
for box, counts in grains.items():
    text = "sampling box %s held only %d to %d grains" % (box, min(counts), max(counts))
    assert sum(text in l for l in warnings) == (1 if min(counts) < 20 else 0), (box, counts, warnings)
assert len(warnings) == sum(1 for c in grains.values() if min(c) < 20), warnings
EOF
fi

# run.toml: fully resolved, with the overrides and the contract's key names.
check "run.toml names its preset" grep -qE '^preset = "tiny"' "$D/run.toml"
check "run.toml has [contact] mu" grep -qE '^mu = ' "$D/run.toml"
check "run.toml has [time] dt" grep -qE '^dt = ' "$D/run.toml"
check "run.toml numbers are in shortest form (tiny: dt = 5e-06)" grep -qE '^dt = 5e-06 +# ' "$D/run.toml"
check "run.toml has no 17-digit expansions" bash -c "! grep -qE '0000000|9999999' '$D/run.toml'"
check "run.toml holds the overrides" grep -qE '^grains_below = 20( |$)' "$D/run.toml"
check "run.toml holds the overrides" grep -qE '^duration = 0\.02( |$)' "$D/run.toml"
check "run.log tells the run finished" grep -q "finished" "$D/run.log"

# --- the resolved run.toml reproduces the run ---------------------------------------
# A fresh bed cache, so that the bed is deposited again rather than loaded.
note "polydem run runs/first/run.toml --out runs/again (2 threads, fresh cache)"
POLYDEM_CACHE="$WORK/cache-again" polydem run "$D/run.toml" --threads 2 --out runs/again
expect_status 0 "run of the resolved run.toml"
check "run.toml reproduces a byte-identical pullout.csv" cmp "$D/pullout.csv" runs/again/pullout.csv
check "run.toml of the rerun is the same file" cmp "$D/run.toml" runs/again/run.toml

# The same again with the bed cached by the first run: loaded, not deposited, and
# the same bytes.
note "polydem run runs/first/run.toml --out runs/cached (bed from the cache)"
polydem run "$D/run.toml" --threads 1 --out runs/cached
expect_status 0 "run from the cached bed"
check "the run loaded the cached bed" grep -q "cache" runs/cached/run.log
check "a run from the cached bed writes a byte-identical pullout.csv" cmp "$D/pullout.csv" runs/cached/pullout.csv

# A preset and overrides given as a file rather than on the command line: same run.
cat >job.toml <<'EOF'
[run]
preset = "tiny"

[deposition]
grains_below = 20
grains_above = 40
max_settle_time = 0.05
allow_unsettled = true

[pull]
duration = 0.02

[output]
checkpoint_interval = 0.005
EOF
POLYDEM_CACHE="$WORK/cache-file" polydem run job.toml --threads 1 --out runs/file
expect_status 0 "run of a hand-written job file"
check "job file and --set give the same run.toml" cmp "$D/run.toml" runs/file/run.toml
check "job file and --set give the same pullout.csv" cmp "$D/pullout.csv" runs/file/pullout.csv

# --- resume of a finished run changes nothing ---------------------------------------
before=$(tree_digest "$D")
polydem resume "$D"
expect_status 0 "resume of a finished run"
expect_stderr "finished already" "resume of a finished run"
check "resume of a finished run changes nothing" test "$before" == "$(tree_digest "$D")"

# --- default run directory: out/<preset> ---------------------------------------------
mkdir -p elsewhere
(cd elsewhere && "$POLYDEM" run "${SHORT[@]}" --threads 1 >/dev/null 2>&1)
check "without --out the run goes to out/tiny" test -s elsewhere/out/tiny/pullout.csv
check "out/tiny/pullout.csv is the same run" cmp "$D/pullout.csv" elsewhere/out/tiny/pullout.csv

note "polydem analyze of a finished run"
polydem analyze "$D" --set analysis.smoothing_window_fraction=0.2
expect_status 0 "analyze"
check "analyze rewrote summary.json with the force-curve analysis" grep -q '"force_curve"' "$D/summary.json"
for file in alpha.csv boxes.csv; do
  check "analyze re-analysed the snapshots into reanalysis/$file" test -s "$D/reanalysis/$file"
done
check "reanalysis/alpha.csv carries the edge variant" \
  test "$(head -1 "$D/reanalysis/alpha.csv")" == "time_s,dh_m,alpha_deg,alpha_edge_deg,alpha_plate_deg,alpha_left_deg,alpha_right_deg"
check "reanalysis/boxes.csv has the run's boxes.csv header" \
  test "$(head -1 "$D/reanalysis/boxes.csv")" == "$(head -1 "$D/boxes.csv")"
check "analyze wrote summary.json with the stable alpha" grep -q '"alpha_stable_deg"' "$D/summary.json"
polydem analyze "$D" --set contact.mu=0.1
expect_status 2 "analyze may not change a physics key"

note "polydem compare of two runs"
polydem compare "$D" runs/again --out runs/compared
expect_status 0 "compare"
for figure in force_displacement alpha; do
  check "compare wrote $figure.png" test -s "runs/compared/$figure.png"
  check "compare wrote $figure.pdf and $figure.svg" test -s "runs/compared/$figure.pdf" -a -s "runs/compared/$figure.svg"
done
polydem compare "$D"
expect_status 2 "compare of a single run"

finish
