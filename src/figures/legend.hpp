// Legends (internal to src/figures): entries (a line, dashed line, marker or colour box and
// its text) in rows of equal columns, drawn with Cairo; below the axes of a line plot, which
// lays its legend out to fit the figure's width, or in a box inside a rose's axes.
#pragma once

#include "figures/colour_map.hpp"
#include "figures/text.hpp"

#include <cairo.h>

#include <string>
#include <vector>

namespace polydem::figures_detail {

/// One legend entry: a sample (line, dashed line, marker or colour box) and its text.
struct LegendEntry {
  enum class Kind { Line, Dashed, Marker, Box };
  Kind kind = Kind::Line;
  Rgb colour;
  double alpha = 1.0;
  std::string text;
};

// Legend geometry (pt): sample length, gaps, row height.
inline constexpr double kLegendSample = 14.0;
inline constexpr double kLegendGap = 3.0;
inline constexpr double kLegendColumnGap = 8.0;
inline constexpr double kLegendRow = 1.35 * kLegendPt;
inline constexpr double kLegendPad = 4.0;

/// The entries in rows of `columns`, filled row by row, `columnWidth` each.
struct LegendLayout {
  std::vector<LegendEntry> entries;
  int columns = 1;
  int rows = 0;
  double columnWidth = 0.0;
  [[nodiscard]] double height() const { return rows == 0 ? 0.0 : 2.0 * kLegendPad + rows * kLegendRow; }
};

/// Draws the legend's rows with their top at y, centred in [0, widthPt].
void drawLegend(cairo_t* cr, const LegendLayout& layout, double widthPt, double y);

}  // namespace polydem::figures_detail
