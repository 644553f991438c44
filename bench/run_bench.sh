#!/usr/bin/env bash
# `polydem bench` at 2000, 12000, 50000 and 200000 grains on 1 and 2 threads, with the
# time per stage of the step (--profile: a clock read at each stage boundary, some 20
# per step against milliseconds of work).
#
# Every size times the same window of the same physics: STEPS steps after WARMUP, the
# plate having displaced its grains just before (those above it fall into the room it
# leaves: contacts per grain drop from 3.5 to 2.4 over the first 7000 steps of the
# 2000-grain bed, so runs of different lengths would time different beds). Small beds
# repeat the window in fresh processes until about SECONDS of timed work have passed
# (at most 30 times); the median repetition is the size's figure.
#
# Writes bench/results/polydem-bench.csv (every `polydem bench` row, with its repetition)
# and bench/results/machine.md (machine, build, date, the medians and the checks), and
# prints the checks: the cost per particle-step within 15 % across the sizes (per thread
# count), the peak memory at most 1.5 KB per grain from 12000 grains up, and per size the
# speed of 2 threads against 1 (at least 1.9x on an idle machine, at least 0.9x with
# --busy).
#
# --busy keeps one core busy (`yes > /dev/null`) through every run, as another user's job
# would, and writes polydem-bench-busy.csv and machine-busy.md instead.
#
# Usage: bench/run_bench.sh [--sizes "2000 12000 50000 200000"] [--threads "1 2"]
#                           [--steps 100] [--warmup 100] [--seconds 15] [--busy]
# Environment: POLYDEM (binary; default: the release build, -O3, built if needed).
# The first run deposits the 2000-grain base bed into the cache if it is not there yet.
set -euo pipefail
source "$(dirname "$0")/bench_common.sh"

sizes="2000 12000 50000 200000"
thread_counts="1 2"
steps=100
warmup=100
seconds=15
max_repeats=30
busy=0
while [[ $# -gt 0 ]]; do
  case $1 in
    --sizes) sizes=$2; shift 2 ;;
    --threads) thread_counts=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --warmup) warmup=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --busy) busy=1; shift ;;
    -h | --help) sed -n '2,25p' "$0"; exit 0 ;;
    *) echo "run_bench: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

polydem=$(polydem_binary)
mkdir -p "$RESULTS_DIR"
suffix=""
((busy)) && suffix="-busy"
csv="$RESULTS_DIR/polydem-bench$suffix.csv"
machine=$(machine_description "$polydem")  # before the runs: the load average is the machine's, not ours
partial=$(mktemp "${TMPDIR:-/tmp}/polydem-bench.XXXXXX")
busy_pid=""
trap 'rm -f "$partial" "$partial.row" "$partial.err"; [[ -z "$busy_pid" ]] || kill "$busy_pid" 2>/dev/null' EXIT
if ((busy)); then
  yes >/dev/null &
  busy_pid=$!
  machine+=$'\n'"- busy: one \`yes > /dev/null\` ran through every run"
fi

header_written=0
for grains in $sizes; do
  for threads in $thread_counts; do
    timed=0
    repeat=0
    while ((repeat < 1)) || { awk -v t="$timed" -v s="$seconds" 'BEGIN { exit !(t < s) }' && ((repeat < max_repeats)); }; do
      repeat=$((repeat + 1))
      if ! "$polydem" bench --grains "$grains" --threads "$threads" --steps "$steps" --warmup "$warmup" --profile \
        >"$partial.row" 2>"$partial.err"; then
        cat "$partial.err" >&2
        exit 1
      fi
      if ((header_written == 0)); then
        echo "repeat,$(head -n 1 "$partial.row")" >"$partial"
        header_written=1
      fi
      echo "$repeat,$(tail -n 1 "$partial.row")" >>"$partial"
      timed=$(awk -v t="$timed" -v w="$(csv_column "$partial.row" wall_s)" 'BEGIN { print t + w }')
    done
    echo "run_bench: $grains grains, $threads thread(s): $repeat x $steps steps, ${timed} s timed" >&2
  done
done
mv "$partial" "$csv"

# Medians per size and thread count, and the checks.
report=$(python3 - "$csv" "$busy" <<'EOF'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
busy = sys.argv[2] == "1"
stages = ["kick_drift_ns", "world_vertices_ns", "list_check_ns", "list_rebuild_ns", "pair_forces_ns", "gather_ns",
          "kick_ns"]
groups = {}
for r in rows:
    groups.setdefault((int(r["grains"]), int(r["threads"])), []).append(r)
def median(runs, key):
    return statistics.median(float(r[key]) for r in runs)
print("| grains | threads | runs x steps | particle-steps/s | ns/particle-step | contacts/grain | peak RSS MB | bytes/grain |"
      + "".join(f" {s[:-3]} ns |" for s in stages))
print("|---" * (8 + len(stages)) + "|")
cost = {}
for (grains, threads), runs in sorted(groups.items()):
    ns = median(runs, "ns_per_particle_step")
    cost.setdefault(threads, []).append((grains, ns))
    print(f"| {grains} | {threads} | {len(runs)} x {runs[0]['steps']} | {median(runs, 'particle_steps_per_s'):.3g} | "
          f"{ns:.1f} | {median(runs, 'contacts_per_grain'):.2f} | {median(runs, 'peak_rss_bytes') / 1e6:.1f} | "
          f"{median(runs, 'bytes_per_grain'):.0f} |" + "".join(f" {median(runs, s):.1f} |" for s in stages))
print()
for threads, points in sorted(cost.items()):
    values = [ns for _, ns in points]
    spread = max(values) / min(values)
    print(f"- cost per particle-step on {threads} thread(s): {min(values):.1f} to {max(values):.1f} ns across "
          f"{len(values)} sizes, max/min {spread:.3f}: within 15 %: {'yes' if spread <= 1.15 else 'NO'}")
for grains in sorted({g for g, _ in groups}):
    if grains < 10000:
        continue
    worst = max(float(r["bytes_per_grain"]) for (g, _), runs in groups.items() if g == grains for r in runs)
    print(f"- peak memory at {grains} grains: {worst:.0f} bytes per grain (at most 1536): "
          f"{'yes' if worst <= 1536 else 'NO'}")
target = 0.9 if busy else 1.9
for grains in sorted({g for g, _ in groups}):
    if (grains, 1) not in groups or (grains, 2) not in groups:
        continue
    ratio = median(groups[(grains, 2)], "particle_steps_per_s") / median(groups[(grains, 1)], "particle_steps_per_s")
    print(f"- {grains} grains{' beside a busy core' if busy else ''}: 2 threads {ratio:.2f}x of 1 "
          f"(at least {target}): {'yes' if ratio >= target else 'NO'}")
EOF
)

{
  echo "# polydem bench: machine, build and medians of polydem-bench.csv"
  echo
  echo "$machine"
  echo "- command: bench/run_bench.sh --sizes \"$sizes\" --threads \"$thread_counts\" --steps $steps --warmup $warmup --seconds $seconds$( ((busy)) && echo " --busy")"
  echo
  echo "## Medians (stage columns: ns per particle-step)"
  echo
  echo "$report"
} >"$RESULTS_DIR/machine$suffix.md"

echo "$report"
echo "(written: ${csv#"$REPO_DIR"/} and ${RESULTS_DIR#"$REPO_DIR"/}/machine$suffix.md)"
