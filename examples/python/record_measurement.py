"""A measurement of one's own at every record of a pullout, with polydem.run(on_record=...).

    python3 examples/python/record_measurement.py [--out DIR] [--preset tiny] [--set KEY=VALUE ...]

At each record of the plate (every pull.record_interval) the function below gets the
world and the record (dh, force, time, ...) and measures the grains that move up with
the plate: the "co-moving block" of the paper, the grains above the plate whose upward
speed is more than half the plate's. It returns their number, the width of the block at
its base and its mean height above the plate; polydem collects the rows into
DIR/python_measurements.csv beside pullout.csv (Run.measurements). An exception in the
function would stop the run there with its checkpoint written (Run(DIR).resume() goes
on).
"""

import argparse

import numpy as np

import polydem


def co_moving_block(world, record):
    """The grains above the plate that move up with it, at this record."""
    plate = list(world.tags).index(record["tag"])
    corners = world.polygons[plate]
    left, right, top = corners[:, 0].min(), corners[:, 0].max(), corners[:, 1].max()
    plate_speed = world.velocities[plate, 1]
    x, y = world.positions[:, 0], world.positions[:, 1]
    above = (world.motions == 0) & (y > top)
    if plate_speed > 0:
        moving = above & (world.velocities[:, 1] > 0.5 * plate_speed)
    else:
        moving = np.zeros_like(above)  # the first record: the plate has not started
    base = moving & (y < top + 0.1 * (right - left))
    return {
        "co_moving_grains": int(moving.sum()),
        "block_base_width_m": float(np.ptp(x[base])) if base.any() else 0.0,
        "block_mean_height_m": float((y[moving] - top).mean()) if moving.any() else 0.0,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/python-record-measurement", help="the run directory")
    parser.add_argument("--preset", default="tiny")
    parser.add_argument("--set", action="append", default=[], help="KEY=VALUE (repeatable), as --set")
    args = parser.parse_args()

    run = polydem.run(args.preset, out=args.out, set=args.set, force=True, progress=False,
                      on_record=co_moving_block)
    table = run.measurements
    print(f"{len(table)} records measured into {run.directory / polydem.MEASUREMENTS_CSV}")
    print(table[["dh_m", "force_y_N", "co_moving_grains", "block_base_width_m"]].tail().to_string(index=False))


if __name__ == "__main__":
    main()
