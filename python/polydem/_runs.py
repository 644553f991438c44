"""Runs from Python (polydem.run, Run.resume) and the run directories they write (Run).

A run here is `polydem run` itself (the C++ entry point the command line calls), so its
tables are the command line's byte for byte; figures and report.html, which the command
line draws from those tables, are not drawn while it runs (Run.analyze() and
Run.report() draw them afterwards, as `polydem analyze DIR` and `polydem report DIR` do).
A function given as on_record measures at every body record; its rows go to
python_measurements.csv in the run directory (Run.measurements).
"""

import json
import numbers
import os
from pathlib import Path

from . import _polydem
from ._settings import assignments, sweep_assignments

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib


def _is_file(what):
    """Whether `what` names a file rather than a preset (preset names are bare words)."""
    return str(what).endswith(".toml") or os.path.sep in str(what) or Path(what).exists()


def _default_out(what):
    """The command line's default run directory: out/<preset>, for a file out/<its
    [run] preset> or, for a scene, out/<file name>."""
    if not _is_file(what):
        return os.path.join("out", str(what))
    try:
        with open(what, "rb") as f:
            table = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError):
        return os.path.join("out", "default")  # the C++ side reports the file's problem
    if "scene" in table:
        return os.path.join("out", Path(what).stem)
    return os.path.join("out", table.get("run", {}).get("preset", "default"))


#: The table of on_record's rows, in the run directory.
MEASUREMENTS_CSV = "python_measurements.csv"
#: Its first columns, from the record; the function's keys follow.
_RECORD_COLUMNS = ("record", "time_s", "dh_m", "force_y_N")


class _RecordMeasurements:
    """on_record's function, called by the run at every body record, and its rows."""

    def __init__(self, function):
        if not callable(function):
            raise TypeError("on_record: give a function f(world, record) that returns a dict of numbers")
        self.function = function
        self.rows = []
        self.first_record = None  # the number of this session's first record

    def __call__(self, world, record):
        if self.first_record is None:
            self.first_record = record["index"]
        value = self.function(world, record)
        if value is None:
            return  # nothing measured at this record
        if not isinstance(value, dict):
            raise TypeError(f"on_record returned {type(value).__name__}; return a dict of numbers (or None)")
        row = dict(zip(_RECORD_COLUMNS, (record["index"], record["time"], record["dh"], record["force"])))
        for key, number in value.items():
            if not isinstance(key, str) or key in row:
                raise ValueError(f"on_record returned the key {key!r}; keys are names other than "
                                 f"{', '.join(_RECORD_COLUMNS)}")
            if not isinstance(number, numbers.Number):
                raise TypeError(f"on_record returned {key!r}: {number!r}; each value must be a number")
            row[key] = number
        self.rows.append(row)

    def write(self, directory, resumed):
        """python_measurements.csv: a resumed run's earlier rows (those before its first
        new record) and this session's; written whole (a temporary file renamed)."""
        import pandas

        path = Path(directory) / MEASUREMENTS_CSV
        table = pandas.DataFrame(self.rows, columns=None if self.rows else list(_RECORD_COLUMNS))
        if resumed and path.is_file():
            old = pandas.read_csv(path, float_precision="round_trip")
            if self.first_record is not None:
                old = old[old["record"] < self.first_record]
            table = pandas.concat([old, table], ignore_index=True)
        temporary = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        table.to_csv(temporary, index=False)
        os.replace(temporary, path)
        return table


def _measured(start, directory, on_record, resumed):
    """Runs start(watcher) with on_record's watcher and writes its table however the run
    ends (finished, stopped, failed: the rows measured so far), unless it was refused
    before it began (ConfigError, FileError: nothing was written)."""
    if on_record is None:
        start(None)
        return None
    measurements = _RecordMeasurements(on_record)
    try:
        start(measurements)
    except (_polydem.ConfigError, _polydem.FileError):
        raise
    except BaseException:
        measurements.write(directory, resumed)
        raise
    measurements.write(directory, resumed)
    return measurements


