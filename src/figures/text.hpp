// Text (internal to src/figures): every text of every figure is Cairo's, in one font at
// exact sizes, with the markup of figures.hpp: runs at the baseline, as subscripts or as
// superscripts, the scripts 0.8 of their text but not smaller than kMinTextPt and shifted by
// a third of the text's size. Owns the text sizes of all figures and the measuring of text
// outside a drawing (TextMeasure), which layouts need before they draw.
// Rejected: PLplot's text (its glyphs and its own markup), so that one font and one markup
// serve all figures alike.
#pragma once

#include "figures/page.hpp"
#include "figures/surface.hpp"

#include <cairo.h>

#include <string>
#include <vector>

namespace polydem::figures_detail {

inline constexpr const char* kFont = "DejaVu Sans";

// Text sizes (pt) at the figure's size: ticks, legends and marks at the smallest size.
inline constexpr double kTickPt = kMinTextPt;
inline constexpr double kLegendPt = kMinTextPt;
inline constexpr double kLabelPt = 8.5;
inline constexpr double kTitlePt = 8.5;

/// A run of text at one level: 0 the baseline, -1 a subscript, +1 a superscript.
struct TextRun {
  std::string text;
  int level = 0;
};

std::vector<TextRun> textRuns(const std::string& text);

/// `text` without its markup ("F_{y} (N)" -> "F_y (N)"), for metadata.
std::string plainText(const std::string& text);

enum class Anchor { Left, Centre, Right };

/// Width and ink extent of `text` at `sizePt`, with its scripts.
struct TextSize {
  double advance = 0.0;  ///< pt
  double ascent = 0.0;   ///< pt above the baseline
  double descent = 0.0;  ///< pt below the baseline
};

TextSize measureText(cairo_t* cr, const std::string& text, double sizePt);

double textWidth(cairo_t* cr, const std::string& text, double sizePt);

/// Draws `text` at `sizePt` with its baseline-left/centre/right at (x, y); vertical
/// centring on the ink when `middle` is set (for tick labels beside a tick).
void drawText(cairo_t* cr, const std::string& text, double sizePt, double x, double y, Anchor anchor,
              bool middle = false);

/// A Cairo context on a small scratch image, for measuring text outside a drawing.
class TextMeasure {
 public:
  TextMeasure()
      : surface_(cairo_image_surface_create(CAIRO_FORMAT_RGB24, 8, 8)),
        context_(cairo_create(surface_.get())) {
    cairo_select_font_face(context_.get(), kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  [[nodiscard]] double width(const std::string& text, double sizePt) const {
    return textWidth(context_.get(), text, sizePt);
  }

 private:
  Surface surface_;
  Context context_;
};

}  // namespace polydem::figures_detail
