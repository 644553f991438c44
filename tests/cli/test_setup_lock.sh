#!/usr/bin/env bash
# scripts/setup.sh waits for another apt to release its lock instead of failing: with
# stand-ins for dpkg-query (every package missing) and apt-get (update refused twice
# with apt's lock message, then done), sourcing setup.sh ends well, having said that it
# waits; any other apt-get failure still fails at once.
# Usage: test_setup_lock.sh PATH/TO/polydem SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/cli_common.sh"
SOURCE=$2

mkdir -p fake
cat >fake/dpkg-query <<'STANDIN'
#!/usr/bin/env bash
exit 1
STANDIN
cat >fake/apt-get <<'STANDIN'
#!/usr/bin/env bash
# Counts its calls in $APT_CALLS; `update` fails with the lock message until the third.
echo "$*" >>"$APT_CALLS"
if [[ " $* " == *" update "* ]]; then
  tries=$(grep -c update "$APT_CALLS")
  if [[ ${APT_MODE:-lock} == broken ]]; then
    echo "E: The repository 'x' does not have a Release file." >&2
    exit 100
  fi
  if [[ $tries -lt 3 ]]; then
    echo "E: Could not get lock /var/lib/apt/lists/lock. It is held by process 4242 (apt-get)" >&2
    exit 100
  fi
fi
exit 0
STANDIN
chmod +x fake/dpkg-query fake/apt-get

note "update refused twice for the lock, then done"
export APT_CALLS="$WORK/calls"
: >"$APT_CALLS"
PATH="$WORK/fake:$PATH" bash -c "source '$SOURCE/scripts/setup.sh'" >out.txt 2>err.txt
check "setup.sh succeeded after the lock was released (stderr: $(tr '\n' ' ' <err.txt))" test $? -eq 0
check "it said it waits for the lock" grep -q "waiting for another apt" err.txt
check "update was tried three times" test "$(grep -c update "$APT_CALLS")" -eq 3
check "then the missing packages were installed" grep -q "^install " "$APT_CALLS"

note "another failure of update fails at once"
: >"$APT_CALLS"
APT_MODE=broken PATH="$WORK/fake:$PATH" bash -c "source '$SOURCE/scripts/setup.sh'" >out.txt 2>err.txt
check "setup.sh failed" test $? -ne 0
check "after one try" test "$(grep -c update "$APT_CALLS")" -eq 1
check "with apt's own message" grep -q "Release file" err.txt
finish
