// Legends (legend.hpp): each entry's sample drawn by its kind, then its text beside it,
// vertically centred on the row.
#include "figures/legend.hpp"

#include "figures/axes.hpp"

#include <algorithm>
#include <array>
#include <numbers>

namespace polydem::figures_detail {

void drawLegend(cairo_t* cr, const LegendLayout& layout, double widthPt, double y) {
  const double left = std::max(kLegendPad, (widthPt - layout.columns * layout.columnWidth) / 2.0);
  for (std::size_t i = 0; i < layout.entries.size(); ++i) {
    const LegendEntry& e = layout.entries[i];
    const auto column = static_cast<int>(i) % layout.columns;
    const auto row = static_cast<int>(i) / layout.columns;
    const double x = left + column * layout.columnWidth;
    const double middle = y + kLegendPad + (row + 0.5) * kLegendRow;
    cairo_set_source_rgba(cr, e.colour.r, e.colour.g, e.colour.b, e.alpha);
    switch (e.kind) {
      case LegendEntry::Kind::Box:
        cairo_rectangle(cr, x, middle - 0.3 * kLegendRow, kLegendSample, 0.6 * kLegendRow);
        cairo_fill(cr);
        break;
      case LegendEntry::Kind::Marker:
        cairo_new_sub_path(cr);  // no line from a current point to the dot
        cairo_arc(cr, x + kLegendSample / 2.0, middle, kMarkerRadius, 0.0, 2.0 * std::numbers::pi);
        cairo_fill(cr);
        break;
      case LegendEntry::Kind::Line:
      case LegendEntry::Kind::Dashed: {
        const std::array<double, 2> dashes{3.0, 2.0};
        cairo_set_dash(cr, dashes.data(), e.kind == LegendEntry::Kind::Dashed ? 2 : 0, 0.0);
        cairo_set_line_width(cr, kCurvePt);
        cairo_move_to(cr, x, middle);
        cairo_line_to(cr, x + kLegendSample, middle);
        cairo_stroke(cr);
        cairo_set_dash(cr, nullptr, 0, 0.0);
        break;
      }
    }
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    drawText(cr, e.text, kLegendPt, x + kLegendSample + kLegendGap, middle, Anchor::Left, true);
  }
}

}  // namespace polydem::figures_detail
