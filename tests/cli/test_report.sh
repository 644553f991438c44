#!/usr/bin/env bash
# report.html: written by `polydem run` at the end of a job and again by `analyze`;
# `polydem report` of a run and of several; opened in headless Chromium, where the page's
# own check must find every image and the video's first frame decoded, and a screenshot
# taken after that check must have the expected layout; bad input refused (2).
# Usage: test_report.sh PATH/TO/polydem
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
PY=/usr/bin/python3  # Debian's, with python3-vtk9 (scripts/setup.sh)

source "$HERE/browser_check.sh"

D=runs/r
note "a short tiny run writes report.html"
polydem run "${SHORT[@]}" --set output.snapshot_interval=0.01 --threads 1 --out $D
expect_status 0 "short run"
check "report.html written by the run" test -s $D/report.html
check "report.html is self-contained (no file references)" \
  bash -c "! grep -qE 'src=\"(file:|/|\\.\\./)' $D/report.html"
figures=$(ls $D/figures/*.png | wc -l)
result=$(browser_check $D/report.html)
check "Chromium: every image ($figures figures) and the video decode (got $result)" \
  test "$result" == "data-report-check=\"ok images=$figures video=ok\""
check "the page has the results table" grep -q "peak force F" $D/report.html
check "the page has the frame readout" grep -q 'id="video0-readout"' $D/report.html

note "the figures in reading order, with captions that say what they show"
grep -o '<figcaption>[^<]*' $D/report.html | sed 's/<figcaption>//' >"$WORK/captions"
# caption_at PREFIX: the place (line) of the first caption starting with PREFIX, 0 if none.
caption_at() {
  local at
  at=$(awk -v prefix="$1" 'index($0, prefix) == 1 { print NR; exit }' "$WORK/captions")
  echo "${at:-0}"
}
# in_order PREFIX...: each caption is there and comes after the one before it.
in_order() {
  local last=0 at
  for prefix in "$@"; do
    at=$(caption_at "$prefix")
    [[ $at -gt $last ]] || { echo "caption '$prefix' at $at, not after $last" >&2; return 1; }
    last=$at
  done
}
check "the force-displacement curve comes first, captioned" \
  test "$(caption_at 'Force on the plate against its displacement Δh')" -eq 1
check "then the animation, the plate's curves, the fields by step, the boxes' figures" in_order \
  'Force on the plate' 'The pullout' 'Cone side angle' 'Force-weighted distance' 'Porosity of the bed at step I' \
  'Vertical velocity v_y / v_plate of the grains at step I' 'Vertical velocity and force chains at every step' \
  'Rotation of each grain since the pull started, at step I' "The sampling boxes at the pull's start" \
  'Coordination number Z' 'Effective friction' 'Down-flow' 'The force ellipse of each box' \
  'Normal contact forces F_N n in box 1' 'Normal contact forces F_N n in box b'
check "every figure has a caption ($figures figures, the animation)" \
  test "$(wc -l <"$WORK/captions")" -eq $((figures + 1))
check "no caption is a file name" bash -c "! grep -q '\.png' '$WORK/captions'"

note "the screenshot's layout"
result=$(browser_check $D/report.html "$WORK/shot.png" 1200x1800)
check "Chromium: the screenshot is taken once the page's check passed (got $result)" \
  test "$result" == "data-report-check=\"ok images=$figures video=ok\""
check "a screenshot was taken" test -s "$WORK/shot.png"
check "the screenshot has the expected layout" "$PY" "$HERE/check_screenshot.py" "$WORK/shot.png" 1200 1800

note "polydem report: --no-video, several runs, and analyze writes it again"
polydem report $D --no-video --out runs/nv.html
expect_status 0 "report --no-video"
result=$(browser_check runs/nv.html)
check "--no-video: images decode, no video (got $result)" \
  test "$result" == "data-report-check=\"ok images=$figures video=none\""
cp -r $D runs/r2
polydem report $D runs/r2 --no-video --out runs/two.html
expect_status 0 "report of two runs"
check "two runs: two sections" test "$(grep -c '<h2>Run ' runs/two.html)" -eq 2
rm $D/report.html
polydem analyze $D
expect_status 0 "analyze"
check "analyze wrote report.html again" test -s $D/report.html

note "output.report = false: no report; output.vtk_format = ascii: text snapshots"
polydem run "${SHORT[@]}" --set output.report=false --set output.vtk_format=ascii --threads 1 --out runs/off
expect_status 0 "run with output.report = false, output.vtk_format = ascii"
check "no report.html" test ! -e runs/off/report.html
check "the default snapshots are binary, zlib-compressed" \
  grep -q 'compressor="vtkZLibDataCompressor"' "$(ls $D/snapshots/grains-*.vtp | tail -1)"
check "output.vtk_format = ascii: text snapshots" grep -q 'format="ascii"' "$(ls runs/off/snapshots/grains-*.vtp | tail -1)"
check "output.vtk_format = ascii: no appended data" \
  bash -c "! grep -q AppendedData runs/off/snapshots/contacts-*.vtp"
check "run.toml records output.vtk_format" grep -qE '^vtk_format = "ascii"' runs/off/run.toml

mkdir -p runs/empty
expect_user_error "report of a folder that does not exist" "runs/none" -- report runs/none
expect_user_error "report of two runs without --out" "--out" -- report $D runs/r2
expect_user_error "report of a folder that is not a run" "runs/empty" -- report runs/empty --out x.html
finish
