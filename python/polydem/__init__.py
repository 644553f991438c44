"""polydem from Python: runs and their run directories, scenes stepped and inspected.

    import polydem
    run = polydem.run("tiny", out="runs/t", set={"contact.mu": 0.25}, threads=2)
    run.pullout                      # pandas DataFrame of pullout.csv
    sim = polydem.Simulation(polydem.Scene.from_file("examples/two_grain_impact.toml"))
    sim.step(1000); sim.positions

docs/python.md has the whole API. Everything runs the same C++ library as the `polydem`
command line: a run here writes the files `polydem run` writes, bit for bit.
"""

from . import _polydem
from ._bench import BenchBed, bench_bed
from ._polydem import BlowUpError, ConfigError, Error, FileError, RunError, World, load_world
from ._runs import MEASUREMENTS_CSV, Run, Snapshot, resume, run, sweep
from ._simulation import Measurement, Scene, Simulation

__version__ = _polydem.__version__
#: The commit polydem was built from, as `polydem --version` says it.
commit = _polydem.commit


def presets():
    """The presets, name -> summary, as `polydem presets` lists them."""
    return dict(_polydem.presets())


__all__ = [
    "BenchBed",
    "BlowUpError",
    "ConfigError",
    "Error",
    "FileError",
    "MEASUREMENTS_CSV",
    "Measurement",
    "Run",
    "RunError",
    "Scene",
    "Simulation",
    "Snapshot",
    "World",
    "bench_bed",
    "commit",
    "load_world",
    "presets",
    "resume",
    "run",
    "sweep",
]
