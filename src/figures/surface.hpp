// The drawing surface (internal to src/figures): a figure is drawn once per output through
// one drawing function into a Cairo surface of each kind, PDF and SVG at its size in points
// and the PNG at kPngDpi, rendered into memory and written with writeFileAtomically, so a
// reader never sees a half-written figure. The PDF carries polydem's version as its Creator;
// the SVG carries the figure's title and axis labels as <title> and <desc> (Cairo writes
// text as glyph outlines, so without them an SVG holds no searchable text).
// Rejected: PLplot's own pngcairo/pdfcairo/svgcairo devices, because they write the file
// themselves (no temporary file + rename, and their errors end in exit()) and would draw
// each format through another device.
#pragma once

#include "figures/colour_map.hpp"

#include <cairo.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace polydem::figures_detail {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using Context = std::unique_ptr<cairo_t, ContextDeleter>;

/// Throws FigureError: "cannot write figure <file>: <why>".
[[noreturn]] void fail(const std::filesystem::path& file, const std::string& why);

/// The PNG of a figure of `widthPt` x `heightPt` must be 100-16000 px a side.
void checkSize(double widthPt, double heightPt, const std::filesystem::path& png);

/// The words of a figure for its PDF and SVG metadata: the title, and what its axes and
/// legend say (labels in plain text, markup braces dropped).
struct FigureText {
  std::string title;
  std::string description;
};

/// Draws a figure of widthPt x heightPt once into each kind of surface — PDF and SVG in
/// points, the PNG image scaled by kPngDpi / 72 — with `draw`, which paints in points from
/// the top left corner on a white page, and writes png, pdfBeside(png) and svgBeside(png).
/// The PNG goes last, so its presence means the other two are there.
void renderFigure(const std::filesystem::path& png, double widthPt, double heightPt, const FigureText& text,
                  const std::function<void(cairo_t*)>& draw);

void setColour(cairo_t* cr, Rgb c, double alpha = 1.0);

}  // namespace polydem::figures_detail
