"""A scene stepped from Python: Scene (its settings) and Simulation (the engine).

A Simulation steps the scene as `polydem run SCENE.toml` does (the same Scene of the C++
library, the same steps), so a simulation stepped to its end holds the bits of the run's
final state, however its steps were split between calls.
"""

import json
import math
import zipfile

from . import _polydem
from ._settings import assignments


class Scene:
    """A scene's settings, checked as `polydem run` checks them: bad ones raise
    ConfigError with the command line's message."""

    def __init__(self, spec):
        self._spec = spec

    @classmethod
    def from_file(cls, path, set=None):
        """A scene file (docs/scenes.md); set: overrides as `polydem run FILE --set`."""
        return cls(_polydem.SceneSpec.from_file(str(path), assignments(set)))

    @classmethod
    def from_preset(cls, name, set=None):
        """A preset's pullout as a scene (`polydem scene --preset NAME`); set: keys of the
        pullout's configuration."""
        return cls(_polydem.SceneSpec.from_preset(str(name), assignments(set)))

    @classmethod
    def from_toml(cls, text, base_directory=".", set=None, source="<string>"):
        """A scene from TOML text; relative file names in it start at base_directory."""
        return cls(_polydem.SceneSpec.from_toml(text, source, str(base_directory), assignments(set)))

    def to_toml(self):
        """The scene as a scene file, every body written out (a run's run.toml)."""
        return self._spec.to_toml()

    dt = property(lambda self: self._spec.dt, doc="time step (s)")
    duration = property(lambda self: self._spec.duration, doc="scene time to run (s), after any deposits")


class Measurement:
    """What a function called by Simulation.every returned, one row per call."""

    def __init__(self, seconds, function):
        self.seconds = seconds
        self.function = function
        self.rows = []

    @property
    def table(self):
        """The rows as a DataFrame: step, time_s, then what the function returned (a
        dict's keys as columns, anything else as `value`)."""
        import pandas

        return pandas.DataFrame(self.rows)


