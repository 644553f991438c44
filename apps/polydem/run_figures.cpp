#include "run_figures.hpp"

#include "analysis/fields.hpp"
#include "figures/figures.hpp"
#include "io/pullout_measurements.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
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

/// "II: Δh = 12.5 mm" from fields/steps.csv (the dh of the state measured), or
/// "0: pull start, Δh = 0 mm"; a step without a row gets its name only.
std::string stepTitle(const std::string& step, const std::filesystem::path& stepsCsv) {
  if (step == PulloutMeasurements::kPullStartStep) return "0: pull start, Δh = 0 mm";
  std::ifstream in(stepsCsv);
  std::string row;
  std::getline(in, row);
  while (std::getline(in, row)) {
    if (!row.starts_with(step + ",")) continue;
    // step,nominal_dh_m,dh_m,time_s
    const std::size_t a = row.find(',');
    const std::size_t b = row.find(',', a + 1);
    const std::size_t c = row.find(',', b + 1);
    if (b == std::string::npos || c == std::string::npos) break;
    char text[96];
    std::snprintf(text, sizeof(text), "%s: Δh = %.4g mm", step.c_str(),
                  std::strtod(row.substr(b + 1, c - b - 1).c_str(), nullptr) * kMm);
    return text;
  }
  return step;
}

/// The comma-separated fields of each row of `csv` after its header; empty when the file
/// cannot be read.
std::vector<std::vector<std::string>> csvRows(const std::filesystem::path& csv) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::size_t start = 0;
    for (std::size_t comma = line.find(',');; comma = line.find(',', start)) {
      fields.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    rows.push_back(std::move(fields));
  }
  return rows;
}

double number(const std::string& field) {
  return field.empty() ? std::numeric_limits<double>::quiet_NaN() : std::strtod(field.c_str(), nullptr);
}

/// The dh (m) of `step` in steps.csv, NaN without a row.
double stepDh(const std::string& step, const std::filesystem::path& stepsCsv) {
  for (const auto& row : csvRows(stepsCsv))
    if (row.size() >= 3 && row[0] == step) return number(row[2]);
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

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
    for (const auto& row : csvRows(fields / ("step-" + step + "-chains.csv")))
      if (row.size() >= 7 && std::isfinite(number(row[6]))) largest = std::max(largest, number(row[6]));
  return largest;
}

GrainPanels fieldStepsFigure(const World& world, const PulloutConfig& config,
                             const PulloutMeasurements::FieldStep& current,
                             const RotationReference& reference, const std::filesystem::path& fields,
                             const std::vector<std::string>& only, double forceScale) {
  const std::filesystem::path stepsCsv = fields / "steps.csv";
  const double currentDh = stepDh(current.name, stepsCsv);
  const double dhNow = std::isfinite(currentDh) ? currentDh : current.dh;
  struct StepData {
    std::string name;
    std::vector<std::vector<std::string>> grains, chains;
    double dh = 0.0;
  };
  std::vector<StepData> steps;
  double maxForce = 0.0;
  double top = 0.0;
  std::vector<std::pair<std::string, double>> wanted = PulloutMeasurements(config, {}).fieldSteps();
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
    StepData step{name, csvRows(grains), csvRows(fields / ("step-" + name + "-chains.csv")),
                  stepDh(name, stepsCsv)};
    if (!std::isfinite(step.dh)) step.dh = nominal;
    for (const auto& row : step.chains)
      if (row.size() >= 7 && std::isfinite(number(row[6]))) maxForce = std::max(maxForce, number(row[6]));
    for (const auto& row : step.grains)
      if (row.size() >= 3 && std::isfinite(number(row[2]))) top = std::max(top, number(row[2]));
    steps.push_back(std::move(step));
  }
  if (steps.empty()) return {};
  if (forceScale > 0.0) maxForce = forceScale;

  std::set<std::uint32_t> present;
  for (std::uint32_t tag : world.tags()) present.insert(tag);
  GrainPanels figure;
  figure.title =
      "Vertical velocity v_{y} / v_{plate} and force chains at the steps, on one colour and force scale";
  for (const StepData& step : steps) {
    GrainPicture p;
    p.title = stepTitle(step.name, stepsCsv);
    useVelocityKey(p);
    if (maxForce > 0.0) p.segmentKey = chainKey(maxForce);
    // Each grain is rigid: its shape at the step is today's turned back by the rotation
    // between then and now about its centroid, moved to the centroid of then.
    for (const auto& row : step.grains) {
      if (row.size() < 5) continue;
      const auto tag = static_cast<std::uint32_t>(std::strtoul(row[0].c_str(), nullptr, 10));
      if (!present.contains(tag)) continue;
      const BodyState b = world.body(tag);
      if (b.motion != Motion::Dynamic) continue;
      const std::optional<double> now = reference.rotation(tag, b.angle);
      const double then = number(row[4]);
      const double turn = now && std::isfinite(then) ? then - *now : 0.0;
      const Vec2 centre{number(row[1]), number(row[2])};
      std::vector<Vec2> shape = corners(world, tag);
      for (Vec2& v : shape) {
        const Vec2 d{v.x - b.position.x, v.y - b.position.y};
        v = {centre.x + std::cos(turn) * d.x - std::sin(turn) * d.y,
             centre.y + std::sin(turn) * d.x + std::cos(turn) * d.y};
      }
      p.polygons.push_back(std::move(shape));
      p.values.push_back(number(row[3]));
    }
    for (std::uint32_t tag : world.tags()) {
      const BodyState b = world.body(tag);
      if (b.motion == Motion::Dynamic) continue;
      std::vector<Vec2> shape = corners(world, tag);
      // The plate was lower then by the displacement since; walls are cut above the bed.
      const double shift = b.motion == Motion::Driven ? step.dh - dhNow : 0.0;
      for (Vec2& v : shape) v.y = std::min(v.y + shift, top + 0.1 * config.box.width);
      p.solidPolygons.push_back(std::move(shape));
    }
    for (const auto& row : step.chains) {
      if (row.size() < 7) continue;
      const double width = chainWidthPt(number(row[6]), maxForce);
      const Vec2 a{number(row[0]), number(row[1])}, c{number(row[2]), number(row[3])},
          b{number(row[4]), number(row[5])};
      p.segments.push_back({a, c, width});
      p.segments.push_back({c, b, width});
    }
    figure.panels.push_back(std::move(p));
  }
  return figure;
}

