// Figures: each kind is written into a temporary folder and read back — the PNG with Cairo
// (valid, of the size of its layout at kPngDpi, not blank, colour bar shows different
// colours, a grain at valueMax carries the colour map's top colour at its centre pixel),
// the PDF and SVG beside it (a PDF header, an SVG that parses as XML with the size in pt).
// With POLYDEM_FIGURE_EXAMPLES=DIR set, the figures are kept in DIR for a human to look at.
#include "figures/figures.hpp"
#include "version/version.hpp"

#include <cairo.h>
#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>
#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <numbers>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace polydem {
namespace {

namespace fs = std::filesystem;

class FiguresTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* keep = std::getenv("POLYDEM_FIGURE_EXAMPLES");
    if (keep != nullptr && *keep != '\0') {
      dir_ = keep;
      keep_ = true;
    } else {
      dir_ = fs::temp_directory_path() / ("polydem_figures_" + std::to_string(::getpid()) + "_" +
                                          ::testing::UnitTest::GetInstance()->current_test_info()->name());
    }
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!keep_) {
      std::error_code ignored;
      fs::remove_all(dir_, ignored);
    }
  }
  fs::path dir_;
  bool keep_ = false;
};

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;

struct Pixel {
  int r = 0;
  int g = 0;
  int b = 0;
};

/// A PNG read back with Cairo, converted to RGB24 for plain pixel access.
class Image {
 public:
  explicit Image(const fs::path& png) : surface_(cairo_image_surface_create_from_png(png.string().c_str())) {}
  [[nodiscard]] bool ok() const { return cairo_surface_status(surface_.get()) == CAIRO_STATUS_SUCCESS; }
  [[nodiscard]] int width() const { return cairo_image_surface_get_width(surface_.get()); }
  [[nodiscard]] int height() const { return cairo_image_surface_get_height(surface_.get()); }
  [[nodiscard]] Pixel at(int x, int y) const {
    cairo_surface_flush(surface_.get());
    const unsigned char* data = cairo_image_surface_get_data(surface_.get());
    const int stride = cairo_image_surface_get_stride(surface_.get());
    std::uint32_t word = 0;
    std::memcpy(&word, data + static_cast<std::ptrdiff_t>(y) * stride + 4 * x, sizeof word);
    return {static_cast<int>((word >> 16) & 0xffu), static_cast<int>((word >> 8) & 0xffu),
            static_cast<int>(word & 0xffu)};
  }
  /// Variance of the grey level over all pixels.
  [[nodiscard]] double variance() const {
    double sum = 0.0;
    double sumSquares = 0.0;
    const double n = static_cast<double>(width()) * height();
    for (int y = 0; y < height(); ++y) {
      for (int x = 0; x < width(); ++x) {
        const Pixel p = at(x, y);
        const double grey = (p.r + p.g + p.b) / 3.0;
        sum += grey;
        sumSquares += grey * grey;
      }
    }
    const double mean = sum / n;
    return sumSquares / n - mean * mean;
  }

 private:
  Surface surface_;
};

void expectColour(Pixel p, Rgb expected, int tolerance = 3) {
  EXPECT_NEAR(p.r, std::round(expected.r * 255.0), tolerance);
  EXPECT_NEAR(p.g, std::round(expected.g * 255.0), tolerance);
  EXPECT_NEAR(p.b, std::round(expected.b * 255.0), tolerance);
}

bool differs(Pixel a, Pixel b) {
  return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b) > 30;
}

/// Only figures in the folder: the temporary files were renamed, not left behind; and
/// `png` has its PDF and SVG beside it.
void expectOnlyFile(const fs::path& dir, const fs::path& png) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    const fs::path p = entry.path();
    if (p.extension() != ".png" && p.extension() != ".pdf" && p.extension() != ".svg") {
      ADD_FAILURE() << "left behind: " << p;
    }
  }
  EXPECT_TRUE(fs::is_regular_file(png));
  EXPECT_TRUE(fs::is_regular_file(pdfBeside(png)));
  EXPECT_TRUE(fs::is_regular_file(svgBeside(png)));
}

std::string readText(const fs::path& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  std::string out;
  if (file == nullptr) return out;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0) out.append(buffer, n);
  std::fclose(file);
  return out;
}

/// The SVG beside `png` parsed as XML (Boost's parser throws on a document that is not
/// well-formed): its root is <svg>, and its width and height in pt are returned.
struct SvgSize {
  bool ok = false;
  double widthPt = 0.0;
  double heightPt = 0.0;
  std::string description;
};

SvgSize readSvg(const fs::path& png) {
  SvgSize size;
  std::istringstream in(readText(svgBeside(png)));
  boost::property_tree::ptree tree;
  try {
    boost::property_tree::read_xml(in, tree);
  } catch (const std::exception& e) {
    ADD_FAILURE() << svgBeside(png) << " is not XML: " << e.what();
    return size;
  }
  const auto root = tree.get_child_optional("svg");
  if (!root) {
    ADD_FAILURE() << svgBeside(png) << " has no <svg> root";
    return size;
  }
  auto points = [&](const char* name) {
    const std::string value = root->get<std::string>(std::string("<xmlattr>.") + name, "");
    EXPECT_TRUE(value.ends_with("pt")) << name << "=" << value;
    return value.ends_with("pt") ? std::stod(value.substr(0, value.size() - 2)) : 0.0;
  };
  size.widthPt = points("width");
  size.heightPt = points("height");
  size.description = root->get<std::string>("desc", "");
  size.ok = true;
  return size;
}

std::vector<double> pdfTextSizes(const fs::path& png);

/// The PNG, the PDF and the SVG of a figure of widthPt x heightPt: the PNG at kPngDpi,
/// the PDF a PDF, the SVG XML of that size in points.
void expectThreeFormats(const fs::path& png, double widthPt, double heightPt) {
  const Image image(png);
  ASSERT_TRUE(image.ok()) << png;
  EXPECT_EQ(image.width(), pngPixels(widthPt)) << png;
  EXPECT_EQ(image.height(), pngPixels(heightPt)) << png;
  EXPECT_TRUE(readText(pdfBeside(png)).starts_with("%PDF-")) << pdfBeside(png);
  const SvgSize svg = readSvg(png);
  ASSERT_TRUE(svg.ok);
  EXPECT_NEAR(svg.widthPt, widthPt, 0.01) << png;
  EXPECT_NEAR(svg.heightPt, heightPt, 0.01) << png;
}

