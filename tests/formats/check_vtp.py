#!/usr/bin/python3
"""Reads polydem's snapshot files with VTK itself, as ParaView would, and checks them.

  check_vtp.py vtp FILE [--points N] [--polys N] [--lines N]
                        [--cell-array NAME:COMPONENTS]... [--dump OUT]
      Reads FILE with vtkXMLPolyDataReader; fails on any VTK error or warning, on counts
      other than those given, on a cell array missing, of another size or component
      count, or present but not named (when --cell-array is given), on a point off the
      z = 0 plane, on a polygon with fewer than 3 corners or not counter-clockwise, and
      on a line with fewer than 2 points. --dump writes what VTK read, for the C++ test
      to compare with the World: a header line "cells <names with :components>", then
      one line per cell: its point count, the x y z of its points, then the values of
      the cell arrays in header order.

  check_vtp.py pvd FILE --entry TIME:NAME...
      Parses the .pvd collection as XML, checks that it lists exactly these entries in
      this order, and reads each listed file (relative to the .pvd's folder) with VTK.

Exit status 0 when everything holds, 1 with the reasons on stderr otherwise.
Needs the Debian package python3-vtk9 (scripts/setup.sh installs it).
"""

import argparse
import math
import os
import sys
import xml.etree.ElementTree as ElementTree

import vtk


def read_polydata(path):
    """The vtkPolyData in `path`, and the text of every VTK error or warning raised."""
    messages = vtk.vtkStringOutputWindow()
    vtk.vtkOutputWindow.SetInstance(messages)
    reader = vtk.vtkXMLPolyDataReader()
    errors = []
    reader.AddObserver("ErrorEvent", lambda obj, event: errors.append("reader error event"))
    reader.SetFileName(path)
    reader.Update()
    text = messages.GetOutput().strip()
    if text:
        errors.append(text)
    if not reader.CanReadFile(path):
        errors.append(f"{path}: vtkXMLPolyDataReader cannot read this file")
    return reader.GetOutput(), errors


def cell_point_ids(cells):
    """Point ids of each cell of a vtkCellArray, as lists."""
    result = []
    ids = vtk.vtkIdList()
    cells.InitTraversal()
    while cells.GetNextCell(ids):
        result.append([ids.GetId(i) for i in range(ids.GetNumberOfIds())])
    return result


def signed_area(points):
    area = 0.0
    for i, (x0, y0, _) in enumerate(points):
        x1, y1, _ = points[(i + 1) % len(points)]
        area += x0 * y1 - x1 * y0
    return 0.5 * area


