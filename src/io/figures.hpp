// Figures as PNG images: line plots, grain pictures and force-direction roses.
//
// Plain data in, one PNG file out; this module never sees the World or the run directory.
//   plotLines   curves against a common x (force-displacement, alpha, d_force, Z, mu_eff
//               and down-flow per box) with shaded phase bands, shaded bands about
//               curves, real axes, tick labels and a legend — PLplot
//               (extcairo device, drawing into our own Cairo image surface).
//   drawGrains  filled polygons coloured by a value (porosity, v_y, rotation) through a
//               colour map, walls/plate in dark grey, force-chain segments on top, a colour
//               bar and axes in metres — Cairo directly (PLplot has no per-polygon colour
//               map with exact equal-aspect world framing that is simpler than this).
//   drawRose    scatter of 2D force vectors with equal axes and an optional 95 % ellipse —
//               PLplot.
// Every image is rendered into memory (cairo_surface_write_to_png_stream) and written with
// writeFileAtomically, so a reader never sees a half-written PNG. Each PNG carries
// polydem's version and commit in a tEXt chunk "Software" (withPngText: neither Cairo nor
// PLplot writes PNG metadata, so the chunk is inserted into Cairo's encoded bytes).
//
// Rejected: PLplot's own pngcairo device, because it writes the file itself (no temporary
// file + rename, and its errors end in exit()); gnuplot or matplotlib as child processes,
// because a figure would then depend on a program found at run time.
// PLplot keeps global state: its calls are serialised by a mutex, each figure in its own
// stream (plmkstrm/plend1), so figures may be drawn from several threads.
#pragma once

#include <polydem/error.hpp>

