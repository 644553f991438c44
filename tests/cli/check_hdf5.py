"""The HDF5 export of a run read back the way an h5py user reads it, against the run
directory's CSV files (read with the csv module): every table's `columns` attribute is
its CSV header in order, counts are integer datasets, names strings and the rest float64,
every value is the CSV's, and /snapshots iterates in time order, as /snapshot_index
lists it. Prints each failure; exit status 1 if there was one.

Usage: check_hdf5.py FILE.h5 RUN_DIRECTORY
"""
import csv
import glob
import math
import os
import re
import sys

import h5py

LAYOUT_VERSION = 2
# The columns whose dtype is fixed by their file's column table (formats/record_columns.cpp
# for pullout.csv, formats/measurement_columns.cpp for boxes.csv and fields/): counts and names.
COUNTS = {"plate_contacts": "int64", "grains": "int64", "grains_counted": "int64", "contacts": "int64",
          "tag": "uint32"}
NAMES = {"box", "step"}

failures = []


def expect(condition, what):
    if not condition:
        failures.append(what)


def same_float(cell, value):
    if cell == "":
        return math.isnan(value)
    return float(cell) == value  # the same decimal digits, parsed the same way


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def check_table(group, csv_path, where):
    header, body = read_csv(csv_path)
    columns = [str(c) for c in group.attrs.get("columns", [])]
    expect(columns == header, f"{where}: columns attribute {columns} != CSV header {header}")
    expect(sorted(group.keys()) == sorted(header), f"{where}: datasets {sorted(group.keys())} != {sorted(header)}")
    for c, name in enumerate(header):
        if name not in group:
            continue
        dataset = group[name]
        cells = [row[c] for row in body]
        data = dataset[()]
        expect(len(data) == len(cells), f"{where}/{name}: {len(data)} values for {len(cells)} rows")
        if len(data) != len(cells):
            continue
        if name in COUNTS:
            expect(dataset.dtype == COUNTS[name], f"{where}/{name}: dtype {dataset.dtype}, not {COUNTS[name]}")
        if name in NAMES:
            expect(dataset.dtype.kind == "O", f"{where}/{name}: dtype {dataset.dtype}, not strings")
        if dataset.dtype.kind in "iu":
            bad = [r for r, cell in enumerate(cells) if int(cell) != int(data[r])]
            expect(not bad, f"{where}/{name}: rows {bad[:5]} differ from the CSV")
        elif dataset.dtype.kind == "f":
            expect(dataset.dtype == "float64", f"{where}/{name}: dtype {dataset.dtype}")
            bad = [r for r, cell in enumerate(cells) if not same_float(cell, float(data[r]))]
            expect(not bad, f"{where}/{name}: rows {bad[:5]} differ from the CSV")
        else:
            expect(list(dataset.asstr()[()]) == cells, f"{where}/{name}: strings differ from the CSV")
        if dataset.dtype.kind in "iuf":
            expect("units" in dataset.attrs, f"{where}/{name}: no units attribute")


def check_tables(h5, run):
    check_table(h5["pullout"], os.path.join(run, "pullout.csv"), "/pullout")
    check_table(h5["boxes"], os.path.join(run, "boxes.csv"), "/boxes")
    for name, units in [("time_s", "s"), ("dh_m", "m"), ("force_y_N", "N"), ("alpha_deg", "deg"),
                        ("plate_contacts", "1")]:
        expect(h5["pullout"][name].attrs.get("units") == units, f"/pullout/{name} units")
    tables = sorted(glob.glob(os.path.join(run, "fields", "*.csv")))
    expect(len(tables) >= 5, f"fields/ has {len(tables)} tables")
    for table in tables:
        stem = os.path.basename(table)[:-4]
        m = re.match(r"(step-[^-]+)-(.+)$", stem)
        where = f"fields/{m.group(1)}/{m.group(2)}" if m else f"fields/{stem}"
        expect(where in h5, f"no group /{where} for {table}")
        if where in h5:
            check_table(h5[where], table, "/" + where)
    grains = [t for t in tables if t.endswith("-grains.csv")]
    expect(bool(grains), "no fields/step-*-grains.csv to check tag and contacts on")


def check_snapshots(h5, run):
    states = sorted(glob.glob(os.path.join(run, "snapshots", "state-*.pdw")))
    steps = sorted(int(os.path.basename(s)[6:-4]) for s in states)
    expect(len(steps) >= 2, f"{len(steps)} snapshot states")
    names = list(h5["snapshots"])  # h5py's iteration order
    expect(all(re.fullmatch(r"[0-9]{12}", n) for n in names), f"snapshot group names {names} not 12 digits")
    expect([int(n) for n in names] == steps, f"snapshot groups iterate as {names}, states are {steps}")
    group_steps = [int(h5["snapshots"][n].attrs["step"]) for n in names]
    group_times = [float(h5["snapshots"][n].attrs["time_s"]) for n in names]
    expect(group_steps == steps, f"step attributes {group_steps} != {steps}")
    expect(all(a < b for a, b in zip(group_times, group_times[1:])), f"times {group_times} not increasing")

    expect("snapshot_index" in h5, "no /snapshot_index")
    if "snapshot_index" not in h5:
        return
    index = h5["snapshot_index"]
    columns = [str(c) for c in index.attrs.get("columns", [])]
    expect(columns == ["group", "step", "time_s", "pull_time_s", "dh_m"], f"/snapshot_index columns {columns}")
    expect(list(index["group"].asstr()[()]) == names, "/snapshot_index/group is not the groups' order")
    expect(index["step"].dtype == "int64", f"/snapshot_index/step dtype {index['step'].dtype}")
    expect(list(index["step"][()]) == group_steps, "/snapshot_index/step differs from the groups")
    expect(list(index["time_s"][()]) == group_times, "/snapshot_index/time_s differs from the groups")
    with open(os.path.join(run, "snapshots", "times.csv"), newline="") as f:
        times = {int(r["step"]): r for r in csv.DictReader(f)}
    for i, step in enumerate(steps):
        row = times.get(step)
        expect(row is not None, f"step {step} not in times.csv")
        if row is None or i >= len(index["step"]):
            continue
        for name in ["pull_time_s", "dh_m"]:
            expect(same_float(row[name], float(index[name][i])), f"/snapshot_index/{name}[{i}] != times.csv")
            attr = float(h5["snapshots"][names[i]].attrs[name])
            expect(same_float(row[name], attr), f"/snapshots/{names[i]} {name} != times.csv")


def main():
    path, run = sys.argv[1], sys.argv[2]
    with h5py.File(path, "r") as h5:
        expect(int(h5.attrs["layout_version"]) == LAYOUT_VERSION, f"layout_version {h5.attrs['layout_version']}")
        check_tables(h5, run)
        check_snapshots(h5, run)
    for failure in failures:
        print(failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
