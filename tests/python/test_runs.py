"""polydem.run, polydem.Run and Run.resume against `polydem run` of the same settings:
the same files byte for byte, read back as the command line wrote them."""

import filecmp
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

import polydem
from conftest import SHORT, set_arguments


@pytest.fixture(scope="module")
def short_runs(tmp_path_factory, cli):
    """The short pullout by the command line and by Python, side by side, each with a
    bed cache of its own: both deposit, so both write the deposition's snapshots too."""
    root = tmp_path_factory.mktemp("runs")
    shared = os.environ["POLYDEM_CACHE"]
    try:
        os.environ["POLYDEM_CACHE"] = str(root / "cli-cache")
        cli("run", "--preset", "tiny", *set_arguments(SHORT), "--out", root / "cli", "--threads", 2)
        os.environ["POLYDEM_CACHE"] = str(root / "python-cache")
        run = polydem.run("tiny", out=root / "python", set=SHORT, threads=2, progress=False)
    finally:
        os.environ["POLYDEM_CACHE"] = shared
    return root / "cli", run


def test_tiny_preset_gives_the_command_lines_pullout_csv(tmp_path, cli):
    cli("run", "--preset", "tiny", "--out", tmp_path / "cli", "--threads", 2)
    run = polydem.run("tiny", out=tmp_path / "python", threads=2, progress=False)
    for table in ("pullout.csv", "boxes.csv"):
        assert (tmp_path / "python" / table).read_bytes() == (tmp_path / "cli" / table).read_bytes(), table
    assert run.config["run"]["preset"] == "tiny"


def test_tables_are_the_command_lines_byte_for_byte(short_runs):
    cli_dir, run = short_runs
    for table in ("pullout.csv", "boxes.csv", "run.toml"):
        assert filecmp.cmp(cli_dir / table, run.directory / table, shallow=False), table
    cli_states = sorted(p.name for p in (cli_dir / "snapshots").glob("state-*.pdw"))
    assert cli_states == sorted(p.name for p in (run.directory / "snapshots").glob("state-*.pdw"))
    for name in cli_states:
        assert filecmp.cmp(cli_dir / "snapshots" / name, run.directory / "snapshots" / name, shallow=False)


def test_run_reads_the_tables_as_written(short_runs):
    cli_dir, run = short_runs
    header = (cli_dir / "pullout.csv").read_text().splitlines()[0].split(",")
    assert list(run.pullout.columns) == header
    pd.testing.assert_frame_equal(
        run.pullout, pd.read_csv(cli_dir / "pullout.csv", float_precision="round_trip"), check_exact=True
    )
    assert len(run.pullout) == len((cli_dir / "pullout.csv").read_text().splitlines()) - 1
    boxes = run.boxes
    assert set(boxes["box"]) <= {"1", "2", "3", "c", "b"}
    assert list(boxes.columns) == (cli_dir / "boxes.csv").read_text().splitlines()[0].split(",")


def test_summary_and_config_are_the_files(short_runs):
    cli_dir, run = short_runs
    assert run.summary == json.loads((run.directory / "summary.json").read_text())
    assert run.summary["finished"] is True
    assert run.config["deposition"]["grains_below"] == 20
    assert run.config["pull"]["duration"] == pytest.approx(0.02)
    assert not run.is_scene


def test_snapshots_in_time_order_with_their_states(short_runs, cli):
    cli_dir, run = short_runs
    snaps = run.snapshots()
    assert snaps, "the short run writes snapshots"
    assert [s.step for s in snaps] == sorted(s.step for s in snaps)
    times = pd.read_csv(cli_dir / "snapshots" / "times.csv", float_precision="round_trip")
    assert [s.step for s in snaps] == list(times["step"])
    assert [s.time for s in snaps] == list(times["time_s"])
    last = snaps[-1]
    world = polydem.load_world(str(cli_dir / "snapshots" / last.path.name))
    assert last.world.step == last.step
    np.testing.assert_array_equal(last.positions, world.positions)
    n = len(last.tags)
    assert last.positions.shape == (n, 2) and last.velocities.shape == (n, 2) and last.angles.shape == (n,)
    assert len(last.polygons) == n and all(p.shape[1] == 2 for p in last.polygons)
    assert list(last.tags) == sorted(last.tags)


