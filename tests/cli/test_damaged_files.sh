#!/usr/bin/env bash
# Damaged and foreign files in a run directory: a checkpoint truncated at many offsets,
# with bytes flipped, from another format version, or not a checkpoint at all; the
# same for run.toml (read by resume) and for the snapshots' world states (read by
# analyze). Every one is refused with exit status 2 and a message that names the file
# and what is wrong, never a crash, and the run directory is left exactly as it was.
# Leftover temporaries of interrupted writes are ignored and cleaned. At the end the
# counts of bad files tried are printed.
# Usage: test_damaged_files.sh PATH/TO/polydem
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$HERE/cli_common.sh"
# How many offsets per damaged file, for truncations and for flips each (beside the
# header's and the last bytes). Fewer under a sanitizer, whose every start is slow: the
# unit tests (test_checkpoint_files.cpp) try every offset in-process anyway.
OFFSETS=16
[[ -n $SANITIZER ]] && OFFSETS=3
OFFSETS=${POLYDEM_DAMAGE_OFFSETS:-$OFFSETS}

# offsets SIZE COUNT: the header bytes, the last ones and COUNT spread over [0, SIZE).
offsets() {
  local size=$1 count=$2 o i
  {
    for o in 0 1 7 8 9 11 12 15 16 20 24 $((size - 9)) $((size - 8)) $((size - 1)); do
      ((o >= 0 && o < size)) && echo $o
    done
    for ((i = 0; i < count; i++)); do echo $((i * size / count + i % 7)); done
  } | sort -nu | awk -v size="$size" '$1 < size'
}
cut_to() { truncate -s "$2" "$1"; }  # cut_to FILE LENGTH
flip() {                             # flip FILE OFFSET MASK: byte ^= MASK
  local byte
  byte=$(od -An -tu1 -j "$2" -N1 "$1" | tr -d ' ')
  printf "$(printf '\\%03o' $((byte ^ $3)))" | dd of="$1" bs=1 seek="$2" conv=notrunc status=none
}
other_version() { python3 "$HERE/set_format_version.py" "$1" "$2"; }  # other_version FILE VERSION

declare -A TRIED=()
report_counts() {
  local summary="bad files tried:" kind
  for kind in "${!TRIED[@]}"; do summary+=" $kind ${TRIED[$kind]};"; done
  echo "$summary"
}
REASONS='truncated|damaged|too short|not a polydem|not a checkpoint|not a [a-z ]* but |another version|not a regular file|is a directory|cannot open|not valid TOML|keys are missing|unknown key|must be|out of range'

# refused KIND FILE WHAT DIR -- ARGS...: polydem ARGS exits with 2, names FILE and a
# reason on a 'polydem: error:' line, and leaves DIR unchanged.
refused() {
  local kind=$1 file=$2 what=$3 dir=$4
  shift 5
  TRIED[$kind]=$((${TRIED[$kind]:-0} + 1))
  local before
  before=$(tree_stat "$dir")
  polydem "$@"
  if [[ $RC -ne 2 ]]; then
    fail "$what: exit status $RC, expected 2; stderr:"
    sed 's/^/    /' "$WORK/last.err" >&2
    return
  fi
  pass
  local err
  err=$(<"$WORK/last.err")
  if [[ $err == *"$file"* && $err =~ $REASONS && $err == "polydem: error: "* ]]; then
    pass
  else
    fail "$what: the message does not name $file and a reason:"
    sed 's/^/    /' "$WORK/last.err" >&2
  fi
  check "$what: the run directory is unchanged" test "$before" == "$(tree_stat "$dir")"
}

