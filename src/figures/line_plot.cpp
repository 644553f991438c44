// Line plots (line_plot.hpp): the layout of a panel (data ranges, ticks, the axes' box from
// the widths of its labels, the legend's rows), then its lines and fills on a PLplot page
// and its text and legend with Cairo. A log y axis is a linear axis over the logarithms.
// Owns the palette of curves without a colour of their own.
#include "figures/line_plot.hpp"

#include "figures/axes.hpp"
#include "figures/legend.hpp"
#include "figures/plplot_canvas.hpp"
#include "figures/surface.hpp"
#include "figures/text.hpp"

#include <cairo.h>
#include <plplot.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <tuple>

namespace polydem {

using namespace figures_detail;

namespace {

// Distinguishable line colours (Tableau 10).
constexpr std::array<Rgb, 8> kPalette{{{0.122, 0.467, 0.706},
                                       {0.839, 0.153, 0.157},
                                       {0.173, 0.627, 0.173},
                                       {1.000, 0.498, 0.055},
                                       {0.580, 0.404, 0.741},
                                       {0.549, 0.337, 0.294},
                                       {0.890, 0.467, 0.761},
                                       {0.090, 0.745, 0.812}}};

}  // namespace

Rgb paletteColour(std::size_t index) { return kPalette[index % kPalette.size()]; }

namespace {

bool hasBand(const Series& s) {
  return !s.x.empty() && s.bandLow.size() == s.x.size() && s.bandHigh.size() == s.x.size();
}

/// Fills the region between bandLow and bandHigh, one polygon per run of finite points.
void fillBand(const Series& s) {
  std::vector<PLFLT> xs;
  std::vector<PLFLT> ys;
  std::size_t begin = 0;
  auto flush = [&](std::size_t end) {  // points [begin, end)
    if (end - begin >= 2) {
      xs.clear();
      ys.clear();
      for (std::size_t k = begin; k < end; ++k) xs.push_back(s.x[k]), ys.push_back(s.bandHigh[k]);
      for (std::size_t k = end; k-- > begin;) xs.push_back(s.x[k]), ys.push_back(s.bandLow[k]);
      plfill(static_cast<PLINT>(xs.size()), xs.data(), ys.data());
    }
  };
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.bandLow[i]) || !std::isfinite(s.bandHigh[i])) {
      flush(i);
      begin = i + 1;
    }
  }
  flush(s.x.size());
}

/// Draws y(x) as runs of finite points, lines broken at NaN (markers are Cairo's: drawMarkers).
void drawSeries(const Series& s) {
  const std::size_t n = std::min(s.x.size(), s.y.size());
  std::vector<PLFLT> xs;
  std::vector<PLFLT> ys;
  auto flush = [&] {
    if (xs.empty()) {
      return;
    }
    if (s.style != LineStyle::Markers && xs.size() >= 2) {
      plline(static_cast<PLINT>(xs.size()), xs.data(), ys.data());
    }
    xs.clear();
    ys.clear();
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
      xs.push_back(s.x[i]);
      ys.push_back(s.y[i]);
    } else {
      flush();
    }
  }
  flush();
}

/// [lo, hi] padded by 5 %, or a unit-sized interval around a single value.
std::pair<double, double> paddedRange(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    return {0.0, 1.0};
  }
  if (hi - lo <= 1e-300 + 1e-12 * std::max(std::abs(lo), std::abs(hi))) {
    const double half = lo == 0.0 ? 1.0 : 0.1 * std::abs(lo);
    return {lo - half, hi + half};
  }
  const double pad = 0.05 * (hi - lo);
  return {lo - pad, hi + pad};
}

/// Colour-map-0 entries a line plot needs.
PLINT lineColours(const LinePlot& plot) {
  return kPlFirstFree + static_cast<PLINT>(plot.bands.size() + plot.series.size()) + 1;
}

std::vector<LegendEntry> legendEntries(const LinePlot& plot) {
  std::vector<LegendEntry> entries;
  std::size_t namedBands = 0;
  for (const Band& b : plot.bands) {
    namedBands += b.label.empty() ? 0 : 1;
  }
  if (plot.series.size() <= 1 && namedBands == 0) {
    return entries;
  }
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const Series& s = plot.series[i];
    const LegendEntry::Kind kind = s.style == LineStyle::Markers  ? LegendEntry::Kind::Marker
                                   : s.style == LineStyle::Dashed ? LegendEntry::Kind::Dashed
                                                                  : LegendEntry::Kind::Line;
    entries.push_back({kind, s.colour.value_or(kPalette[i % kPalette.size()]), 1.0,
                       s.name.empty() ? "series " + std::to_string(i + 1) : s.name});
  }
  for (const Band& b : plot.bands) {
    if (!b.label.empty()) {
      entries.push_back({LegendEntry::Kind::Box, b.colour, std::clamp(b.alpha, 0.0, 1.0), b.label});
    }
  }
  return entries;
}

