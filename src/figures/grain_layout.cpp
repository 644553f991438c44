// The frames of grain pictures (grain_picture.hpp, grain_layout.hpp): the world box of
// everything drawn, scaled to the width between the margins (a tall scene no more than three
// widths high) and centred; panels share one scale and one box, in rows.
#include "figures/grain_layout.hpp"
#include "figures/grain_picture.hpp"

#include "figures/text.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace polydem {

using namespace figures_detail;

namespace {

// Panels side by side: the gap between two axes boxes and the row of their titles (pt).
constexpr double kPanelGap = 6.0;
constexpr double kPanelTitleRow = 1.4 * kLabelPt;

/// The world box (m) of a picture's polygons, segments and outlines, padded by 0.5 %
/// so that outlines on the edge of the scene stay visible: {xLo, xHi, yLo, yHi}.
std::array<double, 4> worldBox(const GrainPicture& picture) {
  double xLo = std::numeric_limits<double>::infinity();
  double xHi = -xLo;
  double yLo = xLo;
  double yHi = -xLo;
  auto include = [&](Vec2 p) {
    if (std::isfinite(p.x) && std::isfinite(p.y)) {
      xLo = std::min(xLo, p.x);
      xHi = std::max(xHi, p.x);
      yLo = std::min(yLo, p.y);
      yHi = std::max(yHi, p.y);
    }
  };
  for (const auto& polygon : picture.polygons) {
    std::for_each(polygon.begin(), polygon.end(), include);
  }
  for (const auto& polygon : picture.solidPolygons) {
    std::for_each(polygon.begin(), polygon.end(), include);
  }
  for (const Segment& s : picture.segments) {
    include(s.a);
    include(s.b);
  }
  for (const Outline& o : picture.outlines) {
    std::for_each(o.corners.begin(), o.corners.end(), include);
  }
  if (!std::isfinite(xLo)) {
    xLo = 0.0;
    xHi = 1.0;
    yLo = 0.0;
    yHi = 1.0;
  }
  const double size = std::max(xHi - xLo, yHi - yLo);
  const double minSpan = size > 0.0 ? 1e-3 * size : 1.0;
  if (xHi - xLo < minSpan) {
    xLo -= minSpan / 2.0;
    xHi += minSpan / 2.0;
  }
  if (yHi - yLo < minSpan) {
    yLo -= minSpan / 2.0;
    yHi += minSpan / 2.0;
  }

  // A margin of 0.5 % so that outlines on the edge of the scene stay visible.
  const double pad = 0.005 * std::max(xHi - xLo, yHi - yLo);
  xLo -= pad;
  xHi += pad;
  yLo -= pad;
  yHi += pad;
  return {xLo, xHi, yLo, yHi};
}

}  // namespace

GrainFrame grainFrame(const GrainPicture& picture) {
  const auto [xLo, xHi, yLo, yHi] = worldBox(picture);
  GrainFrame f;
  f.width = picture.widthPt;
  const double marginRight = picture.colourBar ? kMarginRight : kMarginRightNoBar;
  const double areaWidth = std::max(1.0, picture.widthPt - kMarginLeft - marginRight);
  double scale = areaWidth / (xHi - xLo);
  const double maxPlotHeight = 3.0 * picture.widthPt;
  if ((yHi - yLo) * scale > maxPlotHeight) {
    scale = maxPlotHeight / (yHi - yLo);
  }
  const double plotHeight = (yHi - yLo) * scale;
  const double areaHeight = std::max(plotHeight, kMinPlotHeight);
  f.height = std::round(kMarginTop + areaHeight + kMarginBottom + (picture.segmentKey ? kKeyRow : 0.0));
  f.scale = scale;
  f.plotLeft = kMarginLeft + (areaWidth - (xHi - xLo) * scale) / 2.0;
  f.plotTop = kMarginTop + (areaHeight - plotHeight) / 2.0;
  f.plotRight = f.plotLeft + (xHi - xLo) * scale;
  f.plotBottom = f.plotTop + plotHeight;
  f.offsetX = f.plotLeft - scale * xLo;
  f.offsetY = f.plotTop + scale * yHi;
  f.barLeft = picture.widthPt - marginRight + kBarGap;
  f.barRight = f.barLeft + kBarWidth;
  f.barTop = kMarginTop + 0.05 * areaHeight;
  f.barBottom = kMarginTop + 0.95 * areaHeight;
  return f;
}

std::vector<GrainFrame> grainPanelFrames(const GrainPanels& figure) {
  std::vector<GrainFrame> frames;
  if (figure.panels.empty()) return frames;
  double xLo = std::numeric_limits<double>::infinity();
  double xHi = -xLo;
  double yLo = xLo;
  double yHi = -xLo;
  for (const GrainPicture& p : figure.panels) {
    const auto box = worldBox(p);
    xLo = std::min(xLo, box[0]);
    xHi = std::max(xHi, box[1]);
    yLo = std::min(yLo, box[2]);
    yHi = std::max(yHi, box[3]);
  }
  const GrainPicture& first = figure.panels.front();
  const std::size_t perRow =
      figure.columns > 0 ? static_cast<std::size_t>(figure.columns) : figure.panels.size();
  const std::size_t rows = (figure.panels.size() + perRow - 1) / perRow;
  const auto n = static_cast<double>(perRow);
  const double marginRight = first.colourBar ? kMarginRight : kMarginRightNoBar;
  const double boxWidth =
      std::max(1.0, (figure.widthPt - kMarginLeft - marginRight - (n - 1.0) * kPanelGap) / n);
  double scale = boxWidth / (xHi - xLo);
  scale = std::min(scale, 3.0 * boxWidth / (yHi - yLo));  // a tall scene no more than 3 widths high
  const double plotHeight = (yHi - yLo) * scale;
  // Each row: its panels' titles, the axes box, the x axis below it.
  const double rowHeight = kPanelTitleRow + std::max(plotHeight, 0.5 * kMinPlotHeight) + kMarginBottom;
  const double height =
      std::round(kMarginTop + static_cast<double>(rows) * rowHeight + (first.segmentKey ? kKeyRow : 0.0));
  for (std::size_t i = 0; i < figure.panels.size(); ++i) {
    const double top = kMarginTop + kPanelTitleRow + static_cast<double>(i / perRow) * rowHeight;
    GrainFrame f;
    f.width = figure.widthPt;
    f.height = height;
    f.scale = scale;
    f.plotLeft = kMarginLeft + static_cast<double>(i % perRow) * (boxWidth + kPanelGap);
    f.plotRight = f.plotLeft + (xHi - xLo) * scale;
    f.plotTop = top;
    f.plotBottom = top + plotHeight;
    f.offsetX = f.plotLeft - scale * xLo;
    f.offsetY = f.plotTop + scale * yHi;
    f.barLeft = figure.widthPt - marginRight + kBarGap;
    f.barRight = f.barLeft + kBarWidth;
    f.barTop = f.plotTop + 0.05 * plotHeight;
    f.barBottom = f.plotTop + 0.95 * plotHeight;
    frames.push_back(f);
  }
  return frames;
}

}  // namespace polydem
