// Figures for publication: line plots, grain pictures and force-direction roses, each
// written as PNG and, beside it, as PDF and SVG (same stem, ".pdf", ".svg").
//
// Plain data in, three files out; this module never sees the World or the run directory.
//   plotLines   curves against a common x (force-displacement, alpha, d_force, Z, mu_eff
//               and down-flow per box) with shaded phase bands, shaded bands about
//               curves, real axes, tick labels and a legend below the axes — PLplot
//               (extcairo device, drawing into our own Cairo context).
//   drawGrains  filled polygons coloured by a value (porosity, v_y, rotation) through a
//               colour map, walls/plate in dark grey, force-chain segments on top with a
//               key to their widths, a colour bar and axes in metres — Cairo directly
//               (PLplot has no per-polygon colour map with exact equal-aspect world framing
//               that is simpler than this).
//   drawRose    scatter of 2D force vectors with equal axes and an optional 95 % ellipse —
//               PLplot.
//
// Sizes are those of a journal page, in points (1 pt = 1/72 in): one column is
// kSingleColumnPt (85 mm) wide, a figure of several panels or a picture of the bed
// kDoubleColumnPt (174 mm); no text is smaller than kMinTextPt at that size (sub- and
// superscripts are 0.8 of their text, but not smaller than that either). Markers are
// drawn dots, not glyphs. The layout is drawn once per output through one
// drawing function into a Cairo surface of each kind: PDF and SVG at that size, the PNG a
// raster of the same layout at kPngDpi (a column is 1004 px wide). Every file is rendered
// into memory and written with writeFileAtomically, so a reader never sees a half-written
// figure. Each PNG carries polydem's version and commit in a tEXt chunk "Software"
// (withPngText: neither Cairo nor PLplot writes PNG metadata, so the chunk is inserted
// into Cairo's encoded bytes); the PDF carries it as its Creator, and the SVG carries the
// figure's title and its axis labels as <title> and <desc> (Cairo writes text as glyph
// outlines, so without them an SVG holds no searchable text).
//
// Text markup in titles, labels and legend entries: "_{...}" is a subscript, "^{...}" a
// superscript, everything else is literal UTF-8 (Greek letters as they are: "Δh (mm)",
// "μ_{eff}"); a "_" or "^" without a brace stays as it is.
//
// Rejected: PLplot's own pngcairo/pdfcairo/svgcairo devices, because they write the file
// themselves (no temporary file + rename, and their errors end in exit()) and would draw
// each format through another device; PLplot's automatic axis labels, because they move a
// common factor into an exponent beside the axis ("(x10^-2)"), which a reader of a
// printed figure misses: tick labels are ours (plslabelfunc). Gnuplot or matplotlib as
// child processes, because a figure would then depend on a program found at run time.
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

/// A figure could not be drawn or written; the message names the file.
class FigureError : public RunFailure {
 public:
  using RunFailure::RunFailure;
};

/// `png` (an encoded PNG image) with a tEXt chunk `keyword` = `text` right after its IHDR
/// chunk. FigureError when `png` does not start with a signature and IHDR, or when the
/// keyword is empty, longer than 79 characters, or either holds a NUL.
std::string withPngText(const std::string& png, const std::string& keyword, const std::string& text);

/// One column of a journal page: 85 mm (241 pt; whole points, as PLplot's page is).
inline constexpr int kSingleColumnPt = 241;
/// Two columns, for figures of several panels and pictures of the bed: 174 mm (493 pt).
inline constexpr int kDoubleColumnPt = 493;
/// The resolution of the PNG files: 300 dpi, so that 7 pt text is 29 px high.
inline constexpr double kPngDpi = 300.0;
/// The smallest text of any figure at its size in points.
inline constexpr double kMinTextPt = 7.0;
/// The PNG length (px) of `points` of a figure at kPngDpi, rounded.
int pngPixels(double points);
/// The PDF and SVG files written beside the PNG `png`: the same stem, ".pdf" and ".svg".
std::filesystem::path pdfBeside(const std::filesystem::path& png);
std::filesystem::path svgBeside(const std::filesystem::path& png);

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