std::vector<Vec2> square(Vec2 centre, double half) {
  return {{centre.x - half, centre.y - half},
          {centre.x + half, centre.y - half},
          {centre.x + half, centre.y + half},
          {centre.x - half, centre.y + half}};
}

std::vector<Vec2> regularPolygon(Vec2 centre, double radius, int corners, double phase) {
  std::vector<Vec2> out;
  for (int i = 0; i < corners; ++i) {
    const double a = phase + 2.0 * std::numbers::pi * i / corners;
    out.push_back({centre.x + radius * std::cos(a), centre.y + radius * std::sin(a)});
  }
  return out;
}

/// A force curve with three phases, as the pullout produces (concave, convex, linear).
LinePlot forceCurvePlot() {
  LinePlot plot;
  plot.title = "Pullout force against plate displacement";
  plot.xLabel = "dh (m)";
  plot.yLabel = "F_y (N)";
  Series force{"F_y", {}, {}, LineStyle::Line, std::nullopt};
  Series fit{"linear fit, phase 3", {}, {}, LineStyle::Dashed, std::nullopt};
  Series samples{"F_x", {}, {}, LineStyle::Markers, std::nullopt};
  for (int i = 0; i <= 200; ++i) {
    const double dh = 0.25 * i / 200.0;
    const double f = 4000.0 * (1.0 - std::exp(-dh / 0.01)) + 30000.0 * dh * dh + 2500.0 * dh;
    force.x.push_back(dh);
    force.y.push_back(f + 150.0 * std::sin(i * 1.7));
    if (dh >= 0.08) {
      fit.x.push_back(dh);
      fit.y.push_back(4392.0 + 12400.0 * (dh - 0.08));
    }
    if (i % 10 == 0) {
      samples.x.push_back(dh);
      samples.y.push_back(300.0 * std::sin(i * 0.3));
    }
  }
  plot.series = {force, fit, samples};
  plot.bands = {{0.0, 0.012, {0.3, 0.5, 0.9}, 0.18, "phase 1"},
                {0.012, 0.08, {0.9, 0.6, 0.2}, 0.18, "phase 2"},
                {0.08, 0.25, {0.3, 0.75, 0.3}, 0.18, "phase 3"}};
  return plot;
}

TEST_F(FiguresTest, LinePlotIsAValidPngOfTheRequestedSize) {
  const fs::path png = dir_ / "force_displacement.png";
  plotLines(forceCurvePlot(), png);
  expectOnlyFile(dir_, png);
  const Image image(png);
  ASSERT_TRUE(image.ok());
  // One journal column at 300 dpi: 241 pt = 85 mm = 1004 px; the legend's rows below.
  const auto [width, height] = linePlotSize(forceCurvePlot());
  EXPECT_EQ(width, kSingleColumnPt);
  EXPECT_GT(height, forceCurvePlot().heightPt);
  EXPECT_EQ(image.width(), 1004);
  EXPECT_EQ(image.height(), pngPixels(height));
  expectThreeFormats(png, width, height);
  EXPECT_GT(image.variance(), 0.0);
  // The corner is background, the curve is coloured somewhere in the middle band.
  const Pixel corner = image.at(2, 2);
  EXPECT_GE(corner.r + corner.g + corner.b, 3 * 250);
}

TEST_F(FiguresTest, LinePlotWithOneSeriesAndOtherSizeAndEmptyData) {
  LinePlot plot;
  plot.title = "alpha";
  plot.xLabel = "dh (m)";
  plot.yLabel = "alpha (deg) #1";
  plot.series = {{"alpha",
                  {0.0, 0.1, 0.2, std::nan(""), 0.3},
                  {10.0, 20.0, 25.0, 1.0, 27.0},
                  LineStyle::Line,
                  Rgb{0.0, 0.0, 0.0}}};
  plot.widthPt = 320;
  plot.heightPt = 200;
  const fs::path png = dir_ / "alpha.png";
  plotLines(plot, png);
  const Image image(png);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(image.width(), pngPixels(320));  // one series: no legend
  EXPECT_EQ(image.height(), pngPixels(200));
  expectThreeFormats(png, 320, 200);
  EXPECT_GT(image.variance(), 0.0);

  LinePlot empty;
  empty.xLabel = "dh (m)";
  empty.yLabel = "Z (-)";
  const fs::path emptyPng = dir_ / "empty.png";
  plotLines(empty, emptyPng);
  EXPECT_TRUE(Image(emptyPng).ok());
}

