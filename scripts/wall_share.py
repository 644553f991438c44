#!/usr/bin/env python3
"""How much of the pull the side walls take: for each run directory, the horizontal force
on each side wall at dh = 0, its largest rise during the pull (wall_*_dfx_N of
pullout.csv), and that rise as a fraction of the peak plate force.

Usage: wall_share.py RUN_DIR...   (prints a Markdown table; standard library only)
"""
import csv
import pathlib
import sys


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    print("| run | peak F (N) | left fx(0) (N) | right fx(0) (N) | max left dfx (N) | max right dfx (N) "
          "| max dfx / peak F |")
    print("|---|---|---|---|---|---|---|")
    for name in sys.argv[1:]:
        folder = pathlib.Path(name)
        if not (folder / "pullout.csv").exists():
            continue  # a sweep's figures/ folder, or a run not started
        rows = list(csv.DictReader(open(folder / "pullout.csv")))
        if not rows or "wall_left_dfx_N" not in rows[0]:
            print(f"| {folder.name} | (no wall columns: written by a polydem before them) |||||")
            continue
        peak = max(float(r["force_y_N"]) for r in rows)
        left = max(float(r["wall_left_dfx_N"]) for r in rows)
        right = max(float(r["wall_right_dfx_N"]) for r in rows)
        print(f"| {folder.name} | {peak:.0f} | {float(rows[0]['wall_left_fx_N']):.0f} | "
              f"{float(rows[0]['wall_right_fx_N']):.0f} | {left:+.0f} | {right:+.0f} | "
              f"{max(left, right) / peak:.2f} |")


if __name__ == "__main__":
    main()
