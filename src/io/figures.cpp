#include "io/figures.hpp"

#include "io/files.hpp"
#include "version/version.hpp"

#include <cairo.h>
#include <plplot.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <numbers>
#include <string_view>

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

[[noreturn]] void fail(const std::filesystem::path& png, const std::string& why) {
  throw FigureError("cannot write figure " + png.string() + ": " + why);
}

void checkSize(int width, int height, const std::filesystem::path& png) {
  constexpr int kMin = 100;
  constexpr int kMax = 16000;
  if (width < kMin || height < kMin || width > kMax || height > kMax) {
    fail(png, "image size " + std::to_string(width) + " x " + std::to_string(height) + " px is outside [" +
                  std::to_string(kMin) + ", " + std::to_string(kMax) + "]");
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
/// chunk "Software" (the specification's keyword for the program that made the image),
/// then writes it atomically (temporary + rename).
void writePng(cairo_surface_t* surface, const std::filesystem::path& png) {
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
    writeFileAtomically(png, withPngText(bytes, "Software", polydemProvenance()));
  } catch (const std::exception& e) {
    fail(png, e.what());
  }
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
  return buffer.data();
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
// Cairo text.

constexpr const char* kFont = "DejaVu Sans";

enum class Anchor { Left, Centre, Right };

/// Draws `text` with its baseline-centre/left/right at (x, y); vertical centring when
/// `middle` is set (for tick labels beside a tick).
void drawText(cairo_t* cr, const std::string& text, double x, double y, Anchor anchor, bool middle = false) {
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  double dx = -extents.x_bearing;
  if (anchor == Anchor::Centre) {
    dx = -(extents.x_bearing + extents.width / 2.0);
  } else if (anchor == Anchor::Right) {
    dx = -(extents.x_bearing + extents.width);
  }
  const double dy = middle ? -(extents.y_bearing + extents.height / 2.0) : 0.0;
  cairo_move_to(cr, x + dx, y + dy);
  cairo_show_text(cr, text.c_str());
}

double textWidth(cairo_t* cr, const std::string& text) {
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  return extents.x_advance;
}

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

/// PLplot reads '#' as its escape character; user text is shown literally.
std::string plText(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    out += c;
    if (c == '#') {
      out += '#';
    }
  }
  return out;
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

namespace {

/// A PLplot stream drawing into a white Cairo image; ends the stream on destruction.
class PlplotCanvas {
 public:
  PlplotCanvas(int width, int height, PLINT colours, const std::filesystem::path& png)
      : lock_(plplotMutex()),
        surface_(makeSurface(width, height, png)),
        context_(cairo_create(surface_.get())) {
    if (!extcairoAvailable()) {
      fail(png,
           "PLplot's extcairo device was not found (install plplot-driver-cairo, or point "
           "PLPLOT_DRV_DIR at the folder holding cairo.so)");
    }
    cairo_set_source_rgb(context_.get(), 1.0, 1.0, 1.0);
    cairo_paint(context_.get());
    plgstrm(&previousStream_);
    PLINT stream = 0;
    plmkstrm(&stream);
    plsdev("extcairo");
    plspage(0.0, 0.0, width, height, 0, 0);
    plscolbg(255, 255, 255);
    plscmap0n(std::max<PLINT>(16, colours));
    plinit();
    pl_cmd(PLESC_DEVINIT, context_.get());
    plscol0(kPlWhite, 255, 255, 255);
    plscol0(kPlBlack, 0, 0, 0);
    plscol0(kPlGrid, 215, 215, 215);
    pladv(0);
  }
  PlplotCanvas(const PlplotCanvas&) = delete;
  PlplotCanvas& operator=(const PlplotCanvas&) = delete;
  ~PlplotCanvas() {
    if (!ended_) {
      plend1();
      plsstrm(previousStream_);
    }
  }

  /// Ends the PLplot stream (flushing its drawing) and writes the PNG.
  void finish(const std::filesystem::path& png) {
    end();
    writePng(surface_.get(), png);
  }
  /// Ends the PLplot stream; the image stays, for `surface()`.
  void end() {
    if (!ended_) {
      plend1();
      plsstrm(previousStream_);
      ended_ = true;
    }
  }
  [[nodiscard]] cairo_surface_t* surface() const { return surface_.get(); }

 private:
  std::lock_guard<std::mutex> lock_;
  Surface surface_;
  Context context_;
  PLINT previousStream_ = 0;
  bool ended_ = false;
};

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

/// Draws y(x) as runs of finite points: lines broken at NaN, or markers.
void drawSeries(const Series& s) {
  const std::size_t n = std::min(s.x.size(), s.y.size());
  std::vector<PLFLT> xs;
  std::vector<PLFLT> ys;
  auto flush = [&] {
    if (xs.empty()) {
      return;
    }
    if (s.style == LineStyle::Markers) {
      PLFLT defaultHeight = 0.0;
      PLFLT height = 0.0;
      plgchr(&defaultHeight, &height);
      plschr(0.0, 0.45 * height / defaultHeight);  // markers smaller than the text
      plstring(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), "●");
      plschr(0.0, height / defaultHeight);
    } else if (xs.size() >= 2) {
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
  if (value <= centre) {
    const double t = centre > valueMin ? (centre - value) / (centre - valueMin) : 0.0;
    return threeStops(kWhite, kLightBlue, kBlue, t);
  }
  const double t = valueMax > centre ? (value - centre) / (valueMax - centre) : 0.0;
  return threeStops(kWhite, kLightRed, kRed, t);
}

// ---------------------------------------------------------------------------------------
// Line plots (PLplot).

namespace {

/// Colour-map-0 entries a line plot needs.
PLINT lineColours(const LinePlot& plot) {
  return kPlFirstFree + static_cast<PLINT>(plot.bands.size() + plot.series.size()) + 1;
}

/// Draws `plot` into the open PLplot page, in the band [bottom, top] of the page's
/// height (fractions), `width` x `height` pixels being that band's size.
void drawLinePanel(const LinePlot& plot, double bottom, double top, int width, int height) {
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
  const auto [x0, x1] = paddedRange(xLo, xHi);
  auto [y0, y1] = paddedRange(yLo, yHi);
  if (plot.yRange && std::isfinite(plot.yRange->first) && std::isfinite(plot.yRange->second) &&
      plot.yRange->second > plot.yRange->first) {
    y0 = plot.yRange->first;
    y1 = plot.yRange->second;
  }

  std::size_t namedBands = 0;
  for (const Band& b : plot.bands) {
    namedBands += b.label.empty() ? 0 : 1;
  }
  const bool legend = plot.series.size() > 1 || namedBands > 0;
  const PLINT bandBase = kPlFirstFree;
  const PLINT seriesBase = bandBase + static_cast<PLINT>(plot.bands.size());
  const PLINT markColour = seriesBase + static_cast<PLINT>(plot.series.size());

  // Character height in mm scaled for the image: ~14 px labels at 1000 px wide.
  // Text never smaller than at 1000 x 700 px (readable), larger on large images.
  const double charScale = std::clamp(std::min<double>(width, height * 1.4) / 1000.0, 1.0, 2.0);
  plschr(0.0, 0.85 * charScale);
  // Room for the legend right of the axes, from its longest entry (about 9.5 px a
  // character at 1000 px wide, plus the line sample and the box).
  std::size_t longest = 0;
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    longest = std::max(longest, plot.series[i].name.empty() ? 8 : plot.series[i].name.size());
  }
  for (const Band& b : plot.bands) {
    longest = std::max(longest, b.label.size());
  }
  const double legendPx = 95.0 * charScale + 9.5 * charScale * static_cast<double>(longest);
  const double right = legend ? std::clamp(1.0 - legendPx / width, 0.55, 0.8) : 0.96;
  // The top margin holds the title and, below it, PLplot's exponent of the y labels
  // ("(x10^-3)" above the axis' top end), one over the other: 15 % of the panel, at
  // least 100 px.
  const double topMargin = std::max(0.15, 100.0 / std::max(1, height));
  const double span = top - bottom;
  plvpor(0.1, right, bottom + 0.12 * span, top - topMargin * span);
  plwind(x0, x1, y0, y1);

  // Bands first, under the grid and the curves.
  for (std::size_t i = 0; i < plot.bands.size(); ++i) {
    const Band& b = plot.bands[i];
    if (!std::isfinite(b.x0) || !std::isfinite(b.x1)) {
      continue;
    }
    const double a = std::clamp(std::min(b.x0, b.x1), x0, x1);
    const double c = std::clamp(std::max(b.x0, b.x1), x0, x1);
    if (c <= a) {
      continue;
    }
    const PLINT index = bandBase + static_cast<PLINT>(i);
    setPlColour(index, b.colour, std::clamp(b.alpha, 0.0, 1.0));
    plcol0(index);
    std::array<PLFLT, 4> bx{a, c, c, a};
    std::array<PLFLT, 4> by{y0, y0, y1, y1};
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

  plwidth(1.0);
  plcol0(kPlGrid);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(kPlBlack);
  plwidth(1.5);
  plbox("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  pllab(plText(plot.xLabel).c_str(), plText(plot.yLabel).c_str(), "");
  plschr(0.0, 1.05 * charScale);
  plmtex("t", 4.4, 0.5, 0.5, plText(plot.title).c_str());
  plschr(0.0, 0.85 * charScale);

  // Guides under the curves: dashed grey, horizontal lines and the labelled marks.
  setPlColour(markColour, {0.35, 0.35, 0.35});
  plcol0(markColour);
  plwidth(1.2 * charScale);
  pllsty(2);
  for (const double h : plot.horizontalLines) {
    if (!std::isfinite(h) || h < y0 || h > y1) {
      continue;
    }
    std::array<PLFLT, 2> hx{x0, x1};
    std::array<PLFLT, 2> hy{h, h};
    plline(2, hx.data(), hy.data());
  }
  for (const VerticalMark& m : plot.marks) {
    if (!std::isfinite(m.x) || m.x < x0 || m.x > x1) {
      continue;
    }
    pllsty(2);
    std::array<PLFLT, 2> mx{m.x, m.x};
    std::array<PLFLT, 2> my{y0, y1};
    plline(2, mx.data(), my.data());
    pllsty(1);
    plschr(0.0, 0.8 * charScale);
    // Just right of the line, near the top of the axes.
    plptex(m.x + 0.006 * (x1 - x0), y1 - 0.05 * (y1 - y0), 1.0, 0.0, 0.0, plText(m.label).c_str());
    plschr(0.0, 0.85 * charScale);
  }
  pllsty(1);
  plwidth(1.0);

  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const Series& s = plot.series[i];
    const PLINT index = seriesBase + static_cast<PLINT>(i);
    setPlColour(index, s.colour.value_or(kPalette[i % kPalette.size()]));
    plcol0(index);
    plwidth(2.0 * charScale);
    pllsty(s.style == LineStyle::Dashed ? 2 : 1);
    drawSeries(s);
  }
  pllsty(1);
  plwidth(1.0);

  if (legend) {
    std::vector<PLINT> opts;
    std::vector<std::string> texts;
    std::vector<PLINT> colours;
    std::vector<PLINT> patterns;
    std::vector<PLFLT> boxScales;
    std::vector<PLFLT> boxWidths;
    std::vector<PLINT> lineStyles;
    std::vector<PLFLT> lineWidths;
    std::vector<PLFLT> symbolScales;
    std::vector<PLINT> symbolNumbers;
    std::vector<PLINT> textColours;
    auto add = [&](PLINT opt, const std::string& text, PLINT colour, PLINT lineStyle) {
      opts.push_back(opt);
      texts.push_back(plText(text));
      colours.push_back(colour);
      patterns.push_back(0);
      boxScales.push_back(0.8);
      boxWidths.push_back(1.0);
      lineStyles.push_back(lineStyle);
      lineWidths.push_back(2.0 * charScale);
      symbolScales.push_back(0.6);
      symbolNumbers.push_back(2);
      textColours.push_back(kPlBlack);
    };
    for (std::size_t i = 0; i < plot.series.size(); ++i) {
      const Series& s = plot.series[i];
      const PLINT colour = seriesBase + static_cast<PLINT>(i);
      const PLINT opt = s.style == LineStyle::Markers ? PL_LEGEND_SYMBOL : PL_LEGEND_LINE;
      add(opt, s.name.empty() ? "series " + std::to_string(i + 1) : s.name, colour,
          s.style == LineStyle::Dashed ? 2 : 1);
    }
    for (std::size_t i = 0; i < plot.bands.size(); ++i) {
      if (!plot.bands[i].label.empty()) {
        add(PL_LEGEND_COLOR_BOX, plot.bands[i].label, bandBase + static_cast<PLINT>(i), 1);
      }
    }
    std::vector<const char*> textPtrs;
    std::vector<const char*> symbols(texts.size(), "●");
    for (const std::string& t : texts) {
      textPtrs.push_back(t.c_str());
    }
    PLFLT legendWidth = 0.0;
    PLFLT legendHeight = 0.0;
    plschr(0.0, 0.8 * charScale);
    pllegend(&legendWidth, &legendHeight, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             PL_POSITION_OUTSIDE | PL_POSITION_RIGHT, 0.02, 0.0, 0.06, kPlWhite, kPlBlack, 1, 0, 0,
             static_cast<PLINT>(opts.size()), opts.data(), 0.8, 0.75, 2.0, 0.0, textColours.data(),
             textPtrs.data(), colours.data(), patterns.data(), boxScales.data(), boxWidths.data(),
             colours.data(), lineStyles.data(), lineWidths.data(), colours.data(), symbolScales.data(),
             symbolNumbers.data(), symbols.data());
  }
}

}  // namespace

void plotLines(const LinePlot& plot, const std::filesystem::path& png) {
  checkSize(plot.width, plot.height, png);
  PlplotCanvas canvas(plot.width, plot.height, lineColours(plot), png);
  drawLinePanel(plot, 0.0, 1.0, plot.width, plot.height);
  canvas.finish(png);
}

void plotPanels(const std::vector<LinePlot>& panels, int width, int height,
                const std::filesystem::path& png) {
  checkSize(width, height, png);
  if (panels.empty()) {
    fail(png, "no panels to draw");
  }
  // Each panel on a page of its own, as plotLines draws it (PLplot sizes text and the
  // legend from the page, which a tall page would distort), then composed with Cairo.
  Surface surface = makeSurface(width, height, png);
  Context context(cairo_create(surface.get()));
  cairo_set_source_rgb(context.get(), 1.0, 1.0, 1.0);
  cairo_paint(context.get());
  const auto count = static_cast<int>(panels.size());
  for (int i = 0; i < count; ++i) {
    const int y0 = height * i / count;
    const int y1 = height * (i + 1) / count;
    checkSize(width, y1 - y0, png);
    PlplotCanvas canvas(width, y1 - y0, lineColours(panels[static_cast<std::size_t>(i)]), png);
    drawLinePanel(panels[static_cast<std::size_t>(i)], 0.0, 1.0, width, y1 - y0);
    canvas.end();
    cairo_set_source_surface(context.get(), canvas.surface(), 0.0, y0);
    cairo_paint(context.get());
  }
  writePng(surface.get(), png);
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

constexpr PLINT kRosePoints = kPlFirstFree;
constexpr PLINT kRoseEllipse = kPlFirstFree + 1;
constexpr PLINT kRoseColours = kPlFirstFree + 2;

/// Draws one rose on axes [-extent, extent]^2 into the square viewport that fits the
/// page fractions [left, right] x [bottom, top]; `legend`: the legend box in its top
/// right corner (a single rose), else the vector count goes into the title.
void drawRosePanel(const RosePlot& rose, double extent, double left, double right, double bottom, double top,
                   double charScale, bool legend) {
  plschr(0.0, 0.85 * charScale);
  plvpas(left, right, bottom, top, 1.0);
  plwind(-extent, extent, -extent, extent);
  plcol0(kPlGrid);
  plwidth(1.0);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(kPlBlack);
  plwidth(1.5);
  plbox("bcnsta", 0.0, 0, "bcnstav", 0.0, 0);
  pllab("F_x (N)", "F_y (N)", "");

  setPlColour(kRosePoints, kPalette[0], 0.6);
  plcol0(kRosePoints);
  std::vector<PLFLT> xs;
  std::vector<PLFLT> ys;
  for (const Vec2& v : rose.vectors) {
    if (std::isfinite(v.x) && std::isfinite(v.y)) {
      xs.push_back(v.x);
      ys.push_back(v.y);
    }
  }
  plschr(0.0, 0.4 * charScale);  // plstring glyphs follow the character height
  if (!xs.empty()) {
    plstring(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), "●");
  }
  plschr(0.0, 0.85 * charScale);
  if (xs.empty() && !rose.emptyNote.empty()) {
    plcol0(kPlBlack);
    plptex(0.0, 0.5 * extent, 1.0, 0.0, 0.5, plText(rose.emptyNote).c_str());
  }

  std::vector<PLINT> opts{PL_LEGEND_SYMBOL};
  std::string pointsText = "F_N n (" + std::to_string(xs.size()) + " vectors)";
  std::vector<const char*> texts{pointsText.c_str()};
  std::vector<PLINT> colours{kRosePoints};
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
    setPlColour(kRoseEllipse, kPalette[1]);
    plcol0(kRoseEllipse);
    plwidth(2.5 * charScale);
    plline(kSteps + 1, ex.data(), ey.data());
    plwidth(1.0);
    opts.push_back(PL_LEGEND_LINE);
    texts.push_back("95 % ellipse");
    colours.push_back(kRoseEllipse);
  }
  plcol0(kPlBlack);
  plschr(0.0, (legend ? 1.05 : 0.85) * charScale);
  const std::string title = legend || rose.vectors.empty()
                                ? rose.title
                                : rose.title + " (" + std::to_string(xs.size()) + " vectors)";
  plmtex("t", 1.5, 0.5, 0.5, plText(title).c_str());
  plschr(0.0, 0.85 * charScale);
  if (!legend) {
    return;
  }
  const auto n = static_cast<PLINT>(opts.size());
  std::vector<PLINT> textColours(opts.size(), kPlBlack);
  std::vector<PLINT> zeros(opts.size(), 0);
  std::vector<PLINT> ones(opts.size(), 1);
  std::vector<PLINT> symbolNumbers(opts.size(), 1);
  std::vector<PLFLT> unit(opts.size(), 1.0);
  std::vector<PLFLT> symbolScales(opts.size(), 0.6);
  std::vector<PLFLT> lineWidths(opts.size(), 2.5 * charScale);
  std::vector<const char*> symbols(opts.size(), "●");
  PLFLT legendWidth = 0.0;
  PLFLT legendHeight = 0.0;
  plschr(0.0, 0.8 * charScale);
  pllegend(&legendWidth, &legendHeight, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_INSIDE | PL_POSITION_RIGHT | PL_POSITION_TOP, 0.01, 0.01, 0.06, kPlWhite, kPlBlack, 1,
           0, 0, n, opts.data(), 0.8, 0.75, 2.0, 0.0, textColours.data(), texts.data(), colours.data(),
           zeros.data(), unit.data(), unit.data(), colours.data(), ones.data(), lineWidths.data(),
           colours.data(), symbolScales.data(), symbolNumbers.data(), symbols.data());
}

constexpr int kRoseGridTitlePx = 60;

}  // namespace

void drawRose(const RosePlot& rose, const std::filesystem::path& png) {
  checkSize(rose.size, rose.size, png);
  const double extent = rose.extent > 0.0 && std::isfinite(rose.extent) ? rose.extent : roseExtent(rose);
  PlplotCanvas canvas(rose.size, rose.size, kRoseColours, png);
  const double charScale = std::clamp(rose.size / 700.0, 1.0, 2.0);
  drawRosePanel(rose, extent, 0.15, 0.95, 0.12, 0.9, charScale, true);
  canvas.finish(png);
}

std::pair<int, int> roseGridSize(const RoseGrid& grid) {
  const int columns = std::max(1, grid.columns);
  const int count = std::max<int>(1, static_cast<int>(grid.panels.size()));
  const int rows = (count + columns - 1) / columns;
  return {columns * grid.panelSize, rows * grid.panelSize + kRoseGridTitlePx};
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
  PlplotCanvas canvas(width, height, kRoseColours, png);
  const double charScale = std::clamp(grid.panelSize / 600.0, 0.8, 2.0);
  const double cellW = 1.0 / columns;
  const double cellH = static_cast<double>(grid.panelSize) / height;
  for (std::size_t i = 0; i < grid.panels.size(); ++i) {
    const auto column = static_cast<int>(i) % columns;
    const auto row = static_cast<int>(i) / columns;
    const double left = cellW * column;
    const double top = 1.0 - static_cast<double>(kRoseGridTitlePx) / height - cellH * row;
    drawRosePanel(grid.panels[i], extent, left + 0.18 * cellW, left + 0.95 * cellW, top - 0.84 * cellH,
                  top - 0.09 * cellH, charScale, false);
  }
  // The figure's title over the whole page.
  plvpor(0.0, 1.0, 0.0, 1.0);
  plwind(0.0, 1.0, 0.0, 1.0);
  plcol0(kPlBlack);
  plschr(0.0, 1.1 * charScale);
  plmtex("t", -1.8, 0.5, 0.5, plText(grid.title).c_str());
  canvas.finish(png);
}

// ---------------------------------------------------------------------------------------
// Grain pictures (Cairo).

namespace {
constexpr double kMarginLeft = 90.0;
constexpr double kMarginRight = 180.0;
constexpr double kMarginRightNoBar = 40.0;
constexpr double kMarginTop = 50.0;
constexpr double kMarginBottom = 65.0;
constexpr double kMinPlotHeight = 260.0;
constexpr double kBarGap = 28.0;
constexpr double kBarWidth = 22.0;
}  // namespace

GrainFrame grainFrame(const GrainPicture& picture) {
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

  GrainFrame f;
  f.width = picture.width;
  const double marginRight = picture.colourBar ? kMarginRight : kMarginRightNoBar;
  const double areaWidth = std::max(1.0, picture.width - kMarginLeft - marginRight);
  double scale = areaWidth / (xHi - xLo);
  const double maxPlotHeight = 3.0 * picture.width;
  if ((yHi - yLo) * scale > maxPlotHeight) {
    scale = maxPlotHeight / (yHi - yLo);
  }
  const double plotHeight = (yHi - yLo) * scale;
  const double areaHeight = std::max(plotHeight, kMinPlotHeight);
  f.height = static_cast<int>(std::lround(kMarginTop + areaHeight + kMarginBottom));
  f.scale = scale;
  f.plotLeft = kMarginLeft + (areaWidth - (xHi - xLo) * scale) / 2.0;
  f.plotTop = kMarginTop + (areaHeight - plotHeight) / 2.0;
  f.plotRight = f.plotLeft + (xHi - xLo) * scale;
  f.plotBottom = f.plotTop + plotHeight;
  f.offsetX = f.plotLeft - scale * xLo;
  f.offsetY = f.plotTop + scale * yHi;
  f.barLeft = picture.width - marginRight + kBarGap;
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
    const Vec2 p = f.toPixel(corner);
    if (first) {
      cairo_move_to(cr, p.x, p.y);
      first = false;
    } else {
      cairo_line_to(cr, p.x, p.y);
    }
  }
  cairo_close_path(cr);
}

void drawMetreAxes(cairo_t* cr, const GrainFrame& f) {
  constexpr double kTick = 6.0;
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, f.plotLeft, f.plotTop, f.plotRight - f.plotLeft, f.plotBottom - f.plotTop);
  cairo_stroke(cr);
  cairo_set_font_size(cr, 14.0);
  const double xLo = (f.plotLeft - f.offsetX) / f.scale;
  const double xHi = (f.plotRight - f.offsetX) / f.scale;
  const double yLo = (f.offsetY - f.plotBottom) / f.scale;
  const double yHi = (f.offsetY - f.plotTop) / f.scale;
  const int xTarget = std::max(2, static_cast<int>((f.plotRight - f.plotLeft) / 110.0));
  const int yTarget = std::max(2, static_cast<int>((f.plotBottom - f.plotTop) / 70.0));
  const std::vector<double> xs = ticks(xLo, xHi, xTarget);
  const std::vector<double> ys = ticks(yLo, yHi, yTarget);
  const double xStep = xs.size() > 1 ? xs[1] - xs[0] : std::max(xHi - xLo, 1e-12);
  const double yStep = ys.size() > 1 ? ys[1] - ys[0] : std::max(yHi - yLo, 1e-12);
  for (const double x : xs) {
    const double px = f.offsetX + f.scale * x;
    cairo_move_to(cr, px, f.plotBottom);
    cairo_line_to(cr, px, f.plotBottom + kTick);
    cairo_stroke(cr);
    drawText(cr, tickLabel(x, xStep), px, f.plotBottom + kTick + 16.0, Anchor::Centre);
  }
  double widest = 0.0;
  for (const double y : ys) {
    const double py = f.offsetY - f.scale * y;
    cairo_move_to(cr, f.plotLeft, py);
    cairo_line_to(cr, f.plotLeft - kTick, py);
    cairo_stroke(cr);
    const std::string label = tickLabel(y, yStep);
    widest = std::max(widest, textWidth(cr, label));
    drawText(cr, label, f.plotLeft - kTick - 4.0, py, Anchor::Right, true);
  }
  cairo_set_font_size(cr, 15.0);
  drawText(cr, "x (m)", (f.plotLeft + f.plotRight) / 2.0, f.plotBottom + kTick + 40.0, Anchor::Centre);
  cairo_save(cr);
  cairo_translate(cr, std::max(16.0, f.plotLeft - kTick - 12.0 - widest), (f.plotTop + f.plotBottom) / 2.0);
  cairo_rotate(cr, -std::numbers::pi / 2.0);
  drawText(cr, "y (m)", 0.0, 0.0, Anchor::Centre);
  cairo_restore(cr);
}

