// Force-direction roses (rose_plot.hpp): the largest square axes that fit a panel's cell
// with room for its labels, the lines on one PLplot page for all panels of a figure, then
// each panel's points and text with Cairo. A rose on its own has a legend; in a grid the
// vector count goes into each panel's title.
#include "figures/rose_plot.hpp"

#include "figures/axes.hpp"
#include "figures/legend.hpp"
#include "figures/plplot_canvas.hpp"
#include "figures/surface.hpp"
#include "figures/text.hpp"

#include <cairo.h>
#include <plplot.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace polydem {

using namespace figures_detail;

double roseDataExtent(const RosePlot& rose) {
  double extent = 0.0;
  for (const Vec2& v : rose.vectors) {
    if (std::isfinite(v.x) && std::isfinite(v.y)) {
      extent = std::max({extent, std::abs(v.x), std::abs(v.y)});
    }
  }
  if (rose.ellipse) {
    const Ellipse& e = *rose.ellipse;
    const double r = std::max(std::abs(e.semiAxisA), std::abs(e.semiAxisB));
    if (std::isfinite(r) && std::isfinite(e.centre.x) && std::isfinite(e.centre.y)) {
      extent = std::max({extent, std::abs(e.centre.x) + r, std::abs(e.centre.y) + r});
    }
  }
  return extent;
}

double roseExtent(const RosePlot& rose) { return commonRoseExtent({rose}); }

double commonRoseExtent(const std::vector<RosePlot>& roses) {
  double extent = 0.0;
  for (const RosePlot& rose : roses) {
    extent = std::max(extent, roseDataExtent(rose));
  }
  return extent > 0.0 ? 1.1 * extent : 1.0;
}