TEST_F(FiguresTest, GrainAtValueMaxHasTheTopColourAtItsCentre) {
  GrainPicture picture;
  picture.polygons = {square({0.5, 0.5}, 0.3), square({0.1, 0.1}, 0.05)};
  picture.values = {0.8, std::nan("")};
  picture.valueMin = 0.2;
  picture.valueMax = 0.8;
  picture.colourBarLabel = "porosity n (-)";
  picture.title = "Local porosity";
  picture.solidPolygons = {{{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.02}, {0.0, 0.02}}};
  picture.widthPt = 360;
  const fs::path png = dir_ / "porosity_square.png";
  drawGrains(picture, png);
  expectOnlyFile(dir_, png);

  const GrainFrame frame = grainFrame(picture);
  const Image image(png);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(image.width(), pngPixels(360));
  EXPECT_EQ(image.height(), pngPixels(frame.height));
  expectThreeFormats(png, frame.width, frame.height);
  EXPECT_GT(image.variance(), 0.0);

  const Vec2 centre = frame.toPngPixel({0.5, 0.5});
  const Rgb top = colourOf(ColourMap::Sequential, 1.0, 0.0, 1.0, 0.0);
  expectColour(image.at(static_cast<int>(centre.x), static_cast<int>(centre.y)), top);
  // NaN grain in grey (equal channels).
  const Vec2 grey = frame.toPngPixel({0.1, 0.1});
  const Pixel g = image.at(static_cast<int>(grey.x), static_cast<int>(grey.y));
  EXPECT_EQ(g.r, g.g);
  EXPECT_EQ(g.g, g.b);
  EXPECT_LT(g.r, 240);

  // The colour bar runs from the bottom colour to the top colour.
  const double px = kPngDpi / 72.0;
  const int barX = static_cast<int>(px * (frame.barLeft + frame.barRight) / 2.0);
  const Pixel barTop = image.at(barX, static_cast<int>(px * frame.barTop + 3.0));
  const Pixel barMiddle = image.at(barX, static_cast<int>(px * (frame.barTop + frame.barBottom) / 2.0));
  const Pixel barBottom = image.at(barX, static_cast<int>(px * frame.barBottom - 3.0));
  EXPECT_TRUE(differs(barTop, barBottom));
  EXPECT_TRUE(differs(barTop, barMiddle));
  EXPECT_TRUE(differs(barMiddle, barBottom));
  expectColour(barTop, top, 6);
  expectColour(barBottom, colourOf(ColourMap::Sequential, 0.0, 0.0, 1.0, 0.0), 6);
}

// The paper's key of v_y: green for grains moving with the plate (v_y = v_plate, the
// map's centre), yellow for faster, blue for slower or downward.
TEST_F(FiguresTest, CoMovingMapIsGreenWithThePlateYellowFasterBlueSlower) {
  const Rgb with = colourOf(ColourMap::CoMoving, 1.0, -1.0, 2.0, 1.0);
  EXPECT_GT(with.g, with.r);
  EXPECT_GT(with.g, with.b);
  const Rgb faster = colourOf(ColourMap::CoMoving, 2.0, -1.0, 2.0, 1.0);
  EXPECT_GT(faster.r, 0.8);
  EXPECT_GT(faster.g, 0.7);
  EXPECT_LT(faster.b, 0.3);
  for (const double slower : {0.0, -1.0}) {  // at rest, and moving down as fast as the plate up
    const Rgb c = colourOf(ColourMap::CoMoving, slower, -1.0, 2.0, 1.0);
    EXPECT_GT(c.b, c.r) << slower;
  }
  const Rgb down = colourOf(ColourMap::CoMoving, -1.0, -1.0, 2.0, 1.0);
  EXPECT_GT(down.b, down.g);
}

TEST_F(FiguresTest, DivergingMapIsWhiteAtItsCentreAndRedAtTheTop) {
  const Rgb white = colourOf(ColourMap::Diverging, 0.1, -1.0, 2.0, 0.1);
  EXPECT_DOUBLE_EQ(white.r, 1.0);
  EXPECT_DOUBLE_EQ(white.g, 1.0);
  EXPECT_DOUBLE_EQ(white.b, 1.0);
  const Rgb top = colourOf(ColourMap::Diverging, 5.0, -1.0, 2.0, 0.1);  // clamped
  const Rgb bottom = colourOf(ColourMap::Diverging, -1.0, -1.0, 2.0, 0.1);
  EXPECT_GT(top.r, top.b);
  EXPECT_GT(bottom.b, bottom.r);

  GrainPicture picture;
  picture.polygons = {square({0.0, 0.0}, 1.0), square({1.5, 0.0}, 0.4)};
  picture.values = {2.0, 0.1};
  picture.colourMap = ColourMap::Diverging;
  picture.valueMin = -1.0;
  picture.valueMax = 2.0;
  picture.centre = 0.1;
  picture.colourBarLabel = "v_{y} / v_{plate} (−)";
  const fs::path png = dir_ / "velocity_square.png";
  drawGrains(picture, png);
  const GrainFrame frame = grainFrame(picture);
  const Image image(png);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(frame.width, kDoubleColumnPt);  // the default: two journal columns
  EXPECT_EQ(image.width(), pngPixels(kDoubleColumnPt));
  EXPECT_EQ(image.height(), pngPixels(frame.height));
  const Vec2 c = frame.toPngPixel({0.0, 0.0});
  expectColour(image.at(static_cast<int>(c.x), static_cast<int>(c.y)), top);
  const Vec2 w = frame.toPngPixel({1.5, 0.0});
  expectColour(image.at(static_cast<int>(w.x), static_cast<int>(w.y)), white);
}

/// A bed of irregular grains with a plate, walls and force chains: for looking at.
GrainPicture bedPicture(ColourMap map) {
  GrainPicture picture;
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double width = 1.0;
  const double height = 0.6;
  const double r = 0.018;
  for (double y = 0.03 + r; y < height - r; y += 1.8 * r) {
    for (double x = 0.03 + r; x < width - 0.03 - r; x += 1.9 * r) {
      const Vec2 centre{x + 0.2 * r * unit(random), y + 0.2 * r * unit(random)};
      if (std::abs(centre.x - 0.5) < 0.12 && std::abs(centre.y - 0.2) < 0.02) {
        continue;  // the plate
      }
      picture.polygons.push_back(regularPolygon(centre, r * (0.85 + 0.1 * unit(random)),
                                                5 + static_cast<int>(3.0 * unit(random)),
                                                6.0 * unit(random)));
      if (map == ColourMap::Sequential) {
        picture.values.push_back(unit(random) < 0.03 ? std::nan("")
                                                     : 0.15 + 0.2 * centre.y + 0.1 * unit(random));
      } else {
        const double inCone =
            std::abs(centre.x - 0.5) < 0.12 + 0.4 * (centre.y - 0.2) && centre.y > 0.2 ? 1.0 : 0.0;
        picture.values.push_back(inCone * (0.9 + 0.1 * unit(random)) +
                                 (1.0 - inCone) * 0.1 * (unit(random) - 0.5));
      }
      if (unit(random) < 0.35 && centre.y > 0.21) {
        const Vec2 below{centre.x + 0.02 * (unit(random) - 0.5), centre.y - 1.8 * r};
        picture.segments.push_back({centre, below, 0.15 + 1.65 * unit(random)});
      }
    }
  }
  picture.solidPolygons = {{{0.38, 0.19}, {0.62, 0.19}, {0.62, 0.21}, {0.38, 0.21}},
                           {{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.03}, {0.0, 0.03}},
                           {{0.0, 0.0}, {0.03, 0.0}, {0.03, height}, {0.0, height}},
                           {{0.97, 0.0}, {1.0, 0.0}, {1.0, height}, {0.97, height}}};
  if (map == ColourMap::Sequential) {
    picture.valueMin = 0.1;
    picture.valueMax = 0.4;
    picture.colourBarLabel = "porosity n (−)";
    picture.title = "Local porosity at Δh = 30 mm (step III)";
  } else {
    picture.colourMap = ColourMap::Diverging;
    picture.valueMin = -0.2;
    picture.valueMax = 1.2;
    picture.centre = 0.0;
    picture.colourBarLabel = "v_{y} / v_{plate} (−)";
    picture.title = "Vertical velocity at Δh = 30 mm (step III)";
    picture.segmentKey = SegmentKey{"force chains, F_{N}:", {{0.56, "25 N"}, {0.98, "50 N"}, {1.8, "100 N"}}};
  }
  return picture;
}