def run(preset_or_file, out=None, set=None, threads=0, force=False, progress=None, preset=None,
        on_record=None):
    """Runs a preset (a name, as `polydem presets` lists them) or a configuration or
    scene file (.toml) into the run directory `out`, as `polydem run` does, and returns
    its Run.

    set: {"contact.mu": 0.25} or ["contact.mu=0.25"], as --set. threads: 0 for all
    cores. force: overwrite an existing run directory. progress: None shows the command
    line's progress line on stderr, False nothing, a function gets a dict (stage,
    fraction, simulated_seconds, dh, force, ...) after every chunk of steps; an
    exception it raises stops the run with a checkpoint and is raised here.

    preset: with a file, a preset as well, as `polydem run FILE --preset NAME`, which
    is refused (a file names its preset in [run] preset).

    on_record: a function f(world, record) called at every body record (a pullout's
    plate, a scene's recorded driven body) with the World (read only, valid during the
    call) and the record as a dict (index, time, dh, force, force_x, contacts, d_force,
    the alpha_* and wall_* values of pullout.csv, ...); the dicts of numbers it returns
    become the rows of python_measurements.csv in the run directory (columns record,
    time_s, dh_m, force_y_N, then its keys), Run.measurements. An exception it raises
    stops the run at that record with its checkpoint written and is raised here.

    Ctrl-C stops the run with its checkpoint written (Run(out).resume() goes on) and
    raises KeyboardInterrupt. Bad settings raise ConfigError before anything is
    written; a blow-up raises BlowUpError with its diagnosis as attributes, any other
    failure RunError.
    """
    is_file = preset is not None or _is_file(preset_or_file)
    directory = str(out) if out is not None else _default_out(preset_or_file)
    _measured(
        lambda watcher: _polydem.run(
            str(preset) if preset is not None else "" if is_file else str(preset_or_file),
            str(preset_or_file) if is_file else "",
            assignments(set),
            directory,
            int(threads),
            bool(force),
            progress,
            watcher,
        ),
        directory,
        on_record,
        resumed=False,
    )
    return Run(directory)


def resume(directory, set=None, threads=0, progress=None, on_record=None):
    """Continues the run in `directory` from its newest checkpoint, as `polydem resume`
    (set: keys a resume may change: time.*, contact.*, ...; progress and on_record as
    for run(): python_measurements.csv keeps the rows of the records before this
    session's first); returns its Run."""
    _measured(
        lambda watcher: _polydem.resume(str(directory), assignments(set), int(threads), progress, watcher),
        directory,
        on_record,
        resumed=True,
    )
    return Run(directory)


def sweep(preset_or_file, set=None, out=None, seeds=None, part=None, threads=0, progress=None, preset=None):
    """A grid of runs, as `polydem sweep`: set {"contact.mu": [0.25, 0.5]} makes an axis
    of each list (a single value goes to every run), seeds a run.seed axis (a list), out
    the sweep's folder (required), part "K/N" a share of the points. Returns sweep.csv as
    a DataFrame (the overlay figures are the command line's: not drawn here). Run again
    after a stop, it goes on where it stopped, as the command line does."""
    import pandas

    is_file = preset is not None or _is_file(preset_or_file)
    seed_list = None if seeds is None else ",".join(str(s) for s in seeds)
    _polydem.sweep(
        str(preset) if preset is not None else "" if is_file else str(preset_or_file),
        str(preset_or_file) if is_file else "",
        sweep_assignments(set),
        seed_list,
        "" if out is None else str(out),  # none: the command line's message
        "" if part is None else str(part),
        int(threads),
        progress,
    )
    return pandas.read_csv(Path(out) / "sweep.csv", float_precision="round_trip")


class Snapshot:
    """One snapshot of a run: the world state of snapshots/state-<step>.pdw with its
    times (snapshots/times.csv). The state is read when first asked for."""

    def __init__(self, path, step, time, pull_time=None, dh=None):
        self.path = Path(path)
        self.step = step
        #: s on the run's clock
        self.time = time
        #: s since the pull started (None before it, and for scenes without body records)
        self.pull_time = pull_time
        #: the plate's displacement (m), None before the pull
        self.dh = dh
        self._world = None

    @property
    def world(self):
        """The snapshot's World (read only)."""
        if self._world is None:
            self._world = _polydem.load_world(str(self.path))
        return self._world

    tags = property(lambda self: self.world.tags, doc="tags, in order")
    positions = property(lambda self: self.world.positions, doc="centres (m), N x 2, in tag order")
    angles = property(lambda self: self.world.angles, doc="cumulative rotation (rad)")
    velocities = property(lambda self: self.world.velocities, doc="m/s, N x 2")
    angular_velocities = property(lambda self: self.world.angular_velocities, doc="rad/s")
    polygons = property(lambda self: self.world.polygons, doc="each body's corners (K x 2 each)")

    def contacts(self):
        """The contacts as World.contacts() gives them."""
        return self.world.contacts()

    def __repr__(self):
        return f"Snapshot(step={self.step}, time={self.time})"


def _optional_float(text):
    return float(text) if text.strip() else None


