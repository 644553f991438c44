// Grain pictures (grain_picture.hpp): the grains, walls, segments and outlines clipped to
// the axes box, then the axes in metres, the colour bar (one gradient), the segment key and
// the title; in a figure of panels, one colour bar and one key, those of the first panel.
#include "figures/grain_picture.hpp"

#include "figures/axes.hpp"
#include "figures/grain_layout.hpp"
#include "figures/legend.hpp"
#include "figures/surface.hpp"
#include "figures/text.hpp"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace polydem {

using namespace figures_detail;

namespace {

constexpr Rgb kNanGrey{0.78, 0.78, 0.78};
constexpr Rgb kSolidGrey{0.30, 0.30, 0.30};

void polygonPath(cairo_t* cr, const GrainFrame& f, const std::vector<Vec2>& corners) {
  bool first = true;
  for (const Vec2& corner : corners) {
    if (!std::isfinite(corner.x) || !std::isfinite(corner.y)) {
      continue;
    }
    const Vec2 p = f.toPoint(corner);
    if (first) {
      cairo_move_to(cr, p.x, p.y);
      first = false;
    } else {
      cairo_line_to(cr, p.x, p.y);
    }
  }
  cairo_close_path(cr);
}

/// The axes box, ticks and labels; `yAxis` false: the y ticks only, without their labels
/// (a panel beside the first).
void drawMetreAxes(cairo_t* cr, const GrainFrame& f, bool yAxis = true) {
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  cairo_set_line_width(cr, kFramePt);
  cairo_rectangle(cr, f.plotLeft, f.plotTop, f.plotRight - f.plotLeft, f.plotBottom - f.plotTop);
  cairo_stroke(cr);
  const double xLo = (f.plotLeft - f.offsetX) / f.scale;
  const double xHi = (f.plotRight - f.offsetX) / f.scale;
  const double yLo = (f.offsetY - f.plotBottom) / f.scale;
  const double yHi = (f.offsetY - f.plotTop) / f.scale;
  // A tick every 45 pt, but at least four over a narrow panel.
  const AxisTicks xs =
      axisTicks(xLo, xHi, f.plotRight - f.plotLeft, std::min(45.0, (f.plotRight - f.plotLeft) / 4.0));
  const AxisTicks ys = axisTicks(yLo, yHi, f.plotBottom - f.plotTop, 28.0);
  for (std::size_t i = 0; i < xs.values.size(); ++i) {
    const double px = f.offsetX + f.scale * xs.values[i];
    cairo_move_to(cr, px, f.plotBottom);
    cairo_line_to(cr, px, f.plotBottom + kTickLength);
    cairo_stroke(cr);
    drawText(cr, xs.labels[i], kTickPt, px, f.plotBottom + kTickLength + 2.0 + 0.95 * kTickPt,
             Anchor::Centre);
  }
  double widest = 0.0;
  for (std::size_t i = 0; i < ys.values.size(); ++i) {
    const double py = f.offsetY - f.scale * ys.values[i];
    cairo_move_to(cr, f.plotLeft, py);
    cairo_line_to(cr, f.plotLeft - kTickLength, py);
    cairo_stroke(cr);
    if (!yAxis) continue;
    widest = std::max(widest, textWidth(cr, ys.labels[i], kTickPt));
    drawText(cr, ys.labels[i], kTickPt, f.plotLeft - kTickLength - 2.0, py, Anchor::Right, true);
  }
  if (!yAxis) {
    drawText(cr, "x (m)", kLabelPt, (f.plotLeft + f.plotRight) / 2.0,
             f.plotBottom + kTickLength + 2.0 + 1.25 * kTickPt + 2.0 + 0.95 * kLabelPt, Anchor::Centre);
    return;
  }
  drawText(cr, "x (m)", kLabelPt, (f.plotLeft + f.plotRight) / 2.0,
           f.plotBottom + kTickLength + 2.0 + 1.25 * kTickPt + 2.0 + 0.95 * kLabelPt, Anchor::Centre);
  cairo_save(cr);
  cairo_translate(cr, std::max(1.0 * kLabelPt, f.plotLeft - kTickLength - 5.0 - widest - 0.3 * kLabelPt),
                  (f.plotTop + f.plotBottom) / 2.0);
  cairo_rotate(cr, -std::numbers::pi / 2.0);
  drawText(cr, "y (m)", kLabelPt, 0.0, 0.0, Anchor::Centre);
  cairo_restore(cr);
}

void drawColourBar(cairo_t* cr, const GrainFrame& f, const GrainPicture& picture) {
  constexpr int kSteps = 256;
  const double height = f.barBottom - f.barTop;
  const double range = picture.valueMax - picture.valueMin;
  // One gradient with a stop per step: smooth in the PNG, one object in the PDF and SVG
  // (rectangles per step showed seams where their anti-aliased edges met).
  cairo_pattern_t* gradient = cairo_pattern_create_linear(0.0, f.barBottom, 0.0, f.barTop);
  for (int i = 0; i <= kSteps; ++i) {
    const double t = static_cast<double>(i) / kSteps;
    const Rgb c = colourOf(picture.colourMap, picture.valueMin + range * t, picture.valueMin,
                           picture.valueMax, picture.centre);
    cairo_pattern_add_color_stop_rgb(gradient, t, c.r, c.g, c.b);
  }
  cairo_set_source(cr, gradient);
  cairo_rectangle(cr, f.barLeft, f.barTop, f.barRight - f.barLeft, height);
  cairo_fill(cr);
  cairo_pattern_destroy(gradient);
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  cairo_set_line_width(cr, kFramePt);
  cairo_rectangle(cr, f.barLeft, f.barTop, f.barRight - f.barLeft, height);
  cairo_stroke(cr);
  const AxisTicks vs = axisTicks(picture.valueMin, picture.valueMax, height, 24.0);
  double widest = 0.0;
  for (std::size_t i = 0; i < vs.values.size(); ++i) {
    const double py = f.barBottom - height * (vs.values[i] - picture.valueMin) / range;
    cairo_move_to(cr, f.barRight, py);
    cairo_line_to(cr, f.barRight + kTickLength, py);
    cairo_stroke(cr);
    widest = std::max(widest, textWidth(cr, vs.labels[i], kTickPt));
    drawText(cr, vs.labels[i], kTickPt, f.barRight + kTickLength + 2.0, py, Anchor::Left, true);
  }
  cairo_save(cr);
  cairo_translate(cr, f.barRight + kTickLength + 2.0 + widest + 3.0 + 0.8 * kLabelPt,
                  (f.barTop + f.barBottom) / 2.0);
  cairo_rotate(cr, -std::numbers::pi / 2.0);
  drawText(cr, picture.colourBarLabel, kLabelPt, 0.0, 0.0, Anchor::Centre);
  cairo_restore(cr);
}

/// The key to the segments' widths in a row below the x axis' label: its title, then
/// each sample line with its label.
void drawSegmentKey(cairo_t* cr, const GrainFrame& f, const SegmentKey& key) {
  const double y = f.height - 0.5 * kKeyRow - 2.0;
  double x = f.plotLeft;
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  drawText(cr, key.title, kLegendPt, x, y, Anchor::Left, true);
  x += textWidth(cr, key.title, kLegendPt) + 6.0;
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (const auto& [width, label] : key.samples) {
    if (!(width > 0.0)) continue;
    cairo_set_line_width(cr, width);
    cairo_move_to(cr, x, y);
    cairo_line_to(cr, x + kLegendSample, y);
    cairo_stroke(cr);
    x += kLegendSample + kLegendGap;
    drawText(cr, label, kLegendPt, x, y, Anchor::Left, true);
    x += textWidth(cr, label, kLegendPt) + 2.0 * kLegendColumnGap;
  }
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
}

/// The grains, walls, segments and outlines, clipped to the axes box.
void drawGrainContent(cairo_t* cr, const GrainPicture& picture, const GrainFrame& f) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_save(cr);
  cairo_rectangle(cr, f.plotLeft, f.plotTop, f.plotRight - f.plotLeft, f.plotBottom - f.plotTop);
  cairo_clip(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  constexpr double outline = 0.2;  // pt: thin, yet visible between touching grains
  for (std::size_t i = 0; i < picture.polygons.size(); ++i) {
    if (picture.polygons[i].size() < 3) {
      continue;
    }
    polygonPath(cr, f, picture.polygons[i]);
    const double v = picture.values[i];
    setColour(cr, std::isfinite(v)
                      ? colourOf(picture.colourMap, v, picture.valueMin, picture.valueMax, picture.centre)
                      : kNanGrey);
    cairo_fill_preserve(cr);
    cairo_set_source_rgba(cr, 0.0, 0.0, 0.0, 0.45);
    cairo_set_line_width(cr, outline);
    cairo_stroke(cr);
  }
  for (const auto& solid : picture.solidPolygons) {
    if (solid.size() < 3) {
      continue;
    }
    polygonPath(cr, f, solid);
    setColour(cr, kSolidGrey);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    cairo_set_line_width(cr, 0.35);
    cairo_stroke(cr);
  }
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  for (const Segment& s : picture.segments) {
    if (!(s.widthPt > 0.0) || !std::isfinite(s.a.x) || !std::isfinite(s.a.y) || !std::isfinite(s.b.x) ||
        !std::isfinite(s.b.y)) {
      continue;
    }
    const Vec2 a = f.toPoint(s.a);
    const Vec2 b = f.toPoint(s.b);
    cairo_set_line_width(cr, s.widthPt);
    cairo_move_to(cr, a.x, a.y);
    cairo_line_to(cr, b.x, b.y);
    cairo_stroke(cr);
  }
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
  for (const Outline& o : picture.outlines) {
    if (o.corners.size() < 2 || !(o.widthPt > 0.0)) {
      continue;
    }
    polygonPath(cr, f, o.corners);
    setColour(cr, o.colour);
    cairo_set_line_width(cr, o.widthPt);
    const std::array<double, 2> dashes{3.6, 2.2};
    cairo_set_dash(cr, dashes.data(), o.dashed ? 2 : 0, 0.0);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    if (o.label.empty()) {
      continue;
    }
    // Inside the top-left corner of the outline's bounding box, on a white patch.
    double left = std::numeric_limits<double>::infinity();
    double topY = -left;
    for (const Vec2& c : o.corners) {
      left = std::min(left, c.x);
      topY = std::max(topY, c.y);
    }
    const Vec2 corner = f.toPoint({left, topY});
    const TextSize size = measureText(cr, o.label, kLabelPt);
    const double pad = 1.2;
    const double x = corner.x + o.widthPt + pad;
    const double y = corner.y + o.widthPt + pad;
    cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.85);
    cairo_rectangle(cr, x - 0.5, y - 0.5, size.advance + 2.0 * pad, size.ascent + size.descent + 2.0 * pad);
    cairo_fill(cr);
    setColour(cr, o.colour);
    drawText(cr, o.label, kLabelPt, x + pad - 0.5, y + pad - 0.5 + size.ascent, Anchor::Left);
  }
  cairo_restore(cr);
}

