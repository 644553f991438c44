// Force-direction roses: contact force vectors as points with equal axes and an optional
// 95 % ellipse, alone or in a grid of panels on one scale, so that roses can be compared by
// eye. PLplot draws the axes' lines and the ellipse, Cairo the points, the text and the
// legend.
#pragma once

#include "figures/colour_map.hpp"
#include "figures/page.hpp"
#include "polydem/vec2.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace polydem {

/// An ellipse: centre (N), semi-axes (N) along its own axes, `angleDeg` the angle of the
/// first axis from +x, counter-clockwise, in degrees.
struct Ellipse {
  Vec2 centre;
  double semiAxisA = 0.0;
  double semiAxisB = 0.0;
  double angleDeg = 0.0;
};

/// The colour of a rose's points unless it has its own: the first of the line palette.
inline constexpr Rgb kRosePointColour{0.122, 0.467, 0.706};

/// Contact force vectors F_N n as points, with equal axes "F_x (N)", "F_y (N)" (x and y as
/// subscripts), and the
/// optional 95 % contour of their distribution.
struct RosePlot {
  std::string title;
  std::vector<Vec2> vectors;       ///< N
  std::optional<Ellipse> ellipse;  ///< drawn as the 95 % contour
  int sizePt = kSingleColumnPt;    ///< points, square figure
  /// Half-width of both axes (N): they span [-extent, extent]. 0: roseExtent(*this).
  double extent = 0.0;
  /// Text drawn in the middle of an empty rose instead of nothing (e.g. "not reached").
  std::string emptyNote{};
  /// The points' colour (e.g. that of the sampling box); the ellipse is black.
  Rgb colour = kRosePointColour;
};

/// The largest |F_x| or |F_y| of the rose's finite vectors and of its ellipse's bounding
/// box (N), 0 when it has neither: the half-width its axes need to show everything.
double roseDataExtent(const RosePlot& rose);
/// The axis half-width of a rose on its own scale: roseDataExtent plus 10 %, or 1 N when
/// the rose is empty.
double roseExtent(const RosePlot& rose);
/// One axis half-width for all `roses` (N), so that they can be compared by eye: the
/// largest roseDataExtent over all of them plus 10 %, or 1 N when all are empty.
double commonRoseExtent(const std::vector<RosePlot>& roses);

/// Draws `rose` into the PNG file `png` and its PDF and SVG beside it. FigureError naming
/// the file on failure.
void drawRose(const RosePlot& rose, const std::filesystem::path& png);

/// Roses side by side, `columns` to a row, each square panel `panelSizePt` points, all on
/// the axis half-width `extent` (N) — 0: commonRoseExtent(panels) — with `title` over the
/// whole figure. Figure: columns * panelSizePt wide (two journal columns by default),
/// rows * panelSizePt + title band high (roseGridSize). The panels' own size and extent
/// fields are ignored.
struct RoseGrid {
  std::string title;
  std::vector<RosePlot> panels;
  int columns = 3;
  int panelSizePt = kDoubleColumnPt / 3;
  double extent = 0.0;
};
/// The figure size (width, height in points) drawRoseGrid gives `grid`.
std::pair<int, int> roseGridSize(const RoseGrid& grid);
/// FigureError naming the path on failure, or when there are no panels.
void drawRoseGrid(const RoseGrid& grid, const std::filesystem::path& png);

}  // namespace polydem