class Run:
    """A run directory, pullout or scene, as `polydem run` writes it (docs/outputs.md)."""

    def __init__(self, directory):
        self.directory = Path(directory)
        if not (self.directory / "run.toml").is_file():
            raise _polydem.FileError(f"{self.directory}: not a run directory (no run.toml)")

    def _path(self, name):
        return self.directory / name

    def _csv(self, name, **options):
        import pandas

        path = self._path(name)
        if not path.is_file():
            raise _polydem.FileError(f"{path}: no such file")
        # round_trip: each number the double its text names (pandas' fast parser can be
        # one unit in the last place off).
        return pandas.read_csv(path, float_precision="round_trip", **options)

    @property
    def pullout(self):
        """pullout.csv as a DataFrame, its columns as written."""
        return self._csv("pullout.csv")

    @property
    def boxes(self):
        """boxes.csv as a DataFrame (box as text: 1, 2, 3, c, b)."""
        return self._csv("boxes.csv", dtype={"box": str})

    def table(self, name):
        """Any CSV table of the run directory (a scene's trajectories.csv, energy.csv, ...)."""
        return self._csv(name)

    @property
    def summary(self):
        """summary.json as a dict."""
        path = self._path("summary.json")
        try:
            with open(path) as f:
                return json.load(f)
        except FileNotFoundError:
            raise _polydem.FileError(f"{path}: no such file") from None
        except json.JSONDecodeError as e:
            raise _polydem.FileError(f"{path}: not JSON: {e}") from None

    @property
    def config(self):
        """run.toml, the run's whole configuration, as a dict."""
        with open(self._path("run.toml"), "rb") as f:
            return tomllib.load(f)

    @property
    def is_scene(self):
        """Whether the run is a scene (run.toml has a [scene] table)."""
        return "scene" in self.config

    @property
    def measurements(self):
        """python_measurements.csv as a DataFrame: the rows of on_record (run(), resume())."""
        return self._csv(MEASUREMENTS_CSV)

    def resume(self, set=None, threads=0, progress=None, on_record=None):
        """Continues the run from its newest checkpoint, as `polydem resume`; set: keys
        a resume may change (time.*, contact.*, ...); on_record as for polydem.run().
        Returns self."""
        resume(self.directory, set, threads, progress, on_record)
        return self

    def analyze(self, set=None):
        """`polydem analyze DIR`: the force curve's phases and fit into summary.json, the
        figures into figures/, the snapshots of the pull re-analysed into reanalysis/,
        and report.html when output.report is on; the same files as the command. set:
        analysis.* keys (written into run.toml, as --set). Returns the force curve's
        report (the JSON the command prints) as a dict. ConfigError for a run without
        body records, FileError for one whose records have not started."""
        from . import _figures

        return json.loads(_figures.analyze(str(self.directory), assignments(set)))

    def report(self, out=None, frames=40, video=True):
        """`polydem report DIR`: report.html (or `out`) with the settings, the summary,
        every figure and, with video and ffmpeg, the pull animated from at most `frames`
        snapshots. Run analyze() first for the figures. Returns the report's path."""
        from . import _figures

        if isinstance(frames, bool) or not isinstance(frames, int) or not 2 <= frames <= 100_000:
            raise _polydem.ConfigError(f"report: frames = {frames!r} is not a whole number in the range 2 to "
                                       "100000 (--frames)")
        _figures.report([str(self.directory)], "" if out is None else str(out), frames, not video)
        return Path(out) if out is not None else self._path("report.html")

    @property
    def figures(self):
        """The figure files of figures/ and reanalysis/figures/ (PNG, PDF, SVG), sorted;
        empty until analyze() (a run from Python draws none while it runs)."""
        found = []
        for folder in (self._path("figures"), self._path("reanalysis") / "figures"):
            if folder.is_dir():
                found += sorted(p for p in folder.iterdir() if p.suffix in (".png", ".pdf", ".svg"))
        return found

    def snapshots(self):
        """The snapshots in time order (Snapshot each; their states are read lazily)."""
        folder = self._path("snapshots")
        times = {}
        times_csv = folder / "times.csv"
        if times_csv.is_file():
            for line in times_csv.read_text().splitlines()[1:]:
                fields = line.split(",")
                if len(fields) < 2 or not fields[0].isdigit():
                    continue  # a row cut by a crash
                pull = _optional_float(fields[2]) if len(fields) > 2 else None
                dh = _optional_float(fields[3]) if len(fields) > 3 else None
                times[int(fields[0])] = (float(fields[1]), pull, dh)
        snaps = []
        for path in sorted(folder.glob("state-*.pdw")):
            step = int(path.stem.split("-")[1])
            time, pull, dh = times.get(step, (float("nan"), None, None))
            snaps.append(Snapshot(path, step, time, pull, dh))
        snaps.sort(key=lambda s: s.step)
        return snaps

    def __repr__(self):
        return f"Run({str(self.directory)!r})"