/// A line plot. Labels carry their unit, e.g. "Δh (mm)", "F_{y} (N)". A legend is drawn
/// below the axes, in as many columns as fit the width, when there is more than one series
/// or any band has a label; it adds its rows to the figure's height, so it is never cut.
struct LinePlot {
  std::string title;
  std::string xLabel;
  std::string yLabel;
  std::vector<Series> series;
  std::vector<Band> bands;
  int widthPt = kSingleColumnPt;          ///< points
  int heightPt = 170;                     ///< points, without the legend below the axes
  std::vector<VerticalMark> marks{};      ///< labelled vertical lines (a mark outside x is left out)
  std::vector<double> horizontalLines{};  ///< dashed grey guides at these y, not in the legend
  std::optional<std::pair<double, double>> yRange{};  ///< fixed y axis [lo, hi]; else from the data
  /// y on a log10 axis over whole decades, labelled at the decades (y <= 0 is left out; a
  /// yRange is then in y, not in its logarithm). For data that span decades.
  bool yLog = false;
  double yTickStep = 0.0;  ///< y ticks at the multiples of this step (e.g. 45 degrees); 0: chosen
};

/// The colour a Series without its own colour gets as the `index`-th curve of a plot
/// (so that a second curve, a fit say, can be drawn in the same colour).
Rgb paletteColour(std::size_t index);

/// The size (width, height in points) plotLines gives `plot`: its widthPt, and its
/// heightPt plus the rows of its legend.
std::pair<double, double> linePlotSize(const LinePlot& plot);

/// Draws `plot` into the PNG file `png` and its PDF and SVG beside it. FigureError naming
/// the file on failure.
void plotLines(const LinePlot& plot, const std::filesystem::path& png);

/// Several line plots stacked top to bottom in one figure widthPt wide, each panel
/// heightPt / panels.size() high plus the rows of its own legend, with its own title (e.g.
/// "a) ..."), axes and legend, all axes with one left edge; their own size fields are
/// ignored. FigureError when
/// `panels` is empty.
void plotPanels(const std::vector<LinePlot>& panels, int widthPt, int heightPt,
                const std::filesystem::path& png);
/// The size (width, height in points) plotPanels gives those panels.
std::pair<double, double> panelsSize(const std::vector<LinePlot>& panels, int widthPt, int heightPt);

enum class ColourMap {
  Sequential,  ///< viridis-like, dark purple (min) -> yellow (max); for porosity
  Diverging,   ///< blue (min) -> white (centre) -> red (max); for rotation
  CoMoving,    ///< blue (min) -> green (centre) -> yellow (max): the paper's key for v_y,
               ///< green moving with the plate, yellow faster, blue slower or downward
};

/// The colour of `value` in `map` over [valueMin, valueMax]; values outside are clamped.
/// Diverging: [valueMin, centre] maps to blue..white and [centre, valueMax] to white..red,
/// so the centre value (e.g. zero rotation) is white. CoMoving likewise with blue..green
/// and green..yellow, so the centre (v_plate) is green.
Rgb colourOf(ColourMap map, double value, double valueMin, double valueMax, double centre);

/// A straight segment in the world frame (m), drawn in black, `widthPt` points wide.
struct Segment {
  Vec2 a;
  Vec2 b;
  double widthPt = 0.5;
};

/// What the segments' widths mean: sample lines of these widths (points), each with its
/// label (e.g. "100 N"), after `title` (e.g. "F_{N}"), in a row below the x axis.
struct SegmentKey {
  std::string title;
  std::vector<std::pair<double, std::string>> samples;
};

/// A closed outline in the world frame (m), e.g. a sampling box, drawn `widthPt` points
/// wide in `colour` (dashed when `dashed`), with `label` (if any) inside its top-left corner.
/// Its corners take part in the picture's framing.
struct Outline {
  std::vector<Vec2> corners;
  std::string label;
  Rgb colour{0.85, 0.1, 0.1};
  double widthPt = 1.1;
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
  double centre = 0.0;            ///< the centre value of a diverging or co-moving map
  std::string colourBarLabel;     ///< with its unit, e.g. "v_{y} / v_{plate} (-)"
  std::vector<Segment> segments;  ///< force chains, on top of everything
  std::string title;
  int widthPt = kDoubleColumnPt;           ///< points; the height follows from the aspect ratio of the scene
  std::vector<Outline> outlines{};         ///< e.g. the sampling boxes, on top of the segments
  bool colourBar = true;                   ///< false: no colour bar (grains of one colour)
  std::optional<SegmentKey> segmentKey{};  ///< the key to the force chains' widths
};

/// Where the world of a GrainPicture lands in its figure: point = offset + scale * world,
/// y pointing down. Exposed so tests (and callers) can locate a grain; in the PNG, every
/// length is kPngDpi / 72 times as many pixels (toPngPixel).
struct GrainFrame {
  double width = 0.0;    ///< figure width (pt)
  double height = 0.0;   ///< figure height (pt)
  double scale = 1.0;    ///< pt per metre
  double offsetX = 0.0;  ///< pt of world x = 0
  double offsetY = 0.0;  ///< pt of world y = 0 (world y grows upward, figure y downward)
  double plotLeft = 0.0, plotTop = 0.0, plotRight = 0.0, plotBottom = 0.0;  ///< axes box (pt)
  double barLeft = 0.0, barTop = 0.0, barRight = 0.0, barBottom = 0.0;      ///< colour bar (pt)

