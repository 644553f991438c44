#!/usr/bin/env bash
# browser_check PAGE [SHOT.png WIDTHxHEIGHT]: the page's data-report-check attribute once
# its own check has run in headless Chromium ("ok images=N video=ok" when every image
# loaded and every video's first frame decoded); with SHOT, a screenshot of the window
# taken after that. report_browser.py waits on the page's events, never a fixed time.
# Sourced by test_report.sh; run on its own to check any run's report:
#   tests/cli/browser_check.sh out/default/report.html
browser_check() {
  local here
  here=$(dirname "${BASH_SOURCE[0]}")
  if [[ $# -ge 2 ]]; then
    /usr/bin/python3 "$here/report_browser.py" "$1" --screenshot "$2" --size "${3:-1200x1800}"
  else
    /usr/bin/python3 "$here/report_browser.py" "$1"
  fi
}

if [[ ${BASH_SOURCE[0]} == "$0" ]]; then
  [[ $# -eq 1 ]] || { echo "usage: $0 PAGE.html" >&2; exit 2; }
  result=$(browser_check "$1")
  echo "${result:-no data-report-check: the page did not load or has no check}"
  [[ $result == *'"ok '* ]]
fi
