"""Checks a screenshot of report.html against the page's expected layout.

Usage: check_screenshot.py SHOT.png WIDTH HEIGHT
The image must have the window's size; its top band (the title and the settings table)
must hold dark text on a light page; further down there must be colour (the figures and
the animation's frame). Prints what it measured; exits 1 on a mismatch.
"""
import sys

import vtk
from vtk.util.numpy_support import vtk_to_numpy

shot, width, height = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
reader = vtk.vtkPNGReader()
reader.SetFileName(shot)
reader.Update()
image = reader.GetOutput()
w, h, _ = image.GetDimensions()
pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3].astype(int)
failures = []
if (w, h) != (width, height):
    failures.append(f"size {w}x{h}, expected {width}x{height}")
top = pixels[: h // 8]
dark = (top.max(axis=2) < 100).mean()
light = (top.min(axis=2) > 200).mean()
rest = pixels[h // 4:]
colour = ((rest.max(axis=2) - rest.min(axis=2)) > 60).mean()
print(f"screenshot {w}x{h}: top band {dark:.3f} dark, {light:.3f} light; below {colour:.3f} coloured")
if not (0.002 < dark < 0.2 and light > 0.6):
    failures.append("the top band is not dark text on a light page")
if colour < 0.003:
    failures.append("no colour below the tables (no figure or frame shown)")
for failure in failures:
    print("screenshot:", failure)
sys.exit(1 if failures else 0)
