// Line plots: curves against a common x (force-displacement, alpha, d_force, Z, mu_eff and
// down-flow per box) with shaded phase bands, shaded bands about curves, labelled vertical
// marks, real axes, tick labels and a legend below the axes; several of them stacked as the
// panels of one figure. PLplot draws the lines and fills, Cairo the markers and every text.
#pragma once

#include "figures/colour_map.hpp"
#include "figures/page.hpp"

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace polydem {

enum class LineStyle { Line, Dashed, Markers };

/// One curve: y(x), drawn as a solid line, a dashed line or markers. Non-finite points
/// break the line. Without a colour it gets the next colour of a fixed palette.
/// With bandLow and bandHigh as long as x, the region between them (e.g. mean -+ one
/// standard deviation) is shaded in the curve's colour under all curves; a point where
/// either is not finite breaks the band.
struct Series {
  std::string name;
  std::vector<double> x;
  std::vector<double> y;
  LineStyle style = LineStyle::Line;
  std::optional<Rgb> colour;
  std::vector<double> bandLow{};
  std::vector<double> bandHigh{};
};

/// A shaded vertical band x in [x0, x1] (a phase of the force curve), under the curves.
struct Band {
  double x0 = 0.0;
  double x1 = 0.0;
  Rgb colour{0.6, 0.6, 0.6};
  double alpha = 0.25;  ///< opacity in [0, 1]
  std::string label;    ///< legend entry; empty: not in the legend
};

/// A labelled vertical line at x (e.g. a field step I..V on the force curve), dashed grey
/// across the whole plot with its label at the top; not in the legend.
struct VerticalMark {
  double x = 0.0;
  std::string label;
};

/// A line plot. Labels carry their unit, e.g. "Δh (mm)", "F_{y} (N)". A legend is drawn
/// below the axes, in as many columns as fit the width, when there is more than one series
/// or any band has a label; it adds its rows to the figure's height, so it is never cut.
struct LinePlot {
  std::string title;
  std::string xLabel;
  std::string yLabel;
  std::vector<Series> series;
  std::vector<Band> bands;
  int widthPt = kSingleColumnPt;          ///< points
  int heightPt = 170;                     ///< points, without the legend below the axes
  std::vector<VerticalMark> marks{};      ///< labelled vertical lines (a mark outside x is left out)
  std::vector<double> horizontalLines{};  ///< dashed grey guides at these y, not in the legend
  std::optional<std::pair<double, double>> yRange{};  ///< fixed y axis [lo, hi]; else from the data
  /// y on a log10 axis over whole decades, labelled at the decades (y <= 0 is left out; a
  /// yRange is then in y, not in its logarithm). For data that span decades.
  bool yLog = false;
  double yTickStep = 0.0;  ///< y ticks at the multiples of this step (e.g. 45 degrees); 0: chosen
};

/// The colour a Series without its own colour gets as the `index`-th curve of a plot
/// (so that a second curve, a fit say, can be drawn in the same colour).
Rgb paletteColour(std::size_t index);

/// The size (width, height in points) plotLines gives `plot`: its widthPt, and its
/// heightPt plus the rows of its legend.
std::pair<double, double> linePlotSize(const LinePlot& plot);

/// Draws `plot` into the PNG file `png` and its PDF and SVG beside it. FigureError naming
/// the file on failure.
void plotLines(const LinePlot& plot, const std::filesystem::path& png);

/// Several line plots stacked top to bottom in one figure widthPt wide, each panel
/// heightPt / panels.size() high plus the rows of its own legend, with its own title (e.g.
/// "a) ..."), axes and legend, all axes with one left edge; their own size fields are
/// ignored. FigureError when
/// `panels` is empty.
void plotPanels(const std::vector<LinePlot>& panels, int widthPt, int heightPt,
                const std::filesystem::path& png);
/// The size (width, height in points) plotPanels gives those panels.
std::pair<double, double> panelsSize(const std::vector<LinePlot>& panels, int widthPt, int heightPt);

}  // namespace polydem