/// As many columns of the widest entry as fit `widthPt`; an entry wider than the figure
/// gets a column of its own (and is the only entry that can run past the edge).
LegendLayout legendLayout(const LinePlot& plot, double widthPt) {
  LegendLayout layout;
  layout.entries = legendEntries(plot);
  if (layout.entries.empty()) {
    return layout;
  }
  const TextMeasure measure;
  double widest = 0.0;
  for (const LegendEntry& e : layout.entries) {
    widest = std::max(widest, measure.width(e.text, kLegendPt));
  }
  layout.columnWidth = kLegendSample + kLegendGap + widest + kLegendColumnGap;
  const auto count = static_cast<int>(layout.entries.size());
  layout.columns = std::clamp(static_cast<int>((widthPt - 2.0 * kLegendPad) / layout.columnWidth), 1, count);
  layout.rows = (count + layout.columns - 1) / layout.columns;
  return layout;
}

/// Where a line plot's axes sit on its page (pt from the top left) and what they show.
struct PanelLayout {
  double x0 = 0.0, x1 = 1.0, y0 = 0.0, y1 = 1.0;  ///< data ranges
  double left = 0.0, top = 0.0, right = 0.0, bottom = 0.0;
  AxisTicks xTicks, yTicks;
  double yTickWidth = 0.0;  ///< the widest y tick label (pt)
  LegendLayout legend;
  double widthPt = 0.0, heightPt = 0.0;  ///< the whole page, with the legend

  [[nodiscard]] double toX(double x) const { return left + (x - x0) / (x1 - x0) * (right - left); }
  [[nodiscard]] double toY(double y) const { return bottom - (y - y0) / (y1 - y0) * (bottom - top); }
};