void drawGrainPicture(cairo_t* cr, const GrainPicture& picture, const GrainFrame& f) {
  drawGrainContent(cr, picture, f);
  drawMetreAxes(cr, f);
  if (picture.colourBar) {
    drawColourBar(cr, f, picture);
  }
  if (picture.segmentKey) {
    drawSegmentKey(cr, f, *picture.segmentKey);
  }
  if (!picture.title.empty()) {
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    drawText(cr, picture.title, kTitlePt, (f.plotLeft + f.plotRight) / 2.0, kMarginTop - 7.0, Anchor::Centre);
  }
}

void checkPicture(const GrainPicture& picture, const std::filesystem::path& png) {
  if (picture.values.size() != picture.polygons.size()) {
    fail(png, std::to_string(picture.values.size()) + " values for " +
                  std::to_string(picture.polygons.size()) + " polygons");
  }
  if (!(picture.valueMax > picture.valueMin) || !std::isfinite(picture.valueMin) ||
      !std::isfinite(picture.valueMax)) {
    fail(png, "the colour range [valueMin, valueMax] is empty or not finite");
  }
}

}  // namespace

void drawGrainPanels(const GrainPanels& figure, const std::filesystem::path& png) {
  if (figure.panels.empty()) {
    fail(png, "no panels to draw");
  }
  for (const GrainPicture& p : figure.panels) checkPicture(p, png);
  const std::vector<GrainFrame> frames = grainPanelFrames(figure);
  const GrainPicture& first = figure.panels.front();
  std::string description = "panels:";
  for (const GrainPicture& p : figure.panels) {
    // Appended piece by piece: GCC 12's -Wrestrict misreads " " + std::string here.
    description += ' ';
    description += plainText(p.title);
    description += ';';
  }
  description += " x (m); y (m)";
  if (first.colourBar) description += "; colour: " + plainText(first.colourBarLabel);
  if (first.segmentKey) description += "; line width: " + plainText(first.segmentKey->title);
  renderFigure(
      png, frames[0].width, frames[0].height, {plainText(figure.title), description}, [&](cairo_t* cr) {
        for (std::size_t i = 0; i < figure.panels.size(); ++i) {
          const GrainFrame& f = frames[i];
          drawGrainContent(cr, figure.panels[i], f);
          cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
          drawMetreAxes(
              cr, f,
              i % (figure.columns > 0 ? static_cast<std::size_t>(figure.columns) : frames.size()) == 0);
          drawText(cr, figure.panels[i].title, kLabelPt, (f.plotLeft + f.plotRight) / 2.0, f.plotTop - 4.0,
                   Anchor::Centre);
        }
        if (first.colourBar) drawColourBar(cr, frames[0], first);
        if (first.segmentKey) drawSegmentKey(cr, frames[0], *first.segmentKey);
        if (!figure.title.empty()) {
          cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
          drawText(cr, figure.title, kTitlePt, figure.widthPt / 2.0, kMarginTop - 7.0, Anchor::Centre);
        }
      });
}

void drawGrains(const GrainPicture& picture, const std::filesystem::path& png) {
  checkPicture(picture, png);
  const GrainFrame f = grainFrame(picture);
  std::string description = "x (m); y (m)";
  if (picture.colourBar) description += "; colour: " + plainText(picture.colourBarLabel);
  if (picture.segmentKey) description += "; line width: " + plainText(picture.segmentKey->title);
  renderFigure(png, f.width, f.height, {plainText(picture.title), description},
               [&](cairo_t* cr) { drawGrainPicture(cr, picture, f); });
}

}  // namespace polydem