TEST_F(FiguresTest, BedPicturesWithForceChains) {
  for (const ColourMap map : {ColourMap::Sequential, ColourMap::Diverging}) {
    const GrainPicture picture = bedPicture(map);
    const fs::path png = dir_ / (map == ColourMap::Sequential ? "bed_porosity.png" : "bed_velocity.png");
    drawGrains(picture, png);
    const Image image(png);
    ASSERT_TRUE(image.ok());
    const GrainFrame frame = grainFrame(picture);
    expectThreeFormats(png, frame.width, frame.height);
    // The key to the chains' widths takes a row of its own below the x axis.
    GrainPicture withoutKey = picture;
    withoutKey.segmentKey.reset();
    EXPECT_GT(frame.height, grainFrame(withoutKey).height + (picture.segmentKey ? 10.0 : -1.0));
    EXPECT_GT(image.variance(), 0.0);
  }
}

TEST_F(FiguresTest, GrainPanelsShareOneScaleOneColourBarAndOneKey) {
  // The steps side by side: one length scale over the bounding box of all panels (the
  // second panel's scene is larger), one y axis, the first panel's colour bar and key.
  GrainPanels figure;
  figure.title = "v_{y} at the steps";
  for (int i = 0; i < 3; ++i) {
    GrainPicture p = bedPicture(ColourMap::Diverging);
    p.title = "step " + std::to_string(i + 1);
    if (i == 1) p.solidPolygons.push_back(square({0.5, 0.8}, 0.05));
    figure.panels.push_back(p);
  }
  const std::vector<GrainFrame> frames = grainPanelFrames(figure);
  ASSERT_EQ(frames.size(), 3U);
  for (const GrainFrame& f : frames) {
    EXPECT_DOUBLE_EQ(f.scale, frames[0].scale);
    EXPECT_DOUBLE_EQ(f.plotTop, frames[0].plotTop);
    EXPECT_DOUBLE_EQ(f.plotBottom - f.plotTop, frames[0].plotBottom - frames[0].plotTop);
    EXPECT_EQ(f.width, kDoubleColumnPt);
  }
  EXPECT_GT(frames[1].plotLeft, frames[0].plotRight);
  EXPECT_LT(frames[2].plotRight, frames[0].barLeft);
  // The same world point in each panel is one panel pitch apart.
  const double pitch = frames[1].plotLeft - frames[0].plotLeft;
  EXPECT_NEAR(frames[2].toPoint({0.5, 0.3}).x - frames[1].toPoint({0.5, 0.3}).x, pitch, 1e-9);
  const fs::path png = dir_ / "fields_steps.png";
  drawGrainPanels(figure, png);
  expectOnlyFile(dir_, png);
  expectThreeFormats(png, frames[0].width, frames[0].height);
  const Image image(png);
  ASSERT_TRUE(image.ok());
  EXPECT_GT(image.variance(), 0.0);
  for (const double size : pdfTextSizes(png)) EXPECT_GE(size, kMinTextPt - 1e-9);
  EXPECT_THROW(drawGrainPanels(GrainPanels{}, dir_ / "none.png"), FigureError);
}

TEST_F(FiguresTest, GrainPanelsInRowsOfTwo) {
  // Two runs' steps II and V: two rows of two panels, row by row, on one scale; the second
  // row lies wholly below the first, its panels under theirs, and the figure is taller
  // than one row by a whole row.
  GrainPanels figure;
  figure.columns = 2;
  for (int i = 0; i < 4; ++i) {
    GrainPicture p = bedPicture(ColourMap::CoMoving);
    p.title = "run " + std::to_string(i / 2) + ", step " + (i % 2 == 0 ? "II" : "V");
    figure.panels.push_back(p);
  }
  const std::vector<GrainFrame> frames = grainPanelFrames(figure);
  ASSERT_EQ(frames.size(), 4U);
  GrainPanels oneRow = figure;
  oneRow.panels.resize(2);
  const std::vector<GrainFrame> single = grainPanelFrames(oneRow);
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(frames[i].scale, single[0].scale);
    EXPECT_DOUBLE_EQ(frames[i].plotLeft, single[i % 2].plotLeft) << i;
  }
  EXPECT_DOUBLE_EQ(frames[1].plotTop, frames[0].plotTop);
  EXPECT_GT(frames[2].plotTop, frames[0].plotBottom);
  EXPECT_DOUBLE_EQ(frames[3].plotTop, frames[2].plotTop);
  const double rowPitch = frames[2].plotTop - frames[0].plotTop;
  EXPECT_NEAR(frames[0].height - single[0].height, rowPitch, 1.0);
  const fs::path png = dir_ / "rows.png";
  drawGrainPanels(figure, png);
  expectThreeFormats(png, frames[0].width, frames[0].height);
  const Image image(png);
  ASSERT_TRUE(image.ok());
  EXPECT_GT(image.variance(), 0.0);
}

