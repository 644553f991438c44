"""polydem.Simulation and polydem.Scene: a scene stepped from Python holds the bits of
`polydem run` of that scene, however its steps are split."""

import numpy as np
import pytest

import polydem
from conftest import EXAMPLES

IMPACT = EXAMPLES / "two_grain_impact.toml"


def final_cli_world(cli, scene, out):
    """The world at the end of `polydem run scene` (its last snapshot, taken at the end)."""
    cli("run", scene, "--out", out, "--threads", 2)
    snaps = polydem.Run(out).snapshots()
    return snaps[-1]


@pytest.mark.parametrize("example", ["two_grain_impact.toml", "square_on_incline.toml"])
def test_stepped_to_its_end_it_is_polydem_run_bit_for_bit(example, cli, tmp_path):
    last = final_cli_world(cli, EXAMPLES / example, tmp_path / "cli")
    sim = polydem.Simulation(polydem.Scene.from_file(EXAMPLES / example), threads=2)
    sim.run()
    assert sim.done and sim.step_count == last.step
    np.testing.assert_array_equal(sim.positions, last.positions)
    np.testing.assert_array_equal(sim.velocities, last.velocities)
    np.testing.assert_array_equal(sim.angles, last.angles)
    np.testing.assert_array_equal(sim.angular_velocities, last.angular_velocities)
    assert sim.world.state_hash() == last.world.state_hash()


def test_any_split_of_the_steps_gives_the_same_bits():
    whole = polydem.Simulation(polydem.Scene.from_file(IMPACT), threads=1)
    whole.step(1500)
    split = polydem.Simulation(polydem.Scene.from_file(IMPACT), threads=2)
    while split.step_count < 1500:
        split.step(min(7, 1500 - split.step_count))
    assert split.world.state_hash() == whole.world.state_hash()


def test_arrays_in_tag_order():
    sim = polydem.Simulation(polydem.Scene.from_file(IMPACT), threads=1)
    sim.step(10)
    assert sim.time == pytest.approx(10 * 1e-6)
    assert list(sim.tags) == [0, 1]
    assert sim.positions.shape == (2, 2) and sim.velocities.shape == (2, 2) and sim.forces.shape == (2, 2)
    assert sim.angles.shape == (2,)
    assert sim.positions[0, 0] < 0 < sim.positions[1, 0]  # the file's first grain starts on the left
    assert sim.velocities[0, 0] == pytest.approx(1.0, abs=1e-3)
    assert [p.shape for p in sim.polygons] == [(6, 2), (6, 2)]


def test_contacts_are_a_structured_array_and_the_forces_balance():
    sim = polydem.Simulation(polydem.Scene.from_file(IMPACT), threads=1)
    contacts = sim.contacts()
    assert contacts.dtype.names == (
        "a", "b", "area", "point_x", "point_y", "normal_x", "normal_y",
        "normal_force", "tangential_force", "tangential_spring",
    )
    while len(contacts) == 0:
        sim.step(50)
        contacts = sim.contacts()
    c = contacts[0]
    assert (c["a"], c["b"]) == (0, 1) and c["area"] > 0 and c["normal_force"] > 0
    assert np.hypot(c["normal_x"], c["normal_y"]) == pytest.approx(1.0)
    # No gravity: the two grains' forces are equal and opposite.
    np.testing.assert_allclose(sim.forces[0], -sim.forces[1], atol=1e-9 * abs(sim.forces).max())


def test_energy_ledger_of_the_drive():
    sim = polydem.Simulation(polydem.Scene.from_file(IMPACT), threads=1)
    sim.run()
    e = sim.energy()
    assert e["ledger"] and e["initial"] > 0
    assert e["kinetic"] == pytest.approx(e["kinetic_translational"] + e["kinetic_rotational"])
    assert abs(e["balance"]) < 1e-3 * e["initial"]


def test_checkpoint_and_load_go_on_bit_for_bit(tmp_path):
    whole = polydem.Simulation(polydem.Scene.from_file(IMPACT), threads=1)
    whole.step(1200)
    sim = polydem.Simulation(polydem.Scene.from_file(IMPACT), threads=1)
    sim.step(500)
    sim.save_checkpoint(tmp_path / "sim.zip")
    again = polydem.Simulation.load(tmp_path / "sim.zip", threads=2)
    assert again.step_count == 500
    again.step(700)
    assert again.world.state_hash() == whole.world.state_hash()


def test_load_of_a_damaged_checkpoint_is_a_file_error(tmp_path):
    (tmp_path / "bad.zip").write_bytes(b"not a checkpoint")
    with pytest.raises(polydem.FileError):
        polydem.Simulation.load(tmp_path / "bad.zip")


def test_write_vtk_is_the_snapshot_of_polydem_run(cli, tmp_path):
    last = final_cli_world(cli, IMPACT, tmp_path / "cli")
    sim = polydem.Simulation(polydem.Scene.from_file(IMPACT), threads=1)
    sim.run()
    sim.write_vtk(tmp_path / "contacts.vtp", contacts=True)
    cli_file = tmp_path / "cli" / "snapshots" / f"contacts-{last.step:012d}.vtp"
    assert (tmp_path / "contacts.vtp").read_bytes() == cli_file.read_bytes()
    sim.write_vtk(tmp_path / "grains.vtp")
    assert (tmp_path / "grains.vtp").read_bytes().startswith(b"<?xml")


