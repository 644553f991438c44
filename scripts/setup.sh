#!/usr/bin/env bash
# Installs the Debian packages polydem builds with, only those that are missing.
# Sourced by run.sh and test.sh; safe to run again at any time.
set -euo pipefail

POLYDEM_PACKAGES=(
  cmake ninja-build g++ clang-format
  libgtest-dev libgmock-dev libbenchmark-dev
  libboost-dev libcli11-dev libtomlplusplus-dev zlib1g-dev
  python3-vtk9
  libhdf5-dev python3-h5py
  pkg-config libcairo2-dev libplplot-dev plplot-driver-cairo fonts-dejavu-core
  # report.html: summary.json read with nlohmann's JSON, the pullout animated by ffmpeg
  # (H.264), the page checked in headless Chromium by the test suite
  nlohmann-json3-dev ffmpeg chromium
  # the figures' PDFs rasterised (pdftoppm) to compare with their PNGs, by the test suite
  poppler-utils
  # the Python module (python/, docs/python.md) for Debian's python3, its tests (pytest) and
  # its examples and notebook, which the suite runs (matplotlib, nbclient, the kernel)
  pybind11-dev python3-pybind11 python3-numpy python3-pandas python3-pytest
  python3-matplotlib python3-nbclient python3-nbformat python3-ipykernel
  # clang with its fuzzer runtime (fuzz preset), LLVM OpenMP with its Archer tool (tsan preset)
  clang libclang-rt-14-dev libomp-dev
  # the domain decomposition (POLYDEM_MPI, on where CMake finds Open MPI) and its tests' mpirun
  libopenmpi-dev openmpi-bin
)

# Optional: only bench/lammps_compare.sh needs LAMMPS (with its BODY package and mpirun)
# and installs it itself; libtbb-dev is for the oneTBB build of the comparison
# (-DPOLYDEM_THREADING=tbb). Neither the default build nor the tests use them.
POLYDEM_BENCH_PACKAGES=(lammps libtbb-dev)

# polydem_missing_packages PACKAGE...: those not installed (default: POLYDEM_PACKAGES).
polydem_missing_packages() {
  [ $# -eq 0 ] && set -- "${POLYDEM_PACKAGES[@]}"
  local missing=()
  for package in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$package")
    fi
  done
  echo "${missing[@]}"
}

# polydem_install_missing PACKAGE...: apt-installs those missing (default: POLYDEM_PACKAGES).
polydem_install_missing() {
  local missing
  missing=$(polydem_missing_packages "$@")
  [ -z "$missing" ] && return 0
  echo "polydem: installing missing Debian packages: $missing" >&2
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "polydem: need root or sudo to install: $missing" >&2; return 1; }
    sudo="sudo"
  fi
  # Another apt (unattended upgrades, often, on a new machine) may hold the locks: wait
  # for it rather than fail. dpkg's lock has apt's own timeout; the package lists' lock
  # has none, so update is retried while its failure is the lock's.
  local waited=0 log
  log=$(mktemp)
  until $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -q -o DPkg::Lock::Timeout=900 2>"$log"; do
    if ! grep -q "Could not get lock\|Unable to lock" "$log" || [ "$waited" -ge 900 ]; then
      cat "$log" >&2
      rm -f "$log"
      return 1
    fi
    [ "$waited" -eq 0 ] && echo "polydem: waiting for another apt to release its lock" >&2
    sleep 5
    waited=$((waited + 5))
  done
  rm -f "$log"
  # shellcheck disable=SC2086
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
    -o DPkg::Lock::Timeout=900 $missing
}

polydem_install_missing