def test_progress_callback_gets_the_runs_progress(tmp_path):
    seen = []
    polydem.run("tiny", out=tmp_path / "r", set=SHORT, threads=1, progress=seen.append)
    assert seen and {"stage", "fraction", "simulated_seconds"} <= set(seen[-1])
    assert all(0.0 <= p["fraction"] <= 1.0 for p in seen)


def test_an_error_in_the_callback_stops_the_run_with_a_checkpoint(tmp_path):
    class Enough(Exception):
        pass

    def stop(progress):
        raise Enough("stop here")

    with pytest.raises(Enough):
        polydem.run("tiny", out=tmp_path / "r", set=SHORT, threads=1, progress=stop)
    run = polydem.Run(tmp_path / "r")
    assert run.summary["finished"] is False
    assert list((tmp_path / "r" / "checkpoints").glob("checkpoint-*.pdc"))


def test_ctrl_c_stops_with_a_checkpoint_and_resume_finishes_the_same_run(tmp_path, cli):
    out = tmp_path / "stopped"
    # A run long enough to be stopped mid-way: the short job with a longer pull.
    longer = dict(SHORT, **{"pull.duration": 0.1})
    cli("run", "--preset", "tiny", *set_arguments(longer), "--out", tmp_path / "cli", "--threads", 2)
    script = (
        "import polydem, sys\n"
        "try:\n"
        f"    polydem.run('tiny', out={str(out)!r}, set={longer!r}, threads=1, progress=False)\n"
        "except KeyboardInterrupt:\n"
        "    sys.exit(42)\n"
        "sys.exit(0)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True)
    # Stopped once the pull has begun (pullout.csv has a row), before the end.
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and child.poll() is None:
        csv = out / "pullout.csv"
        if csv.is_file() and len(csv.read_text().splitlines()) > 2:
            break
        time.sleep(0.01)
    child.send_signal(signal.SIGINT)
    _, stderr = child.communicate(timeout=120)
    if child.returncode == 0:
        pytest.skip("the run ended before the signal came")
    assert child.returncode == 42, stderr
    run = polydem.Run(out)
    assert "stopped by signal 2" in (out / "run.log").read_text()
    assert run.summary["finished"] is False
    run.resume(threads=1, progress=False)
    assert run.summary["finished"] is True
    assert (out / "pullout.csv").read_bytes() == (tmp_path / "cli" / "pullout.csv").read_bytes()


def test_version_and_commit_are_polydem_versions(cli):
    assert cli("--version").stdout.strip() == f"polydem {polydem.__version__} (commit {polydem.commit})"


def test_presets_are_the_command_lines(cli):
    listed = [line.split()[0] for line in cli("presets").stdout.splitlines()]
    assert list(polydem.presets()) == listed


def plate_height(world, record):
    """A measurement of the tests' own: the plate's top and the grains above it."""
    plate = list(world.tags).index(record["tag"])
    top = world.polygons[plate][:, 1].max()
    grains = world.motions == 0
    return {"plate_top_m": float(top), "grains_above": int((world.positions[grains, 1] > top).sum())}


def test_on_record_measures_at_every_record_into_python_measurements_csv(short_runs, tmp_path):
    cli_dir, _ = short_runs
    seen = []

    def measure(world, record):
        seen.append(record)
        return plate_height(world, record)

    run = polydem.run("tiny", out=tmp_path / "r", set=SHORT, threads=2, progress=False, on_record=measure)
    # The watcher cuts the chunks at the records: the bits are those of the command line.
    assert (run.directory / "pullout.csv").read_bytes() == (cli_dir / "pullout.csv").read_bytes()
    table = run.measurements
    assert polydem.MEASUREMENTS_CSV == "python_measurements.csv"
    assert list(table.columns) == ["record", "time_s", "dh_m", "force_y_N", "plate_top_m", "grains_above"]
    assert list(table["record"]) == list(range(len(run.pullout)))
    np.testing.assert_allclose(table["time_s"], run.pullout["time_s"], rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(table["force_y_N"], run.pullout["force_y_N"], rtol=1e-8)
    # The record is filled by the run's own measurements before the function sees it.
    assert {"index", "tag", "time", "dh", "force", "contacts", "alpha_deg", "surface_mean"} <= set(seen[0])
    assert seen[-1]["contacts"] == run.pullout["plate_contacts"].iloc[-1]
    assert (table["grains_above"] > 0).all()


def test_an_error_in_on_record_stops_at_that_record_and_resume_goes_on(short_runs, tmp_path):
    cli_dir, _ = short_runs

    class Broken(Exception):
        pass

    def fails_at_the_third(world, record):
        if record["index"] == 2:
            raise Broken("measurement failed")
        return plate_height(world, record)

    out = tmp_path / "r"
    with pytest.raises(Broken, match="measurement failed"):
        polydem.run("tiny", out=out, set=SHORT, threads=1, progress=False, on_record=fails_at_the_third)
    run = polydem.Run(out)
    assert run.summary["finished"] is False
    assert list(run.measurements["record"]) == [0, 1]
    # Stopped at that record: the checkpoint holds the three records, and no more.
    assert len(run.pullout) == 3
    assert "stopped by signal 2" in (out / "run.log").read_text()
    run.resume(threads=1, progress=False, on_record=plate_height)
    assert run.summary["finished"] is True
    assert (out / "pullout.csv").read_bytes() == (cli_dir / "pullout.csv").read_bytes()
    records = list(run.measurements["record"])
    assert records == [0, 1] + list(range(3, len(run.pullout)))  # the third raised: no row


def test_on_record_must_return_a_dict_of_numbers(tmp_path):
    with pytest.raises(TypeError, match="each value must be a number"):
        polydem.run("tiny", out=tmp_path / "a", set=SHORT, threads=1, progress=False,
                    on_record=lambda world, record: {"name": "text"})
    with pytest.raises(TypeError, match="return a dict of numbers"):
        polydem.run("tiny", out=tmp_path / "b", set=SHORT, threads=1, progress=False,
                    on_record=lambda world, record: [1.0])
    with pytest.raises(TypeError, match="on_record: give a function"):
        polydem.run("tiny", out=tmp_path / "c", set=SHORT, threads=1, progress=False, on_record=42)


def test_a_refused_run_leaves_an_existing_directorys_measurements_alone(tmp_path):
    out = tmp_path / "r"
    polydem.run("tiny", out=out, set=SHORT, threads=1, progress=False, on_record=plate_height)
    before = (out / polydem.MEASUREMENTS_CSV).read_bytes()
    with pytest.raises(polydem.Error):
        polydem.run("tiny", out=out, set=SHORT, threads=1, progress=False, on_record=plate_height)
    assert (out / polydem.MEASUREMENTS_CSV).read_bytes() == before


def test_a_blow_up_of_a_run_and_of_its_resume_raise_blow_up_error(tmp_path):
    out = tmp_path / "limit"
    low = dict(SHORT, **{"health.max_overlap_fraction": 1e-5})
    with pytest.raises(polydem.BlowUpError) as raised:
        polydem.run("tiny", out=out, set=low, threads=1, progress=False)
    error = raised.value
    assert isinstance(error, RuntimeError) and "numerical blow-up" in str(error)
    assert error.setting == "health.max_overlap_fraction" and error.suggested_value == "0.2"
    assert float(error.setting_value) == 1e-5 and error.changeable_on_resume is True
    assert "overlap" in error.what and error.reason
    assert error.step > 0 and error.time == pytest.approx(error.step * polydem.Run(out).config["time"]["dt"])
    # Resumed as it is, it blows up again, from resume() too.
    with pytest.raises(polydem.BlowUpError) as again:
        polydem.Run(out).resume(threads=1, progress=False)
    assert again.value.setting == "health.max_overlap_fraction" and again.value.step == error.step
    run = polydem.Run(out).resume(set={error.setting: float(error.suggested_value)}, threads=1, progress=False)
    assert run.summary["finished"] is True


def test_on_record_in_a_scene_with_body_records(cli, tmp_path):
    scene = tmp_path / "tiny_scene.toml"
    scene.write_text(cli("scene", "--preset", "tiny", *set_arguments(SHORT)).stdout)
    run = polydem.run(scene, out=tmp_path / "scene", threads=1, progress=False, on_record=plate_height)
    assert run.is_scene
    table = run.measurements
    assert len(table) == len(run.pullout) > 2
    assert list(table["record"]) == list(range(len(run.pullout)))
    np.testing.assert_allclose(table["dh_m"], run.pullout["dh_m"], rtol=1e-8, atol=1e-12)
