"""Shared fixtures of the Python module's tests: the polydem executable they compare
with (POLYDEM_EXE, set by CTest), the source tree, a bed cache of their own and the
short pullout of the command-line tests (tests/cli/cli_common.sh, SHORT)."""

import os
import subprocess
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("POLYDEM_SOURCE_DIR", Path(__file__).resolve().parents[2]))
EXAMPLES = SOURCE_DIR / "examples"

# 20 + 40 grains, too short to settle (allowed), 0.02 s of pull: a few seconds.
SHORT = {
    "pull.duration": 0.02,
    "deposition.max_settle_time": 0.05,
    "deposition.allow_unsettled": True,
    "deposition.grains_below": 20,
    "deposition.grains_above": 40,
    "output.checkpoint_interval": 0.005,
}


def set_arguments(settings):
    """The command line's --set arguments of a settings dict."""
    from polydem._settings import assignments

    out = []
    for a in assignments(settings):
        out += ["--set", a]
    return out


@pytest.fixture(scope="session", autouse=True)
def bed_cache(tmp_path_factory):
    """A bed cache of the tests' own, never ~/.cache (the command line's tests do the same)."""
    os.environ["POLYDEM_CACHE"] = str(tmp_path_factory.mktemp("cache"))


@pytest.fixture(scope="session")
def polydem_exe():
    exe = os.environ.get("POLYDEM_EXE")
    if not exe:
        pytest.skip("POLYDEM_EXE not set (run the tests through ctest)")
    return exe


@pytest.fixture(scope="session")
def cli(polydem_exe):
    """cli(args...) -> CompletedProcess of polydem with text stdout and stderr."""

    def run(*args, check=True, cwd=None):
        done = subprocess.run([polydem_exe, *map(str, args)], capture_output=True, text=True, cwd=cwd)
        if check and done.returncode != 0:
            raise AssertionError(f"polydem {' '.join(map(str, args))}: exit {done.returncode}\n{done.stderr}")
        return done

    return run