void drawFieldStepsFigure(const World& world, const PulloutConfig& config,
                          const PulloutMeasurements::FieldStep& current, const RotationReference& reference,
                          const std::filesystem::path& fields, const std::filesystem::path& png) {
  const GrainPanels figure = fieldStepsFigure(world, config, current, reference, fields);
  if (!figure.panels.empty()) drawGrainPanels(figure, png);
}

void drawStepFigures(const World& world, std::uint32_t /*plateTag*/, const PulloutConfig& config,
                     const PulloutMeasurements::FieldStep& fieldStep, const RotationReference& reference,
                     const std::filesystem::path& figures) {
  std::filesystem::create_directories(figures);
  const std::string& step = fieldStep.name;
  // The state's own dh: the first record (or snapshot) at or past the step's nominal dh.
  const double dh = fieldStep.dh;
  char title[200];
  // Porosity per grain: the coarse-grained field at the cell its centroid lies in.
  const PulloutMeasurements measurements(config, {});
  const PorosityField field = measurements.bedPorosity(world);
  const double cell = field.cellSize;
  const int nx = field.nx;
  const int ny = field.ny;
  const double top = world.highestGrainCentre();

  GrainPicture porosity, velocity, rotation;
  double maxForce = 0.0;
  for (const ContactRecord& c : world.contacts()) maxForce = std::max(maxForce, c.normalForce);
  for (std::uint32_t tag : world.tags()) {
    const BodyState b = world.body(tag);
    if (b.motion != Motion::Dynamic) {
      // Walls are cut just above the bed, so the picture shows the grains, not the
      // empty upper part of the box. Clamping a rectangle's corners keeps it one.
      std::vector<Vec2> shape = corners(world, tag);
      const double ceiling = top + 0.1 * config.box.width;
      for (Vec2& v : shape) v.y = std::min(v.y, ceiling);
      for (GrainPicture* p : {&porosity, &velocity, &rotation}) p->solidPolygons.push_back(shape);
      continue;
    }
    const auto ix = std::clamp(static_cast<int>(b.position.x / cell), 0, nx - 1);
    const auto iy = std::clamp(static_cast<int>(b.position.y / cell), 0, ny - 1);
    for (GrainPicture* p : {&porosity, &velocity, &rotation}) p->polygons.push_back(corners(world, tag));
    porosity.values.push_back(field.cell(ix, iy));
    velocity.values.push_back(config.plate.velocity != 0.0 ? b.velocity.y / config.plate.velocity
                                                           : b.velocity.y);
    rotation.values.push_back(reference.rotation(tag, b.angle).value_or(0.0));
  }
  for (const ContactRecord& c : world.contacts()) {
    const BodyState a = world.body(c.tagA);
    const BodyState b = world.body(c.tagB);
    const double width = chainWidthPt(c.normalForce, maxForce);
    if (a.motion == Motion::Dynamic) velocity.segments.push_back({a.position, c.point, width});
    if (b.motion == Motion::Dynamic) velocity.segments.push_back({c.point, b.position, width});
  }
  if (maxForce > 0.0) velocity.segmentKey = chainKey(maxForce);
  std::snprintf(title, sizeof(title), "Porosity at Δh = %.4g mm (step %s)", dh * kMm, step.c_str());
  porosity.title = title;
  porosity.colourMap = ColourMap::Sequential;
  porosity.valueMin = 0.0;
  porosity.valueMax = 0.5;
  porosity.colourBarLabel = "porosity n (−)";
  drawGrains(porosity, figures / ("porosity_step_" + step + ".png"));

  std::snprintf(title, sizeof(title), "Vertical velocity and force chains at Δh = %.4g mm (step %s)",
                dh * kMm, step.c_str());
  velocity.title = title;
  useVelocityKey(velocity);
  drawGrains(velocity, figures / ("velocity_step_" + step + ".png"));

  double largest = 0.1;
  for (double v : rotation.values) largest = std::max(largest, std::abs(v));
  std::snprintf(title, sizeof(title), "Rotation since the pull started, at Δh = %.4g mm (step %s)", dh * kMm,
                step.c_str());
  rotation.title = title;
  rotation.colourMap = ColourMap::Diverging;
  rotation.valueMin = -std::min(largest, 3.2);
  rotation.valueMax = std::min(largest, 3.2);
  rotation.colourBarLabel = "rotation since pull start (rad), CCW > 0";
  drawGrains(rotation, figures / ("rotation_step_" + step + ".png"));
  drawFieldStepsFigure(world, config, fieldStep, reference, figures.parent_path() / "fields",
                       figures / "fields_steps.png");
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

void drawPullStartFigures(const World& world, std::uint32_t plateTag, const PulloutConfig& config,
                          const PulloutMeasurements::FieldStep& step, const std::filesystem::path& figures) {
  std::filesystem::create_directories(figures);
  GrainPicture picture = boxLocationPicture(world, plateTag, config);
  char title[200];
  std::snprintf(title, sizeof(title),
                "Sampling boxes at the pull's start (Δh = %.4g mm): 1, 2, 3, c move with the plate",
                step.dh * kMm);
  picture.title = title;
  drawGrains(picture, figures / "box_locations.png");
}

GrainPicture boxLocationPicture(const World& world, std::uint32_t plateTag, const PulloutConfig& config) {
  GrainPicture picture;
  picture.colourBar = false;
  double top = world.highestGrainCentre();
  const PulloutMeasurements measurements(config, {});
  const auto boxes = measurements.boxes(world, plateTag);
  for (const auto& [name, box] : boxes) top = std::max(top, box.yMax);
  for (std::uint32_t tag : world.tags()) {
    std::vector<Vec2> shape = corners(world, tag);
    if (world.body(tag).motion == Motion::Dynamic) {
      picture.polygons.push_back(std::move(shape));
      picture.values.push_back(std::numeric_limits<double>::quiet_NaN());  // grey
      continue;
    }
    const double ceiling = top + 0.1 * config.box.width;  // walls cut above the bed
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
  centre.corners = {{0.5 * config.box.width, 0.0}, {0.5 * config.box.width, top}};
  centre.colour = {0.1, 0.1, 0.1};
  centre.widthPt = 0.7;
  centre.dashed = true;
  picture.outlines.push_back(std::move(centre));
  return picture;
}

std::vector<RoseGrid> roseFigures(const PulloutConfig& config, const std::filesystem::path& fields) {
  std::vector<std::string> steps{PulloutMeasurements::kPullStartStep};
  const PulloutMeasurements measurements(config, {});
  for (const auto& [name, dh] : measurements.fieldSteps()) steps.push_back(name);
  std::vector<RoseGrid> grids;
  bool any = false;
  for (const auto& [name, box] : measurements.boxes(Vec2{0.0, 0.0}, Vec2{0.0, 0.0})) {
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
    for (const auto& [name, box] : measurements.boxes(Vec2{0.0, 0.0}, Vec2{0.0, 0.0})) {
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

void drawRoseFigures(const PulloutConfig& config, const std::filesystem::path& fields,
                     const std::filesystem::path& figures) {
  const std::vector<RoseGrid> grids = roseFigures(config, fields);
  if (grids.empty()) return;
  std::filesystem::create_directories(figures);
  const PulloutMeasurements measurements(config, {});
  std::size_t i = 0;
  for (const auto& [name, box] : measurements.boxes(Vec2{0.0, 0.0}, Vec2{0.0, 0.0}))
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
                    const PulloutConfig& config, const std::filesystem::path& boxesCsv,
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
  drawForceDisplacement(dh, force, report, figures / "force_displacement.png",
                        PulloutMeasurements(config, {}).fieldSteps());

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
  drawRoseFigures(config, fields, figures);
}

void useVelocityKey(GrainPicture& picture) {
  picture.colourMap = ColourMap::CoMoving;
  picture.valueMin = -1.0;
  picture.valueMax = 2.0;
  picture.centre = 1.0;
  picture.colourBarLabel = "v_{y} / v_{plate} (−)";
}

}  // namespace polydem::app
