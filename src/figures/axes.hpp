// Axes and ticks (internal to src/figures): ticks at 1-2-5 steps, at whole decades or at the
// multiples of a given step, with their labels (a minus sign, not a hyphen), and the look
// every figure with axes shares: tick length, frame, grid and guide widths, the curves'
// width and the marker dots.
// Rejected: PLplot's automatic axis labels, because they move a common factor into an
// exponent beside the axis ("(x10^-2)"), which a reader of a printed figure misses: PLplot
// draws the ticks, the labels are ours.
#pragma once

#include "figures/colour_map.hpp"
#include "polydem/vec2.hpp"

#include <cairo.h>

#include <string>
#include <vector>

namespace polydem::figures_detail {

/// The ticks of an axis over [lo, hi], about one per `spacingPt` of its `lengthPt`, and
/// their labels (PLplot's major ticks fall on the same multiples of the step).
struct AxisTicks {
  std::vector<double> values;
  std::vector<std::string> labels;
  double step = 1.0;
};

AxisTicks axisTicks(double lo, double hi, double lengthPt, double spacingPt);

/// The ticks of a log axis over [lo, hi] (in log10, whole decades): at the decades, every
/// one or every few so that about one falls per `spacingPt` of `lengthPt`.
AxisTicks decadeTicks(double lo, double hi, double lengthPt, double spacingPt);

/// The multiples of `step` in [lo, hi] as ticks.
AxisTicks fixedStepTicks(double lo, double hi, double step);

// The geometry of axes (pt), the same in every figure.
inline constexpr double kTickLength = 3.0;
inline constexpr double kFramePt = 0.6;
inline constexpr double kGridPt = 0.4;
inline constexpr double kGuidePt = 0.6;
inline constexpr double kRightMargin = 10.0;

// Curves are 1 pt wide, markers dots of 1.35 pt radius (Cairo's, not PLplot's text glyphs,
// so that no glyph below the smallest text size is in a figure).
inline constexpr double kCurvePt = 1.0;
inline constexpr double kMarkerRadius = 1.35;

/// Filled dots at the points (already in points on the page), clipped to the axes box.
void drawMarkers(cairo_t* cr, const std::vector<Vec2>& points, double radius, Rgb colour, double alpha,
                 double left, double top, double right, double bottom);

}  // namespace polydem::figures_detail
