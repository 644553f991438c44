# shellcheck shell=bash
# Shared helpers of bench/run_bench.sh and bench/lammps_compare.sh; sourced, not run.
#
# polydem_binary: the polydem to time. $POLYDEM if set, else the release build
# (build/release, -O3), configured and built here when it is missing or stale.
# machine_description: markdown lines about this machine and build, for the results.

BENCH_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO_DIR=$(cd "$BENCH_DIR/.." && pwd)
# shellcheck disable=SC2034  # used by the scripts that source this file
RESULTS_DIR="$BENCH_DIR/results"

polydem_binary() {
  if [[ -n "${POLYDEM:-}" ]]; then
    [[ -x "$POLYDEM" ]] || { echo "bench: POLYDEM=$POLYDEM is not an executable" >&2; return 2; }
    echo "$POLYDEM"
    return 0
  fi
  (cd "$REPO_DIR" && source scripts/setup.sh >&2 && cmake --preset release >/dev/null &&
    cmake --build --preset release --target polydem -j "$(nproc 2>/dev/null || echo 2)" >&2) || return 1
  echo "$REPO_DIR/build/release/apps/polydem/polydem"
}

# build_cache_value BUILD_DIR KEY: a CMakeCache.txt entry of the build that made $1's binary.
build_cache_value() {
  local cache="$1/CMakeCache.txt"
  [[ -f "$cache" ]] && sed -n "s/^$2:[A-Z]*=//p" "$cache" | head -n 1
}

# machine_description POLYDEM_BINARY: markdown, one item a line.
machine_description() {
  local binary=$1
  local build
  build=$(cd "$(dirname "$binary")/../.." && pwd)
  local cpu cores memory compiler flags build_type
  cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1)
  cores=$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo "?")
  memory=$(awk '/^MemTotal/ {printf "%.1f GiB", $2 / 1048576}' /proc/meminfo)
  compiler=$(build_cache_value "$build" CMAKE_CXX_COMPILER)
  build_type=$(build_cache_value "$build" CMAKE_BUILD_TYPE)
  flags="$(build_cache_value "$build" CMAKE_CXX_FLAGS) $(build_cache_value "$build" "CMAKE_CXX_FLAGS_$(tr '[:lower:]' '[:upper:]' <<<"$build_type")")"
  echo "- date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "- CPU: ${cpu:-unknown}, $cores logical cores ($(lscpu 2>/dev/null | sed -n 's/^Thread(s) per core:[[:space:]]*/threads per core: /p'))"
  echo "- memory: $memory"
  echo "- OS: $(. /etc/os-release 2>/dev/null && echo "$PRETTY_NAME") ($(uname -r))"
  echo "- compiler: ${compiler:-unknown} ($("${compiler:-c++}" --version 2>/dev/null | head -n 1))"
  echo "- build: $build_type, flags '${flags# }' (plus the project's -ffp-contract=off)"
  echo "- polydem commit: $(git -C "$REPO_DIR" rev-parse --short HEAD 2>/dev/null)$(git -C "$REPO_DIR" diff --quiet HEAD 2>/dev/null || echo ' (with uncommitted changes)')"
  echo "- threads: polydem's own pool (waits spin at most 10 us, then sleep; src/world/thread_pool.hpp)"
  echo "- load average at the start: $(cut -d' ' -f1-3 /proc/loadavg) (other processes share the cores when it exceeds the core count)"
}

# csv_column FILE NAME: the value of column NAME in the first data row of FILE.
csv_column() {
  awk -F, -v name="$2" 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == name) column = i }
                        NR == 2 && column { print $column }' "$1"
}