namespace {

constexpr PLINT kRoseEllipse = kPlFirstFree;
constexpr PLINT kRoseColours = kPlFirstFree + 1;
constexpr double kRoseMarkerRadius = 1.1;
// Black: it stands out from points of any box's colour.
constexpr Rgb kRoseEllipseColour{0.0, 0.0, 0.0};
constexpr double kRoseGridTitlePt = 16.0;

/// A rose's square axes (pt from the page's top left) and their ticks.
struct RoseLayout {
  double left = 0.0;
  double top = 0.0;
  double side = 0.0;
  double extent = 1.0;
  AxisTicks ticks;
};

/// The largest square axes that fit the cell [cellLeft, +cellWidth] x [cellTop, +cellHeight]
/// with room for a title above and the tick and axis labels left of and below them.
RoseLayout roseLayout(double extent, double cellLeft, double cellTop, double cellWidth, double cellHeight) {
  RoseLayout l;
  l.extent = extent;
  const double below = kTickLength + 2.0 + 1.25 * kTickPt + 2.0 + 1.3 * kLabelPt;
  const double above = 6.0 + 1.4 * kTitlePt;
  // The tick labels' width depends on the ticks, and they on the side: two passes.
  double side = std::min(cellWidth, cellHeight) - below - above;
  double labelWidth = 0.0;
  const TextMeasure measure;
  for (int pass = 0; pass < 2; ++pass) {
    l.ticks = axisTicks(-extent, extent, std::max(10.0, side), 30.0);
    labelWidth = 0.0;
    for (const std::string& label : l.ticks.labels) {
      labelWidth = std::max(labelWidth, measure.width(label, kTickPt));
    }
    const double leftRoom = 3.0 + 1.3 * kLabelPt + 3.0 + labelWidth + 2.0 + kTickLength;
    side = std::max(10.0, std::min(cellWidth - leftRoom - kRightMargin, cellHeight - below - above));
    l.left = cellLeft + leftRoom + std::max(0.0, (cellWidth - leftRoom - kRightMargin - side) / 2.0);
  }
  l.side = side;
  l.top = cellTop + above;
  return l;
}

[[nodiscard]] double roseX(const RoseLayout& l, double x) {
  return l.left + (x + l.extent) / (2.0 * l.extent) * l.side;
}
[[nodiscard]] double roseY(const RoseLayout& l, double y) {
  return l.top + l.side - (y + l.extent) / (2.0 * l.extent) * l.side;
}

std::vector<Vec2> finiteVectors(const RosePlot& rose) {
  std::vector<Vec2> out;
  for (const Vec2& v : rose.vectors) {
    if (std::isfinite(v.x) && std::isfinite(v.y)) out.push_back(v);
  }
  return out;
}

/// The rose's lines, points and ellipse into the open PLplot page of pageW x pageH.
void drawRoseLines(const RosePlot& rose, const RoseLayout& l, double pageW, double pageH) {
  plvpor(l.left / pageW, (l.left + l.side) / pageW, 1.0 - (l.top + l.side) / pageH, 1.0 - l.top / pageH);
  plwind(-l.extent, l.extent, -l.extent, l.extent);
  plcol0(kPlGrid);
  plwidth(kGridPt);
  plbox("g", l.ticks.step, 0, "g", l.ticks.step, 0);
  plcol0(kPlBlack);
  plwidth(kFramePt);
  plbox("bcsta", l.ticks.step, 0, "bcsta", l.ticks.step, 0);

  if (rose.ellipse) {
    const Ellipse& e = *rose.ellipse;
    const double angle = e.angleDeg * std::numbers::pi / 180.0;
    constexpr int kSteps = 240;
    std::vector<PLFLT> ex(kSteps + 1);
    std::vector<PLFLT> ey(kSteps + 1);
    for (int i = 0; i <= kSteps; ++i) {
      const double t = 2.0 * std::numbers::pi * i / kSteps;
      const double a = e.semiAxisA * std::cos(t);
      const double b = e.semiAxisB * std::sin(t);
      ex[static_cast<std::size_t>(i)] = e.centre.x + a * std::cos(angle) - b * std::sin(angle);
      ey[static_cast<std::size_t>(i)] = e.centre.y + a * std::sin(angle) + b * std::cos(angle);
    }
    setPlColour(kRoseEllipse, kRoseEllipseColour);
    plcol0(kRoseEllipse);
    plwidth(1.2 * kCurvePt);
    plline(kSteps + 1, ex.data(), ey.data());
    plwidth(1.0);
  }
}

/// The rose's texts with Cairo: ticks, axis labels, title, the empty note and, for a
/// rose on its own (`legend`), the legend inside the axes' top right corner; in a grid
/// the vector count goes into the title instead.
void drawRoseText(cairo_t* cr, const RosePlot& rose, const RoseLayout& l, bool legend) {
  std::vector<Vec2> points;
  for (const Vec2& v : finiteVectors(rose)) points.push_back({roseX(l, v.x), roseY(l, v.y)});
  drawMarkers(cr, points, kRoseMarkerRadius, rose.colour, 0.6, l.left, l.top, l.left + l.side,
              l.top + l.side);
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  const double bottom = l.top + l.side;
  for (std::size_t i = 0; i < l.ticks.values.size(); ++i) {
    const double v = l.ticks.values[i];
    drawText(cr, l.ticks.labels[i], kTickPt, roseX(l, v), bottom + kTickLength + 2.0 + 0.95 * kTickPt,
             Anchor::Centre);
    drawText(cr, l.ticks.labels[i], kTickPt, l.left - kTickLength - 2.0, roseY(l, v), Anchor::Right, true);
  }
  double labelWidth = 0.0;
  for (const std::string& label : l.ticks.labels)
    labelWidth = std::max(labelWidth, textWidth(cr, label, kTickPt));
  drawText(cr, "F_{x} (N)", kLabelPt, l.left + l.side / 2.0,
           bottom + kTickLength + 2.0 + 1.25 * kTickPt + 2.0 + 0.95 * kLabelPt, Anchor::Centre);
  cairo_save(cr);
  cairo_translate(cr, l.left - kTickLength - 2.0 - labelWidth - 3.0 - 0.3 * kLabelPt, l.top + l.side / 2.0);
  cairo_rotate(cr, -std::numbers::pi / 2.0);
  drawText(cr, "F_{y} (N)", kLabelPt, 0.0, 0.0, Anchor::Centre);
  cairo_restore(cr);
  const std::size_t count = finiteVectors(rose).size();
  const std::string title =
      legend || rose.vectors.empty() ? rose.title : rose.title + " (" + std::to_string(count) + " vectors)";
  drawText(cr, title, kTitlePt, l.left + l.side / 2.0, l.top - 5.0, Anchor::Centre);
  if (count == 0 && !rose.emptyNote.empty()) {
    drawText(cr, rose.emptyNote, kLabelPt, l.left + l.side / 2.0, l.top + 0.25 * l.side, Anchor::Centre);
  }
  if (!legend) {
    return;
  }
  std::vector<LegendEntry> entries{
      {LegendEntry::Kind::Marker, rose.colour, 0.6, "F_{N} n (" + std::to_string(count) + " vectors)"}};
  if (rose.ellipse) entries.push_back({LegendEntry::Kind::Line, kRoseEllipseColour, 1.0, "95 % ellipse"});
  LegendLayout layout;
  layout.entries = entries;
  layout.rows = static_cast<int>(entries.size());
  double widest = 0.0;
  for (const LegendEntry& e : entries) widest = std::max(widest, textWidth(cr, e.text, kLegendPt));
  layout.columnWidth = kLegendSample + kLegendGap + widest + kLegendPad;
  const double boxLeft = l.left + l.side - 2.0 - layout.columnWidth - kLegendPad;
  const double boxTop = l.top + 2.0;
  cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
  cairo_rectangle(cr, boxLeft, boxTop, layout.columnWidth + kLegendPad, layout.height());
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  cairo_set_line_width(cr, 0.5);
  cairo_stroke(cr);
  cairo_save(cr);
  cairo_translate(cr, boxLeft, boxTop);
  drawLegend(cr, layout, layout.columnWidth + kLegendPad, 0.0);
  cairo_restore(cr);
}

std::string roseDescription(const RosePlot& rose) {
  return plainText(rose.title) + ": x: F_x (N); y: F_y (N); " + std::to_string(finiteVectors(rose).size()) +
         " vectors" + (rose.ellipse ? ", 95 % ellipse" : "");
}

}  // namespace