def test_every_calls_a_measurement_on_the_simulated_clock():
    sim = polydem.Simulation(polydem.Scene.from_file(IMPACT), threads=1)
    gap = sim.every(5e-4, lambda s: {"separation": float(np.hypot(*(s.positions[1] - s.positions[0])))})
    sim.run()
    table = gap.table
    assert list(table["step"]) == [500, 1000, 1500, 2000]
    assert list(table.columns) == ["step", "time_s", "separation"]
    assert (table["separation"] > 0).all()


def test_a_preset_as_a_scene():
    scene = polydem.Scene.from_preset("tiny", set={"deposition.grains_below": 20, "deposition.grains_above": 40})
    sim = polydem.Simulation(scene, threads=1)
    sim.step(100)
    assert sim.stage == "deposit" and sim.step_count == 100
    assert len(sim.driven_tags) == 0 or all(t in list(sim.tags) for t in sim.driven_tags)
    assert "[scene]" in scene.to_toml()


def test_a_blow_up_raises_blow_up_error_with_its_diagnosis():
    scene = polydem.Scene.from_file(IMPACT, set={"scene.max_overlap_fraction": 1e-9})
    sim = polydem.Simulation(scene, threads=1)
    # The state is checked after every call (and every 2000 steps): this overlap lasts
    # only while the grains touch, so the steps are taken a few at a time.
    with pytest.raises(polydem.BlowUpError) as raised:
        while not sim.done:
            sim.step(10)
    assert isinstance(raised.value, RuntimeError)
    # A limit far below a settled bed's overlaps is itself the setting at fault.
    assert raised.value.setting == "scene.max_overlap_fraction" and raised.value.suggested_value == "0.2"
    assert "overlap" in raised.value.what
    assert raised.value.step == sim.step_count


PUSHER = """[scene]
duration = 0.01
dt = 1e-6
gravity = [0.0, 0.0]

[[material]]
name = "m"
density = 5000.0

[[contact]]
youngs_modulus = 1e8
damping = 0.3
mu = 0.5

[[grain]]
corners = 6
radius = 0.01
position = [0.0, 0.0]
material = "m"

[[driven]]
corners = 4
radius = 0.01
position = [0.05, 0.0]
velocity = [0.0, 0.0]
material = "m"
"""


def test_set_velocity_steers_a_driven_body():
    sim = polydem.Simulation(polydem.Scene.from_toml(PUSHER), threads=1)
    (driven,) = sim.driven_tags
    start, start_angle = sim.positions[driven].copy(), sim.angles[driven]
    sim.set_velocity(driven, (-1.0, 0.0), omega=2.0)
    sim.step(1000)
    np.testing.assert_allclose(sim.positions[driven] - start, [-1e-3, 0.0], atol=1e-12)
    assert sim.angles[driven] - start_angle == pytest.approx(2e-3)
    sim.follow_table(driven)  # the table's constant [0, 0]
    held = sim.positions[driven].copy()
    sim.step(100)
    np.testing.assert_array_equal(sim.positions[driven], held)
    with pytest.raises(polydem.ConfigError, match="not a driven body"):
        sim.set_velocity(0, (1.0, 0.0))


BOX = """[scene]
duration = 0.5
dt = 1e-5
gravity = [0.0, -9.81]

[[material]]
name = "sand"
density = 2500.0

[[material]]
name = "light"
density = 500.0

[[contact]]
youngs_modulus = 1e7
damping = 5.0
mu = 0.5

[[wall]]
rectangle = [[-0.1, -0.02], [0.1, 0.0]]
material = "sand"

[[grain]]
frame = "world"
vertices = [[-0.01, 0.0], [0.01, 0.0], [0.01, 0.02], [-0.01, 0.02]]
material = "sand"
"""

SQUARE = [(-0.01, -0.01), (0.01, -0.01), (0.01, 0.01), (-0.01, 0.01)]


def resting_box():
    sim = polydem.Simulation(polydem.Scene.from_toml(BOX), threads=1)
    sim.step(3000)  # the grain settles on the floor
    return sim


def test_add_polygon_falls_and_lands_on_the_resting_grain():
    sim = resting_box()
    below = sim.positions[0].copy()
    assert np.abs(sim.velocities[0]).max() < 1e-3
    tags_before = list(sim.tags)
    tag = sim.add_polygon(SQUARE, position=(0.0, 0.06), material="sand")
    assert tag > max(tags_before) and list(sim.tags) == sorted(tags_before + [tag])
    assert sim.source_of(tag) == "add_polygon[0]"
    new = list(sim.tags).index(tag)
    np.testing.assert_allclose(sim.positions[new], [0.0, 0.06])
    assert sim.world.masses[new] == pytest.approx(2500.0 * 4e-4)
    sim.step(200)
    assert sim.positions[new, 1] < 0.06 and sim.velocities[new, 1] < 0  # it falls at once
    sim.step(20000)
    # On top of the lower grain: its centre a grain's height above the other's, at rest.
    assert sim.positions[new, 1] == pytest.approx(below[1] + 0.02, abs=2e-4)
    assert abs(sim.positions[new, 0]) < 1e-3 and np.abs(sim.velocities[new]).max() < 2e-2
    pairs = {(int(c["a"]), int(c["b"])) for c in sim.contacts()}
    assert (0, tag) in pairs


