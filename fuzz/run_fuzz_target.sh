#!/usr/bin/env bash
# Runs one libFuzzer target for a while over its seed corpus; non-zero when it finds
# a crash, a sanitizer report, a leak, a timeout or an out-of-memory input (libFuzzer
# then writes the input as crash-*, timeout-*, oom-* into the working folder).
# Usage: run_fuzz_target.sh TARGET SECONDS SEED_FOLDER WORK_FOLDER [DICTIONARY]
# The seed folder (in the repository) is only read; new inputs go to WORK_FOLDER.
set -euo pipefail
target=$1 seconds=$2 seeds=$3 work=$4 dict=${5:-}
mkdir -p "$work/corpus"
cd "$work"
args=(-max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len=65536 -print_final_stats=1)
[[ -n $dict ]] && args+=(-dict="$dict")
exec "$target" "${args[@]}" corpus "$seeds"