TEST_F(FiguresTest, RoseWithEllipse) {
  RosePlot rose;
  rose.title = "Contact normal forces, box c";
  std::mt19937 random(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 600; ++i) {
    const double angle = std::numbers::pi / 2.0 + 0.5 * normal(random);
    const double magnitude = std::abs(40.0 + 25.0 * normal(random));
    const double sign = i % 2 == 0 ? 1.0 : -1.0;
    rose.vectors.push_back({sign * magnitude * std::cos(angle), sign * magnitude * std::sin(angle)});
  }
  rose.ellipse = Ellipse{{0.0, 0.0}, 90.0, 35.0, 80.0};
  const fs::path png = dir_ / "rose_box_c.png";
  drawRose(rose, png);
  expectOnlyFile(dir_, png);
  const Image image(png);
  ASSERT_TRUE(image.ok());
  expectThreeFormats(png, kSingleColumnPt, kSingleColumnPt);
  EXPECT_GT(image.variance(), 0.0);

  RosePlot empty;
  empty.sizePt = 180;
  const fs::path emptyPng = dir_ / "rose_empty.png";
  drawRose(empty, emptyPng);
  const Image emptyImage(emptyPng);
  ASSERT_TRUE(emptyImage.ok());
  EXPECT_EQ(emptyImage.width(), pngPixels(180));
}

TEST(RoseScale, CommonExtentIsTheLargestComponentOfAllRosesPlusTenPercent) {
  RosePlot a;
  a.vectors = {{3.0, -4.0}, {-3.0, 4.0}};
  RosePlot b;
  b.vectors = {{-12.0, 1.0}, {12.0, -1.0}, {std::nan(""), 100.0}};  // the NaN one is left out
  RosePlot c;                                                       // empty: no say
  EXPECT_DOUBLE_EQ(roseDataExtent(a), 4.0);
  EXPECT_DOUBLE_EQ(roseDataExtent(b), 12.0);
  EXPECT_DOUBLE_EQ(roseDataExtent(c), 0.0);
  EXPECT_DOUBLE_EQ(commonRoseExtent({a, b, c}), 1.1 * 12.0);
  EXPECT_DOUBLE_EQ(commonRoseExtent({c, a}), 1.1 * 4.0);
  EXPECT_DOUBLE_EQ(roseExtent(a), 1.1 * 4.0);
  EXPECT_DOUBLE_EQ(commonRoseExtent({c}), 1.0);
  EXPECT_DOUBLE_EQ(commonRoseExtent({}), 1.0);
  // An ellipse reaching further than its points sets the extent: centre 1 + semi-axis 20.
  a.ellipse = Ellipse{{1.0, 0.0}, 20.0, 2.0, 0.0};
  EXPECT_DOUBLE_EQ(commonRoseExtent({a, b}), 1.1 * 21.0);
}

TEST_F(FiguresTest, RoseGridHasOnePanelPerRoseAtTheGridSize) {
  RoseGrid grid;
  grid.title = "Normal forces in box 1; all roses on one scale";
  grid.panelSizePt = 150;
  for (int i = 0; i < 6; ++i) {
    RosePlot rose;
    rose.title = "step " + std::to_string(i);
    if (i < 4) {
      rose.vectors = {{10.0 * i, 5.0}, {-10.0 * i, -5.0}, {2.0, 8.0 * i}, {-2.0, -8.0 * i}};
      rose.ellipse = Ellipse{{0.0, 0.0}, 10.0 * i + 1.0, 5.0, 30.0};
    } else {
      rose.emptyNote = "not reached";
    }
    grid.panels.push_back(rose);
  }
  const auto [width, height] = roseGridSize(grid);
  EXPECT_EQ(width, 450);
  EXPECT_GT(height, 300);
  const fs::path png = dir_ / "rose_box_1.png";
  drawRoseGrid(grid, png);
  expectOnlyFile(dir_, png);
  const Image image(png);
  ASSERT_TRUE(image.ok());
  expectThreeFormats(png, width, height);
  EXPECT_EQ(roseGridSize(RoseGrid{}).first, 3 * (kDoubleColumnPt / 3));  // two columns by default
  EXPECT_GT(image.variance(), 0.0);
  EXPECT_THROW(drawRoseGrid(RoseGrid{}, dir_ / "none.png"), FigureError);
}

TEST_F(FiguresTest, StackedPanelsWithMarksGuidesAndAFixedRange) {
  LinePlot phi{"a) phi",
               "dh (m)",
               "phi (deg)",
               {{"box 1", {0.0, 0.01, 0.02}, {10.0, 170.0, 90.0}, LineStyle::Markers, std::nullopt}},
               {}};
  phi.yRange = std::pair{0.0, 180.0};
  phi.horizontalLines = {90.0, 180.0};
  LinePlot e{"b) e",
             "dh (m)",
             "e (-)",
             {{"box 1", {0.0, 0.01, 0.02}, {1.0, std::nan(""), 3.0}, LineStyle::Line, std::nullopt}},
             {}};
  e.marks = {{0.005, "I"}, {0.015, "II"}, {1.0, "outside"}};
  const fs::path png = dir_ / "direction_evolution.png";
  plotPanels({phi, e}, kSingleColumnPt, 300, png);
  expectOnlyFile(dir_, png);
  const Image image(png);
  ASSERT_TRUE(image.ok());
  const auto [width, height] = panelsSize({phi, e}, kSingleColumnPt, 300);
  EXPECT_EQ(width, kSingleColumnPt);
  EXPECT_EQ(height, 300);  // one series a panel: no legends
  expectThreeFormats(png, width, height);
  EXPECT_GT(image.variance(), 0.0);
  EXPECT_THROW(plotPanels({}, kSingleColumnPt, 300, dir_ / "none.png"), FigureError);
}

