// Grain pictures: filled polygons coloured by a value (porosity, v_y, rotation) through a
// colour map, walls and plate in dark grey, force-chain segments on top with a key to their
// widths, outlines such as the sampling boxes, a colour bar and axes in metres; alone, or as
// panels on one length scale. Drawn with Cairo directly, the world framed by a GrainFrame.
// Rejected: PLplot, because it has no per-polygon colour map with exact equal-aspect world
// framing that is simpler than this.
#pragma once

#include "figures/colour_map.hpp"
#include "figures/page.hpp"
#include "polydem/vec2.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace polydem {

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

}  // namespace polydem
