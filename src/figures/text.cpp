// Text (text.hpp): the markup split into runs, each run measured and drawn at its size and
// level with Cairo's toy text API in the font the caller selected, and the markup dropped for
// the files' metadata.
#include "figures/text.hpp"

#include <algorithm>

namespace polydem::figures_detail {
namespace {

// Sub- and superscripts: 0.8 of their text but never below the smallest text, shifted by a
// third of the text's size.
constexpr double kScriptScale = 0.8;
double scriptPt(double sizePt) { return std::max(kMinTextPt, kScriptScale * sizePt); }

}  // namespace

std::vector<TextRun> textRuns(const std::string& text) {
  std::vector<TextRun> runs(1);
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if ((c == '_' || c == '^') && i + 1 < text.size() && text[i + 1] == '{') {
      const std::size_t close = text.find('}', i + 2);
      if (close != std::string::npos) {
        runs.push_back({text.substr(i + 2, close - i - 2), c == '_' ? -1 : 1});
        runs.push_back({});
        i = close;
        continue;
      }
    }
    runs.back().text += c;
  }
  return runs;
}

std::string plainText(const std::string& text) {
  std::string out;
  for (const TextRun& run : textRuns(text)) {
    out += run.level < 0 ? "_" + run.text : run.level > 0 ? "^" + run.text : run.text;
  }
  return out;
}

TextSize measureText(cairo_t* cr, const std::string& text, double sizePt) {
  TextSize size;
  for (const TextRun& run : textRuns(text)) {
    if (run.text.empty()) continue;
    const double runSize = run.level == 0 ? sizePt : scriptPt(sizePt);
    const double rise = run.level * sizePt / 3.0;
    cairo_set_font_size(cr, runSize);
    cairo_text_extents_t extents;
    cairo_text_extents(cr, run.text.c_str(), &extents);
    size.advance += extents.x_advance;
    size.ascent = std::max(size.ascent, -extents.y_bearing + rise);
    size.descent = std::max(size.descent, extents.height + extents.y_bearing - rise);
  }
  return size;
}

double textWidth(cairo_t* cr, const std::string& text, double sizePt) {
  return measureText(cr, text, sizePt).advance;
}

void drawText(cairo_t* cr, const std::string& text, double sizePt, double x, double y, Anchor anchor,
              bool middle) {
  const TextSize size = measureText(cr, text, sizePt);
  double pen = x;
  if (anchor == Anchor::Centre) {
    pen -= size.advance / 2.0;
  } else if (anchor == Anchor::Right) {
    pen -= size.advance;
  }
  const double baseline = middle ? y + (size.ascent - size.descent) / 2.0 : y;
  for (const TextRun& run : textRuns(text)) {
    if (run.text.empty()) continue;
    const double runSize = run.level == 0 ? sizePt : scriptPt(sizePt);
    cairo_set_font_size(cr, runSize);
    cairo_move_to(cr, pen, baseline - run.level * sizePt / 3.0);
    cairo_show_text(cr, run.text.c_str());
    cairo_text_extents_t extents;
    cairo_text_extents(cr, run.text.c_str(), &extents);
    pen += extents.x_advance;
  }
  // cairo_show_text leaves the current point after the text; a cairo_arc drawn next would
  // join it to the arc's start with a line, which a PDF viewer draws as a hairline.
  cairo_new_path(cr);
}

}  // namespace polydem::figures_detail
