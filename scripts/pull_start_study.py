#!/usr/bin/env python3
"""The pull's start, measured: mu_eff of each sampling box and the plate force from dh = 0
over the first millimetres of a sweep over deposition.relax_time and
deposition.plate_during_upper (docs/pull-start.md gives the sweep's command).

Usage: pull_start_study.py SWEEP_DIR [--figure FILE.png]
Prints a Markdown table; with --figure (needs matplotlib) draws mu_eff of each box
and the plate force against dh, one line per run. Standard library otherwise.
"""
import argparse
import csv
import math
import pathlib
import sys
import tomllib

BOXES = ["1", "2", "3", "c", "b"]


def read_run(folder):
    with open(folder / "run.toml", "rb") as f:
        config = tomllib.load(f)
    pull = list(csv.DictReader(open(folder / "pullout.csv")))
    boxes = {}
    for row in csv.DictReader(open(folder / "boxes.csv")):
        boxes.setdefault(row["box"], []).append(row)
    return config, pull, boxes


def at_dh(rows, dh):
    """The first row whose dh reaches dh (the last one if none does)."""
    for row in rows:
        if float(row["dh_m"]) >= dh:
            return row
    return rows[-1]


def mean_between(rows, key, lo, hi):
    values = [float(r[key]) for r in rows if lo <= float(r["dh_m"]) <= hi and r[key] != ""]
    return sum(values) / len(values) if values else math.nan


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep")
    parser.add_argument("--figure")
    args = parser.parse_args()
    runs = []
    for folder in sorted(pathlib.Path(args.sweep).iterdir()):
        if (folder / "boxes.csv").exists() and (folder / "run.toml").exists():
            runs.append(read_run(folder))
    if not runs:
        sys.exit(f"pull_start_study: no finished run directories in {args.sweep}")
    runs.sort(key=lambda r: (r[0]["deposition"].get("plate_during_upper", "held"),
                             r[0]["deposition"]["relax_time"]))

    print("| plate | relax (s) | F(0) (N) | F(1e-4 s) (N) | peak F (N) at dh (mm) | "
          + " | ".join(f"mu_eff {b}: dh=0 / 1st / 0.5-1 mm" for b in BOXES) + " |")
    print("|" + "---|" * (5 + len(BOXES)))
    for config, pull, boxes in runs:
        plate = config["deposition"].get("plate_during_upper", "held")
        relax = config["deposition"]["relax_time"]
        force = [float(r["force_y_N"]) for r in pull]
        peak = max(range(len(force)), key=lambda k: force[k])
        cells = [plate, f"{relax:g}", f"{force[0]:.0f}", f"{force[1]:.0f}",
                 f"{force[peak]:.0f} at {1e3 * float(pull[peak]['dh_m']):.2f}"]
        for b in BOXES:
            rows = boxes[b]
            cells.append(f"{float(rows[0]['mu_eff']):.2f} / {float(rows[1]['mu_eff']):.2f} / "
                         f"{mean_between(rows, 'mu_eff', 0.5e-3, 1e-3):.2f}")
        print("| " + " | ".join(cells) + " |")

    if args.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(2, 3, figsize=(13, 7), sharex=True)
        panels = [("force", None)] + [("mu_eff", b) for b in BOXES]
        for ax, (what, box) in zip(axes.flat, panels):
            for config, pull, boxes in runs:
                plate = config["deposition"].get("plate_during_upper", "held")
                relax = config["deposition"]["relax_time"]
                rows = pull if box is None else boxes[box]
                dh = [1e3 * float(r["dh_m"]) for r in rows]
                y = [float(r["force_y_N" if box is None else "mu_eff"]) for r in rows]
                ax.plot(dh, y, lw=0.8, ls="-" if plate == "held" else "--",
                        label=f"{plate}, relax {relax:g} s")
            ax.set_title("plate force F (N)" if box is None else f"mu_eff, box {box}")
            ax.set_xscale("symlog", linthresh=0.01)
            ax.grid(alpha=0.3)
        for ax in axes[1]:
            ax.set_xlabel("dh (mm)")
        axes[0][0].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(args.figure, dpi=110)


if __name__ == "__main__":
    main()