/// Columns of `image` with a pixel of `colour` (within a small tolerance) in its upper half.
int columnsInUpperHalf(const Image& image, Rgb colour) {
  const Pixel wanted{static_cast<int>(std::round(colour.r * 255.0)),
                     static_cast<int>(std::round(colour.g * 255.0)),
                     static_cast<int>(std::round(colour.b * 255.0))};
  int columns = 0;
  for (int x = 0; x < image.width(); ++x) {
    bool found = false;
    for (int y = 0; y < image.height() / 2 && !found; ++y) found = !differs(image.at(x, y), wanted);
    columns += found ? 1 : 0;
  }
  return columns;
}

TEST_F(FiguresTest, LogAxisSpreadsTheDecadesEvenlyAndLeavesOutWhatHasNoLogarithm) {
  // y = 10^x over four decades: on a log axis a straight line from the bottom to the top
  // of the axes, half of it in the upper half; on a linear axis the curve hugs the bottom
  // until the last decade rises steeply.
  const Rgb colour{0.8, 0.1, 0.1};
  LinePlot plot{"e",
                "x",
                "e (-)",
                {{"e", {0.0, 1.0, 2.0, 3.0, 4.0}, {1.0, 10.0, 100.0, 1e3, 1e4}, LineStyle::Line, colour}},
                {}};
  const fs::path linearPng = dir_ / "linear.png";
  plotLines(plot, linearPng);
  plot.yLog = true;
  // A zero and a negative value have no logarithm: left out, not an error.
  plot.series[0].x.insert(plot.series[0].x.end(), {5.0, 6.0});
  plot.series[0].y.insert(plot.series[0].y.end(), {0.0, -1.0});
  const fs::path logPng = dir_ / "log.png";
  plotLines(plot, logPng);
  expectThreeFormats(logPng, kSingleColumnPt, plot.heightPt);
  const Image logImage(logPng);
  const Image linearImage(linearPng);
  ASSERT_TRUE(logImage.ok());
  ASSERT_TRUE(linearImage.ok());
  const int logColumns = columnsInUpperHalf(logImage, colour);
  const int linearColumns = columnsInUpperHalf(linearImage, colour);
  EXPECT_GT(logColumns, 2 * linearColumns) << logColumns << " " << linearColumns;
  EXPECT_GT(linearColumns, 0);
}

TEST_F(FiguresTest, OutlinesAreDrawnWhereTheirCornersAre) {
  GrainPicture picture;
  picture.polygons = {square({0.5, 0.5}, 0.4)};
  picture.values = {std::nan("")};
  picture.colourBar = false;
  const Rgb green{0.0, 0.8, 0.0};
  Outline box;
  box.corners = square({0.3, 0.3}, 0.1);
  box.colour = green;
  box.widthPt = 2.0;
  box.label = "1";
  picture.outlines = {box};
  const fs::path png = dir_ / "box_locations.png";
  drawGrains(picture, png);
  const Image image(png);
  ASSERT_TRUE(image.ok());
  const GrainFrame f = grainFrame(picture);
  EXPECT_EQ(image.width(), pngPixels(f.width));
  EXPECT_EQ(image.height(), pngPixels(f.height));
  // The middle of the outline's right and bottom edges, and not its inside.
  const Vec2 right = f.toPngPixel({0.4, 0.3});
  const Vec2 bottom = f.toPngPixel({0.3, 0.2});
  const Vec2 inside = f.toPngPixel({0.33, 0.27});
  expectColour(image.at(static_cast<int>(right.x), static_cast<int>(right.y)), green, 10);
  expectColour(image.at(static_cast<int>(bottom.x), static_cast<int>(bottom.y)), green, 10);
  EXPECT_TRUE(differs(image.at(static_cast<int>(inside.x), static_cast<int>(inside.y)), {0, 204, 0}));
  // Without a colour bar the scene takes the room on the right.
  picture.colourBar = true;
  EXPECT_GT(f.plotRight, grainFrame(picture).plotRight);
}

TEST_F(FiguresTest, SeriesBandIsShadedInItsColourAboutTheCurve) {
  // A flat curve at 0 with a band of -+1, in red: just above the curve (the middle of the
  // axes box; no legend with one series) the band tints the background; without the
  // band the same pixels are white.
  auto draw = [&](bool band, const fs::path& png) {
    LinePlot plot;
    plot.xLabel = "dh (m)";
    plot.yLabel = "flow (m/s)";
    Series s{"flow", {0.0, 0.5, 1.0}, {0.0, 0.0, 0.0}, LineStyle::Line, Rgb{1.0, 0.0, 0.0}};
    if (band) {
      s.bandLow = {-1.0, -1.0, -1.0};
      s.bandHigh = {1.0, 1.0, 1.0};
    }
    plot.series = {s};
    plotLines(plot, png);
    return Image(png);
  };
  const Image with = draw(true, dir_ / "band.png");
  const Image without = draw(false, dir_ / "plain.png");
  ASSERT_TRUE(with.ok() && without.ok());
  auto tinted = [](const Image& image) {
    int count = 0;
    const int x = image.width() * 53 / 100;
    for (int y = image.height() * 40 / 100; y < image.height() * 46 / 100; ++y) {
      const Pixel p = image.at(x, y);
      count += (p.r - p.g > 30 && p.r - p.b > 30 && p.r > 200) ? 1 : 0;
    }
    return count;
  };
  const int run = with.height() * 6 / 100;
  EXPECT_GT(tinted(with), run * 8 / 10);
  EXPECT_LT(tinted(without), run * 2 / 10);
}

