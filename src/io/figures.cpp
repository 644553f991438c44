#include "io/figures.hpp"

#include "io/files.hpp"
#include "io/report_html.hpp"  // htmlEscaped: the same five characters as XML
#include "version/version.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <plplot.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <numbers>
#include <string_view>
#include <tuple>

namespace polydem {
namespace {

// ---------------------------------------------------------------------------------------
// Cairo helpers: owning handles, PNG encoding into memory, atomic write.

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using Context = std::unique_ptr<cairo_t, ContextDeleter>;

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& why) {
  throw FigureError("cannot write figure " + file.string() + ": " + why);
}

/// The PNG of a figure of `widthPt` x `heightPt` must be 100-16000 px a side.
void checkSize(double widthPt, double heightPt, const std::filesystem::path& png) {
  constexpr int kMin = 100;
  constexpr int kMax = 16000;
  const int width = pngPixels(widthPt);
  const int height = pngPixels(heightPt);
  if (width < kMin || height < kMin || width > kMax || height > kMax) {
    char size[160];
    std::snprintf(size, sizeof(size), "figure size %.0f x %.0f pt (%d x %d px at %.0f dpi)", widthPt,
                  heightPt, width, height, kPngDpi);
    fail(png,
         std::string(size) + " is outside [" + std::to_string(kMin) + ", " + std::to_string(kMax) + "] px");
  }
}

Surface makeSurface(int width, int height, const std::filesystem::path& png) {
  Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    fail(png, std::string("cairo surface: ") + cairo_status_to_string(cairo_surface_status(surface.get())));
  }
  return surface;
}

cairo_status_t appendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

// PNG text chunks. Neither library here can write one: Cairo's PNG writer
// (cairo_surface_write_to_png*) has no metadata call (cairo_*_surface_set_metadata is for
// PDF only), and PLplot draws into our Cairo surface (extcairo) and never writes the file.
// So the chunk goes into Cairo's encoded bytes, after IHDR, as the PNG specification
// (section 11.3.4) allows a tEXt chunk anywhere between IHDR and IEND.
namespace {

/// CRC-32 of the PNG specification (annex D): polynomial 0xedb88320, reflected, over the
/// chunk type and data.
std::uint32_t pngCrc(std::string_view bytes) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xedb88320U ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xffffffffU;
  for (const char byte : bytes) c = table[(c ^ static_cast<unsigned char>(byte)) & 0xffU] ^ (c >> 8);
  return c ^ 0xffffffffU;
}

void appendBigEndian(std::string& out, std::uint32_t value) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((value >> shift) & 0xffU));
}

}  // namespace

std::string withPngText(const std::string& png, const std::string& keyword, const std::string& text) {
  constexpr std::size_t kSignature = 8;
  constexpr std::size_t kIhdrEnd = kSignature + 4 + 4 + 13 + 4;  // length, type, data, CRC
  if (png.size() < kIhdrEnd || png.compare(kSignature + 4, 4, "IHDR") != 0)
    throw FigureError("not a PNG image (no IHDR chunk after the signature)");
  // Keywords are 1-79 Latin-1 characters; the text is Latin-1 without NUL (our text is ASCII).
  if (keyword.empty() || keyword.size() > 79 || keyword.find('\0') != std::string::npos ||
      text.find('\0') != std::string::npos)
    throw FigureError("PNG tEXt keyword '" + keyword + "' or its text is not allowed");
  const std::string typeAndData = "tEXt" + keyword + std::string(1, '\0') + text;
  std::string chunk;
  appendBigEndian(chunk, static_cast<std::uint32_t>(typeAndData.size() - 4));
  chunk += typeAndData;
  appendBigEndian(chunk, pngCrc(typeAndData));
  std::string out = png.substr(0, kIhdrEnd);
  out += chunk;
  out.append(png, kIhdrEnd, std::string::npos);
  return out;
}

