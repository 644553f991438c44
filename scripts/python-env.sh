#!/usr/bin/env bash
# Creates or updates a Python virtual environment at DIR in which `import polydem` works:
#   scripts/python-env.sh DIR && DIR/bin/python -c "import polydem"
# The environment is made from Debian's interpreter (/usr/bin/python3), with the system's
# site packages visible so that numpy and pandas come from Debian's packages: the first
# python3 on a PATH may be another interpreter (pyenv, conda) that has neither, and the
# module must be built for the interpreter that runs it. Installs the Debian packages that
# are missing (scripts/setup.sh), builds the release preset's module if it is missing or
# older than the source, and points the environment at it (a .pth file: a rebuild is seen
# without running this again).
set -euo pipefail
if [[ $# -ne 1 ]]; then
  echo "usage: scripts/python-env.sh DIR   (a virtual environment in which polydem imports)" >&2
  exit 2
fi
target=$1
root=$(cd "$(dirname "$0")/.." && pwd)
python=${POLYDEM_PYTHON_EXECUTABLE:-/usr/bin/python3}
[[ -x $python ]] || { echo "polydem: $python not found: install Debian's python3" >&2; exit 1; }

source "$root/scripts/setup.sh"

[[ -f $root/build/release/CMakeCache.txt ]] || (cd "$root" && cmake --preset release >/dev/null)
cmake --build "$root/build/release" --target _polydem -j "$(nproc 2>/dev/null || echo 2)"

if [[ ! -x $target/bin/python ]]; then
  # No pip: every package comes from Debian (and Debian's python3 has no ensurepip
  # without python3-venv).
  "$python" -m venv --system-site-packages --without-pip "$target"
fi
site=$("$target/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
echo "$root/build/release/python" >"$site/polydem.pth"
"$target/bin/python" -c 'import polydem; print(f"polydem {polydem.__version__} (commit {polydem.commit}) in '"$target"'")'
