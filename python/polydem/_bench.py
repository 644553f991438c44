"""The bed of `polydem bench` stepped from Python (bench/python_stepping.py times it).

bench_bed() builds the very bodies `polydem bench` times (the same library function):
the cached base bed replicated side by side, friction 0.5, the plate moving up through
it; so the state after the same steps is the command line's bit for bit
(`polydem bench --write-state FILE` keeps it for comparison).
"""

from . import _polydem


def _whole(name, value, lowest, highest, option):
    if isinstance(value, bool) or not isinstance(value, int):
        raise _polydem.ConfigError(f"bench_bed: {name} must be a whole number, not {value!r}")
    if not lowest <= value <= highest:
        raise _polydem.ConfigError(f"bench_bed: {name} = {value} is out of range [{lowest}, {highest}] ({option})")
    return value


class BenchBed:
    """The bench bed in the engine: step() advances it with the GIL released, in chunks
    between which Ctrl-C raises KeyboardInterrupt. Arrays are in tag order."""

    def __init__(self, grains=12000, plate=True, base_grains=2000, seed=1, threads=0):
        _whole("grains", grains, 1, 2**31 - 1, "--grains")
        _whole("base_grains", base_grains, 2, 1_000_000, "--base-grains")
        _whole("seed", seed, 0, 2**64 - 1, "the base bed's seed; the command line's is 1")
        _whole("threads", threads, 0, 4096, "--threads; 0: all cores")
        self._bed = _polydem.BenchBed(grains, base_grains, bool(plate), seed, threads)
        self.plate = bool(plate)

    def step(self, steps=1):
        """Advances `steps` steps; returns them."""
        steps = int(steps)
        if steps < 0:
            raise ValueError("step(steps): steps must be >= 0")
        return self._bed.step(steps)

    world = property(lambda self: self._bed.world, doc="the World, read only (valid while the BenchBed lives)")
    threads = property(lambda self: self._bed.threads, doc="threads of the step")
    grains = property(lambda self: self._bed.world.grain_count, doc="grains in the bed (less the plate's room)")
    step_count = property(lambda self: self._bed.world.step, doc="steps taken since the bed was built")
    positions = property(lambda self: self._bed.world.positions, doc="centres of mass (m), N x 2")

    def state_hash(self):
        """The world's state hash (World.state_hash)."""
        return self._bed.world.state_hash()


def bench_bed(grains=12000, plate=True, base_grains=2000, seed=1, threads=0):
    """The bed `polydem bench --grains GRAINS [--no-plate] --base-grains BASE_GRAINS`
    times, as a BenchBed: the base bed of base_grains grains from the bed cache
    (deposited and stored the first time, which takes minutes for 2000 grains), copied
    side by side to about `grains`. threads: 0 for all cores. ConfigError for values
    the command line refuses."""
    return BenchBed(grains, plate, base_grains, seed, threads)