namespace {

/// Encodes the surface as PNG in memory, with polydem's version and commit in a tEXt
/// chunk "Software" (the specification's keyword for the program that made the image).
std::string encodePng(cairo_surface_t* surface, const std::filesystem::path& png) {
  cairo_surface_flush(surface);
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    fail(png, std::string("drawing: ") + cairo_status_to_string(cairo_surface_status(surface)));
  }
  std::string bytes;
  const cairo_status_t status = cairo_surface_write_to_png_stream(surface, appendToString, &bytes);
  if (status != CAIRO_STATUS_SUCCESS) {
    fail(png, std::string("PNG encoding: ") + cairo_status_to_string(status));
  }
  try {
    return withPngText(bytes, "Software", polydemProvenance());
  } catch (const std::exception& e) {
    fail(png, e.what());
  }
}

/// `svg` with <title> and <desc> as the first children of its root element (SVG 1.1,
/// section 5.4), which viewers show and search, and which a test can read.
std::string withSvgText(const std::string& svg, const std::string& title, const std::string& description,
                        const std::filesystem::path& file) {
  const std::size_t root = svg.find("<svg");
  const std::size_t end = root == std::string::npos ? root : svg.find('>', root);
  if (end == std::string::npos) fail(file, "Cairo's SVG has no <svg> element");
  return svg.substr(0, end + 1) + "\n<title>" + htmlEscaped(title) + "</title>\n<desc>" +
         htmlEscaped(description) + "</desc>" + svg.substr(end + 1);
}

/// The words of a figure for its PDF and SVG metadata: the title, and what its axes and
/// legend say (labels in plain text, markup braces dropped).
struct FigureText {
  std::string title;
  std::string description;
};

/// Writes one file of the figure `png`; a failure names the figure and the file.
void writeOrFail(const std::filesystem::path& png, const std::filesystem::path& file,
                 const std::string& bytes) {
  try {
    writeFileAtomically(file, bytes);
  } catch (const std::exception& e) {
    fail(png, e.what());
  }
}

/// Draws a figure of widthPt x heightPt once into each kind of surface — PDF and SVG in
/// points, the PNG image scaled by kPngDpi / 72 — with `draw`, which paints in points from
/// the top left corner on a white page, and writes png, pdfBeside(png) and svgBeside(png).
/// The PNG goes last, so its presence means the other two are there.
void renderFigure(const std::filesystem::path& png, double widthPt, double heightPt, const FigureText& text,
                  const std::function<void(cairo_t*)>& draw) {
  checkSize(widthPt, heightPt, png);
  auto paint = [&](cairo_surface_t* surface, double scale, const std::filesystem::path& file) {
    Context context(cairo_create(surface));
    cairo_t* cr = context.get();
    cairo_scale(cr, scale, scale);
    cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
    cairo_paint(cr);
    draw(cr);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS) {
      fail(file, std::string("drawing: ") + cairo_status_to_string(cairo_status(cr)));
    }
  };
  auto finishVector = [&](cairo_surface_t* surface, const std::filesystem::path& file) {
    cairo_surface_finish(surface);
    if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
      fail(file, std::string("encoding: ") + cairo_status_to_string(cairo_surface_status(surface)));
    }
  };

  const std::filesystem::path pdf = pdfBeside(png);
  std::string pdfBytes;
  {
    Surface surface(cairo_pdf_surface_create_for_stream(appendToString, &pdfBytes, widthPt, heightPt));
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_TITLE, text.title.c_str());
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_CREATOR, polydemProvenance().c_str());
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_SUBJECT, text.description.c_str());
    paint(surface.get(), 1.0, pdf);
    finishVector(surface.get(), pdf);
  }
  const std::filesystem::path svg = svgBeside(png);
  std::string svgBytes;
  {
    Surface surface(cairo_svg_surface_create_for_stream(appendToString, &svgBytes, widthPt, heightPt));
    cairo_svg_surface_set_document_unit(surface.get(), CAIRO_SVG_UNIT_PT);
    paint(surface.get(), 1.0, svg);
    finishVector(surface.get(), svg);
  }
  Surface image = makeSurface(pngPixels(widthPt), pngPixels(heightPt), png);
  paint(image.get(), kPngDpi / 72.0, png);
  const std::string pngBytes = encodePng(image.get(), png);
  writeOrFail(png, pdf, pdfBytes);
  writeOrFail(png, svg, withSvgText(svgBytes, text.title, text.description, svg));
  writeOrFail(png, png, pngBytes);
}

