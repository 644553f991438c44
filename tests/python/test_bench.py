"""polydem.bench_bed: the bed `polydem bench` times, the same bits after the same steps
(nothing is timed here: bench/python_stepping.py times it)."""

import numpy as np
import pytest

import polydem

# A 40-grain base bed (deposited into the tests' cache in a second or two), two copies,
# as tests/cli/test_bench.sh uses.
SMALL = {"grains": 80, "base_grains": 40}


@pytest.mark.parametrize("plate", [True, False])
def test_the_bench_bed_is_the_command_lines_after_the_same_steps(plate, cli, tmp_path):
    state = tmp_path / "bench.pdw"
    args = ["bench", "--base-grains", 40, "--grains", 80, "--warmup", 10, "--steps", 20, "--threads", 1,
            "--write-state", state]
    done = cli(*args, *([] if plate else ["--no-plate"]))
    row = dict(zip(*(line.split(",") for line in done.stdout.splitlines()[:2])))
    bed = polydem.bench_bed(**SMALL, plate=plate, threads=2)
    assert bed.grains == int(row["grains"]) and bed.step_count == 0
    bed.step(10)
    bed.step(20)
    world = polydem.load_world(str(state))
    assert bed.step_count == world.step == 30
    assert bed.state_hash() == world.state_hash()
    np.testing.assert_array_equal(bed.positions, world.positions)
    assert bed.world.candidate_list_builds >= 1 and bed.world.candidate_pair_count >= bed.world.contact_count


def test_bench_bed_refuses_what_the_command_line_refuses():
    with pytest.raises(polydem.ConfigError, match=r"grains = 0 is out of range"):
        polydem.bench_bed(grains=0)
    with pytest.raises(polydem.ConfigError, match=r"base_grains = 1 is out of range.*--base-grains"):
        polydem.bench_bed(grains=10, base_grains=1)
    with pytest.raises(polydem.ConfigError, match="whole number"):
        polydem.bench_bed(grains=12.5)