  [[nodiscard]] Vec2 toPoint(Vec2 world) const {
    return {offsetX + scale * world.x, offsetY - scale * world.y};
  }
  [[nodiscard]] Vec2 toPngPixel(Vec2 world) const {
    const Vec2 p = toPoint(world);
    return {p.x * kPngDpi / 72.0, p.y * kPngDpi / 72.0};
  }
};

/// The layout drawGrains uses for `picture` (bounding box of all polygons and segments).
GrainFrame grainFrame(const GrainPicture& picture);

/// Draws `picture` into the PNG file `png` and its PDF and SVG beside it. FigureError
/// naming the file on failure, or when values.size() != polygons.size() or
/// valueMax <= valueMin.
void drawGrains(const GrainPicture& picture, const std::filesystem::path& png);

/// Grain pictures side by side (e.g. the fields at the steps I..V), each with its own title
/// above it, all on one length scale (the bounding box of all of them) and one y axis (on
/// the left of the first), with one colour bar and one segment key: those of the first
/// panel, which stand for all — give every panel the same colour map, range and segment
/// widths. `title` goes over the whole figure, two journal columns wide by default.
/// With `columns` > 0 the panels fill rows of that many, top to bottom (e.g. one row per
/// run of a comparison), each row with its own y axis; 0: all in one row.
struct GrainPanels {
  std::string title;
  std::vector<GrainPicture> panels;
  int widthPt = kDoubleColumnPt;
  int columns = 0;
};

/// Where each panel's world lands (all in the one figure: width and height are the
/// figure's, the colour bar is in the first frame).
std::vector<GrainFrame> grainPanelFrames(const GrainPanels& figure);

/// Draws `figure` into the PNG file `png` and its PDF and SVG beside it. FigureError naming
/// the file on failure, when there are no panels, or when a panel's values do not match its
/// polygons or the first panel's range is empty.
void drawGrainPanels(const GrainPanels& figure, const std::filesystem::path& png);

/// An ellipse: centre (N), semi-axes (N) along its own axes, `angleDeg` the angle of the
/// first axis from +x, counter-clockwise, in degrees.
struct Ellipse {
  Vec2 centre;
  double semiAxisA = 0.0;
  double semiAxisB = 0.0;
  double angleDeg = 0.0;
};

/// The colour of a rose's points unless it has its own: the first of the line palette.
inline constexpr Rgb kRosePointColour{0.122, 0.467, 0.706};

/// Contact force vectors F_N n as points, with equal axes "F_x (N)", "F_y (N)" (x and y as
/// subscripts), and the
/// optional 95 % contour of their distribution.
struct RosePlot {
  std::string title;
  std::vector<Vec2> vectors;       ///< N
  std::optional<Ellipse> ellipse;  ///< drawn as the 95 % contour
  int sizePt = kSingleColumnPt;    ///< points, square figure
  /// Half-width of both axes (N): they span [-extent, extent]. 0: roseExtent(*this).
  double extent = 0.0;
  /// Text drawn in the middle of an empty rose instead of nothing (e.g. "not reached").
  std::string emptyNote{};
  /// The points' colour (e.g. that of the sampling box); the ellipse is black.
  Rgb colour = kRosePointColour;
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

/// Draws `rose` into the PNG file `png` and its PDF and SVG beside it. FigureError naming
/// the file on failure.
void drawRose(const RosePlot& rose, const std::filesystem::path& png);

/// Roses side by side, `columns` to a row, each square panel `panelSizePt` points, all on
/// the axis half-width `extent` (N) — 0: commonRoseExtent(panels) — with `title` over the
/// whole figure. Figure: columns * panelSizePt wide (two journal columns by default),
/// rows * panelSizePt + title band high (roseGridSize). The panels' own size and extent
/// fields are ignored.
struct RoseGrid {
  std::string title;
  std::vector<RosePlot> panels;
  int columns = 3;
  int panelSizePt = kDoubleColumnPt / 3;
  double extent = 0.0;
};
/// The figure size (width, height in points) drawRoseGrid gives `grid`.
std::pair<int, int> roseGridSize(const RoseGrid& grid);
/// FigureError naming the path on failure, or when there are no panels.
void drawRoseGrid(const RoseGrid& grid, const std::filesystem::path& png);

}  // namespace polydem