/// log10 of `y`, NaN where it has none (y <= 0 or not finite).
double log10OrNaN(double y) {
  return std::isfinite(y) && y > 0.0 ? std::log10(y) : std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> log10OrNaN(std::vector<double> ys) {
  for (double& y : ys) y = log10OrNaN(y);
  return ys;
}

/// `plot` with its y values (curves, bands about them, guides and a fixed range) in
/// log10 when it has a log y axis: the axes are then linear in what they are given.
LinePlot onLinearAxes(const LinePlot& plot) {
  if (!plot.yLog) return plot;
  LinePlot out = plot;
  for (Series& s : out.series) {
    s.y = log10OrNaN(s.y);
    s.bandLow = log10OrNaN(s.bandLow);
    s.bandHigh = log10OrNaN(s.bandHigh);
  }
  out.horizontalLines = log10OrNaN(out.horizontalLines);
  if (out.yRange) out.yRange = std::pair{log10OrNaN(out.yRange->first), log10OrNaN(out.yRange->second)};
  return out;
}

/// `minLeft`: the axes start at least this far from the left edge (pt), so that panels
/// stacked one above the other share their left edge.
PanelLayout panelLayout(const LinePlot& plot, double widthPt, double heightPt, double minLeft = 0.0) {
  double xLo = std::numeric_limits<double>::infinity();
  double xHi = -xLo;
  double yLo = xLo;
  double yHi = -xLo;
  for (const Series& s : plot.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        xLo = std::min(xLo, s.x[i]);
        xHi = std::max(xHi, s.x[i]);
        yLo = std::min(yLo, s.y[i]);
        yHi = std::max(yHi, s.y[i]);
      }
    }
    if (hasBand(s)) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (std::isfinite(s.x[i]) && std::isfinite(s.bandLow[i]) && std::isfinite(s.bandHigh[i])) {
          yLo = std::min({yLo, s.bandLow[i], s.bandHigh[i]});
          yHi = std::max({yHi, s.bandLow[i], s.bandHigh[i]});
        }
      }
    }
  }
  if (!std::isfinite(xLo)) {  // no data: the bands alone set x
    for (const Band& b : plot.bands) {
      if (std::isfinite(b.x0) && std::isfinite(b.x1)) {
        xLo = std::min({xLo, b.x0, b.x1});
        xHi = std::max({xHi, b.x0, b.x1});
      }
    }
  }
  for (const double h : plot.horizontalLines) {
    if (std::isfinite(h)) {
      yLo = std::min(yLo, h);
      yHi = std::max(yHi, h);
    }
  }
  PanelLayout l;
  std::tie(l.x0, l.x1) = paddedRange(xLo, xHi);
  std::tie(l.y0, l.y1) = paddedRange(yLo, yHi);
  if (plot.yRange && std::isfinite(plot.yRange->first) && std::isfinite(plot.yRange->second) &&
      plot.yRange->second > plot.yRange->first) {
    l.y0 = plot.yRange->first;
    l.y1 = plot.yRange->second;
  }
  l.widthPt = widthPt;
  l.legend = legendLayout(plot, widthPt);
  l.heightPt = heightPt + l.legend.height();
  l.top = (plot.title.empty() ? 8.0 : 6.0 + 1.4 * kTitlePt) + (plot.marks.empty() ? 0.0 : 1.2 * kTickPt);
  // Below the axes: ticks, their labels, the x label.
  l.bottom = heightPt - (kTickLength + 2.0 + 1.25 * kTickPt + 2.0 + 1.3 * kLabelPt);
  if (plot.yLog) {
    // Whole decades, so that the axis starts and ends at a labelled tick.
    l.y0 = std::isfinite(yLo) ? std::floor(yLo) : 0.0;
    l.y1 = std::isfinite(yHi) ? std::max(std::ceil(yHi), l.y0 + 1.0) : l.y0 + 1.0;
    if (plot.yRange && plot.yRange->second > plot.yRange->first) {
      l.y0 = plot.yRange->first;
      l.y1 = plot.yRange->second;
    }
    l.yTicks = decadeTicks(l.y0, l.y1, std::max(10.0, l.bottom - l.top), 22.0);
  } else if (plot.yTickStep > 0.0 && std::isfinite(plot.yTickStep)) {
    // Multiples of the step, doubled until the labels stand 22 pt apart (the spacing the
    // chosen ticks keep): an unwrapped angle may span many half turns.
    double step = plot.yTickStep;
    const double span = std::max(10.0, l.bottom - l.top);
    while (l.y1 > l.y0 && span * step / (l.y1 - l.y0) < 22.0) step *= 2.0;
    l.yTicks = fixedStepTicks(l.y0, l.y1, step);
  } else {
    l.yTicks = axisTicks(l.y0, l.y1, std::max(10.0, l.bottom - l.top), 22.0);
  }
  const TextMeasure measure;
  for (const std::string& label : l.yTicks.labels) {
    l.yTickWidth = std::max(l.yTickWidth, measure.width(label, kTickPt));
  }
  // The y label, a gap that keeps its subscripts off the tick labels, the tick labels.
  l.left = std::max(minLeft, 3.0 + 1.3 * kLabelPt + 5.0 + l.yTickWidth + 2.0 + kTickLength);
  l.right = widthPt - kRightMargin;
  l.xTicks = axisTicks(l.x0, l.x1, std::max(10.0, l.right - l.left), 38.0);
  return l;
}

