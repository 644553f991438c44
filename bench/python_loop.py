"""The cost of stepping from Python: a Python loop of sim.step(1000) against `polydem run`
of the same scene, side by side on the same machine, as one CSV row each.

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_loop.py [SCENE.toml] [--threads N]

Both step the same Scene of the library with the same steps (the state at the end is
compared bit for bit); `polydem run` also writes its tables and snapshots, so its figure
is the lower bound of the two only when writing costs little. Particle-steps count the
dynamic bodies of each step.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import polydem

ROOT = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", nargs="?", default=str(ROOT / "examples" / "hexagon_pullout.toml"))
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--polydem", default=str(ROOT / "build" / "release" / "apps" / "polydem" / "polydem"))
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as work:
        start = time.perf_counter()
        subprocess.run([args.polydem, "run", args.scene, "--out", os.path.join(work, "cli"), "--threads",
                        str(args.threads)], check=True, capture_output=True)
        cli_wall = time.perf_counter() - start
        cli_last = polydem.Run(os.path.join(work, "cli")).snapshots()[-1]

    sim = polydem.Simulation(polydem.Scene.from_file(args.scene), threads=args.threads)
    particle_steps = 0
    start = time.perf_counter()
    while not sim.done:
        grains = int((sim.world.motions == 0).sum())
        particle_steps += grains * sim.step(1000)
    py_wall = time.perf_counter() - start
    same = sim.world.state_hash() == cli_last.world.state_hash()
    load = os.getloadavg()[0]
    print("how,threads,steps,wall_s,particle_steps_per_s,same_final_state,load_average")
    print(f"polydem run,{args.threads},{sim.step_count},{cli_wall:.3f},{particle_steps / cli_wall:.4g},{same},{load:.2f}")
    print(f"python step(1000),{args.threads},{sim.step_count},{py_wall:.3f},{particle_steps / py_wall:.4g},{same},{load:.2f}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