void drawColourBar(cairo_t* cr, const GrainFrame& f, const GrainPicture& picture) {
  constexpr int kSteps = 256;
  const double height = f.barBottom - f.barTop;
  const double range = picture.valueMax - picture.valueMin;
  for (int i = 0; i < kSteps; ++i) {
    const double value = picture.valueMin + range * (i + 0.5) / kSteps;
    setColour(cr, colourOf(picture.colourMap, value, picture.valueMin, picture.valueMax, picture.centre));
    const double y0 = f.barBottom - height * (i + 1) / kSteps;
    cairo_rectangle(cr, f.barLeft, std::floor(y0), f.barRight - f.barLeft, height / kSteps + 1.0);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, f.barLeft, f.barTop, f.barRight - f.barLeft, height);
  cairo_stroke(cr);
  cairo_set_font_size(cr, 13.0);
  const std::vector<double> vs =
      ticks(picture.valueMin, picture.valueMax, std::max(2, static_cast<int>(height / 55.0)));
  const double step = vs.size() > 1 ? vs[1] - vs[0] : range;
  double widest = 0.0;
  for (const double v : vs) {
    const double py = f.barBottom - height * (v - picture.valueMin) / range;
    cairo_move_to(cr, f.barRight, py);
    cairo_line_to(cr, f.barRight + 5.0, py);
    cairo_stroke(cr);
    const std::string label = tickLabel(v, step);
    widest = std::max(widest, textWidth(cr, label));
    drawText(cr, label, f.barRight + 8.0, py, Anchor::Left, true);
  }
  cairo_set_font_size(cr, 15.0);
  cairo_save(cr);
  cairo_translate(cr, f.barRight + 8.0 + widest + 22.0, (f.barTop + f.barBottom) / 2.0);
  cairo_rotate(cr, -std::numbers::pi / 2.0);
  drawText(cr, picture.colourBarLabel, 0.0, 0.0, Anchor::Centre);
  cairo_restore(cr);
}

}  // namespace