void setColour(cairo_t* cr, Rgb c, double alpha = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

// ---------------------------------------------------------------------------------------
// Ticks: 1-2-5 steps, about `target` of them over [lo, hi].

double niceStep(double range, int target) {
  const double raw = range / std::max(1, target);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / magnitude;
  double nice = 10.0;
  if (fraction <= 1.0) {
    nice = 1.0;
  } else if (fraction <= 2.0) {
    nice = 2.0;
  } else if (fraction <= 2.5) {
    nice = 2.5;
  } else if (fraction <= 5.0) {
    nice = 5.0;
  }
  return nice * magnitude;
}

std::vector<double> ticks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!(hi > lo)) {
    out.push_back(lo);
    return out;
  }
  const double step = niceStep(hi - lo, target);
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (int i = 0; i < 1000; ++i) {
    double t = first + i * step;
    if (t > hi + 1e-9 * step) {
      break;
    }
    if (std::abs(t) < 1e-12 * step) {
      t = 0.0;  // no "-0" and no 1e-17 at zero
    }
    out.push_back(t);
  }
  return out;
}

/// Tick label: as many decimals as the step needs, exponent form for very large/small.
std::string tickLabel(double value, double step) {
  std::array<char, 64> buffer{};
  const double magnitude = std::max(std::abs(value), step);
  if (magnitude >= 1e5 || (magnitude < 1e-3 && magnitude > 0.0)) {
    std::snprintf(buffer.data(), buffer.size(), "%.2g", value);
  } else {
    const int decimals =
        std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)) +
                       (std::abs(step / std::pow(10.0, std::floor(std::log10(step))) - 2.5) < 1e-9 ? 1 : 0),
                   0, 6);
    std::snprintf(buffer.data(), buffer.size(), "%.*f", decimals, value);
  }
  // A minus sign, not a hyphen: as wide as a digit, as typesetting has it.
  const std::string label = buffer.data();
  return label.starts_with('-') ? "\u2212" + label.substr(1) : label;
}

// ---------------------------------------------------------------------------------------
// Colour maps.

// Viridis sampled at 9 points (matplotlib's _viridis_data at 0, 1/8, ..., 1).
constexpr std::array<Rgb, 9> kViridis{{{0.267004, 0.004874, 0.329415},
                                       {0.277018, 0.185228, 0.489898},
                                       {0.229739, 0.322361, 0.545706},
                                       {0.172719, 0.448791, 0.557885},
                                       {0.127568, 0.566949, 0.550556},
                                       {0.157851, 0.683765, 0.501686},
                                       {0.369214, 0.788888, 0.382914},
                                       {0.678489, 0.863742, 0.189503},
                                       {0.993248, 0.906157, 0.143936}}};

// Blue-white-red (ColorBrewer RdBu ends, white centre).
constexpr Rgb kBlue{0.020, 0.188, 0.380};
constexpr Rgb kLightBlue{0.263, 0.576, 0.765};
constexpr Rgb kWhite{1.0, 1.0, 1.0};
constexpr Rgb kLightRed{0.839, 0.376, 0.302};
constexpr Rgb kRed{0.404, 0.0, 0.122};
// The paper's key of v_y: blue (down or slower), green (with the plate), yellow (faster).
constexpr Rgb kCoMovingSlow{0.129, 0.4, 0.675};
constexpr Rgb kCoMovingSlower{0.3, 0.6, 0.85};
constexpr Rgb kCoMovingGreen{0.2, 0.63, 0.17};
constexpr Rgb kCoMovingFaster{0.7, 0.84, 0.2};
constexpr Rgb kCoMovingFast{0.99, 0.85, 0.1};

