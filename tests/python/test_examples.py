"""examples/python: the three scripts and the notebook run as a user would run them
(on short settings), and polydem.sweep against `polydem sweep`."""

import os
import subprocess
import sys

import pandas as pd
import pytest

import polydem
from conftest import EXAMPLES, SHORT, set_arguments

SCRIPTS = EXAMPLES / "python"


def run_script(name, *args, cwd):
    done = subprocess.run([sys.executable, str(SCRIPTS / name), *map(str, args)], capture_output=True, text=True,
                          cwd=cwd)
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    return polydem.run("tiny", out=tmp_path_factory.mktemp("run") / "r", set=SHORT, threads=2, progress=False)


def test_force_curve_script(short_run, tmp_path):
    out = run_script("pullout_force_curve.py", short_run.directory, "--png", tmp_path / "f.png", cwd=tmp_path)
    assert "records" in out
    assert (tmp_path / "f.png").read_bytes().startswith(b"\x89PNG")


def test_mu_sweep_script_and_sweep_against_the_command_line(tmp_path, cli):
    sets = [f"--set={a}" for a in set_arguments(SHORT)[1::2]]
    out = run_script("mu_sweep.py", "--out", tmp_path / "py", "--mu", "0.25,0.5", *sets, cwd=tmp_path)
    assert "mu" in out
    table = pd.read_csv(tmp_path / "py" / "sweep.csv")
    assert len(table) == 2
    curves = pd.read_csv(tmp_path / "py" / "all_pullouts.csv")
    assert sorted(curves["mu"].unique()) == [0.25, 0.5]
    cli("sweep", "--preset", "tiny", *set_arguments(SHORT), "--set", "contact.mu=0.25,0.5", "--out", tmp_path / "cli")
    for point in (tmp_path / "cli").iterdir():
        if (point / "pullout.csv").is_file():
            assert (point / "pullout.csv").read_bytes() == (tmp_path / "py" / point.name / "pullout.csv").read_bytes()
    cli_table = pd.read_csv(tmp_path / "cli" / "sweep.csv")
    assert list(cli_table.columns) == list(table.columns)
    assert len(cli_table) == len(table)


def test_sweep_returns_sweep_csv(tmp_path):
    table = polydem.sweep("tiny", set=dict(SHORT, **{"contact.mu": [0.25, 0.5]}), out=tmp_path / "s", progress=False)
    pd.testing.assert_frame_equal(
        table, pd.read_csv(tmp_path / "s" / "sweep.csv", float_precision="round_trip"), check_exact=True
    )
    with pytest.raises(polydem.ConfigError, match="nothing to sweep"):
        polydem.sweep("tiny", set=SHORT, out=tmp_path / "none")


def test_custom_measurement_script(tmp_path):
    out = run_script("custom_measurement.py", "--out", tmp_path / "heap", "--duration", 0.05, cwd=tmp_path)
    assert "heap" in out
    heap = pd.read_csv(tmp_path / "heap" / "heap.csv")
    assert list(heap.columns) == ["step", "time_s", "heap_height_m", "kinetic_J", "coordination"]
    assert len(heap) == 10
    assert (tmp_path / "heap" / "heap.vtp").is_file()


def test_notebook_runs(short_run, tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    monkeypatch.setenv("POLYDEM_RUN_DIR", str(short_run.directory))
    notebook = nbformat.read(SCRIPTS / "pullout_force_curve.ipynb", as_version=4)
    nbclient.NotebookClient(notebook, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    assert polydem.__version__ in "".join(o.get("text", "") for o in outputs)


def test_record_measurement_script(tmp_path):
    sets = [f"--set={a}" for a in set_arguments(SHORT)[1::2]]
    out = run_script("record_measurement.py", "--out", tmp_path / "r", *sets, cwd=tmp_path)
    assert "records measured" in out
    table = pd.read_csv(tmp_path / "r" / polydem.MEASUREMENTS_CSV)
    assert list(table.columns) == ["record", "time_s", "dh_m", "force_y_N", "co_moving_grains",
                                   "block_base_width_m", "block_mean_height_m"]
    assert len(table) == len(polydem.Run(tmp_path / "r").pullout)
    assert (table["co_moving_grains"] >= 0).all()