/// Draws `plot` laid out as `l` on the PLplot page at the context's origin: the lines
/// and fills through PLplot, then every text and the legend with Cairo.
void drawLinePanel(cairo_t* cr, const LinePlot& plot, const PanelLayout& l,
                   const std::filesystem::path& png) {
  const PLINT bandBase = kPlFirstFree;
  const PLINT seriesBase = bandBase + static_cast<PLINT>(plot.bands.size());
  const PLINT markColour = seriesBase + static_cast<PLINT>(plot.series.size());
  {
    PlplotCanvas canvas(cr, static_cast<int>(std::lround(l.widthPt)),
                        static_cast<int>(std::lround(l.heightPt)), lineColours(plot), png);
    // PLplot's viewport in page fractions, y from the bottom.
    plvpor(l.left / l.widthPt, l.right / l.widthPt, 1.0 - l.bottom / l.heightPt, 1.0 - l.top / l.heightPt);
    plwind(l.x0, l.x1, l.y0, l.y1);

    // Bands first, under the grid and the curves.
    for (std::size_t i = 0; i < plot.bands.size(); ++i) {
      const Band& b = plot.bands[i];
      if (!std::isfinite(b.x0) || !std::isfinite(b.x1)) {
        continue;
      }
      const double a = std::clamp(std::min(b.x0, b.x1), l.x0, l.x1);
      const double c = std::clamp(std::max(b.x0, b.x1), l.x0, l.x1);
      if (c <= a) {
        continue;
      }
      const PLINT index = bandBase + static_cast<PLINT>(i);
      setPlColour(index, b.colour, std::clamp(b.alpha, 0.0, 1.0));
      plcol0(index);
      std::array<PLFLT, 4> bx{a, c, c, a};
      std::array<PLFLT, 4> by{l.y0, l.y0, l.y1, l.y1};
      plfill(4, bx.data(), by.data());
    }
    // Bands around curves, also under the grid and every curve.
    for (std::size_t i = 0; i < plot.series.size(); ++i) {
      const Series& s = plot.series[i];
      if (!hasBand(s)) {
        continue;
      }
      const PLINT index = seriesBase + static_cast<PLINT>(i);
      setPlColour(index, s.colour.value_or(kPalette[i % kPalette.size()]), 0.2);
      plcol0(index);
      fillBand(s);
    }

    // A log axis ("l"): major ticks at the decades, minor ticks at 2..9 of each.
    plwidth(kGridPt);
    plcol0(kPlGrid);
    plbox("g", l.xTicks.step, 0, plot.yLog ? "gl" : "g", l.yTicks.step, 0);
    plcol0(kPlBlack);
    plwidth(kFramePt);
    plbox("bcst", l.xTicks.step, 0, plot.yLog ? "bcstl" : "bcst", l.yTicks.step, 0);

    // Guides under the curves: dashed grey, horizontal lines and the marks.
    setPlColour(markColour, {0.35, 0.35, 0.35});
    plcol0(markColour);
    plwidth(kGuidePt);
    pllsty(2);
    for (const double h : plot.horizontalLines) {
      if (!std::isfinite(h) || h < l.y0 || h > l.y1) {
        continue;
      }
      std::array<PLFLT, 2> hx{l.x0, l.x1};
      std::array<PLFLT, 2> hy{h, h};
      plline(2, hx.data(), hy.data());
    }
    for (const VerticalMark& m : plot.marks) {
      if (!std::isfinite(m.x) || m.x < l.x0 || m.x > l.x1) {
        continue;
      }
      std::array<PLFLT, 2> mx{m.x, m.x};
      std::array<PLFLT, 2> my{l.y0, l.y1};
      plline(2, mx.data(), my.data());
    }
    pllsty(1);

    for (std::size_t i = 0; i < plot.series.size(); ++i) {
      const Series& s = plot.series[i];
      const PLINT index = seriesBase + static_cast<PLINT>(i);
      setPlColour(index, s.colour.value_or(kPalette[i % kPalette.size()]));
      plcol0(index);
      plwidth(kCurvePt);
      pllsty(s.style == LineStyle::Dashed ? 2 : 1);
      drawSeries(s);
    }
    pllsty(1);
    plwidth(1.0);
  }

  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const Series& s = plot.series[i];
    if (s.style != LineStyle::Markers) {
      continue;
    }
    std::vector<Vec2> points;
    for (std::size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k) {
      if (std::isfinite(s.x[k]) && std::isfinite(s.y[k])) points.push_back({l.toX(s.x[k]), l.toY(s.y[k])});
    }
    drawMarkers(cr, points, kMarkerRadius, s.colour.value_or(kPalette[i % kPalette.size()]), 1.0, l.left,
                l.top, l.right, l.bottom);
  }
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  for (std::size_t i = 0; i < l.xTicks.values.size(); ++i) {
    drawText(cr, l.xTicks.labels[i], kTickPt, l.toX(l.xTicks.values[i]),
             l.bottom + kTickLength + 2.0 + 0.95 * kTickPt, Anchor::Centre);
  }
  for (std::size_t i = 0; i < l.yTicks.values.size(); ++i) {
    drawText(cr, l.yTicks.labels[i], kTickPt, l.left - kTickLength - 2.0, l.toY(l.yTicks.values[i]),
             Anchor::Right, true);
  }
  const double labelBaseline = l.bottom + kTickLength + 2.0 + 1.25 * kTickPt + 2.0 + 0.95 * kLabelPt;
  drawText(cr, plot.xLabel, kLabelPt, (l.left + l.right) / 2.0, labelBaseline, Anchor::Centre);
  cairo_save(cr);
  cairo_translate(cr, 3.0 + 0.95 * kLabelPt, (l.top + l.bottom) / 2.0);
  cairo_rotate(cr, -std::numbers::pi / 2.0);
  // A y label longer than the axes are high is set smaller, down to the smallest text.
  const double yRoom = l.bottom - l.top + 12.0;
  const double yNatural = textWidth(cr, plot.yLabel, kLabelPt);
  drawText(cr, plot.yLabel, yNatural > yRoom ? std::max(kMinTextPt, kLabelPt * yRoom / yNatural) : kLabelPt,
           0.0, 0.0, Anchor::Centre);
  cairo_restore(cr);
  if (!plot.title.empty()) {
    // A long title is set smaller to fit the column, down to the smallest text.
    const double room = l.widthPt - 8.0;
    const double natural = textWidth(cr, plot.title, kTitlePt);
    const double size = natural > room ? std::max(kMinTextPt, kTitlePt * room / natural) : kTitlePt;
    drawText(cr, plot.title, size, l.widthPt / 2.0, 4.0 + kTitlePt, Anchor::Centre);
  }
  // The marks' labels above the axes, centred on their lines (beside a dashed line, "II"
  // read as three strokes).
  cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
  for (const VerticalMark& m : plot.marks) {
    if (std::isfinite(m.x) && m.x >= l.x0 && m.x <= l.x1) {
      drawText(cr, m.label, kTickPt, l.toX(m.x), l.top - 2.0, Anchor::Centre);
    }
  }
  if (!l.legend.entries.empty()) {
    drawLegend(cr, l.legend, l.widthPt, l.heightPt - l.legend.height());
  }
}