# refused_or_harmless KIND FILE WHAT DIR -- ARGS...: for damage that can leave a valid
# file (a changed digit in run.toml): either refused as above, or accepted with exit 0
# and the (finished) run directory unchanged. Never a crash.
refused_or_harmless() {
  local kind=$1 file=$2 what=$3 dir=$4
  shift 5
  local before
  before=$(tree_stat "$dir")
  polydem "$@"
  if [[ $RC -eq 2 ]]; then
    TRIED[$kind]=$((${TRIED[$kind]:-0} + 1))
    local err
    err=$(<"$WORK/last.err")
    check "$what: the message names $file" test "${err/"$file"/}" != "$err"
  elif [[ $RC -eq 0 ]]; then
    TRIED["$kind (harmless, accepted)"]=$((${TRIED["$kind (harmless, accepted)"]:-0} + 1))
    pass
  else
    fail "$what: exit status $RC, expected 2 or 0; stderr:"
    sed 's/^/    /' "$WORK/last.err" >&2
  fi
  check "$what: the run directory is unchanged" test "$before" == "$(tree_stat "$dir")"
}

# --- a finished run and its files -------------------------------------------------
note "a finished short run"
polydem run "${SHORT[@]}" --threads 1 --out runs/ref
expect_status 0 "reference run"
[[ $RC -eq 0 ]] || finish
mapfile -t CHECKPOINTS < <(compgen -G "runs/ref/checkpoints/checkpoint-*.pdc" | LC_ALL=C sort)
mapfile -t STATES < <(compgen -G "runs/ref/snapshots/state-*.pdw" | LC_ALL=C sort)
check "two checkpoints kept" test ${#CHECKPOINTS[@]} -eq 2
check "snapshots with world states" test ${#STATES[@]} -ge 1
NEWEST=${CHECKPOINTS[1]}
OLDER=${CHECKPOINTS[0]}
STATE=${STATES[-1]}
mkdir -p pristine
cp "$NEWEST" pristine/newest.pdc
cp "$OLDER" pristine/older.pdc
cp "$STATE" pristine/state.pdw
cp runs/ref/run.toml pristine/run.toml
# restore [FILE...]: the pristine copies back (all of them without arguments).
restore() {
  [[ $# -eq 0 || " $* " == *" $NEWEST "* ]] && cp pristine/newest.pdc "$NEWEST"
  [[ $# -eq 0 || " $* " == *" $OLDER "* ]] && cp pristine/older.pdc "$OLDER"
  [[ $# -eq 0 || " $* " == *" $STATE "* ]] && cp pristine/state.pdw "$STATE"
  [[ $# -eq 0 || " $* " == *" runs/ref/run.toml "* ]] && cp pristine/run.toml runs/ref/run.toml
  return 0
}

CONTENT_BEFORE=$(tree_digest runs/ref)

# --- the newest checkpoint ------------------------------------------------------------
note "resume: the newest checkpoint truncated and with flipped bytes"
size=$(stat -c %s "$NEWEST")
for length in $(offsets "$size" "$OFFSETS"); do
  cut_to "$NEWEST" "$length"
  refused checkpoint "$NEWEST" "checkpoint truncated to $length bytes" runs/ref -- resume runs/ref
  expect_stderr "The older checkpoint $OLDER (step " "checkpoint truncated to $length: names the intact older one"
  restore "$NEWEST"
done
for offset in $(offsets "$size" "$OFFSETS"); do
  for mask in 255 1; do
    flip "$NEWEST" "$offset" "$mask"
    refused checkpoint "$NEWEST" "checkpoint byte $offset ^ $mask" runs/ref -- resume runs/ref
    restore "$NEWEST"
  done
done

note "resume: foreign checkpoints"
other_version "$NEWEST" 7
refused checkpoint "$NEWEST" "checkpoint of format version 7" runs/ref -- resume runs/ref
expect_stderr "written by another version of polydem" "checkpoint of format version 7"
restore
cp "$STATE" "$NEWEST"
refused checkpoint "$NEWEST" "a world state in place of the checkpoint" runs/ref -- resume runs/ref
expect_stderr "not a checkpoint but a world state" "a world state in place of the checkpoint"
restore
cp runs/ref/run.toml "$NEWEST"
refused checkpoint "$NEWEST" "a text file in place of the checkpoint" runs/ref -- resume runs/ref
restore
: >"$NEWEST"
refused checkpoint "$NEWEST" "an empty checkpoint" runs/ref -- resume runs/ref
restore
head -c 50000 /dev/urandom >"$NEWEST"
refused checkpoint "$NEWEST" "random bytes as checkpoint" runs/ref -- resume runs/ref
restore
cp runs/ref/figures/*.png "$NEWEST" 2>/dev/null || printf '\x89PNG\r\n\x1a\n' >"$NEWEST"
refused checkpoint "$NEWEST" "a PNG as checkpoint" runs/ref -- resume runs/ref
restore
rm "$NEWEST" && mkdir "$NEWEST"
refused checkpoint "$NEWEST" "a folder named like a checkpoint" runs/ref -- resume runs/ref
rmdir "$NEWEST" && restore
rm "$NEWEST" && mkfifo "$NEWEST"
refused checkpoint "$NEWEST" "a named pipe as checkpoint (must not hang)" runs/ref -- resume runs/ref
rm "$NEWEST" && restore
cut_to "$NEWEST" 1000
flip "$OLDER" 3000 255
refused checkpoint "$NEWEST" "both checkpoints damaged" runs/ref -- resume runs/ref
expect_stderr "The older checkpoint $OLDER is not usable either" "both checkpoints damaged"
expect_stderr "No intact checkpoint is left" "both checkpoints damaged"
restore
flip "$NEWEST" 5000 255
refused checkpoint "$NEWEST" "analyze with a damaged newest checkpoint" runs/ref -- analyze runs/ref
restore

# --- run.toml ---------------------------------------------------------------------------
note "resume: run.toml truncated and with flipped bytes"
size=$(stat -c %s runs/ref/run.toml)
for length in $(offsets "$size" "$OFFSETS"); do
  cut_to runs/ref/run.toml "$length"
  refused_or_harmless run.toml runs/ref/run.toml "run.toml truncated to $length bytes" runs/ref -- resume runs/ref
  restore runs/ref/run.toml
done
for offset in $(offsets "$size" "$OFFSETS"); do
  for mask in 255 1; do
    flip runs/ref/run.toml "$offset" "$mask"
    refused_or_harmless run.toml runs/ref/run.toml "run.toml byte $offset ^ $mask" runs/ref -- resume runs/ref
    restore runs/ref/run.toml
  done
done
# A run.toml cut at a line end is valid TOML: it must be refused for its missing keys.
head -n 20 pristine/run.toml >runs/ref/run.toml
refused run.toml runs/ref/run.toml "run.toml cut after 20 lines" runs/ref -- resume runs/ref
expect_stderr "keys are missing" "run.toml cut after 20 lines"
restore
: >runs/ref/run.toml
refused run.toml runs/ref/run.toml "an empty run.toml" runs/ref -- resume runs/ref
restore
cp "$NEWEST" runs/ref/run.toml
refused run.toml runs/ref/run.toml "a checkpoint as run.toml" runs/ref -- resume runs/ref
restore
rm runs/ref/run.toml && mkdir runs/ref/run.toml
refused run.toml runs/ref/run.toml "a folder as run.toml" runs/ref -- resume runs/ref
rmdir runs/ref/run.toml && restore
sed 's/^mu = /mue = /' pristine/run.toml >runs/ref/run.toml
refused run.toml runs/ref/run.toml "run.toml with an unknown key" runs/ref -- resume runs/ref
restore
sed 's/^dt = .*/dt = -1.0/' pristine/run.toml >runs/ref/run.toml
refused run.toml runs/ref/run.toml "run.toml with a negative time step" runs/ref -- resume runs/ref
restore

# --- snapshots read by analyze ------------------------------------------------------------
note "analyze: a snapshot's world state truncated, with flipped bytes, foreign"
size=$(stat -c %s "$STATE")
for length in $(offsets "$size" "$OFFSETS"); do
  cut_to "$STATE" "$length"
  refused snapshot "$STATE" "state truncated to $length bytes" runs/ref -- analyze runs/ref
  restore "$STATE"
done
for offset in $(offsets "$size" "$OFFSETS"); do
  flip "$STATE" "$offset" 255
  refused snapshot "$STATE" "state byte $offset ^ 255" runs/ref -- analyze runs/ref
  restore "$STATE"
done
other_version "$STATE" 9
refused snapshot "$STATE" "state of format version 9" runs/ref -- analyze runs/ref
expect_stderr "written by another version of polydem" "state of format version 9"
restore
cp "$NEWEST" "$STATE"
refused snapshot "$STATE" "a checkpoint in place of a state" runs/ref -- analyze runs/ref
restore
: >"$STATE"
refused snapshot "$STATE" "an empty state" runs/ref -- analyze runs/ref
restore
head -c 4000 /dev/urandom >"$STATE"
refused snapshot "$STATE" "random bytes as state" runs/ref -- analyze runs/ref
restore
rm "$STATE" && mkdir "$STATE"
refused snapshot "$STATE" "a folder named like a state" runs/ref -- analyze runs/ref
rmdir "$STATE" && restore

check "after every refusal and restore, the run directory holds the same bytes as before" \
  test "$CONTENT_BEFORE" == "$(tree_digest runs/ref)"

# --- leftovers of interrupted writes -------------------------------------------------------
note "temporaries of interrupted writes are never taken for files"
head -c 3000 pristine/newest.pdc >"$NEWEST.4242.tmp"
head -c 3000 pristine/state.pdw >"${STATE%.pdw}-999999.pdw.4242.tmp"
polydem analyze runs/ref
expect_status 0 "analyze beside half-written temporaries"
check "analyze leaves the temporaries of another process alone" test -e "$NEWEST.4242.tmp"
polydem resume runs/ref
expect_status 0 "resume of the finished run beside half-written temporaries"
check "resume cleans the temporaries" test ! -e "$NEWEST.4242.tmp" -a ! -e "${STATE%.pdw}-999999.pdw.4242.tmp"

# The rest runs polydem through whole runs: in the optimised build only (the sanitizer
# builds check the same code in the other command-line tests).
if [[ -n $SANITIZER ]]; then
  report_counts
  finish
fi

# --- and nothing was lost: following the advice continues the run ---------------------------
note "following the advice of a refused resume finishes the run with the same results"
cp -r runs/ref runs/advice
cut_to runs/advice/checkpoints/$(basename "$NEWEST") 12345
polydem resume runs/advice
expect_status 2 "resume with a truncated newest checkpoint"
advice=$(grep -E '^    mv ' "$WORK/last.err" | sed 's/^ *//')
check "the message gives the command to continue" test -n "$advice"
rm runs/advice/summary.json
bash -c "${advice//polydem resume/\"$POLYDEM\" resume} --threads 1" >/dev/null 2>"$WORK/advice.err"
check "the advised command finishes the run" test $? -eq 0
check "pullout.csv as the uninterrupted run's" cmp runs/ref/pullout.csv runs/advice/pullout.csv
check "boxes.csv as the uninterrupted run's" cmp runs/ref/boxes.csv runs/advice/boxes.csv

# --- a damaged cached bed ------------------------------------------------------------------
note "a damaged deposited bed in the cache is ignored, removed and replaced"
bed=$(compgen -G "$POLYDEM_CACHE/beds/pullout-bed-*.pdc" | head -1)
check "the reference run cached its bed" test -n "$bed"
if [[ -n $bed ]]; then
  TRIED[cached bed]=1
  cut_to "$bed" 5000
  polydem run "${SHORT[@]}" --threads 1 --out runs/after-bad-cache
  expect_status 0 "a run beside a damaged cached bed"
  check "the damaged bed was logged as ignored" grep -q "cached bed ignored and removed (truncated" \
    runs/after-bad-cache/run.log
  check "the run deposited again, with the same results" cmp runs/ref/pullout.csv runs/after-bad-cache/pullout.csv
  polydem run "${SHORT[@]}" --threads 1 --out runs/after-bad-cache-2
  check "the bed was cached again, whole: the next run loads it" grep -q "loaded from the cache" \
    runs/after-bad-cache-2/run.log
fi

report_counts
finish
