#!/usr/bin/env bash
# The PDF of a figure draws what its PNG draws: each line plot and rose of a short run,
# its PDF rasterised by poppler at the PNG's size, has no line that the PNG has not
# (check_pdf_like_png.py); the legends' markers once left one across the axes.
# Usage: test_figure_pdf.sh PATH/TO/polydem
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)  # before cli_common.sh changes folder
source "$HERE/cli_common.sh"
PY=/usr/bin/python3  # Debian's, with python3-vtk9 (scripts/setup.sh)

check "pdftoppm is installed (poppler-utils, scripts/setup.sh)" bash -c "command -v pdftoppm >/dev/null"

D=runs/r
note "a short tiny run draws its figures"
polydem run "${SHORT[@]}" --threads 1 --out $D
expect_status 0 "short run"
F=$D/figures
# Markers in the axes and in the legend (alpha, phi), curves, bands and guides, roses.
figures=($F/alpha.png $F/direction_evolution.png $F/force_displacement.png $F/d_force.png
  $F/coordination.png $F/mu_eff.png $F/downflow.png $F/rose_box_*.png)
check "the figures are there (${#figures[@]})" test -s $F/alpha.png -a -s $F/rose_box_1.pdf
check "every PDF draws no line its PNG has not" "$PY" "$HERE/check_pdf_like_png.py" "${figures[@]}"
finish
