"""A sweep over the friction coefficient mu, read into one DataFrame.

    python3 examples/python/mu_sweep.py [--out DIR] [--mu 0.25,0.5] [--set KEY=VALUE ...]

polydem.sweep runs one run directory per value, as `polydem sweep` does (a run per
point, the deposited bed shared), and returns sweep.csv; the pullout.csv of every point
is then read into one long DataFrame with a column for mu, ready for groupby and plots.
"""

import argparse
from pathlib import Path

import pandas as pd

import polydem


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/python-mu-sweep", help="the sweep's folder")
    parser.add_argument("--mu", default="0.25,0.5", help="the values of contact.mu, comma-separated")
    parser.add_argument("--set", action="append", default=[], help="KEY=VALUE for every run (repeatable)")
    args = parser.parse_args()

    settings = dict(s.split("=", 1) for s in args.set)
    settings["contact.mu"] = [float(mu) for mu in args.mu.split(",")]
    table = polydem.sweep("tiny", set=settings, out=args.out, progress=False)

    curves = []
    for point in sorted(p for p in Path(args.out).iterdir() if (p / "pullout.csv").is_file()):
        run = polydem.Run(point)
        curve = run.pullout
        curve.insert(0, "mu", run.config["contact"]["mu"])
        curves.append(curve)
    curves = pd.concat(curves, ignore_index=True)
    curves.to_csv(Path(args.out) / "all_pullouts.csv", index=False)
    print(table.to_string())
    print(curves.groupby("mu")["force_y_N"].agg(["count", "mean", "max"]).to_string())


if __name__ == "__main__":
    main()
