"""Checks that the PDF of a figure draws no line its PNG has not.

Usage: check_pdf_like_png.py FIGURE.png...
Each FIGURE.pdf beside the PNG is rasterised by poppler (pdftoppm) at the PNG's size. The
PDF's ink (pixels clearly not white) that lies further than a few pixels from the PNG's ink
is left over; the two rasterisers differ in anti-aliasing and glyph hinting (a long title
ends a few pixels apart), which leaves small blobs at the edges of text. A stroke the PNG
lacks (the hairline a PDF viewer draws for a zero-area fill, say) leaves long thin
straight pieces instead: any piece of leftover ink longer than MIN_LENGTH pixels and
thinner than MAX_WIDTH fails the check. Prints what it measured; exits 1 on such a line.
"""
import os
import subprocess
import sys
import tempfile

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

# A pixel has ink when one channel is this far below white (0-255): low, as a hairline
# is light once anti-aliased.
INK = 30
# Pixels a stroke of the PDF may lie from one of the PNG (rasterisers' differences).
TOLERANCE = 3
# A straight piece of leftover ink at least this long (px, at 300 dpi about 4 pt) and at
# most this wide (standard deviation across it, px) is a line the PNG has not.
MIN_LENGTH = 50
MAX_WIDTH = 1.5
# Pixels of one piece may be this far apart.
GAP = 2


def read_png(path):
    reader = vtk.vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)
    return pixels[::-1, :, :3].astype(int)


def ink(pixels):
    return (255 - pixels).max(axis=2) > INK


def dilated(mask, radius):
    h, w = mask.shape
    padded = np.pad(mask, radius)
    out = np.zeros_like(mask)
    for dy in range(2 * radius + 1):
        for dx in range(2 * radius + 1):
            out |= padded[dy:dy + h, dx:dx + w]
    return out


def pieces(mask):
    """The pieces of `mask`, each as an array of (y, x): pixels at most GAP apart in x and
    in y are in one piece (a light hairline, anti-aliased, leaves gaps at the threshold)."""
    left = set(zip(*np.nonzero(mask)))
    out = []
    while left:
        stack = [left.pop()]
        piece = []
        while stack:
            y, x = stack.pop()
            piece.append((y, x))
            for dy in range(-GAP, GAP + 1):
                for dx in range(-GAP, GAP + 1):
                    neighbour = (y + dy, x + dx)
                    if neighbour in left:
                        left.remove(neighbour)
                        stack.append(neighbour)
        out.append(np.array(piece, dtype=float))
    return out


def length_and_width(piece):
    """Extent along the piece's main axis (px) and its standard deviation across it."""
    if len(piece) < 2:
        return 1.0, 0.0
    centred = piece - piece.mean(axis=0)
    values, vectors = np.linalg.eigh(np.cov(centred.T))
    along = centred @ vectors[:, 1]
    return along.max() - along.min() + 1.0, float(np.sqrt(max(values[0], 0.0)))


def pdf_raster(pdf, width, height, folder):
    stem = os.path.join(folder, "page")
    subprocess.run(["pdftoppm", "-png", "-singlefile", "-scale-to-x", str(width), "-scale-to-y",
                    str(height), pdf, stem], check=True)
    return read_png(stem + ".png")


def check(png, folder):
    pdf = os.path.splitext(png)[0] + ".pdf"
    expected = read_png(png)
    h, w = expected.shape[:2]
    raster = pdf_raster(pdf, w, h, folder)
    if raster.shape[:2] != (h, w):
        return f"{pdf}: rasterised at {raster.shape[1]}x{raster.shape[0]}, not {w}x{h}"
    extra = ink(raster) & ~dilated(ink(expected), TOLERANCE)
    lines = []
    longest = 0.0
    for piece in pieces(extra):
        length, width = length_and_width(piece)
        if width <= MAX_WIDTH:
            longest = max(longest, length)
            if length >= MIN_LENGTH:
                y, x = piece.mean(axis=0)
                lines.append(f"{length:.0f} px long about ({x:.0f}, {y:.0f})")
    print(f"{os.path.basename(pdf)}: {extra.sum()} pixels of ink not in the PNG; "
          f"longest thin piece {longest:.0f} px")
    if lines:
        return f"{pdf} draws lines that {os.path.basename(png)} has not: " + "; ".join(lines)
    return None


failures = []
with tempfile.TemporaryDirectory() as folder:
    for png in sys.argv[1:]:
        failure = check(png, folder)
        if failure:
            failures.append(failure)
for failure in failures:
    print("pdf:", failure)
sys.exit(1 if failures else 0)
