#!/usr/bin/env bash
# browser_check PAGE: the page's data-report-check attribute after it has loaded in
# headless Chromium ("ok images=N video=ok" when every image and the video decoded).
# Sourced by test_report.sh; run on its own to check any run's report:
#   tests/cli/browser_check.sh out/default/report.html
browser_check() {
  timeout 120 chromium --headless --no-sandbox --disable-gpu --virtual-time-budget=20000 \
    --dump-dom "file://$(cd "$(dirname "$1")" && pwd)/$(basename "$1")" 2>/dev/null |
    grep -o 'data-report-check="[^"]*"' | head -1
}

if [[ ${BASH_SOURCE[0]} == "$0" ]]; then
  [[ $# -eq 1 ]] || { echo "usage: $0 PAGE.html" >&2; exit 2; }
  result=$(browser_check "$1")
  echo "${result:-no data-report-check: the page did not load or has no check}"
  [[ $result == *'"ok '* ]]
fi