TEST_F(FiguresTest, ManyLegendEntriesGoBelowTheAxesInRowsThatAddToTheHeight) {
  // A sweep's overlay: 12 runs and their 12 fits. The legend takes rows below the axes,
  // so the axes keep their height and no entry is cut off at the figure's edge.
  auto overlay = [](int runs) {
    LinePlot plot;
    plot.xLabel = "Δh (mm)";
    plot.yLabel = "F_{y} (N)";
    for (int i = 0; i < runs; ++i) {
      const double mu = 0.1 * (i + 1);
      Series run{"μ = " + std::to_string(mu).substr(0, 3) + ", seed 1",
                 {0.0, 100.0},
                 {0.0, 100.0 * mu},
                 LineStyle::Line,
                 std::nullopt};
      Series fit{run.name + ": fit", {50.0, 100.0}, {50.0 * mu, 100.0 * mu}, LineStyle::Dashed, std::nullopt};
      plot.series.push_back(run);
      plot.series.push_back(fit);
    }
    return plot;
  };
  const LinePlot few = overlay(1);
  const LinePlot many = overlay(12);
  EXPECT_GT(linePlotSize(few).second, few.heightPt);
  EXPECT_GT(linePlotSize(many).second, linePlotSize(few).second + 5.0 * 1.35 * kMinTextPt);
  const fs::path png = dir_ / "force_displacement.png";
  plotLines(many, png);
  expectThreeFormats(png, linePlotSize(many).first, linePlotSize(many).second);
  const Image image(png);
  ASSERT_TRUE(image.ok());
  // The legend is drawn in the added rows (ink there), and a white margin stays below it.
  auto inkInRows = [&](int from, int to) {
    int ink = 0;
    for (int y = from; y < to; ++y) {
      for (int x = 0; x < image.width(); ++x) {
        const Pixel p = image.at(x, y);
        ink += p.r + p.g + p.b < 3 * 200 ? 1 : 0;
      }
    }
    return ink;
  };
  EXPECT_GT(inkInRows(pngPixels(many.heightPt), image.height() - 8), 1000);
  EXPECT_EQ(inkInRows(image.height() - 4, image.height()), 0);
  // Every entry is named in the SVG's description.
  const SvgSize svg = readSvg(png);
  EXPECT_NE(svg.description.find("μ = 1.2, seed 1: fit"), std::string::npos) << svg.description;
}

TEST_F(FiguresTest, SvgDescribesTheAxesWithTheirMarkupAsPlainText) {
  LinePlot plot = forceCurvePlot();
  plot.xLabel = "Δh (mm)";
  plot.yLabel = "F_{y} (N)";
  const fs::path png = dir_ / "labels.png";
  plotLines(plot, png);
  const SvgSize svg = readSvg(png);
  EXPECT_NE(svg.description.find("x: Δh (mm); y: F_y (N)"), std::string::npos) << svg.description;
  // The PDF's Info dictionary has the title and a Creator (polydem's version, which Cairo
  // writes in UTF-16 hex because of its parentheses).
  const std::string pdf = readText(pdfBeside(png));
  EXPECT_NE(pdf.find("/Title (Pullout force against plate displacement)"), std::string::npos);
  EXPECT_NE(pdf.find("/Creator"), std::string::npos);
}

/// The font sizes (pt) of every run of text in the PDF beside `png`: Cairo sets each run
/// with "1 Tf" and its size in the text matrix "a b c d e f Tm" (size = |(a, b)|, rotated
/// text too), in Flate-compressed content streams.
std::vector<double> pdfTextSizes(const fs::path& png) {
  const std::string pdf = readText(pdfBeside(png));
  std::vector<double> sizes;
  const std::regex tm(R"(([-\d.]+) ([-\d.]+) ([-\d.]+) ([-\d.]+) ([-\d.]+) ([-\d.]+) Tm)");
  for (std::size_t at = pdf.find("stream"); at != std::string::npos; at = pdf.find("stream", at + 1)) {
    std::size_t begin = at + 6;
    if (pdf.compare(begin, 2, "\r\n") == 0)
      begin += 2;
    else if (pdf[begin] == '\n')
      begin += 1;
    else
      continue;  // "endstream"
    const std::size_t end = pdf.find("endstream", begin);
    if (end == std::string::npos) break;
    z_stream z{};
    if (inflateInit(&z) != Z_OK) continue;
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(pdf.data() + begin));
    z.avail_in = static_cast<uInt>(end - begin);
    std::string out;
    char buffer[16384];
    int status = Z_OK;
    while (status == Z_OK) {
      z.next_out = reinterpret_cast<Bytef*>(buffer);
      z.avail_out = sizeof buffer;
      status = inflate(&z, Z_NO_FLUSH);
      out.append(buffer, sizeof buffer - z.avail_out);
    }
    inflateEnd(&z);
    for (auto it = std::sregex_iterator(out.begin(), out.end(), tm); it != std::sregex_iterator(); ++it) {
      sizes.push_back(std::hypot(std::stod((*it)[1]), std::stod((*it)[2])));
    }
    at = end;
  }
  return sizes;
}

TEST_F(FiguresTest, NoTextOfAnyFigureIsSmallerThanSevenPoints) {
  // At the figures' own size (the PDF's points), sub- and superscripts included.
  const fs::path lines = dir_ / "force_displacement.png";
  LinePlot curve = forceCurvePlot();
  curve.xLabel = "Δh (mm)";
  curve.yLabel = "F_{y} (N)";
  curve.marks = {{0.05, "I"}, {0.1, "II"}};
  plotLines(curve, lines);
  const fs::path bed = dir_ / "velocity.png";
  drawGrains(bedPicture(ColourMap::Diverging), bed);
  RosePlot rose;
  rose.title = "box c";
  rose.vectors = {{1.0, 0.5}, {-0.3, 0.8}, {0.2, -0.9}};
  rose.ellipse = Ellipse{{0.0, 0.0}, 1.0, 0.5, 30.0};
  const fs::path single = dir_ / "rose.png";
  drawRose(rose, single);
  RoseGrid grid;
  grid.title = "Normal forces F_{N} n in box c";
  grid.panels = {rose, rose, RosePlot{}};
  const fs::path roses = dir_ / "rose_box_c.png";
  drawRoseGrid(grid, roses);
  LinePlot phi{"a) φ",
               "Δh (mm)",
               "φ (°)",
               {{"box 1", {0.0, 1.0}, {10.0, 20.0}, LineStyle::Markers, std::nullopt}},
               {}};
  LinePlot e{
      "b) e", "Δh (mm)", "e (−)", {{"box 1", {0.0, 1.0}, {1.0, 2.0}, LineStyle::Line, std::nullopt}}, {}};
  phi.series.push_back(phi.series[0]);
  const fs::path panels = dir_ / "direction_evolution.png";
  plotPanels({phi, e}, kSingleColumnPt, 300, panels);
  for (const fs::path& png : {lines, bed, single, roses, panels}) {
    const std::vector<double> sizes = pdfTextSizes(png);
    ASSERT_GT(sizes.size(), 5U) << png;
    EXPECT_GE(*std::min_element(sizes.begin(), sizes.end()), kMinTextPt - 1e-9) << png;
    EXPECT_LE(*std::max_element(sizes.begin(), sizes.end()), 9.0) << png;
  }
}