void drawRose(const RosePlot& rose, const std::filesystem::path& png) {
  checkSize(rose.sizePt, rose.sizePt, png);
  const double extent = rose.extent > 0.0 && std::isfinite(rose.extent) ? rose.extent : roseExtent(rose);
  const double size = rose.sizePt;
  const RoseLayout layout = roseLayout(extent, 0.0, 0.0, size, size);
  renderFigure(png, size, size, {plainText(rose.title), roseDescription(rose)}, [&](cairo_t* cr) {
    {
      PlplotCanvas canvas(cr, rose.sizePt, rose.sizePt, kRoseColours, png);
      drawRoseLines(rose, layout, size, size);
    }
    drawRoseText(cr, rose, layout, true);
  });
}

std::pair<int, int> roseGridSize(const RoseGrid& grid) {
  const int columns = std::max(1, grid.columns);
  const int count = std::max<int>(1, static_cast<int>(grid.panels.size()));
  const int rows = (count + columns - 1) / columns;
  return {columns * grid.panelSizePt, rows * grid.panelSizePt + static_cast<int>(kRoseGridTitlePt)};
}

void drawRoseGrid(const RoseGrid& grid, const std::filesystem::path& png) {
  if (grid.panels.empty()) {
    fail(png, "no roses to draw");
  }
  const auto [width, height] = roseGridSize(grid);
  checkSize(width, height, png);
  const double extent =
      grid.extent > 0.0 && std::isfinite(grid.extent) ? grid.extent : commonRoseExtent(grid.panels);
  const int columns = std::max(1, grid.columns);
  std::vector<RoseLayout> layouts;
  std::string description = plainText(grid.title);
  for (std::size_t i = 0; i < grid.panels.size(); ++i) {
    const auto column = static_cast<int>(i) % columns;
    const auto row = static_cast<int>(i) / columns;
    layouts.push_back(roseLayout(extent, column * grid.panelSizePt, kRoseGridTitlePt + row * grid.panelSizePt,
                                 grid.panelSizePt, grid.panelSizePt));
    description += " | " + roseDescription(grid.panels[i]);
  }
  renderFigure(png, width, height, {plainText(grid.title), description}, [&](cairo_t* cr) {
    {
      PlplotCanvas canvas(cr, width, height, kRoseColours, png);
      for (std::size_t i = 0; i < grid.panels.size(); ++i) {
        drawRoseLines(grid.panels[i], layouts[i], width, height);
      }
    }
    for (std::size_t i = 0; i < grid.panels.size(); ++i) {
      drawRoseText(cr, grid.panels[i], layouts[i], false);
    }
    // The figure's title over the whole page.
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    drawText(cr, grid.title, kTitlePt, width / 2.0, 4.0 + kTitlePt, Anchor::Centre);
  });
}

}  // namespace polydem