Rgb mix(Rgb a, Rgb b, double t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

/// t in [0, 1] along three stops: a (0), b (0.5), c (1).
Rgb threeStops(Rgb a, Rgb b, Rgb c, double t) {
  return t < 0.5 ? mix(a, b, 2.0 * t) : mix(b, c, 2.0 * t - 1.0);
}

constexpr Rgb kNanGrey{0.78, 0.78, 0.78};
constexpr Rgb kSolidGrey{0.30, 0.30, 0.30};

// ---------------------------------------------------------------------------------------
// Text: the markup "_{...}" (subscript) and "^{...}" (superscript), drawn with Cairo.

constexpr const char* kFont = "DejaVu Sans";

// Text sizes (pt) at the figure's size: ticks, legends and marks at the smallest size.
constexpr double kTickPt = kMinTextPt;
constexpr double kLegendPt = kMinTextPt;
constexpr double kLabelPt = 8.5;
constexpr double kTitlePt = 8.5;
// Sub- and superscripts: 0.8 of their text but never below the smallest text, shifted by a
// third of the text's size.
constexpr double kScriptScale = 0.8;
double scriptPt(double sizePt) { return std::max(kMinTextPt, kScriptScale * sizePt); }

/// A run of text at one level: 0 the baseline, -1 a subscript, +1 a superscript.
struct TextRun {
  std::string text;
  int level = 0;
};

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

/// `text` without its markup ("F_{y} (N)" -> "F_y (N)"), for metadata.
std::string plainText(const std::string& text) {
  std::string out;
  for (const TextRun& run : textRuns(text)) {
    out += run.level < 0 ? "_" + run.text : run.level > 0 ? "^" + run.text : run.text;
  }
  return out;
}

enum class Anchor { Left, Centre, Right };

/// Width and ink extent of `text` at `sizePt`, with its scripts.
struct TextSize {
  double advance = 0.0;  ///< pt
  double ascent = 0.0;   ///< pt above the baseline
  double descent = 0.0;  ///< pt below the baseline
};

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

/// Draws `text` at `sizePt` with its baseline-left/centre/right at (x, y); vertical
/// centring on the ink when `middle` is set (for tick labels beside a tick).
void drawText(cairo_t* cr, const std::string& text, double sizePt, double x, double y, Anchor anchor,
              bool middle = false) {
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

// ---------------------------------------------------------------------------------------
// PLplot: one global library, so one figure at a time, each in a fresh stream that draws
// into our own Cairo context (extcairo device).

std::mutex& plplotMutex() {
  static std::mutex mutex;
  return mutex;
}

bool extcairoAvailable() {
  static const bool available = [] {
    constexpr int kMaxDevices = 128;
    std::array<const char*, kMaxDevices> menu{};
    std::array<const char*, kMaxDevices> names{};
    int count = kMaxDevices;
    const char** menuPtr = menu.data();
    const char** namesPtr = names.data();
    plgDevs(&menuPtr, &namesPtr, &count);
    for (int i = 0; i < count && i < kMaxDevices; ++i) {
      if (names[static_cast<std::size_t>(i)] != nullptr &&
          std::string_view(names[static_cast<std::size_t>(i)]) == "extcairo") {
        return true;
      }
    }
    return false;
  }();
  return available;
}

PLINT channel(double v) { return static_cast<PLINT>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); }

// Colour-map-0 indices of this module's PLplot figures.
constexpr PLINT kPlWhite = 0;
constexpr PLINT kPlBlack = 1;
constexpr PLINT kPlGrid = 2;
constexpr PLINT kPlFirstFree = 3;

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

int pngPixels(double points) { return static_cast<int>(std::lround(points * kPngDpi / 72.0)); }

std::filesystem::path pdfBeside(const std::filesystem::path& png) {
  return std::filesystem::path(png).replace_extension(".pdf");
}
std::filesystem::path svgBeside(const std::filesystem::path& png) {
  return std::filesystem::path(png).replace_extension(".svg");
}

namespace {

/// A PLplot stream drawing into `cr` on a page of widthPt x heightPt points from the
/// context's current origin; ends the stream and restores the context on destruction.
/// PLplot draws lines and fills only: every text is Cairo's (drawText), so that one
/// font at exact sizes and the markup serve all figures alike.
class PlplotCanvas {
 public:
  PlplotCanvas(cairo_t* cr, int widthPt, int heightPt, PLINT colours, const std::filesystem::path& png)
      : lock_(plplotMutex()), cr_(cr) {
    if (!extcairoAvailable()) {
      fail(png,
           "PLplot's extcairo device was not found (install plplot-driver-cairo, or point "
           "PLPLOT_DRV_DIR at the folder holding cairo.so)");
    }
    // extcairo multiplies its own y flip into the context's matrix and leaves it there.
    cairo_save(cr_);
    plgstrm(&previousStream_);
    PLINT stream = 0;
    plmkstrm(&stream);
    plsdev("extcairo");
    // The cairo driver's page is in device units of 1/72 in: points, as our context is.
    plspage(0.0, 0.0, widthPt, heightPt, 0, 0);
    plscolbg(255, 255, 255);
    plscmap0n(std::max<PLINT>(16, colours));
    plinit();
    pl_cmd(PLESC_DEVINIT, cr_);
    plscol0(kPlWhite, 255, 255, 255);
    plscol0(kPlBlack, 0, 0, 0);
    plscol0(kPlGrid, 215, 215, 215);
    pladv(0);
  }
  PlplotCanvas(const PlplotCanvas&) = delete;
  PlplotCanvas& operator=(const PlplotCanvas&) = delete;
  ~PlplotCanvas() { end(); }

  /// Ends the PLplot stream (flushing its drawing); the context is as before it.
  void end() {
    if (!ended_) {
      plend1();
      plsstrm(previousStream_);
      cairo_restore(cr_);
      ended_ = true;
    }
  }

 private:
  std::lock_guard<std::mutex> lock_;
  cairo_t* cr_;
  PLINT previousStream_ = 0;
  bool ended_ = false;
};

// Curves are 1 pt wide, markers dots of 1.35 pt radius (Cairo's, not PLplot's text glyphs,
// so that no glyph below the smallest text size is in a figure).
constexpr double kCurvePt = 1.0;
constexpr double kMarkerRadius = 1.35;

/// Filled dots at the points (already in points on the page), clipped to the axes box.
void drawMarkers(cairo_t* cr, const std::vector<Vec2>& points, double radius, Rgb colour, double alpha,
                 double left, double top, double right, double bottom) {
  cairo_save(cr);
  cairo_rectangle(cr, left, top, right - left, bottom - top);
  cairo_clip(cr);
  setColour(cr, colour, alpha);
  for (const Vec2& p : points) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, p.x, p.y, radius, 0.0, 2.0 * std::numbers::pi);
  }
  cairo_fill(cr);
  cairo_restore(cr);
}