/// The words of a line plot for the PDF's and SVG's metadata.
std::string panelDescription(const LinePlot& plot) {
  std::string text = "x: " + plainText(plot.xLabel) + "; y: " + plainText(plot.yLabel);
  const std::vector<LegendEntry> entries = legendEntries(plot);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    text += (i == 0 ? "; legend: " : ", ") + plainText(entries[i].text);
  }
  return text;
}

}  // namespace

std::pair<double, double> linePlotSize(const LinePlot& plot) {
  return {plot.widthPt, plot.heightPt + legendLayout(plot, plot.widthPt).height()};
}

void plotLines(const LinePlot& given, const std::filesystem::path& png) {
  checkSize(given.widthPt, given.heightPt, png);
  const LinePlot plot = onLinearAxes(given);
  const PanelLayout layout = panelLayout(plot, plot.widthPt, plot.heightPt);
  renderFigure(png, layout.widthPt, layout.heightPt, {plainText(plot.title), panelDescription(plot)},
               [&](cairo_t* cr) { drawLinePanel(cr, plot, layout, png); });
}

std::pair<double, double> panelsSize(const std::vector<LinePlot>& panels, int widthPt, int heightPt) {
  double height = 0.0;
  const auto count = static_cast<int>(std::max<std::size_t>(1, panels.size()));
  for (int i = 0; i < static_cast<int>(panels.size()); ++i) {
    const int share = heightPt * (i + 1) / count - heightPt * i / count;
    height += share + legendLayout(panels[static_cast<std::size_t>(i)], widthPt).height();
  }
  return {widthPt, height};
}

void plotPanels(const std::vector<LinePlot>& given, int widthPt, int heightPt,
                const std::filesystem::path& png) {
  checkSize(widthPt, heightPt, png);
  if (given.empty()) {
    fail(png, "no panels to draw");
  }
  std::vector<LinePlot> panels;
  for (const LinePlot& panel : given) panels.push_back(onLinearAxes(panel));
  // Each panel on a PLplot page of its own, one below the other in the same context.
  std::vector<PanelLayout> layouts;
  std::string title;
  std::string description;
  const auto count = static_cast<int>(panels.size());
  for (int i = 0; i < count; ++i) {
    const LinePlot& panel = panels[static_cast<std::size_t>(i)];
    const int share = heightPt * (i + 1) / count - heightPt * i / count;
    layouts.push_back(panelLayout(panel, widthPt, share));
    title += (i == 0 ? "" : " | ") + plainText(panel.title);
    description += (i == 0 ? "" : " | ") + panelDescription(panel);
  }
  // One left edge for all axes: that of the panel with the widest tick labels.
  double left = 0.0;
  for (const PanelLayout& l : layouts) left = std::max(left, l.left);
  for (int i = 0; i < count; ++i) {
    const int share = heightPt * (i + 1) / count - heightPt * i / count;
    layouts[static_cast<std::size_t>(i)] =
        panelLayout(panels[static_cast<std::size_t>(i)], widthPt, share, left);
  }
  const auto [width, height] = panelsSize(panels, widthPt, heightPt);
  renderFigure(png, width, height, {title, description}, [&](cairo_t* cr) {
    double y = 0.0;
    for (std::size_t i = 0; i < panels.size(); ++i) {
      cairo_save(cr);
      cairo_translate(cr, 0.0, y);
      drawLinePanel(cr, panels[i], layouts[i], png);
      cairo_restore(cr);
      y += layouts[i].heightPt;
    }
  });
}

}  // namespace polydem
