#!/usr/bin/env bash
# polydem against LAMMPS's body/rounded/polygon on the same deposited bed, for the same
# dt and number of steps, on 1 core and on 2 (polydem: threads of its pool; LAMMPS: MPI ranks).
#
# polydem writes the bed it times (`polydem bench --no-plate --write-lammps`: the same
# grains' corners, positions, velocities and walls, in mm-g-ms) and LAMMPS runs it with
# bench/lammps/in.compare. The models differ (LAMMPS: rounded outlines, a force linear
# in the depth, no friction history; polydem: overlap area, Cundall-Strack friction
# mu = 0.5); what is compared is the time per particle-step of each on the same grains.
#
# Usage: bench/lammps_compare.sh [--grains N] [--steps S] [--warmup W] [--repeats R]
#   defaults 12000 grains, 400 timed steps after 100 untimed ones, once; with R > 1
#   the four runs are interleaved R times and the medians compared.
# Environment: POLYDEM (binary; default: the release build, built if needed),
#   LMP (default lmp), MPIRUN (default mpirun; --allow-run-as-root is added for root).
# Writes bench/results/lammps-compare.csv and .md; logs go to a temporary folder that
# is kept when something fails. Installs the Debian package lammps when lmp is missing.
set -euo pipefail
source "$(dirname "$0")/bench_common.sh"

grains=12000
steps=400
warmup=100
repeats=1
while [[ $# -gt 0 ]]; do
  case $1 in
    --grains) grains=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --warmup) warmup=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    -h | --help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "lammps_compare: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

polydem=$(polydem_binary)
LMP=${LMP:-lmp}
if ! command -v "$LMP" >/dev/null; then
  (cd "$REPO_DIR" && source scripts/setup.sh && polydem_install_missing "${POLYDEM_BENCH_PACKAGES[@]}")
fi
read -r -a mpirun <<<"${MPIRUN:-mpirun}"
[[ $(id -u) -eq 0 ]] && mpirun+=(--allow-run-as-root)

machine=$(machine_description "$polydem")  # before the runs: the load average is the machine's, not ours
work=$(mktemp -d "${TMPDIR:-/tmp}/polydem-lammps.XXXXXX")
trap 'echo "lammps_compare: failed; logs kept in $work" >&2' ERR
mkdir -p "$RESULTS_DIR"

# "Loop time of T on P procs for S steps with N atoms": the last one is the timed run.
lammps_row() {
  local line
  line=$(grep '^Loop time of' "$1" | tail -n 1)
  [[ -n "$line" ]] || { echo "lammps_compare: no timed run in $1" >&2; return 1; }
  awk -v cores="$2" -v repeat="$3" \
    '{ t = $4; s = $9; n = $12; printf "lammps,%d,%d,%d,%d,%.4f,%.6g\n", cores, repeat, n, s, t, n * s / t }' <<<"$line"
}
polydem_row() {
  local file=$1
  printf 'polydem,%s,%s,%s,%s,%s,%s\n' "$(csv_column "$file" threads)" "$2" "$(csv_column "$file" grains)" \
    "$(csv_column "$file" steps)" "$(csv_column "$file" wall_s)" "$(csv_column "$file" particle_steps_per_s)"
}

# The four runs interleaved, `repeats` times, so that a burst of load elsewhere on the
# machine spreads over all of them; the medians are compared.
rows="$work/rows.csv"
echo "code,cores,repeat,grains,steps,wall_s,particle_steps_per_s" >"$rows"
for repeat in $(seq 1 "$repeats"); do
  write=()
  [[ $repeat -eq 1 ]] && write=(--write-lammps "$work/bed.data")
  for threads in 1 2; do
    echo "[$repeat/$repeats] polydem: $grains grains, $warmup + $steps steps, $threads thread(s)" >&2
    "$polydem" bench --grains "$grains" --no-plate --threads "$threads" --warmup "$warmup" --steps "$steps" \
      "${write[@]}" >"$work/polydem.csv"
    write=()
    polydem_row "$work/polydem.csv" "$repeat" >>"$rows"
  done
  # LAMMPS is MPI-parallel only here: one OpenMP thread per rank.
  echo "[$repeat/$repeats] lammps: 1 rank" >&2
  OMP_NUM_THREADS=1 "$LMP" -in "$BENCH_DIR/lammps/in.compare" -var data "$work/bed.data" -var nwarm "$warmup" \
    -var nsteps "$steps" -log "$work/lammps-1.log" -screen none
  lammps_row "$work/lammps-1.log" 1 "$repeat" >>"$rows"
  echo "[$repeat/$repeats] lammps: 2 ranks" >&2
  OMP_NUM_THREADS=1 "${mpirun[@]}" -np 2 "$LMP" -in "$BENCH_DIR/lammps/in.compare" -var data "$work/bed.data" \
    -var nwarm "$warmup" -var nsteps "$steps" -log "$work/lammps-2.log" -screen none
  lammps_row "$work/lammps-2.log" 2 "$repeat" >>"$rows"
done
lammps_version=$(head -n 1 "$work/lammps-1.log")

csv="$RESULTS_DIR/lammps-compare.csv"
cp "$rows" "$csv"
# Medians per code and core count, the ratios, and a check that both ran the same grains.
summary=$(python3 - "$csv" <<'EOF'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
grains = {r["grains"] for r in rows}
if len(grains) != 1:
    sys.exit(f"lammps_compare: the runs differ in grains: {sorted(grains)}")
median = {}
for code in ("polydem", "lammps"):
    for cores in ("1", "2"):
        runs = [r for r in rows if r["code"] == code and r["cores"] == cores]
        rates = [float(r["particle_steps_per_s"]) for r in runs]
        wall = statistics.median(float(r["wall_s"]) for r in runs)
        median[code, cores] = (statistics.median(rates), min(rates), max(rates), wall)
print("| code | cores | median wall s | particle-steps/s median [min-max] |")
print("|---|---|---|---|")
for (code, cores), (m, lo, hi, wall) in median.items():
    print(f"| {code} | {cores} | {wall:.3f} | {m:.3g} [{lo:.3g}-{hi:.3g}] |")
print()
r1 = median["polydem", "1"][0] / median["lammps", "1"][0]
r2 = median["polydem", "2"][0] / median["lammps", "2"][0]
print(f"polydem / LAMMPS particle-steps per second: **{r1:.2f}** on 1 core, **{r2:.2f}** on 2 cores")
EOF
)

{
  echo "# polydem and LAMMPS body/rounded/polygon on the same bed"
  echo
  echo "$grains-grain bed (the cached 2000-grain bed side by side, no plate), dt 2.5e-6 s,"
  echo "$warmup untimed + $steps timed steps, $repeats interleaved repeat(s). polydem: overlap-area law,"
  echo "Cundall-Strack friction mu = 0.5, its own thread pool; $lammps_version:"
  echo "k_n 1e8 N/m, c_n 1000 kg/s, c_t 500 kg/s, no friction, units lj as mm-g-ms, MPI ranks"
  echo "(bench/lammps/in.compare). Particle-steps per second = grains x timed steps / wall s;"
  echo "every run is in lammps-compare.csv."
  echo
  echo "$summary"
  echo
  echo "## Machine"
  echo "$machine"
  echo "- command: bench/lammps_compare.sh --grains $grains --steps $steps --warmup $warmup --repeats $repeats"
} >"$RESULTS_DIR/lammps-compare.md"

echo "${summary//\*\*/}"
echo "(written: ${csv#"$REPO_DIR"/} and ${RESULTS_DIR#"$REPO_DIR"/}/lammps-compare.md)"
rm -rf "$work"