def check_vtp(args):
    problems = []
    data, errors = read_polydata(args.file)
    problems += errors
    if problems:
        return problems

    counts = {
        "points": data.GetNumberOfPoints(),
        "polys": data.GetNumberOfPolys(),
        "lines": data.GetNumberOfLines(),
        "verts": data.GetNumberOfVerts(),
        "strips": data.GetNumberOfStrips(),
    }
    cells = data.GetNumberOfCells()
    for name in ("points", "polys", "lines"):
        expected = getattr(args, name)
        if expected is not None and counts[name] != expected:
            problems.append(f"{name}: expected {expected}, read {counts[name]}")
    if counts["verts"] or counts["strips"]:
        problems.append(f"unexpected verts ({counts['verts']}) or strips ({counts['strips']})")

    cell_data = data.GetCellData()
    arrays = {}
    for i in range(cell_data.GetNumberOfArrays()):
        array = cell_data.GetAbstractArray(i)
        arrays[array.GetName()] = array
    wanted = []
    for spec in args.cell_array:
        name, _, components = spec.partition(":")
        wanted.append(name)
        array = arrays.get(name)
        if array is None:
            problems.append(f"cell array {name}: missing (present: {sorted(arrays)})")
            continue
        if array.GetNumberOfComponents() != int(components):
            problems.append(f"cell array {name}: {array.GetNumberOfComponents()} components, expected {components}")
        if array.GetNumberOfTuples() != cells:
            problems.append(f"cell array {name}: {array.GetNumberOfTuples()} tuples for {cells} cells")
    if args.cell_array:
        extra = sorted(set(arrays) - set(wanted))
        if extra:
            problems.append(f"cell arrays not expected: {extra}")

    points = data.GetPoints()
    coordinates = [points.GetPoint(i) for i in range(points.GetNumberOfPoints())] if points else []
    if any(z != 0.0 for _, _, z in coordinates):
        problems.append("a point lies off the z = 0 plane")
    if any(not all(math.isfinite(c) for c in p) for p in coordinates):
        problems.append("a point coordinate is not finite")
    polys = cell_point_ids(data.GetPolys())
    lines = cell_point_ids(data.GetLines())
    for index, ids in enumerate(polys):
        if len(ids) < 3:
            problems.append(f"polygon {index}: {len(ids)} corners")
        elif signed_area([coordinates[i] for i in ids]) <= 0.0:
            problems.append(f"polygon {index}: not counter-clockwise")
    for index, ids in enumerate(lines):
        if len(ids) < 2:
            problems.append(f"line {index}: {len(ids)} points")

    names = wanted or sorted(arrays)
    print(f"{args.file}: {counts['points']} points, {counts['polys']} polys, {counts['lines']} lines; cell arrays "
          + ", ".join(f"{n}({arrays[n].GetNumberOfComponents()}x{arrays[n].GetNumberOfTuples()})"
                      for n in names if n in arrays))

    if args.dump and not problems:
        # Cells in VTK's order: vertices, lines, polygons, strips (only lines and polygons here).
        with open(args.dump, "w") as out:
            out.write("cells " + " ".join(f"{n}:{arrays[n].GetNumberOfComponents()}" for n in names) + "\n")
            for cell, ids in enumerate(lines + polys):
                values = [str(len(ids))]
                for i in ids:
                    values += [repr(c) for c in coordinates[i]]
                for n in names:
                    array = arrays[n]
                    values += [repr(array.GetComponent(cell, c)) for c in range(array.GetNumberOfComponents())]
                out.write(" ".join(values) + "\n")
    return problems


def check_pvd(args):
    problems = []
    try:
        root = ElementTree.parse(args.file).getroot()
    except (ElementTree.ParseError, OSError) as error:
        return [f"{args.file}: {error}"]
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        problems.append(f"root is <{root.tag} type={root.get('type')!r}>, expected <VTKFile type='Collection'>")
    listed = [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]
    expected = []
    for entry in args.entry:
        time, _, name = entry.partition(":")
        expected.append((float(time), name))
    if listed != expected:
        problems.append(f"lists {listed}, expected {expected}")
    folder = os.path.dirname(os.path.abspath(args.file))
    for _, name in listed:
        path = os.path.join(folder, name)
        if not os.path.isfile(path):
            problems.append(f"{name}: listed but missing")
            continue
        _, errors = read_polydata(path)
        problems += [f"{name}: {e}" for e in errors]
    print(f"{args.file}: {len(listed)} data sets")
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    kinds = parser.add_subparsers(dest="kind", required=True)
    vtp = kinds.add_parser("vtp")
    vtp.add_argument("file")
    vtp.add_argument("--points", type=int)
    vtp.add_argument("--polys", type=int)
    vtp.add_argument("--lines", type=int)
    vtp.add_argument("--cell-array", action="append", default=[], metavar="NAME:COMPONENTS")
    vtp.add_argument("--dump")
    pvd = kinds.add_parser("pvd")
    pvd.add_argument("file")
    pvd.add_argument("--entry", action="append", default=[], metavar="TIME:NAME")
    args = parser.parse_args()

    problems = check_vtp(args) if args.kind == "vtp" else check_pvd(args)
    for problem in problems:
        print(f"check_vtp: {args.file}: {problem}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