def test_add_polygon_takes_the_materials_density_or_its_own():
    sim = resting_box()
    light = sim.add_polygon(SQUARE, position=(0.05, 0.05), material="light", angle=0.3, velocity=(0.1, 0.0))
    own = sim.add_polygon([(0.1, 0.1), (0.12, 0.1), (0.11, 0.12)], density=1000.0, material=1)
    index = list(sim.tags).index
    assert sim.world.masses[index(light)] == pytest.approx(500.0 * 4e-4)
    assert sim.world.masses[index(own)] == pytest.approx(1000.0 * 2e-4)
    assert sim.angles[index(light)] == pytest.approx(0.3)
    np.testing.assert_allclose(sim.velocities[index(light)], [0.1, 0.0])
    # Corners given clockwise are taken as the same polygon.
    cw = sim.add_polygon(SQUARE[::-1], position=(-0.05, 0.05))
    assert sim.polygons[list(sim.tags).index(cw)].shape == (4, 2)


@pytest.mark.parametrize(
    "vertices, reason",
    [
        ([(0, 0), (0.02, 0), (0.01, 0.005), (0.02, 0.02), (0, 0.02)], "not a strictly convex polygon"),
        ([(0, 0), (0.01, 0.01), (0.02, 0.02)], "degenerate"),
        ([(0, 0), (0.02, 0), (0.02, 0.02), (0.01, 0.02), (0, 0.02)], "no three in a line"),
        ([(0, 0), (0.02, 0)], "a grain needs 3 to 64"),
        ([(0, 0), (0.02, float("nan")), (0, 0.02)], "not a finite point"),
        ([0.0, 1.0, 2.0], "K x 2"),
    ],
)
def test_add_polygon_refuses_a_bad_polygon_naming_the_reason(vertices, reason):
    sim = resting_box()
    with pytest.raises(polydem.ConfigError, match=reason):
        sim.add_polygon(vertices, position=(0.0, 0.05))
    assert len(sim.tags) == 2  # nothing was added


def test_add_polygon_refuses_bad_settings():
    sim = resting_box()
    for kwargs, reason in [
        ({"material": "glass"}, "no material 'glass' in the scene; its materials are 'sand', 'light'"),
        ({"material": 7}, "no material 7"),
        ({"density": -1.0}, "density must be a positive"),
        ({"velocity": (float("inf"), 0.0)}, "velocity is not a finite number"),
        ({"position": ("a", 0.0)}, "must be numbers"),
    ]:
        with pytest.raises(polydem.ConfigError, match=reason):
            sim.add_polygon(SQUARE, **{"position": (0.0, 0.05), **kwargs})
    assert len(sim.tags) == 2


def test_a_checkpoint_after_add_polygon_goes_on_bit_for_bit(tmp_path):
    live = resting_box()
    tag = live.add_polygon(SQUARE, position=(0.0, 0.06), omega=1.0)
    live.step(100)
    live.save_checkpoint(tmp_path / "sim.zip")
    live.step(3000)
    loaded = polydem.Simulation.load(tmp_path / "sim.zip", threads=2)
    assert tag in list(loaded.tags) and loaded.source_of(tag) == "add_polygon[0]"
    loaded.step(3000)
    assert loaded.world.state_hash() == live.world.state_hash()
    np.testing.assert_array_equal(loaded.positions, live.positions)


def test_a_checkpoint_keeps_the_steering(tmp_path):
    live = polydem.Simulation(polydem.Scene.from_toml(PUSHER), threads=1)
    (driven,) = live.driven_tags
    live.set_velocity(driven, (-0.7, 0.1), omega=1.5)
    live.step(400)
    live.save_checkpoint(tmp_path / "steered.zip")
    live.step(2000)  # the pusher reaches the grain
    loaded = polydem.Simulation.load(tmp_path / "steered.zip", threads=1)
    loaded.step(2000)
    assert loaded.world.state_hash() == live.world.state_hash()
    np.testing.assert_array_equal(loaded.positions, live.positions)
    # Given back to its table, the state saved says so: a loaded copy follows the table.
    live.follow_table(driven)
    live.save_checkpoint(tmp_path / "table.zip")
    live.step(300)
    again = polydem.Simulation.load(tmp_path / "table.zip", threads=1)
    again.step(300)
    assert again.world.state_hash() == live.world.state_hash()


def test_set_velocity_refuses_a_value_that_is_not_finite():
    sim = polydem.Simulation(polydem.Scene.from_toml(PUSHER), threads=1)
    with pytest.raises(polydem.ConfigError, match="must be finite"):
        sim.set_velocity(sim.driven_tags[0], (float("nan"), 0.0))
