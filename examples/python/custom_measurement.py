"""A scene built in Python, with a measurement of its own written as a Python function.

    python3 examples/python/custom_measurement.py [--out DIR] [--duration SECONDS]

Twelve hexagons and squares are dropped into a narrow box; every 5 ms of simulated time
the function below measures the height of the heap, its kinetic energy and the mean
number of contacts per grain (the coordination number), from the world's arrays and its
contact list. The rows go to DIR/heap.csv, the last state to DIR/heap.vtp (ParaView).
"""

import argparse
from pathlib import Path

import numpy as np

import polydem


def scene_text(duration):
    """The scene as a scene file (docs/scenes.md) written from Python."""
    grains = []
    for i in range(12):
        corners = 6 if i % 2 == 0 else 4
        x = 0.008 + 0.014 * (i % 4)
        y = 0.012 + 0.016 * (i // 4)
        grains.append(
            f"[[grain]]\ncorners = {corners}\nradius = 0.006\nposition = [{x}, {y}]\n"
            f"angle = {0.3 * i}\nmaterial = \"grain\"\n"
        )
    walls = "".join(
        f"[[wall]]\nrectangle = {r}\nmaterial = \"grain\"\n"
        for r in ("[[-0.01, -0.01], [0.0, 0.12]]", "[[0.0, -0.01], [0.058, 0.0]]", "[[0.058, -0.01], [0.068, 0.12]]")
    )
    return f"""[scene]
name = "heap of twelve"
duration = {duration}
dt = 1e-5
gravity = [0.0, -9.81]

[[material]]
name = "grain"
density = 2000.0

[[contact]]
youngs_modulus = 1e7
damping = 0.3
mu = 0.4

{walls}
{"".join(grains)}"""


def heap_measure(sim):
    """What a row holds: the function sees the whole Simulation, read only."""
    dynamic = sim.world.motions == 0
    tops = [p[:, 1].max() for p, d in zip(sim.polygons, dynamic) if d]
    contacts = sim.contacts()
    grains = set(np.flatnonzero(dynamic))
    grain_contacts = sum(1 for c in contacts for t in (c["a"], c["b"]) if t in grains)
    return {
        "heap_height_m": float(max(tops)),
        "kinetic_J": sim.energy()["kinetic"],
        "coordination": grain_contacts / len(grains),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/python-heap", help="folder for heap.csv and heap.vtp")
    parser.add_argument("--duration", type=float, default=0.3, help="simulated seconds (default 0.3)")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    sim = polydem.Simulation(polydem.Scene.from_toml(scene_text(args.duration)), threads=2)
    heap = sim.every(0.005, heap_measure)
    sim.run()
    heap.table.to_csv(out / "heap.csv", index=False)
    sim.write_vtk(out / "heap.vtp")
    last = heap.table.iloc[-1]
    print(f"{len(heap.table)} rows in {out / 'heap.csv'}; at t = {last.time_s:.3f} s the heap is "
          f"{last.heap_height_m * 100:.2f} cm high, Z = {last.coordination:.2f}")


if __name__ == "__main__":
    main()