TEST_F(FiguresTest, UnwritablePathThrowsFigureErrorNamingIt) {
  const fs::path missing = dir_ / "no_such_folder" / "figure.png";
  LinePlot plot = forceCurvePlot();
  try {
    plotLines(plot, missing);
    FAIL() << "no exception";
  } catch (const FigureError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(drawRose(RosePlot{}, missing), FigureError);
  GrainPicture picture;
  picture.polygons = {square({0.0, 0.0}, 1.0)};
  picture.values = {0.5};
  EXPECT_THROW(drawGrains(picture, missing), FigureError);
  EXPECT_FALSE(fs::exists(missing.parent_path()));

  picture.values.clear();  // one value per polygon is required
  EXPECT_THROW(drawGrains(picture, dir_ / "bad.png"), FigureError);
  picture.values = {0.5};
  picture.valueMax = picture.valueMin;
  EXPECT_THROW(drawGrains(picture, dir_ / "bad.png"), FigureError);
  plot.widthPt = 10;
  EXPECT_THROW(plotLines(plot, dir_ / "bad.png"), FigureError);
}

}  // namespace
}  // namespace polydem

namespace polydem {
namespace {

/// The tEXt chunks of `png` as libpng reads them (an independent reader: chunk CRC
/// errors are made fatal, so a wrong CRC fails instead of dropping the chunk).
/// Empty with `ok` false when libpng refuses the file.
struct PngText {
  bool ok = false;
  std::vector<std::pair<std::string, std::string>> entries;
};

PngText readPngText(const fs::path& path) {
  PngText result;
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return result;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(file);
    return result;
  }
  if (setjmp(png_jmpbuf(png)) != 0) {  // a libpng error: nothing of ours with a destructor is alive here
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(file);
    result.entries.clear();
    result.ok = false;
    return result;
  }
  png_set_crc_action(png, PNG_CRC_ERROR_QUIT, PNG_CRC_ERROR_QUIT);
  png_init_io(png, file);
  png_read_info(png, info);
  png_textp text = nullptr;
  int count = 0;
  png_get_text(png, info, &text, &count);
  for (int i = 0; i < count; ++i) result.entries.emplace_back(text[i].key, text[i].text);
  result.ok = true;
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(file);
  return result;
}

TEST_F(FiguresTest, EveryKindOfFigureCarriesPolydemsVersionAndCommitInAPngTextChunk) {
  // Cairo's PNG writer has no metadata call and PLplot writes no file of its own here:
  // the chunk is inserted by withPngText. One figure of each drawing path.
  const fs::path lines = dir_ / "lines.png";
  plotLines(forceCurvePlot(), lines);
  const fs::path rose = dir_ / "rose.png";
  RosePlot r;
  r.title = "rose";
  r.vectors = {{1.0, 0.5}, {-0.3, 0.8}, {0.2, -0.9}};
  drawRose(r, rose);
  for (const fs::path& png : {lines, rose}) {
    const PngText text = readPngText(png);
    ASSERT_TRUE(text.ok) << png;
    ASSERT_EQ(text.entries.size(), 1U) << png;
    EXPECT_EQ(text.entries[0].first, "Software");
    EXPECT_EQ(text.entries[0].second, polydemProvenance());
    EXPECT_TRUE(text.entries[0].second.starts_with(std::string("polydem ") + polydemVersion() + " (commit "));
    const Image image(png);  // and the image itself still reads
    EXPECT_TRUE(image.ok());
  }
}

TEST(PngText, ChunkGoesAfterIhdrWithTheSpecificationsCrcAndBadInputIsRefused) {
  // The 8-byte signature, the IHDR chunk of a 1 x 1 RGB image and IEND (CRCs from
  // Python's zlib.crc32): enough to check the splice byte by byte.
  const std::string signature("\x89PNG\r\n\x1a\n", 8);
  const std::string ihdr("\0\0\0\x0dIHDR\0\0\0\x01\0\0\0\x01\x08\x02\0\0\0\x90\x77\x53\xde", 25);
  const std::string iend("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  const std::string out = withPngText(signature + ihdr + iend, "Software", "polydem");
  const std::string chunk = out.substr(33, out.size() - 33 - 12);
  // Length 16 ("Software", NUL, "polydem"), type, data, CRC-32 over type and data.
  EXPECT_EQ(chunk.substr(0, 8), std::string("\0\0\0\x10tEXt", 8));
  EXPECT_EQ(chunk.substr(8, 16), std::string("Software\0polydem", 16));
  EXPECT_EQ(chunk.substr(24), std::string("\x8e\x66\x40\x1b", 4));  // zlib.crc32(b"tEXtSoftware\0polydem")
  EXPECT_EQ(chunk.size(), 4U + 4U + 16U + 4U);
  EXPECT_EQ(out.substr(0, 33), signature + ihdr);
  EXPECT_EQ(out.substr(out.size() - 12), iend);
  EXPECT_THROW(withPngText("not a png", "Software", "x"), FigureError);
  EXPECT_THROW(withPngText(signature + ihdr + iend, "", "x"), FigureError);
  EXPECT_THROW(withPngText(signature + ihdr + iend, std::string(80, 'k'), "x"), FigureError);
}

}  // namespace
}  // namespace polydem
