#!/usr/bin/env bash
# polydem against LAMMPS's body/rounded/polygon on the same deposited bed, for the same
# dt and number of steps, on 1 core and on 2 (polydem: OpenMP threads; LAMMPS: MPI ranks).
#
# polydem writes the bed it times (`polydem bench --no-plate --write-lammps`: the same
# grains' corners, positions, velocities and walls, in mm-g-ms) and LAMMPS runs it with
# bench/lammps/in.compare. The models differ (LAMMPS: rounded outlines, a force linear
# in the depth, no friction history; polydem: overlap area, Cundall-Strack friction
# mu = 0.5); what is compared is the time per particle-step of each on the same grains.
#
# Usage: bench/lammps_compare.sh [--grains N] [--steps S] [--warmup W]
#   defaults 12000 grains, 400 timed steps after 100 untimed ones.
# Environment: POLYDEM (binary; default: the release build, built if needed),
#   LMP (default lmp), MPIRUN (default mpirun; --allow-run-as-root is added for root).
# Writes bench/results/lammps-compare.csv and .md; logs go to a temporary folder that
# is kept when something fails. Installs the Debian package lammps when lmp is missing.
set -euo pipefail
source "$(dirname "$0")/bench_common.sh"

grains=12000
steps=400
warmup=100
while [[ $# -gt 0 ]]; do
  case $1 in
    --grains) grains=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --warmup) warmup=$2; shift 2 ;;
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

work=$(mktemp -d "${TMPDIR:-/tmp}/polydem-lammps.XXXXXX")
trap 'echo "lammps_compare: failed; logs kept in $work" >&2' ERR
mkdir -p "$RESULTS_DIR"

echo "polydem: $grains grains, $warmup + $steps steps, 1 thread (writes the bed for LAMMPS)" >&2
"$polydem" bench --grains "$grains" --no-plate --threads 1 --warmup "$warmup" --steps "$steps" \
  --write-lammps "$work/bed.data" >"$work/polydem-1.csv"
echo "polydem: 2 threads" >&2
"$polydem" bench --grains "$grains" --no-plate --threads 2 --warmup "$warmup" --steps "$steps" >"$work/polydem-2.csv"

# LAMMPS is MPI-parallel only here: one OpenMP thread per rank.
export OMP_NUM_THREADS=1
echo "lammps: 1 rank" >&2
"$LMP" -in "$BENCH_DIR/lammps/in.compare" -var data "$work/bed.data" -var nwarm "$warmup" -var nsteps "$steps" \
  -log "$work/lammps-1.log" -screen none
echo "lammps: 2 ranks" >&2
"${mpirun[@]}" -np 2 "$LMP" -in "$BENCH_DIR/lammps/in.compare" -var data "$work/bed.data" -var nwarm "$warmup" \
  -var nsteps "$steps" -log "$work/lammps-2.log" -screen none

# "Loop time of T on P procs for S steps with N atoms": the last one is the timed run.
lammps_row() {
  local line
  line=$(grep '^Loop time of' "$1" | tail -n 1)
  [[ -n "$line" ]] || { echo "lammps_compare: no timed run in $1" >&2; return 1; }
  awk -v cores="$2" '{ t = $4; s = $9; n = $12; printf "lammps,%d,%d,%d,%.4f,%.6g\n", cores, n, s, t, n * s / t }' <<<"$line"
}
polydem_row() {
  local file=$1
  printf 'polydem,%s,%s,%s,%s,%s\n' "$(csv_column "$file" threads)" "$(csv_column "$file" grains)" \
    "$(csv_column "$file" steps)" "$(csv_column "$file" wall_s)" "$(csv_column "$file" particle_steps_per_s)"
}

csv="$RESULTS_DIR/lammps-compare.csv"
{
  echo "code,cores,grains,steps,wall_s,particle_steps_per_s"
  polydem_row "$work/polydem-1.csv"
  lammps_row "$work/lammps-1.log" 1
  polydem_row "$work/polydem-2.csv"
  lammps_row "$work/lammps-2.log" 2
} >"$csv"

rate() { awk -F, -v code="$1" -v cores="$2" '$1 == code && $2 == cores { print $6 }' "$csv"; }
ratio1=$(awk -v a="$(rate polydem 1)" -v b="$(rate lammps 1)" 'BEGIN { printf "%.2f", a / b }')
ratio2=$(awk -v a="$(rate polydem 2)" -v b="$(rate lammps 2)" 'BEGIN { printf "%.2f", a / b }')
lammps_grains=$(awk -F, '$1 == "lammps" { print $3; exit }' "$csv")
polydem_grains=$(csv_column "$work/polydem-1.csv" grains)
if [[ "$lammps_grains" != "$polydem_grains" ]]; then
  echo "lammps_compare: LAMMPS ran $lammps_grains grains, polydem $polydem_grains" >&2
  exit 1
fi

{
  echo "# polydem and LAMMPS body/rounded/polygon on the same bed"
  echo
  echo "$grains-grain bed (the cached 2000-grain bed side by side, no plate), dt 2.5e-6 s,"
  echo "$warmup untimed + $steps timed steps. polydem: overlap-area law, Cundall-Strack friction"
  echo "mu = 0.5, OpenMP threads; $(head -n 1 "$work/lammps-1.log"):"
  echo "k_n 1e8 N/m, c_n 1000 kg/s, c_t 500 kg/s, no friction, units lj as mm-g-ms, MPI ranks"
  echo "(bench/lammps/in.compare). Particle-steps per second = grains x timed steps / wall s."
  echo
  echo "| code | cores | grains | steps | wall s | particle-steps/s |"
  echo "|---|---|---|---|---|---|"
  tail -n +2 "$csv" | awk -F, '{ printf "| %s | %s | %s | %s | %s | %s |\n", $1, $2, $3, $4, $5, $6 }'
  echo
  echo "polydem / LAMMPS: **$ratio1** on 1 core, **$ratio2** on 2."
  echo
  echo "## Machine"
  machine_description "$polydem"
} >"$RESULTS_DIR/lammps-compare.md"

column -t -s, "$csv"
echo "polydem / LAMMPS particle-steps per second: $ratio1 on 1 core, $ratio2 on 2 cores"
echo "(written: ${csv#"$REPO_DIR"/} and ${RESULTS_DIR#"$REPO_DIR"/}/lammps-compare.md)"
rm -rf "$work"
