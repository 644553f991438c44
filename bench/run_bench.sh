#!/usr/bin/env bash
# `polydem bench` at 2000, 12000, 50000 and 200000 grains on 1 and 2 threads, each timed
# run about SECONDS long (its step count comes from the warm-up's pace), with the time
# per stage of the step (--profile: a clock read at each stage boundary, some 20 per
# step against milliseconds of work).
#
# Writes bench/results/polydem-bench.csv (one `polydem bench` row per run) and
# bench/results/machine.md (machine, build, date, and the checks below), and prints
# whether the cost per particle-step stays within 20 % across the sizes (per thread
# count) and whether the peak memory at the largest size is at most 2 KB per grain.
#
# Usage: bench/run_bench.sh [--sizes "2000 12000 50000 200000"] [--threads "1 2"]
#                           [--seconds 15] [--warmup 100]
# Environment: POLYDEM (binary; default: the release build, -O3, built if needed).
# The first run deposits the 2000-grain base bed into the cache if it is not there yet.
set -euo pipefail
source "$(dirname "$0")/bench_common.sh"

sizes="2000 12000 50000 200000"
thread_counts="1 2"
seconds=15
warmup=100
while [[ $# -gt 0 ]]; do
  case $1 in
    --sizes) sizes=$2; shift 2 ;;
    --threads) thread_counts=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --warmup) warmup=$2; shift 2 ;;
    -h | --help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "run_bench: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

polydem=$(polydem_binary)
mkdir -p "$RESULTS_DIR"
csv="$RESULTS_DIR/polydem-bench.csv"
machine=$(machine_description "$polydem")  # before the runs: the load average is the machine's, not ours
partial=$(mktemp "${TMPDIR:-/tmp}/polydem-bench.XXXXXX")
trap 'rm -f "$partial" "$partial.row"' EXIT

first=1
for grains in $sizes; do
  for threads in $thread_counts; do
    echo "run_bench: $grains grains, $threads thread(s), ~${seconds} s" >&2
    "$polydem" bench --grains "$grains" --threads "$threads" --seconds "$seconds" --warmup "$warmup" --profile \
      >"$partial.row"
    if [[ $first -eq 1 ]]; then head -n 1 "$partial.row" >"$partial"; first=0; fi
    tail -n +2 "$partial.row" >>"$partial"
    tail -n +2 "$partial.row" | cut -d, -f1-7 >&2
  done
done
mv "$partial" "$csv"

# Checks, from the CSV by column name.
checks=$(awk -F, '
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  {
    t = $col["threads"]; ns = $col["ns_per_particle_step"]; g = $col["grains"]
    if (!(t in lo) || ns < lo[t]) lo[t] = ns
    if (!(t in hi) || ns > hi[t]) hi[t] = ns
    b = $col["bytes_per_grain"] + 0
    if (g + 0 > largest) { largest = g + 0; worst = b } else if (g + 0 == largest && b > worst) worst = b
  }
  END {
    ok = 1
    for (t in lo) {
      spread = hi[t] / lo[t]
      verdict = spread <= 1.2 ? "yes" : "NO"
      if (spread > 1.2) ok = 0
      printf "- cost per particle-step, %d thread(s): %.1f to %.1f ns, max/min %.3f: within 20 %%: %s\n", t, lo[t], hi[t], spread, verdict
    }
    printf "- peak memory at %d grains: %.0f bytes per grain (limit 2048): %s\n", largest, worst, worst <= 2048 ? "yes" : "NO"
  }' "$csv")

{
  echo "# Machine and build of polydem-bench.csv"
  echo
  echo "$machine"
  echo "- command: bench/run_bench.sh --sizes \"$sizes\" --threads \"$thread_counts\" --seconds $seconds --warmup $warmup"
  echo
  echo "## Checks"
  echo "$checks"
} >"$RESULTS_DIR/machine.md"

column -t -s, <(cut -d, -f1-13 "$csv")
echo "$checks"
echo "(written: ${csv#"$REPO_DIR"/} and ${RESULTS_DIR#"$REPO_DIR"/}/machine.md)"
