#include "run_figures.hpp"

#include "analysis/fields.hpp"
#include "figures/figures.hpp"
#include "io/csv_table.hpp"
#include "measure/field_steps.hpp"
#include "measure/sampling_boxes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string_view>

namespace polydem::app {
namespace {

std::vector<Vec2> corners(const World& world, std::uint32_t tag) { return world.worldShape(tag).vertices; }

/// Millimetres per metre: the figures show dh in mm, where its values need no exponent.
constexpr double kMm = 1000.0;

std::vector<double> inMm(std::vector<double> metres) {
  for (double& v : metres) v *= kMm;
  return metres;
}

/// The dh (m) of `step` in steps.csv, NaN without a row.
double stepDh(const std::string& step, const std::filesystem::path& stepsCsv) {
  const CsvTable table = CsvTable::read(stepsCsv);
  for (std::size_t r = 0; r < table.rowCount(); ++r)
    if (table.cell(r, "step") == step) return table.number(r, "dh_m");
  return std::numeric_limits<double>::quiet_NaN();
}

/// "II: Δh = 12.5 mm" from fields/steps.csv (the dh of the state measured), or
/// "0: pull start, Δh = 0 mm"; a step without a row gets its name only.
std::string stepTitle(const std::string& step, const std::filesystem::path& stepsCsv) {
  if (step == kPullStartStep) return "0: pull start, Δh = 0 mm";
  const double dh = stepDh(step, stepsCsv);
  if (!std::isfinite(dh)) return step;
  char text[96];
  std::snprintf(text, sizeof(text), "%s: Δh = %.4g mm", step.c_str(), dh * kMm);
  return text;
}

/// The largest normal_force_N of a step's chains table; 0 without one.
double largestForce(const CsvTable& chains) {
  double largest = 0.0;
  for (double f : chains.numbers("normal_force_N"))
    if (std::isfinite(f)) largest = std::max(largest, f);
  return largest;
}

/// The force chains of a step's chains table as segments centre A -> contact point ->
/// centre B, widths on the scale of `maxForce`; the end at a wall or the plate (recorded
/// as the contact point itself) is left out.
std::vector<Segment> chainSegments(const CsvTable& chains, double maxForce) {
  std::vector<Segment> segments;
  for (std::size_t r = 0; r < chains.rowCount(); ++r) {
    const double width = chainWidthPt(chains.number(r, "normal_force_N"), maxForce);
    const Vec2 a{chains.number(r, "xa_m"), chains.number(r, "ya_m")};
    const Vec2 c{chains.number(r, "x_contact_m"), chains.number(r, "y_contact_m")};
    const Vec2 b{chains.number(r, "xb_m"), chains.number(r, "yb_m")};
    if (a.x != c.x || a.y != c.y) segments.push_back({a, c, width});
    if (b.x != c.x || b.y != c.y) segments.push_back({c, b, width});
  }
  return segments;
}

}  // namespace

StepGrains grainsAtStep(const World& world, const RotationReference& reference, const CsvTable& grains,
                        double dhShift, double ceilingAbove) {
  StepGrains step;
  std::set<std::uint32_t> present;
  for (std::uint32_t tag : world.tags()) present.insert(tag);
  for (std::size_t r = 0; r < grains.rowCount(); ++r) {
    const double tagValue = grains.number(r, "tag");
    if (!std::isfinite(tagValue)) continue;
    const auto tag = static_cast<std::uint32_t>(tagValue);
    if (!present.contains(tag)) continue;
    const BodyState b = world.body(tag);
    if (b.motion != Motion::Dynamic) continue;
    // Each grain is rigid: its shape at the step is today's turned back by the rotation
    // between then and now about its centroid, moved to the centroid of then.
    const std::optional<double> now = reference.rotation(tag, b.angle);
    const double then = grains.number(r, "rotation_rad");
    const double turn = now && std::isfinite(then) ? then - *now : 0.0;
    const Vec2 centre{grains.number(r, "x_m"), grains.number(r, "y_m")};
    std::vector<Vec2> shape = corners(world, tag);
    for (Vec2& v : shape) {
      const Vec2 d{v.x - b.position.x, v.y - b.position.y};
      v = {centre.x + std::cos(turn) * d.x - std::sin(turn) * d.y,
           centre.y + std::sin(turn) * d.x + std::cos(turn) * d.y};
    }
    step.polygons.push_back(std::move(shape));
    step.centres.push_back(centre);
    step.vyRelative.push_back(grains.number(r, "vy_relative"));
    step.rotation.push_back(std::isfinite(then) ? then : 0.0);
    step.top = std::max(step.top, centre.y);
  }
  for (std::uint32_t tag : world.tags()) {
    const BodyState b = world.body(tag);
    if (b.motion == Motion::Dynamic) continue;
    std::vector<Vec2> shape = corners(world, tag);
    // The driven bodies were lower then by the displacement since; walls are cut above
    // the bed (clamping a rectangle's corners keeps it one).
    const double shift = b.motion == Motion::Driven ? dhShift : 0.0;
    for (Vec2& v : shape) v.y = std::min(v.y + shift, step.top + ceilingAbove);
    step.solids.push_back(std::move(shape));
  }
  return step;
}

Rgb boxColour(std::string_view box) {
  for (const BoxColour& entry : kBoxColours)
    if (entry.box == box) return entry.colour;
  return kUnknownBoxColour;
}

// A quarter, half and all of the largest force (N, 2 digits).
SegmentKey chainKey(double maxForce) {
  SegmentKey key{"force chains, F_{N}:", {}};
  for (const double share : {0.25, 0.5, 1.0}) {
    // Two significant digits, without an exponent ("120 N", "2.5 N").
    const double force = share * maxForce;
    const double unit = std::pow(10.0, std::floor(std::log10(force)) - 1.0);
    const double rounded = std::round(force / unit) * unit;
    char label[48];
    if (rounded >= 10.0)
      std::snprintf(label, sizeof(label), "%.0f N", rounded);
    else
      std::snprintf(label, sizeof(label), "%.2g N", rounded);
    key.samples.emplace_back(chainWidthPt(share * maxForce, maxForce), label);
  }
  return key;
}

double chainWidthPt(double force, double maxForce) {
  return maxForce > 0.0 ? 0.15 + 1.65 * force / maxForce : 0.5;
}

double largestChainForce(const std::filesystem::path& fields, const std::vector<std::string>& steps) {
  double largest = 0.0;
  for (const std::string& step : steps)
    largest = std::max(largest, largestForce(CsvTable::read(fields / ("step-" + step + "-chains.csv"))));
  return largest;
}

GrainPanels fieldStepsFigure(const World& world, const RecordSettings& settings, double dhNow,
                             const RotationReference& reference, const std::filesystem::path& fields,
                             const std::vector<std::string>& only, double forceScale) {
  const std::filesystem::path stepsCsv = fields / "steps.csv";
  struct StepData {
    std::string name;
    CsvTable grains, chains;
    double dh = 0.0;
  };
  std::vector<StepData> steps;
  double maxForce = 0.0;
  std::vector<std::pair<std::string, double>> wanted = fieldSteps(settings);
  if (!only.empty()) {
    std::vector<std::pair<std::string, double>> chosen;
    for (const std::string& name : only)
      for (const auto& step : wanted)
        if (step.first == name) chosen.push_back(step);
    wanted = std::move(chosen);
  }
  for (const auto& [name, nominal] : wanted) {
    const std::filesystem::path grains = fields / ("step-" + name + "-grains.csv");
    if (!std::filesystem::exists(grains)) continue;
    StepData step{name, CsvTable::read(grains), CsvTable::read(fields / ("step-" + name + "-chains.csv")),
                  stepDh(name, stepsCsv)};
    if (!std::isfinite(step.dh)) step.dh = nominal;
    maxForce = std::max(maxForce, largestForce(step.chains));
    steps.push_back(std::move(step));
  }
  if (steps.empty()) return {};
  if (forceScale > 0.0) maxForce = forceScale;
  // One ceiling for the walls of every panel: that of the highest step.
  double top = 0.0;
  for (const StepData& step : steps)
    for (double y : step.grains.numbers("y_m"))
      if (std::isfinite(y)) top = std::max(top, y);

  GrainPanels figure;
  figure.title =
      "Vertical velocity v_{y} / v_{plate} and force chains at the steps, on one colour and force scale";
  for (const StepData& step : steps) {
    StepGrains grains =
        grainsAtStep(world, reference, step.grains, step.dh - dhNow, std::numeric_limits<double>::infinity());
    GrainPicture p;
    p.title = stepTitle(step.name, stepsCsv);
    useVelocityKey(p);
    if (maxForce > 0.0) p.segmentKey = chainKey(maxForce);
    p.polygons = std::move(grains.polygons);
    p.values = std::move(grains.vyRelative);
    p.solidPolygons = std::move(grains.solids);
    for (std::vector<Vec2>& solid : p.solidPolygons)
      for (Vec2& v : solid) v.y = std::min(v.y, top + 0.1 * settings.boxWidth);
    p.segments = chainSegments(step.chains, maxForce);
    figure.panels.push_back(std::move(p));
  }
  return figure;
}

void drawFieldStepsFigure(const World& world, const RecordSettings& settings, double dhNow,
                          const RotationReference& reference, const std::filesystem::path& fields,
                          const std::filesystem::path& png) {
  const GrainPanels figure = fieldStepsFigure(world, settings, dhNow, reference, fields);
  if (!figure.panels.empty()) drawGrainPanels(figure, png);
}

void drawStepFigures(const StepFigureInput& in) {
  std::filesystem::create_directories(in.figures);
  const std::string& step = in.step.name;
  const std::string prefix = "step-" + step + "-";
  const CsvTable grainsTable = CsvTable::read(in.fields / (prefix + "grains.csv"));
  const CsvTable chains = CsvTable::read(in.fields / (prefix + "chains.csv"));
  const CsvTable porosityTable = CsvTable::read(in.fields / (prefix + "porosity.csv"));
  const StepGrains grains =
      grainsAtStep(in.world, in.reference, grainsTable, in.step.dh - in.dhNow, 0.1 * in.settings.boxWidth);

  // Porosity per grain: the coarse-grained field at the cell its centroid lies in (cells
  // one mean radius wide from the origin, as measure/field_steps.hpp writes them).
  const double cell = in.settings.meanRadius;
  std::map<std::pair<long, long>, double> porosityOfCell;
  for (std::size_t r = 0; r < porosityTable.rowCount(); ++r)
    porosityOfCell[{std::lround(std::floor(porosityTable.number(r, "x_m") / cell)),
                    std::lround(std::floor(porosityTable.number(r, "y_m") / cell))}] =
        porosityTable.number(r, "porosity");
  long nx = 0, ny = 0;
  for (const auto& [key, value] : porosityOfCell)
    nx = std::max(nx, key.first + 1), ny = std::max(ny, key.second + 1);

  GrainPicture porosity, velocity, rotation;
  for (GrainPicture* p : {&porosity, &velocity, &rotation}) {
    p->polygons = grains.polygons;
    p->solidPolygons = grains.solids;
  }
  for (const Vec2& c : grains.centres) {
    const long ix = std::clamp(static_cast<long>(c.x / cell), 0L, std::max(0L, nx - 1));
    const long iy = std::clamp(static_cast<long>(c.y / cell), 0L, std::max(0L, ny - 1));
    const auto it = porosityOfCell.find({ix, iy});
    porosity.values.push_back(it != porosityOfCell.end() ? it->second
                                                         : std::numeric_limits<double>::quiet_NaN());
  }
  velocity.values = grains.vyRelative;
  rotation.values = grains.rotation;
  const double maxForce = largestForce(chains);
  velocity.segments = chainSegments(chains, maxForce);
  if (maxForce > 0.0) velocity.segmentKey = chainKey(maxForce);

  const double dh = in.step.dh;  // the state's own dh: the first record at or past the step's nominal dh
  char title[200];
  std::snprintf(title, sizeof(title), "Porosity at Δh = %.4g mm (step %s)", dh * kMm, step.c_str());
  porosity.title = title;
  porosity.colourMap = ColourMap::Sequential;
  porosity.valueMin = 0.0;
  porosity.valueMax = 0.5;
  porosity.colourBarLabel = "porosity n (−)";
  drawGrains(porosity, in.figures / ("porosity_step_" + step + ".png"));

  std::snprintf(title, sizeof(title), "Vertical velocity and force chains at Δh = %.4g mm (step %s)",
                dh * kMm, step.c_str());
  velocity.title = title;
  useVelocityKey(velocity);
  drawGrains(velocity, in.figures / ("velocity_step_" + step + ".png"));

  double largest = 0.1;
  for (double v : rotation.values) largest = std::max(largest, std::abs(v));
  std::snprintf(title, sizeof(title), "Rotation since the pull started, at Δh = %.4g mm (step %s)", dh * kMm,
                step.c_str());
  rotation.title = title;
  rotation.colourMap = ColourMap::Diverging;
  rotation.valueMin = -std::min(largest, 3.2);
  rotation.valueMax = std::min(largest, 3.2);
  rotation.colourBarLabel = "rotation since pull start (rad), CCW > 0";
  drawGrains(rotation, in.figures / ("rotation_step_" + step + ".png"));
  drawFieldStepsFigure(in.world, in.settings, in.dhNow, in.reference, in.fields,
                       in.figures / "fields_steps.png");
}

void drawForceDisplacement(const std::vector<double>& dh, const std::vector<double>& force,
                           const ForceCurveReport& report, const std::filesystem::path& png,
                           const std::vector<std::pair<std::string, double>>& steps) {
  const double end = dh.empty() ? 0.0 : dh.back();
  LinePlot curve;
  for (const auto& [name, at] : steps)
    if (at <= end) curve.marks.push_back({at * kMm, name});
  curve.title = "Pullout force against plate displacement";
  curve.xLabel = "Δh (mm)";
  curve.yLabel = "F_{y} (N)";
  const std::vector<double> dhMm = inMm(dh);
  curve.series.push_back({"F_{y}", dhMm, force, LineStyle::Line, std::nullopt});
  if (report.phases.smoothed.size() == dh.size() && !dh.empty()) {
    char name[96];
    if (report.phases.windowGrowth > 0.0)
      std::snprintf(name, sizeof(name), "smoothed (window %.3g Δh, %.3g–%.3g mm)", report.phases.windowGrowth,
                    report.phases.window * kMm, report.phases.maxWindow * kMm);
    else
      std::snprintf(name, sizeof(name), "smoothed (window %.3g mm)", report.phases.window * kMm);
    curve.series.push_back({name, dhMm, report.phases.smoothed, LineStyle::Line, Rgb{0.1, 0.1, 0.1}});
  }
  const PhaseAnalysis& p = report.phases;
  if (p.found12) {
    curve.bands.push_back({0.0, p.dh12 * kMm, {0.3, 0.45, 0.9}, 0.18, "phase 1 (concave)"});
    const double to = p.found23 ? p.dh23 : end;
    curve.bands.push_back({p.dh12 * kMm, to * kMm, {0.95, 0.6, 0.2}, 0.18, "phase 2 (convex)"});
    if (p.found23)
      curve.bands.push_back({p.dh23 * kMm, end * kMm, {0.3, 0.75, 0.3}, 0.18, "phase 3 (linear)"});
  }
  if (report.fit.valid) {
    const double x0 = report.fitRange.lo;
    const double x1 = std::min(report.fitRange.hi, end);
    curve.series.push_back(
        {"linear fit",
         {x0 * kMm, x1 * kMm},
         {report.fit.intercept + report.fit.slope * x0, report.fit.intercept + report.fit.slope * x1},
         LineStyle::Dashed,
         Rgb{0.85, 0.1, 0.1}});
  }
  plotLines(curve, png);
}

void drawPullStartFigures(const StepFigureInput& in) {
  std::filesystem::create_directories(in.figures);
  const CsvTable grainsTable =
      CsvTable::read(in.fields / (std::string("step-") + kPullStartStep + "-grains.csv"));
  const double shift = in.step.dh - in.dhNow;
  const StepGrains grains =
      grainsAtStep(in.world, in.reference, grainsTable, shift, std::numeric_limits<double>::infinity());
  auto [lo, hi] = plateRectangle(in.world, in.body);
  lo.y += shift, hi.y += shift;
  GrainPicture picture = boxLocationPicture(grains, lo, hi, in.settings);
  char title[200];
  std::snprintf(title, sizeof(title),
                "Sampling boxes at the pull's start (Δh = %.4g mm): 1, 2, 3, c move with the plate",
                in.step.dh * kMm);
  picture.title = title;
  drawGrains(picture, in.figures / "box_locations.png");
}

GrainPicture boxLocationPicture(const StepGrains& grains, Vec2 plateLo, Vec2 plateHi,
                                const RecordSettings& settings) {
  GrainPicture picture;
  picture.colourBar = false;
  double top = grains.top;
  const auto boxes = samplingBoxes(settings, plateLo, plateHi);
  for (const auto& [name, box] : boxes) top = std::max(top, box.yMax);
  picture.polygons = grains.polygons;
  picture.values.assign(grains.polygons.size(), std::numeric_limits<double>::quiet_NaN());  // grey
  const double ceiling = top + 0.1 * settings.boxWidth;  // walls cut above the bed
  for (std::vector<Vec2> shape : grains.solids) {
    for (Vec2& v : shape) v.y = std::min(v.y, ceiling);
    picture.solidPolygons.push_back(std::move(shape));
  }
  for (const auto& [name, box] : boxes) {
    Outline o;
    o.corners = {{box.xMin, box.yMin}, {box.xMax, box.yMin}, {box.xMax, box.yMax}, {box.xMin, box.yMax}};
    o.label = name;
    o.colour = boxColour(name);
    picture.outlines.push_back(std::move(o));
  }
  // The centre of the plate and of the box, dashed (the paper's sample-box figure).
  Outline centre;
  centre.corners = {{0.5 * settings.boxWidth, 0.0}, {0.5 * settings.boxWidth, top}};
  centre.colour = {0.1, 0.1, 0.1};
  centre.widthPt = 0.7;
  centre.dashed = true;
  picture.outlines.push_back(std::move(centre));
  return picture;
}

std::vector<RoseGrid> roseFigures(const RecordSettings& settings, const std::filesystem::path& fields) {
  std::vector<std::string> steps{kPullStartStep};
  for (const auto& [name, dh] : fieldSteps(settings)) steps.push_back(name);
  std::vector<RoseGrid> grids;
  bool any = false;
  for (const auto& [name, box] : samplingBoxes(settings, Vec2{0.0, 0.0}, Vec2{0.0, 0.0})) {
    RoseGrid grid;
    grid.title = "Normal forces F_{N} n in box " + name + " (95 % ellipse in black)";
    grids.push_back(std::move(grid));
  }
  for (const std::string& step : steps) {
    const std::filesystem::path csv = fields / ("step-" + step + "-box-forces.csv");
    const bool reached = std::filesystem::exists(csv);
    any = any || reached;
    const auto roses = readBoxForcesCsv(csv);
    std::size_t i = 0;
    for (const auto& [name, box] : samplingBoxes(settings, Vec2{0.0, 0.0}, Vec2{0.0, 0.0})) {
      RosePlot rose;
      rose.title = stepTitle(step, fields / "steps.csv");
      rose.colour = boxColour(name);
      rose.emptyNote = reached ? "no contacts in the box" : "not reached";
      for (const auto& [box2, vectors] : roses)
        if (box2 == name) rose.vectors = vectors;
      if (rose.vectors.size() >= 2) {
        const GaussianFit fit = fitGaussian(rose.vectors);
        rose.ellipse =
            Ellipse{fit.mean, 0.5 * fit.majorAxisLength, 0.5 * fit.minorAxisLength, fit.orientationDeg};
      }
      grids[i++].panels.push_back(std::move(rose));
    }
  }
  if (!any) return {};
  std::vector<RosePlot> all;
  for (const RoseGrid& grid : grids) all.insert(all.end(), grid.panels.begin(), grid.panels.end());
  const double extent = commonRoseExtent(all);
  char scale[120];
  std::snprintf(scale, sizeof(scale), "; all roses of the run on one scale, ±%.3g N", extent);
  for (RoseGrid& grid : grids) {
    grid.extent = extent;
    grid.title += scale;
  }
  return grids;
}

void drawRoseFigures(const RecordSettings& settings, const std::filesystem::path& fields,
                     const std::filesystem::path& figures) {
  const std::vector<RoseGrid> grids = roseFigures(settings, fields);
  if (grids.empty()) return;
  std::filesystem::create_directories(figures);
  std::size_t i = 0;
  for (const auto& [name, box] : samplingBoxes(settings, Vec2{0.0, 0.0}, Vec2{0.0, 0.0}))
    drawRoseGrid(grids[i++], figures / ("rose_box_" + name + ".png"));
}

std::vector<double> unwrappedOrientationDeg(const std::vector<double>& phiDeg) {
  std::vector<double> out = phiDeg;
  // An axis at phi is also the axis at phi +- 180: each value takes the half turn nearest
  // the last finite one, so that a box turning through 0/180 stays one curve.
  double previous = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> finite;
  for (double& v : out) {
    if (!std::isfinite(v)) continue;
    if (std::isfinite(previous)) v -= 180.0 * std::round((v - previous) / 180.0);
    previous = v;
    finite.push_back(v);
  }
  if (finite.empty()) return out;
  // Whole half turns put the median in [0, 180), where a reader looks for an angle from +x.
  const auto middle = finite.begin() + static_cast<std::ptrdiff_t>(finite.size() / 2);
  std::nth_element(finite.begin(), middle, finite.end());
  const double shift = -180.0 * std::floor(*middle / 180.0);
  for (double& v : out)
    if (std::isfinite(v)) v += shift;
  return out;
}

std::vector<LinePlot> directionEvolutionAxes() {
  LinePlot phi{
      "a) Orientation φ of the force ellipse's major axis (unwrapped)", "Δh (mm)", "φ from +x (°)", {}, {}};
  // The guides at 0, 90 and 180 degrees also keep that range in view; an unwrapped box may
  // run past it.
  phi.horizontalLines = {0.0, 90.0, 180.0};
  phi.yTickStep = 45.0;
  // Log scale: a box with two contacts has a needle of an ellipse (e up to 1e5 and more),
  // which on a linear axis flattens every other box's curve.
  LinePlot elongation{"b) Elongation e = long axis / short axis (log scale)", "Δh (mm)", "e (−)", {}, {}};
  elongation.yLog = true;
  LinePlot major{"c) Long axis of the force ellipse (95 % contour)", "Δh (mm)", "long axis (N)", {}, {}};
  return {phi, elongation, major};
}

std::vector<LinePlot> directionEvolutionPanels(const std::vector<BoxSeries>& boxSeries) {
  std::vector<LinePlot> panels = directionEvolutionAxes();
  LinePlot& phi = panels[0];
  LinePlot& elongation = panels[1];
  LinePlot& major = panels[2];
  for (const BoxSeries& box : boxSeries) {
    const Rgb colour = boxColour(box.box);
    const std::vector<double> dhMm = inMm(box.dh);
    phi.series.push_back(
        {box.label(), dhMm, unwrappedOrientationDeg(box.phiDeg), LineStyle::Markers, colour});
    elongation.series.push_back({box.label(), dhMm, box.elongation, LineStyle::Line, colour});
    major.series.push_back({box.label(), dhMm, box.majorAxis, LineStyle::Line, colour});
  }
  return panels;
}

void drawDirectionEvolution(const std::vector<BoxSeries>& boxSeries, const std::filesystem::path& png) {
  plotPanels(directionEvolutionPanels(boxSeries), kSingleColumnPt, kDirectionEvolutionHeightPt, png);
}

LinePlot coordinationPlot(const std::vector<BoxSeries>& boxSeries) {
  // A box that held fewer than kFewGrainsInBox grains carries its grain range in the
  // legend, and the title says what that means (shrunk to fit the column when it is long).
  LinePlot coordination{
      "Coordination number in the sampling boxes", "Δh (mm)", "Z (contacts per grain)", {}, {}};
  bool anyFew = false;
  for (const BoxSeries& box : boxSeries) {
    coordination.series.push_back(
        {box.label(), inMm(box.dh), box.coordinationNumber, LineStyle::Line, boxColour(box.box)});
    anyFew = anyFew || box.fewGrains();
  }
  if (anyFew) coordination.title += " (< " + std::to_string(kFewGrainsInBox) + " grains: unreliable)";
  return coordination;
}

LinePlot frictionPlot(const std::vector<BoxSeries>& boxSeries) {
  LinePlot friction{
      "Effective friction in the sampling boxes", "Δh (mm)", "μ_{eff} = med(|F_{T}|/F_{N}) / μ", {}, {}};
  for (const BoxSeries& box : boxSeries)
    friction.series.push_back(
        {box.label(), inMm(box.dh), box.effectiveFriction, LineStyle::Line, boxColour(box.box)});
  return friction;
}

LinePlot downflowPlot(const std::vector<BoxSeries>& boxSeries) {
  char title[128];
  std::snprintf(title, sizeof(title), "Down-flow N_{down} |v_{y}<0| in the boxes (mean ± std, %zu records)",
                2 * kDownflowHalfWindow + 1);
  LinePlot downflow{title, "Δh (mm)", "N_{down} |v_{y}| (m/s)", {}, {}};
  for (const BoxSeries& box : boxSeries) {
    // Box c rides on the plate and moves up with it: the paper leaves it out.
    if (box.box == "c") continue;
    // The moving mean and one moving standard deviation about it: single records jump
    // with each discrete flow event.
    const MovingStatistics moving = movingMeanStd(box.downflow, kDownflowHalfWindow);
    Series curve{box.label(), inMm(box.dh), moving.mean, LineStyle::Line, boxColour(box.box)};
    for (std::size_t i = 0; i < moving.mean.size(); ++i) {
      curve.bandLow.push_back(moving.mean[i] - moving.std[i]);
      curve.bandHigh.push_back(moving.mean[i] + moving.std[i]);
    }
    downflow.series.push_back(std::move(curve));
  }
  return downflow;
}

void drawRunFigures(const std::vector<DrivenBodyRecord>& records, const ForceCurveReport& report,
                    const RecordSettings& settings, const std::filesystem::path& boxesCsv,
                    const std::filesystem::path& fields, const std::filesystem::path& figures) {
  std::filesystem::create_directories(figures);
  std::vector<double> dh, force, alpha, alphaEdge, alphaPlate, dForce;
  for (const DrivenBodyRecord& r : records) {
    dh.push_back(r.dh);
    force.push_back(r.forceY);
    alpha.push_back(r.alphaDeg);
    alphaEdge.push_back(r.alphaEdgeDeg);
    alphaPlate.push_back(r.alphaPlateDeg);
    dForce.push_back(r.dForce);
  }
  drawForceDisplacement(dh, force, report, figures / "force_displacement.png", fieldSteps(settings));

  const std::vector<double> dhMm = inMm(dh);
  LinePlot alphaPlot{
      "Cone side angle (positive: inward)",
      "Δh (mm)",
      "α (°)",
      {{"α (mean corners)", dhMm, alpha, LineStyle::Markers, std::nullopt},
       {"α_{edge} (outermost corners)", dhMm, alphaEdge, LineStyle::Markers, std::nullopt},
       {"α_{plate} (plate corner to top mean)", dhMm, alphaPlate, LineStyle::Markers, std::nullopt}},
      {}};
  plotLines(alphaPlot, figures / "alpha.png");
  LinePlot forcePlot{"Force-weighted distance of plate contacts from its centre",
                     "Δh (mm)",
                     "d_{force} (half plate widths)",
                     {{"d_{force}", dhMm, dForce, LineStyle::Line, std::nullopt}},
                     {}};
  plotLines(forcePlot, figures / "d_force.png");

  // Per box from boxes.csv: Z, and mu_eff and the down-flow, the paper's "Mobilization of
  // friction" and "Particle flow" figures.
  const std::vector<BoxSeries> boxSeries = readBoxesCsv(boxesCsv);
  plotLines(coordinationPlot(boxSeries), figures / "coordination.png");
  plotLines(frictionPlot(boxSeries), figures / "mu_eff.png");
  plotLines(downflowPlot(boxSeries), figures / "downflow.png");
  drawDirectionEvolution(boxSeries, figures / "direction_evolution.png");
  drawRoseFigures(settings, fields, figures);
}

void useVelocityKey(GrainPicture& picture) {
  picture.colourMap = ColourMap::CoMoving;
  picture.valueMin = -1.0;
  picture.valueMax = 2.0;
  picture.centre = 1.0;
  picture.colourBarLabel = "v_{y} / v_{plate} (−)";
}

}  // namespace polydem::app