void setPlColour(PLINT index, Rgb c, double alpha = 1.0) {
  plscol0a(index, channel(c.r), channel(c.g), channel(c.b), alpha);
}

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

}  // namespace

// ---------------------------------------------------------------------------------------

Rgb colourOf(ColourMap map, double value, double valueMin, double valueMax, double centre) {
  if (!(valueMax > valueMin)) {
    valueMax = valueMin + 1.0;
  }
  value = std::clamp(value, valueMin, valueMax);
  if (map == ColourMap::Sequential) {
    const double t = (value - valueMin) / (valueMax - valueMin);
    const double scaled = t * static_cast<double>(kViridis.size() - 1);
    const auto i = std::min(static_cast<std::size_t>(scaled), kViridis.size() - 2);
    return mix(kViridis[i], kViridis[i + 1], scaled - static_cast<double>(i));
  }
  centre = std::clamp(centre, valueMin, valueMax);
  const bool coMoving = map == ColourMap::CoMoving;
  if (value <= centre) {
    const double t = centre > valueMin ? (centre - value) / (centre - valueMin) : 0.0;
    return coMoving ? threeStops(kCoMovingGreen, kCoMovingSlower, kCoMovingSlow, t)
                    : threeStops(kWhite, kLightBlue, kBlue, t);
  }
  const double t = valueMax > centre ? (value - centre) / (valueMax - centre) : 0.0;
  return coMoving ? threeStops(kCoMovingGreen, kCoMovingFaster, kCoMovingFast, t)
                  : threeStops(kWhite, kLightRed, kRed, t);
}

// ---------------------------------------------------------------------------------------
// Line plots (PLplot).

