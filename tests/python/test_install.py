"""`import polydem` made to work as the README says: scripts/python-env.sh DIR (a virtual
environment from Debian's interpreter) and `cmake --install` (the package beside the
executable)."""

import os
import subprocess
import sys
from pathlib import Path

import polydem
from conftest import SOURCE_DIR


def test_python_env_makes_an_environment_that_imports_polydem(tmp_path):
    venv = tmp_path / "venv"
    for _ in range(2):  # made, then updated
        done = subprocess.run(["bash", str(SOURCE_DIR / "scripts" / "python-env.sh"), str(venv)],
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = subprocess.run([str(venv / "bin" / "python"), "-c",
                          "import polydem, numpy, pandas; print(polydem.__version__, polydem.commit)"],
                         capture_output=True, text=True, env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == [polydem.__version__, polydem.commit]


def test_cmake_install_puts_the_package_where_python_finds_it(tmp_path):
    build = Path(polydem.__file__).resolve().parents[2]  # build/<preset>/python/polydem
    done = subprocess.run(["cmake", "--install", str(build), "--prefix", str(tmp_path)], capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    site = next(tmp_path.glob("lib*/python3/dist-packages"))
    env = dict(os.environ, PYTHONPATH=str(site))
    out = subprocess.run([sys.executable, "-c", "import polydem; print(polydem.__file__, polydem.commit)"],
                         capture_output=True, text=True, env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    where, commit = out.stdout.split()
    assert Path(where).is_relative_to(tmp_path) and commit == polydem.commit
    version = subprocess.run([str(tmp_path / "bin" / "polydem"), "--version"], capture_output=True, text=True)
    assert version.stdout.strip() == f"polydem {polydem.__version__} (commit {polydem.commit})"