#include "polydem/vec2.hpp"

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace polydem {

/// A figure could not be drawn or written; the message names the PNG path.
class FigureError : public RunFailure {
 public:
  using RunFailure::RunFailure;
};

/// `png` (an encoded PNG image) with a tEXt chunk `keyword` = `text` right after its IHDR
/// chunk. FigureError when `png` does not start with a signature and IHDR, or when the
/// keyword is empty, longer than 79 characters, or either holds a NUL.
std::string withPngText(const std::string& png, const std::string& keyword, const std::string& text);

/// A colour, each channel in [0, 1].
struct Rgb {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;
};

enum class LineStyle { Line, Dashed, Markers };

/// One curve: y(x), drawn as a solid line, a dashed line or markers. Non-finite points
/// break the line. Without a colour it gets the next colour of a fixed palette.
/// With bandLow and bandHigh as long as x, the region between them (e.g. mean -+ one
/// standard deviation) is shaded in the curve's colour under all curves; a point where
/// either is not finite breaks the band.
struct Series {
  std::string name;
  std::vector<double> x;
  std::vector<double> y;
  LineStyle style = LineStyle::Line;
  std::optional<Rgb> colour;
  std::vector<double> bandLow{};
  std::vector<double> bandHigh{};
};

/// A shaded vertical band x in [x0, x1] (a phase of the force curve), under the curves.
struct Band {
  double x0 = 0.0;
  double x1 = 0.0;
  Rgb colour{0.6, 0.6, 0.6};
  double alpha = 0.25;  ///< opacity in [0, 1]
  std::string label;    ///< legend entry; empty: not in the legend
};

/// A labelled vertical line at x (e.g. a field step I..V on the force curve), dashed grey
/// across the whole plot with its label at the top; not in the legend.
struct VerticalMark {
  double x = 0.0;
  std::string label;
};

/// A line plot. Labels carry their unit, e.g. "dh (m)", "F_y (N)". A legend is drawn when
/// there is more than one series or any band has a label.
struct LinePlot {
  std::string title;
  std::string xLabel;
  std::string yLabel;
  std::vector<Series> series;
  std::vector<Band> bands;
  int width = 1000;                       ///< pixels
  int height = 700;                       ///< pixels
  std::vector<VerticalMark> marks{};      ///< labelled vertical lines (a mark outside x is left out)
  std::vector<double> horizontalLines{};  ///< dashed grey guides at these y, not in the legend
  std::optional<std::pair<double, double>> yRange{};  ///< fixed y axis [lo, hi]; else from the data
};

/// The colour a Series without its own colour gets as the `index`-th curve of a plot
/// (so that a second curve, a fit say, can be drawn in the same colour).
Rgb paletteColour(std::size_t index);

/// Draws `plot` into the PNG file `png`. FigureError naming the path on failure.
void plotLines(const LinePlot& plot, const std::filesystem::path& png);

/// Several line plots stacked top to bottom in one image of width x height pixels, each
/// in an equal share of the height with its own title (e.g. "a) ..."), axes and legend;
/// their width and height fields are ignored. FigureError when `panels` is empty.
void plotPanels(const std::vector<LinePlot>& panels, int width, int height, const std::filesystem::path& png);

enum class ColourMap {
  Sequential,  ///< viridis-like, dark purple (min) -> yellow (max); for porosity
  Diverging,   ///< blue (min) -> white (centre) -> red (max); for velocity or rotation
};

/// The colour of `value` in `map` over [valueMin, valueMax]; values outside are clamped.
/// Diverging: [valueMin, centre] maps to blue..white and [centre, valueMax] to white..red,
/// so the centre value (e.g. v_plate, or zero rotation) is white.
Rgb colourOf(ColourMap map, double value, double valueMin, double valueMax, double centre);

/// A straight segment in the world frame (m), drawn in black, `widthPx` pixels wide.
struct Segment {
  Vec2 a;
  Vec2 b;
  double widthPx = 1.0;
};

/// A closed outline in the world frame (m), e.g. a sampling box, drawn `widthPx` pixels
/// wide in `colour` (dashed when `dashed`), with `label` (if any) inside its top-left corner.
/// Its corners take part in the picture's framing.
struct Outline {
  std::vector<Vec2> corners;
  std::string label;
  Rgb colour{0.85, 0.1, 0.1};
  double widthPx = 2.5;
  bool dashed = false;
};

/// A picture of grains in the world frame (m).
struct GrainPicture {
  std::vector<std::vector<Vec2>> polygons;       ///< world-frame corners, one per grain
  std::vector<double> values;                    ///< one per polygon; NaN: drawn in grey
  std::vector<std::vector<Vec2>> solidPolygons;  ///< walls and plate, dark grey
  ColourMap colourMap = ColourMap::Sequential;
  double valueMin = 0.0;
  double valueMax = 1.0;
  double centre = 0.0;            ///< the white value of the diverging map
  std::string colourBarLabel;     ///< with its unit, e.g. "v_y - v_plate (m/s)"
  std::vector<Segment> segments;  ///< force chains, on top of everything
  std::string title;
  int width = 1000;                 ///< pixels; the height follows from the aspect ratio of the scene
  std::vector<Outline> outlines{};  ///< e.g. the sampling boxes, on top of the segments
  bool colourBar = true;            ///< false: no colour bar (grains of one colour)
};

/// Where the world of a GrainPicture lands in its image: pixel = offset + scale * world,
/// y pointing down in pixels. Exposed so tests (and callers) can locate a grain.
struct GrainFrame {
  int width = 0;         ///< image width (px)
  int height = 0;        ///< image height (px)
  double scale = 1.0;    ///< px per metre
  double offsetX = 0.0;  ///< px of world x = 0
  double offsetY = 0.0;  ///< px of world y = 0 (world y grows upward, pixel y downward)
  double plotLeft = 0.0, plotTop = 0.0, plotRight = 0.0, plotBottom = 0.0;  ///< axes box (px)
  double barLeft = 0.0, barTop = 0.0, barRight = 0.0, barBottom = 0.0;      ///< colour bar (px)

  [[nodiscard]] Vec2 toPixel(Vec2 world) const {
    return {offsetX + scale * world.x, offsetY - scale * world.y};
  }
};

/// The layout drawGrains uses for `picture` (bounding box of all polygons and segments).
GrainFrame grainFrame(const GrainPicture& picture);

/// Draws `picture` into the PNG file `png`. FigureError naming the path on failure, or
/// when values.size() != polygons.size() or valueMax <= valueMin.
void drawGrains(const GrainPicture& picture, const std::filesystem::path& png);

/// An ellipse: centre (N), semi-axes (N) along its own axes, `angleDeg` the angle of the
/// first axis from +x, counter-clockwise, in degrees.
struct Ellipse {
  Vec2 centre;
  double semiAxisA = 0.0;
  double semiAxisB = 0.0;
  double angleDeg = 0.0;
};

/// Contact force vectors F_N n as points, with equal axes "F_x (N)", "F_y (N)", and the
/// optional 95 % contour of their distribution.
struct RosePlot {
  std::string title;
  std::vector<Vec2> vectors;       ///< N
  std::optional<Ellipse> ellipse;  ///< drawn as the 95 % contour
  int size = 700;                  ///< pixels, square image
  /// Half-width of both axes (N): they span [-extent, extent]. 0: roseExtent(*this).
  double extent = 0.0;
  /// Text drawn in the middle of an empty rose instead of nothing (e.g. "not reached").
  std::string emptyNote{};
};

/// The largest |F_x| or |F_y| of the rose's finite vectors and of its ellipse's bounding
/// box (N), 0 when it has neither: the half-width its axes need to show everything.
double roseDataExtent(const RosePlot& rose);
/// The axis half-width of a rose on its own scale: roseDataExtent plus 10 %, or 1 N when
/// the rose is empty.
double roseExtent(const RosePlot& rose);
/// One axis half-width for all `roses` (N), so that they can be compared by eye: the
/// largest roseDataExtent over all of them plus 10 %, or 1 N when all are empty.
double commonRoseExtent(const std::vector<RosePlot>& roses);

/// Draws `rose` into the PNG file `png`. FigureError naming the path on failure.
void drawRose(const RosePlot& rose, const std::filesystem::path& png);

/// Roses side by side, `columns` to a row, each square panel `panelSize` pixels, all on
/// the axis half-width `extent` (N) — 0: commonRoseExtent(panels) — with `title` over the
/// whole figure. Image: columns * panelSize wide, rows * panelSize + title band high
/// (roseGridSize). The panels' own size and extent fields are ignored.
struct RoseGrid {
  std::string title;
  std::vector<RosePlot> panels;
  int columns = 3;
  int panelSize = 500;
  double extent = 0.0;
};
/// The image size (width, height in px) drawRoseGrid gives `grid`.
std::pair<int, int> roseGridSize(const RoseGrid& grid);
/// FigureError naming the path on failure, or when there are no panels.
void drawRoseGrid(const RoseGrid& grid, const std::filesystem::path& png);

}  // namespace polydem