void drawGrains(const GrainPicture& picture, const std::filesystem::path& png) {
  if (picture.values.size() != picture.polygons.size()) {
    fail(png, std::to_string(picture.values.size()) + " values for " +
                  std::to_string(picture.polygons.size()) + " polygons");
  }
  if (!(picture.valueMax > picture.valueMin) || !std::isfinite(picture.valueMin) ||
      !std::isfinite(picture.valueMax)) {
    fail(png, "the colour range [valueMin, valueMax] is empty or not finite");
  }
  const GrainFrame f = grainFrame(picture);
  checkSize(f.width, f.height, png);
  Surface surface = makeSurface(f.width, f.height, png);
  Context context(cairo_create(surface.get()));
  cairo_t* cr = context.get();
  cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
  cairo_paint(cr);
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);

  cairo_save(cr);
  cairo_rectangle(cr, f.plotLeft, f.plotTop, f.plotRight - f.plotLeft, f.plotBottom - f.plotTop);
  cairo_clip(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  constexpr double outline = 0.5;  // px: thin, yet visible between touching grains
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
    cairo_set_line_width(cr, 0.8);
    cairo_stroke(cr);
  }
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  for (const Segment& s : picture.segments) {
    if (!(s.widthPx > 0.0) || !std::isfinite(s.a.x) || !std::isfinite(s.a.y) || !std::isfinite(s.b.x) ||
        !std::isfinite(s.b.y)) {
      continue;
    }
    const Vec2 a = f.toPixel(s.a);
    const Vec2 b = f.toPixel(s.b);
    cairo_set_line_width(cr, s.widthPx);
    cairo_move_to(cr, a.x, a.y);
    cairo_line_to(cr, b.x, b.y);
    cairo_stroke(cr);
  }
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
  for (const Outline& o : picture.outlines) {
    if (o.corners.size() < 2 || !(o.widthPx > 0.0)) {
      continue;
    }
    polygonPath(cr, f, o.corners);
    setColour(cr, o.colour);
    cairo_set_line_width(cr, o.widthPx);
    const std::array<double, 2> dashes{8.0, 5.0};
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
    const Vec2 corner = f.toPixel({left, topY});
    cairo_set_font_size(cr, 16.0);
    cairo_text_extents_t extents;
    cairo_text_extents(cr, o.label.c_str(), &extents);
    const double pad = 3.0;
    const double x = corner.x + o.widthPx + pad;
    const double y = corner.y + o.widthPx + pad;
    cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.85);
    cairo_rectangle(cr, x - 1.0, y - 1.0, extents.x_advance + 2.0 * pad, extents.height + 2.0 * pad);
    cairo_fill(cr);
    setColour(cr, o.colour);
    drawText(cr, o.label, x + pad - 1.0, y + pad - 1.0 - extents.y_bearing, Anchor::Left);
  }
  cairo_restore(cr);

  drawMetreAxes(cr, f);
  if (picture.colourBar) {
    drawColourBar(cr, f, picture);
  }
  if (!picture.title.empty()) {
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    cairo_set_font_size(cr, 18.0);
    drawText(cr, picture.title, (f.plotLeft + f.plotRight) / 2.0, kMarginTop - 18.0, Anchor::Centre);
  }
  writePng(surface.get(), png);
}

}  // namespace polydem