class Simulation:
    """A scene in the engine, stepped from Python.

    Arrays are in tag order (grains, then walls, then driven bodies); each read copies
    only the array it returns. The GIL is released while the engine steps; Ctrl-C stops
    step() between two chunks of steps (the state stays whole) with KeyboardInterrupt.
    """

    def __init__(self, scene, threads=0, _state=None):
        if not isinstance(scene, Scene):
            raise TypeError("Simulation(scene): give a polydem.Scene (Scene.from_file, Scene.from_preset)")
        self.scene = scene
        if _state is None:
            self._sim = _polydem.Simulation(scene._spec, int(threads))
        else:
            self._sim = _polydem.Simulation(scene._spec, _state, int(threads))
        self._measurements = []
        self._steering = {}  # tag -> (vx, vy, omega) of set_velocity, saved with the state
        self._added = []  # tags of add_polygon, in order

    # stepping
    def step(self, steps=1):
        """Steps up to `steps` steps (fewer when the scene ends); returns how many were
        taken. Raises BlowUpError at a numerical blow-up, RunError when a deposit that
        did not settle holds the scene."""
        steps = int(steps)
        taken = 0
        while taken < steps and not self.done:
            chunk = steps - taken
            due = [m for m in self._measurements]
            for m in due:
                chunk = min(chunk, m._next - self.step_count)
            if chunk > 0:
                done_now = self._sim.step(chunk)
                taken += done_now
                if done_now == 0:
                    break
            for m in due:
                if self.step_count >= m._next:
                    self._measure(m)
        return taken

    def run(self):
        """Steps to the scene's end; returns the steps taken."""
        taken = 0
        while not self.done:
            taken += self.step(1_000_000)
        return taken

    def every(self, seconds, function):
        """Calls function(simulation) every `seconds` of simulated time from now on, at
        the first step at or past each time; what it returns is kept as a row of the
        returned Measurement (its .table is a DataFrame)."""
        if not seconds > 0:
            raise ValueError("every(seconds, ...): seconds must be > 0")
        m = Measurement(seconds, function)
        m._every_steps = max(1, round(seconds / self.scene.dt))
        m._next = self.step_count + m._every_steps
        self._measurements.append(m)
        return m

    def _measure(self, m):
        value = m.function(self)
        row = {"step": self.step_count, "time_s": self.time}
        if isinstance(value, dict):
            row.update(value)
        elif value is not None:
            row["value"] = value
        m.rows.append(row)
        m._next += m._every_steps

    # state
    world = property(lambda self: self._sim.world, doc="the World, read only (valid while the Simulation lives)")
    done = property(lambda self: self._sim.done, doc="whether the scene has ended")
    stage = property(lambda self: self._sim.stage, doc='"deposit", "run" or "done"')
    time = property(lambda self: self._sim.world.time, doc="simulated time since the start (s)")
    scene_time = property(lambda self: self._sim.scene_time, doc="the scene's clock (s), 0 until deposits end")
    step_count = property(lambda self: self._sim.world.step, doc="steps taken since the start")
    total_steps = property(lambda self: self._sim.total_steps, doc="steps of the scene's clocked stages")
    tags = property(lambda self: self._sim.world.tags)
    positions = property(lambda self: self._sim.world.positions, doc="centres of mass (m), N x 2")
    angles = property(lambda self: self._sim.world.angles, doc="cumulative rotation (rad), N")
    velocities = property(lambda self: self._sim.world.velocities, doc="m/s, N x 2")
    angular_velocities = property(lambda self: self._sim.world.angular_velocities, doc="rad/s, N")
    forces = property(lambda self: self._sim.world.forces, doc="N, N x 2, of the last step")
    polygons = property(lambda self: self._sim.world.polygons, doc="each body's corners (K x 2 each)")
    driven_tags = property(lambda self: list(self._sim.driven_tags), doc="tags of the driven bodies")

    def contacts(self):
        """The contacts as a structured numpy array (World.contacts)."""
        return self._sim.world.contacts()

    def energy(self):
        """Kinetic energy and the energy ledger where it is on (a scene's drive stage)."""
        return self._sim.world.energy()

    def set_velocity(self, tag, velocity, omega=0.0):
        """Drives the driven body `tag` at `velocity` (m/s, a pair) and `omega` (rad/s) in
        the scene's drive stages from the next step on, in place of its table (until
        follow_table). Saved by save_checkpoint: a loaded simulation is steered the same.
        ConfigError for a body that is not driven or a value that is not finite."""
        vx, vy = velocity
        steering = (float(vx), float(vy), float(omega))
        if not all(math.isfinite(v) for v in steering):
            raise _polydem.ConfigError(f"set_velocity: velocity {velocity!r} and omega {omega!r} must be finite")
        self._sim.set_velocity(int(tag), steering[:2], steering[2])
        self._steering[int(tag)] = steering

    def follow_table(self, tag):
        """Gives the driven body `tag` back to its table of velocities."""
        self._sim.follow_table(int(tag))
        self._steering.pop(int(tag), None)

    def add_polygon(self, vertices, density=None, position=None, angle=0.0, velocity=(0.0, 0.0), omega=0.0,
                    material=None):
        """Adds a dynamic grain between steps; returns its tag (the next one: arrays in tag
        order end with it). vertices: its corners in world coordinates (K x 2, 3 to 64
        corners, either way round); position: where its centroid goes (None: where the
        corners put it); angle: turned about its centroid (rad); velocity (m/s), omega
        (rad/s); material: a name or index of the scene's materials (None: the first);
        density: areal (kg/m^2), None: the material's. The candidate list is rebuilt at
        the next step, so the grain collides at once. The grain is part of the state
        (save_checkpoint keeps it); the energy ledger does not book its arrival.
        ConfigError for a polygon that is not strictly convex or is degenerate, naming
        the reason, and for any other bad value."""
        import numpy

        try:
            corners = numpy.asarray(vertices, dtype=float)
        except (TypeError, ValueError):
            corners = None
        if corners is None or corners.ndim != 2 or corners.shape[1] != 2:
            raise _polydem.ConfigError("add_polygon: vertices must be a list of (x, y) corners (K x 2 numbers)")
        try:
            centre = None if position is None else (float(position[0]), float(position[1]))
            speed = (float(velocity[0]), float(velocity[1]))
            mass_density = None if density is None else float(density)
            angle, omega = float(angle), float(omega)
        except (TypeError, ValueError, IndexError) as e:
            raise _polydem.ConfigError(f"add_polygon: position, velocity, angle, omega and density must be "
                                       f"numbers ({e})") from None
        if material is not None and not isinstance(material, (str, int)) and not hasattr(material, "__index__"):
            raise _polydem.ConfigError(f"add_polygon: material must be a name or an index, not {material!r}")
        if material is not None and not isinstance(material, str):
            material = int(material)
        tag = self._sim.add_polygon([(x, y) for x, y in corners.tolist()], centre, angle, mass_density, speed,
                                    omega, material)
        self._added.append(tag)
        return tag

    def source_of(self, tag):
        """Where body `tag` came from ("grain[2]", "wall[0]", "deposit[0]", "add_polygon[0]")."""
        if int(tag) in self._added:
            return f"add_polygon[{self._added.index(int(tag))}]"
        return self._sim.source_of(int(tag))

    # files
    def save_checkpoint(self, path):
        """The scene and its whole state in one file, a zip of scene.toml, state.pdc (the
        sealed state of the command line's checkpoints) and python.json (what only
        Python sets: the steering of set_velocity, the tags of add_polygon);
        Simulation.load(path) goes on bit for bit, steered as this one is."""
        extra = {
            "format": 1,
            "steering": [[tag, *v] for tag, v in sorted(self._steering.items())],
            "added": self._added,
        }
        with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as z:
            z.writestr("scene.toml", self.scene.to_toml())
            z.writestr("state.pdc", self._sim.state())
            # json writes each float in its shortest exact form: the very velocities come back.
            z.writestr("python.json", json.dumps(extra))

    @classmethod
    def load(cls, path, threads=0):
        """A Simulation saved by save_checkpoint; FileError for a file that is not one."""
        try:
            with zipfile.ZipFile(path) as z:
                toml = z.read("scene.toml").decode()
                state = z.read("state.pdc")
                extra = json.loads(z.read("python.json")) if "python.json" in z.namelist() else {}
                steering = [(int(t), float(vx), float(vy), float(w)) for t, vx, vy, w in extra.get("steering", [])]
                added = [int(t) for t in extra.get("added", [])]
        except (OSError, KeyError, ValueError, TypeError, zipfile.BadZipFile) as e:
            raise _polydem.FileError(f"{path}: not a polydem simulation checkpoint ({e})") from None
        sim = cls(Scene.from_toml(toml, source=str(path)), threads, _state=state)
        try:
            for tag, vx, vy, omega in steering:
                sim.set_velocity(tag, (vx, vy), omega)
        except _polydem.ConfigError as e:
            raise _polydem.FileError(f"{path}: python.json steers a body the state does not drive ({e})") from None
        sim._added = added
        return sim

    def write_vtk(self, path, contacts=False):
        """The bodies (or, with contacts=True, the contact network) as a VTK .vtp file."""
        self._sim.write_vtk(str(path), bool(contacts))
