#!/usr/bin/env bash
# The paper's cross-mu figures: a 2-point sweep of the tiny preset over contact.mu (the
# plate pulled at 0.08 m/s, so that dh reaches 20 mm: past steps II and V, the cavity
# below the plate and the start of the phase-3 fit range) writes them into its figures/
# folder, each a valid PNG with its PDF and SVG; `polydem compare` of the same runs draws
# the same set. pullout.csv carries the free-surface columns, filled once a cavity and a
# surface exist; summary.json the co-moving width at the surface at the steps.
# Usage: test_crossmu.sh PATH/TO/polydem
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)  # before cli_common.sh changes folder
source "$HERE/cli_common.sh"

FIGURES=(force_displacement alpha alpha_sides d_force coordination_box_1 coordination_box_c mu_eff_box_1
  mu_eff_box_c coordination_steady direction_evolution velocity_steps_II_V)

# valid_figures DIR: every figure of FIGURES in DIR is a PNG (signature, IHDR), a PDF
# (header, %%EOF) and an SVG (an <svg> element).
valid_figures() {
  python3 - "$1" "${FIGURES[@]}" <<'PY'
import pathlib, struct, sys
folder = pathlib.Path(sys.argv[1])
bad = []
for name in sys.argv[2:]:
    png = (folder / (name + ".png")).read_bytes() if (folder / (name + ".png")).exists() else b""
    if png[:8] != b"\x89PNG\r\n\x1a\n" or png[12:16] != b"IHDR" or struct.unpack(">II", png[16:24])[0] < 100:
        bad.append(name + ".png")
    pdf = (folder / (name + ".pdf")).read_bytes() if (folder / (name + ".pdf")).exists() else b""
    if not pdf.startswith(b"%PDF-") or b"%%EOF" not in pdf[-64:]:
        bad.append(name + ".pdf")
    svg = (folder / (name + ".svg")).read_text() if (folder / (name + ".svg")).exists() else ""
    if "<svg" not in svg:
        bad.append(name + ".svg")
if bad:
    print("invalid or missing:", ", ".join(bad), file=sys.stderr)
    sys.exit(1)
PY
}

note "sweep over contact.mu = 0.25, 0.5 (tiny, v_plate = 0.08 m/s)"
polydem sweep --preset tiny --set plate.velocity=0.08 --set contact.mu=0.25,0.5 --threads 1 --out sweep
expect_status 0 "sweep"
check "the sweep's cross-mu figures are valid PNG, PDF and SVG" valid_figures sweep/figures

for point in mu=0.25 mu=0.5; do
  check "$point: pullout.csv has the free-surface columns" test "$(head -1 sweep/$point/pullout.csv)" == "$PULLOUT_HEADER"
  check "$point: the backfill, surface and heap as the pull goes on" python3 - "sweep/$point" <<'PY'
import csv, json, math, sys
run = sys.argv[1]
rows = list(csv.DictReader(open(run + "/pullout.csv")))
num = lambda v: float(v) if v != "" else math.nan
diameter = 0.01  # the tiny preset's mean grain diameter (m)
for r in rows:
    dh = num(r["dh_m"])
    for side in ("left", "right"):
        b = num(r[f"backfill_{side}_deg"])
        # No cavity before one grain diameter of pull; an angle within [-90, 90] after
        # (at exactly one diameter the recorded dh may round either way).
        if dh < 0.999 * diameter:
            assert math.isnan(b), r
        elif dh > 1.001 * diameter:
            assert -90.0 <= b <= 90.0, r
    assert 0.0 < num(r["surface_mean_m"]) < 0.5, r
    assert not math.isnan(num(r["heap_height_m"])), r
assert any(not math.isnan(num(r["backfill_left_deg"])) for r in rows), "no backfill measured"
# The first record's heap: its highest column above its own mean surface, >= 0.
assert num(rows[0]["heap_height_m"]) >= 0.0, rows[0]
s = json.load(open(run + "/summary.json"))
assert s["comoving_surface_width_steps"] == ["I", "II", "III", "IV", "V"], s
widths = s["comoving_surface_width_m"]
assert len(widths) == 5 and all(w is not None for w in widths), widths
assert all(0.0 <= w <= 0.12 + 1e-9 for w in widths), widths  # the tiny box is 0.12 m wide
PY
done

note "polydem compare of the two runs draws the same figures"
polydem compare sweep/mu=0.25 sweep/mu=0.5 --out compared
expect_status 0 "compare"
check "compare's cross-mu figures are valid PNG, PDF and SVG" valid_figures compared
check "compare names the velocity figure" grep -q "velocity_steps_II_V.png" last.out
finish