namespace {

/// Colour-map-0 entries a line plot needs.
PLINT lineColours(const LinePlot& plot) {
  return kPlFirstFree + static_cast<PLINT>(plot.bands.size() + plot.series.size()) + 1;
}

/// One legend entry: a sample (line, dashed line, marker or colour box) and its text.
struct LegendEntry {
  enum class Kind { Line, Dashed, Marker, Box };
  Kind kind = Kind::Line;
  Rgb colour;
  double alpha = 1.0;
  std::string text;
};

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

// Legend geometry (pt): sample length, gaps, row height.
constexpr double kLegendSample = 14.0;
constexpr double kLegendGap = 3.0;
constexpr double kLegendColumnGap = 8.0;
constexpr double kLegendRow = 1.35 * kLegendPt;
constexpr double kLegendPad = 4.0;

/// The entries in rows of `columns`, filled row by row, `columnWidth` each.
struct LegendLayout {
  std::vector<LegendEntry> entries;
  int columns = 1;
  int rows = 0;
  double columnWidth = 0.0;
  [[nodiscard]] double height() const { return rows == 0 ? 0.0 : 2.0 * kLegendPad + rows * kLegendRow; }
};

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

/// Draws the legend's rows with their top at y, centred in [0, widthPt].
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

/// The ticks of an axis over [lo, hi], about one per `spacingPt` of its `lengthPt`, and
/// their labels (PLplot's major ticks fall on the same multiples of the step).
struct AxisTicks {
  std::vector<double> values;
  std::vector<std::string> labels;
  double step = 1.0;
};

AxisTicks axisTicks(double lo, double hi, double lengthPt, double spacingPt) {
  AxisTicks t;
  const int target = std::max(2, static_cast<int>(lengthPt / spacingPt));
  t.values = ticks(lo, hi, target);
  t.step = t.values.size() > 1 ? t.values[1] - t.values[0] : niceStep(std::max(hi - lo, 1e-12), target);
  for (const double v : t.values) {
    t.labels.push_back(tickLabel(v, t.step));
  }
  return t;
}

// Line plot geometry (pt).
constexpr double kTickLength = 3.0;
constexpr double kFramePt = 0.6;
constexpr double kGridPt = 0.4;
constexpr double kGuidePt = 0.6;
constexpr double kRightMargin = 10.0;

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

/// "10^{k}", with a minus sign for k < 0.
std::string decadeLabel(int k) {
  return "10^{" + (k < 0 ? "\u2212" + std::to_string(-k) : std::to_string(k)) + "}";
}

/// The ticks of a log axis over [lo, hi] (in log10, whole decades): at the decades, every
/// one or every few so that about one falls per `spacingPt` of `lengthPt`.
AxisTicks decadeTicks(double lo, double hi, double lengthPt, double spacingPt) {
  AxisTicks t;
  const int first = static_cast<int>(std::lround(lo));
  const int last = static_cast<int>(std::lround(hi));
  const int target = std::max(2, static_cast<int>(lengthPt / spacingPt));
  const int step = std::max(1, (last - first + target - 1) / target);
  t.step = step;
  for (int k = first; k <= last; k += step) {
    t.values.push_back(k);
    t.labels.push_back(decadeLabel(k));
  }
  return t;
}

/// The multiples of `step` in [lo, hi] as ticks.
AxisTicks fixedStepTicks(double lo, double hi, double step) {
  AxisTicks t;
  t.step = step;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0) {
    t.values.push_back(k * step == 0.0 ? 0.0 : k * step);
    t.labels.push_back(tickLabel(t.values.back(), step));
  }
  return t;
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

// ---------------------------------------------------------------------------------------
// Force-direction roses (PLplot).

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

// ---------------------------------------------------------------------------------------
// Grain pictures (Cairo).

namespace {
// Margins (pt): the y axis' labels on the left, the colour bar and its label on the
// right, the title above, the x axis' labels (and the segment key) below.
constexpr double kMarginLeft = 40.0;
constexpr double kMarginRight = 62.0;
constexpr double kMarginRightNoBar = 12.0;
constexpr double kMarginTop = 20.0;
constexpr double kMarginBottom = 30.0;
constexpr double kKeyRow = 14.0;
constexpr double kMinPlotHeight = 90.0;
constexpr double kBarGap = 10.0;
constexpr double kBarWidth = 9.0;
}  // namespace

namespace {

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

namespace {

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

}  // namespace

namespace {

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

// Panels side by side: the gap between two axes boxes and the row of their titles (pt).
constexpr double kPanelGap = 6.0;
constexpr double kPanelTitleRow = 1.4 * kLabelPt;

}  // namespace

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
