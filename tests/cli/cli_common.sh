# Shared helpers of the command-line tests; sourced by tests/cli/test_*.sh.
#
# Each test gets its own scratch folder ($WORK, removed at exit unless the test failed
# or POLYDEM_KEEP_TEST_DIRS is set) and its own bed cache ($POLYDEM_CACHE), so tests
# never touch ~/.cache and never see each other's beds.

set -u

if [[ $# -lt 1 || ! -x "$1" ]]; then
  echo "usage: $0 PATH/TO/polydem" >&2
  exit 2
fi
POLYDEM=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
TEST_NAME=$(basename "$0" .sh)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/polydem-${TEST_NAME}.XXXXXX")
export POLYDEM_CACHE="$WORK/cache"
FAILURES=0
CHECKS=0
MS_AT_START=$(($(date +%s%N) / 1000000))

cleanup() {
  local status=$?
  if [[ $FAILURES -eq 0 && -z "${POLYDEM_KEEP_TEST_DIRS:-}" ]]; then
    rm -rf "$WORK"
  else
    echo "($TEST_NAME: scratch folder kept: $WORK)" >&2
  fi
  exit $status
}
trap cleanup EXIT
cd "$WORK" || exit 1

# The short tiny job of these tests: 20 + 40 grains, 0.05 s per deposition stage (too
# short to settle, so the unsettled bed is allowed: these tests are about the files),
# 0.01 s relaxation, 0.02 s of pull (9 rows), a checkpoint every 1000 steps. A few
# seconds at most.
SHORT=(--preset tiny
  --set pull.duration=0.02
  --set deposition.max_settle_time=0.05
  --set deposition.allow_unsettled=true
  --set deposition.grains_below=20
  --set deposition.grains_above=40
  --set output.checkpoint_interval=0.005)

PULLOUT_HEADER='time_s,dh_m,force_y_N,force_x_N,plate_contacts,d_force,alpha_deg,alpha_edge_deg,alpha_plate_deg,alpha_left_deg,alpha_right_deg,wall_left_fx_N,wall_right_fx_N,wall_left_dfx_N,wall_right_dfx_N,backfill_left_deg,backfill_right_deg,surface_mean_m,heap_height_m,heap_slope_deg'

pass() { CHECKS=$((CHECKS + 1)); }
fail() {
  CHECKS=$((CHECKS + 1))
  FAILURES=$((FAILURES + 1))
  echo "FAIL: $*" >&2
}
check() {  # check DESCRIPTION COMMAND...: passes when COMMAND succeeds
  local what=$1
  shift
  if "$@"; then pass; else fail "$what"; fi
}
note() { echo "-- $*"; }

# Runs polydem with stdout and stderr captured in $WORK/last.out and $WORK/last.err;
# sets RC. Never aborts the test.
polydem() {
  "$POLYDEM" "$@" >"$WORK/last.out" 2>"$WORK/last.err"
  RC=$?
}

# expect_status CODE DESCRIPTION: the last polydem exited with CODE.
expect_status() {
  if [[ $RC -eq $1 ]]; then
    pass
  else
    fail "$2: exit status $RC, expected $1; stderr:"
    sed 's/^/    /' "$WORK/last.err" >&2
  fi
}

# expect_stderr TEXT DESCRIPTION: the last polydem's stderr contains TEXT literally.
expect_stderr() {
  if grep -qF -- "$1" "$WORK/last.err"; then
    pass
  else
    fail "$2: stderr lacks \"$1\"; stderr:"
    sed 's/^/    /' "$WORK/last.err" >&2
  fi
}

# The sanitizer polydem was built with: "address" (GCC links libasan dynamically),
# "thread" (clang links its runtime statically), or "".
SANITIZER=""
if ldd "$POLYDEM" 2>/dev/null | grep -q libasan; then
  SANITIZER=address
elif grep -q __tsan_init "$POLYDEM" 2>/dev/null; then
  SANITIZER=thread
fi
# The fault-injection wrapper (LD_PRELOAD) goes after a dynamic sanitizer runtime; a
# static one (the thread sanitizer's) wraps write(2) inside the executable, where a
# preloaded library cannot reach: tests that need the wrapper skip themselves then.
if [[ $SANITIZER == address ]]; then
  export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}verify_asan_link_order=0"
fi
SKIPPED=77  # exit status of a skipped test (SKIP_RETURN_CODE in tests/CMakeLists.txt)

# tree_digest DIR: one line per file below DIR, path and checksum, sorted; and the
# folders. Equal digests mean nothing was created, removed or changed.
tree_digest() {
  (cd "$1" && find . -type d | LC_ALL=C sort && find . -type f -print0 | LC_ALL=C sort -z | xargs -0 -r sha256sum)
}

# tree_stat DIR: like tree_digest but from the file system's metadata only (path, size,
# modification time in ns, inode): one process, cheap enough to take around every
# command of a long loop. Writing, replacing (a new inode), creating or removing a file
# changes it (the listing order of an unchanged folder does not change either).
tree_stat() { find "$1" -printf '%P %y %s %T@ %i\n'; }

# csv_rows FILE: data rows (lines after the header).
csv_rows() { tail -n +2 "$1" | wc -l; }

# expect_user_error DESCRIPTION TEXT... -- ARGS...: polydem ARGS exits with 2, its
# stderr contains every TEXT, and the scratch folder is left exactly as it was.
expect_user_error() {
  local what=$1
  shift
  local texts=()
  while [[ $1 != -- ]]; do
    texts+=("$1")
    shift
  done
  shift
  local before after
  before=$(tree_digest "$WORK")
  polydem "$@"
  after=$(tree_digest "$WORK")
  expect_status 2 "$what"
  local text
  for text in "${texts[@]}"; do expect_stderr "$text" "$what"; done
  # The last.out/last.err capture files are the only expected change.
  if [[ "$(grep -v -e './last.out' -e './last.err' <<<"$before")" == "$(grep -v -e './last.out' -e './last.err' <<<"$after")" ]]; then
    pass
  else
    fail "$what: files were created or changed:"
    diff <(echo "$before") <(echo "$after") | grep -v -e last.out -e last.err >&2
  fi
  if grep -q '^polydem: error: ' "$WORK/last.err"; then pass; else fail "$what: no 'polydem: error:' line"; fi
}

newest_step() {  # newest_step DIR: step of the newest checkpoint, -1 when none
  local newest
  newest=$(compgen -G "$1/checkpoints/checkpoint-*.pdc" | LC_ALL=C sort | tail -1)
  if [[ -z $newest ]]; then
    echo -1
  else
    newest=${newest##*/checkpoint-}
    echo $((10#${newest%.pdc}))
  fi
}

# stop_when DIR PID MIN_STEP DELAY SIGNAL: waits until DIR holds a checkpoint of step
# MIN_STEP or later, waits DELAY seconds more (to land between checkpoints), sends
# SIGNAL to PID and waits for it; STOP_RC is its exit status, STOP_STEP the newest
# checkpoint seen before the signal. Returns 1 when the process ended by itself
# before the signal (the job is too short for this machine's speed: lower MIN_STEP).
stop_when() {
  local dir=$1 pid=$2 min_step=$3 delay=$4 signal=$5
  local deadline=$((SECONDS + 120))
  STOP_STEP=-1
  while :; do
    STOP_STEP=$(newest_step "$dir")
    [[ $STOP_STEP -ge $min_step ]] && break
    if ! kill -0 "$pid" 2>/dev/null || [[ $SECONDS -ge $deadline ]]; then
      kill -KILL "$pid" 2>/dev/null
      wait "$pid" 2>/dev/null
      STOP_RC=$?
      return 1
    fi
    sleep 0.002
  done
  sleep "$delay"
  if ! kill -s "$signal" "$pid" 2>/dev/null; then
    wait "$pid" 2>/dev/null
    STOP_RC=$?
    echo "(the process had ended before SIG$signal could be sent; newest checkpoint seen: $STOP_STEP)" >&2
    return 1
  fi
  wait "$pid" 2>/dev/null
  STOP_RC=$?
  return 0
}

# start DIR THREADS [polydem arguments...]: starts polydem in the background; PID.
start() {
  local log=$1.stderr
  shift
  "$POLYDEM" "$@" >/dev/null 2>"$log" &
  PID=$!
}

# expect_prefix FILE REFERENCE WHAT: FILE's bytes are the first bytes of REFERENCE.
expect_prefix() {
  local size
  size=$(stat -c %s "$1" 2>/dev/null || echo 0)
  if cmp -s -n "$size" "$1" "$2"; then pass; else fail "$3: $1 is not a prefix of $2"; fi
}

finish() {
  local ms=$(($(date +%s%N) / 1000000 - MS_AT_START))
  local elapsed
  elapsed=$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))
  if [[ $FAILURES -eq 0 ]]; then
    echo "$TEST_NAME: all $CHECKS checks passed (${elapsed} s)"
    exit 0
  fi
  echo "$TEST_NAME: $FAILURES of $CHECKS checks FAILED (${elapsed} s)" >&2
  exit 1
}
