#include "run_figures.hpp"

#include "analysis/fields.hpp"
#include "io/figures.hpp"
#include "io/pullout_measurements.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

namespace polydem::app {
namespace {

std::vector<Vec2> corners(const World& world, std::uint32_t tag) { return world.worldShape(tag).vertices; }

/// Distinct colours of the sampling boxes' outlines, in the order of their definition.
constexpr Rgb kBoxColours[] = {
    {0.84, 0.15, 0.16}, {0.12, 0.47, 0.71}, {0.58, 0.40, 0.74}, {0.17, 0.63, 0.17}, {1.00, 0.50, 0.05}};

/// "step II, dh = 0.0125 m" from fields/steps.csv (the dh of the state measured), or
/// "step 0 (pull start)"; a step without a row gets its name only.
std::string stepTitle(const std::string& step, const std::filesystem::path& stepsCsv) {
  if (step == PulloutMeasurements::kPullStartStep) return "0: pull start, dh = 0 m";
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
    return step + ": dh = " + row.substr(b + 1, c - b - 1) + " m";
  }
  return step;
}

}  // namespace

void drawStepFigures(const World& world, std::uint32_t /*plateTag*/, const RunConfig& config,
                     const PulloutMeasurements::FieldStep& fieldStep, const RotationReference& reference,
                     const std::filesystem::path& figures) {
  std::filesystem::create_directories(figures);
  const std::string& step = fieldStep.name;
  // The state's own dh: the first record (or snapshot) at or past the step's nominal dh.
  const double dh = fieldStep.dh;
  char title[200];
  // Porosity per grain: of the cell (one mean diameter) its centroid lies in.
  const PulloutMeasurements measurements(config, {});
  const PorosityField field = measurements.bedPorosity(world);
  const double cell = field.cellSize;
  const int nx = field.nx;
  const int ny = field.ny;
  double top = 0.0;
  for (std::uint32_t tag : world.tags())
    if (world.body(tag).motion == Motion::Dynamic) top = std::max(top, world.body(tag).position.y);

  GrainPicture porosity, velocity, rotation;
  for (GrainPicture* p : {&porosity, &velocity, &rotation}) p->width = 1100;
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
    const double width = maxForce > 0 ? 0.3 + 3.7 * c.normalForce / maxForce : 1.0;
    if (a.motion == Motion::Dynamic) velocity.segments.push_back({a.position, c.point, width});
    if (b.motion == Motion::Dynamic) velocity.segments.push_back({c.point, b.position, width});
  }
  std::snprintf(title, sizeof(title), "Porosity at dh = %.4g m (step %s)", dh, step.c_str());
  porosity.title = title;
  porosity.colourMap = ColourMap::Sequential;
  porosity.valueMin = 0.0;
  porosity.valueMax = 0.5;
  porosity.colourBarLabel = "porosity n (-)";
  drawGrains(porosity, figures / ("porosity_step_" + step + ".png"));

  std::snprintf(title, sizeof(title), "Vertical velocity and force chains at dh = %.4g m (step %s)", dh,
                step.c_str());
  velocity.title = title;
  velocity.colourMap = ColourMap::Diverging;
  velocity.valueMin = -1.0;
  velocity.valueMax = 2.0;
  velocity.centre = 0.0;
  velocity.colourBarLabel = "v_y / v_plate (-)";
  drawGrains(velocity, figures / ("velocity_step_" + step + ".png"));

  double largest = 0.1;
  for (double v : rotation.values) largest = std::max(largest, std::abs(v));
  std::snprintf(title, sizeof(title), "Rotation since the pull started, at dh = %.4g m (step %s)", dh,
                step.c_str());
  rotation.title = title;
  rotation.colourMap = ColourMap::Diverging;
  rotation.valueMin = -std::min(largest, 3.2);
  rotation.valueMax = std::min(largest, 3.2);
  rotation.colourBarLabel = "rotation since pull start (rad), CCW > 0";
  drawGrains(rotation, figures / ("rotation_step_" + step + ".png"));
}

void drawForceDisplacement(const std::vector<double>& dh, const std::vector<double>& force,
                           const ForceCurveReport& report, const std::filesystem::path& png,
                           const std::vector<std::pair<std::string, double>>& steps) {
  const double end = dh.empty() ? 0.0 : dh.back();
  LinePlot curve;
  for (const auto& [name, at] : steps)
    if (at <= end) curve.marks.push_back({at, name});
  curve.title = "Pullout force against plate displacement";
  curve.xLabel = "dh (m)";
  curve.yLabel = "F_y (N)";
  curve.series.push_back({"F_y", dh, force, LineStyle::Line, std::nullopt});
  if (report.phases.smoothed.size() == dh.size() && !dh.empty()) {
    char name[96];
    if (report.phases.windowGrowth > 0.0)
      std::snprintf(name, sizeof(name), "smoothed (window %.3g dh, %.3g-%.3g m)", report.phases.windowGrowth,
                    report.phases.window, report.phases.maxWindow);
    else
      std::snprintf(name, sizeof(name), "smoothed (window %.3g m)", report.phases.window);
    curve.series.push_back({name, dh, report.phases.smoothed, LineStyle::Line, Rgb{0.1, 0.1, 0.1}});
  }
  const PhaseAnalysis& p = report.phases;
  if (p.found12) {
    curve.bands.push_back({0.0, p.dh12, {0.3, 0.45, 0.9}, 0.18, "phase 1 (concave)"});
    const double to = p.found23 ? p.dh23 : end;
    curve.bands.push_back({p.dh12, to, {0.95, 0.6, 0.2}, 0.18, "phase 2 (convex)"});
    if (p.found23) curve.bands.push_back({p.dh23, end, {0.3, 0.75, 0.3}, 0.18, "phase 3 (linear)"});
  }
  if (report.fit.valid) {
    const double x0 = report.fitRange.lo;
    const double x1 = std::min(report.fitRange.hi, end);
    curve.series.push_back(
        {"linear fit",
         {x0, x1},
         {report.fit.intercept + report.fit.slope * x0, report.fit.intercept + report.fit.slope * x1},
         LineStyle::Dashed,
         Rgb{0.85, 0.1, 0.1}});
  }
  plotLines(curve, png);
}

void drawPullStartFigures(const World& world, std::uint32_t plateTag, const RunConfig& config,
                          const PulloutMeasurements::FieldStep& step, const std::filesystem::path& figures) {
  std::filesystem::create_directories(figures);
  GrainPicture picture = boxLocationPicture(world, plateTag, config);
  char title[200];
  std::snprintf(title, sizeof(title),
                "Sampling boxes at the pull's start (dh = %.4g m): 1, 2, 3, c move with the plate", step.dh);
  picture.title = title;
  drawGrains(picture, figures / "box_locations.png");
}

GrainPicture boxLocationPicture(const World& world, std::uint32_t plateTag, const RunConfig& config) {
  GrainPicture picture;
  picture.width = 1100;
  picture.colourBar = false;
  double top = 0.0;
  for (std::uint32_t tag : world.tags())
    if (world.body(tag).motion == Motion::Dynamic) top = std::max(top, world.body(tag).position.y);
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
  std::size_t i = 0;
  for (const auto& [name, box] : boxes) {
    Outline o;
    o.corners = {{box.xMin, box.yMin}, {box.xMax, box.yMin}, {box.xMax, box.yMax}, {box.xMin, box.yMax}};
    o.label = name;
    o.colour = kBoxColours[i++ % std::size(kBoxColours)];
    picture.outlines.push_back(std::move(o));
  }
  // The centre of the plate and of the box, dashed (the paper's sample-box figure).
  Outline centre;
  centre.corners = {{0.5 * config.box.width, 0.0}, {0.5 * config.box.width, top}};
  centre.colour = {0.1, 0.1, 0.1};
  centre.widthPx = 1.5;
  centre.dashed = true;
  picture.outlines.push_back(std::move(centre));
  return picture;
}

std::vector<RoseGrid> roseFigures(const RunConfig& config, const std::filesystem::path& fields) {
  std::vector<std::string> steps{PulloutMeasurements::kPullStartStep};
  const PulloutMeasurements measurements(config, {});
  for (const auto& [name, dh] : measurements.fieldSteps()) steps.push_back(name);
  std::vector<RoseGrid> grids;
  bool any = false;
  for (const auto& [name, box] : measurements.boxes(Vec2{0.0, 0.0}, Vec2{0.0, 0.0})) {
    RoseGrid grid;
    grid.title = "Normal forces F_N n in box " + name + " (95 % ellipse in red)";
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
  std::snprintf(scale, sizeof(scale), "; all roses of the run on one scale, +-%.3g N", extent);
  for (RoseGrid& grid : grids) {
    grid.extent = extent;
    grid.title += scale;
  }
  return grids;
}

void drawRoseFigures(const RunConfig& config, const std::filesystem::path& fields,
                     const std::filesystem::path& figures) {
  const std::vector<RoseGrid> grids = roseFigures(config, fields);
  if (grids.empty()) return;
  std::filesystem::create_directories(figures);
  const PulloutMeasurements measurements(config, {});
  std::size_t i = 0;
  for (const auto& [name, box] : measurements.boxes(Vec2{0.0, 0.0}, Vec2{0.0, 0.0}))
    drawRoseGrid(grids[i++], figures / ("rose_box_" + name + ".png"));
}

void drawDirectionEvolution(const std::vector<BoxSeries>& boxSeries, const std::filesystem::path& png) {
  LinePlot phi{
      "a) Orientation phi of the force ellipse's major axis (from +x)", "dh (m)", "phi (deg)", {}, {}};
  phi.yRange = std::pair{0.0, 180.0};
  phi.horizontalLines = {90.0, 180.0};
  LinePlot elongation{
      "b) Elongation e = long axis / short axis of the force ellipse", "dh (m)", "e (-)", {}, {}};
  LinePlot major{"c) Length of the ellipse's long axis (95 % contour)", "dh (m)", "long axis (N)", {}, {}};
  std::size_t i = 0;
  for (const BoxSeries& box : boxSeries) {
    const Rgb colour = kBoxColours[i++ % std::size(kBoxColours)];
    phi.series.push_back({box.label(), box.dh, box.phiDeg, LineStyle::Markers, colour});
    elongation.series.push_back({box.label(), box.dh, box.elongation, LineStyle::Line, colour});
    major.series.push_back({box.label(), box.dh, box.majorAxis, LineStyle::Line, colour});
  }
  plotPanels({phi, elongation, major}, 1000, 1500, png);
}

void drawRunFigures(const std::vector<PulloutRecord>& records, const ForceCurveReport& report,
                    const RunConfig& config, const std::filesystem::path& boxesCsv,
                    const std::filesystem::path& fields, const std::filesystem::path& figures) {
  std::filesystem::create_directories(figures);
  std::vector<double> dh, force, alpha, alphaEdge, dForce;
  for (const PulloutRecord& r : records) {
    dh.push_back(r.dh);
    force.push_back(r.forceY);
    alpha.push_back(r.alphaDeg);
    alphaEdge.push_back(r.alphaEdgeDeg);
    dForce.push_back(r.dForce);
  }
  drawForceDisplacement(dh, force, report, figures / "force_displacement.png",
                        PulloutMeasurements(config, {}).fieldSteps());

  LinePlot alphaPlot{"Cone side angle (positive: inward)",
                     "dh (m)",
                     "alpha (deg)",
                     {{"alpha (mean corners)", dh, alpha, LineStyle::Markers, std::nullopt},
                      {"alpha_edge (outermost corners)", dh, alphaEdge, LineStyle::Markers, std::nullopt}},
                     {},
                     1000,
                     600};
  plotLines(alphaPlot, figures / "alpha.png");
  LinePlot forcePlot{"Force-weighted distance of plate contacts from its centre",
                     "dh (m)",
                     "d_force (half plate widths)",
                     {{"d_force", dh, dForce, LineStyle::Line, std::nullopt}},
                     {},
                     1000,
                     600};
  plotLines(forcePlot, figures / "d_force.png");

  // Z per box from boxes.csv; a box that held fewer than kFewGrainsInBox grains carries
  // its grain range in the legend, and the title says what that means (a longer title
  // is cut off at the image's 1000 px).
  LinePlot coordination{
      "Coordination number in the sampling boxes", "dh (m)", "Z (contacts per grain)", {}, {}, 1000, 600};
  bool anyFew = false;
  const std::vector<BoxSeries> boxSeries = readBoxesCsv(boxesCsv);
  for (const BoxSeries& box : boxSeries) {
    coordination.series.push_back(
        {box.label(), box.dh, box.coordinationNumber, LineStyle::Line, std::nullopt});
    anyFew = anyFew || box.fewGrains();
  }
  if (anyFew) coordination.title += " (< " + std::to_string(kFewGrainsInBox) + " grains: unreliable)";
  plotLines(coordination, figures / "coordination.png");

  // mu_eff and the down-flow per box, the paper's "Mobilization of friction" and
  // "Particle flow" figures. The down-flow leaves out box c, as the paper does: it
  // rides on the plate and moves up with it. Its curve is the moving mean over
  // kDownflowHalfWindow records either side (11 records) and the band one moving
  // standard deviation about it: single records jump with each discrete flow event.
  LinePlot friction{"Effective friction in the sampling boxes",
                    "dh (m)",
                    "mu_eff = med(|F_T|/F_N) / mu",
                    {},
                    {},
                    1000,
                    600};
  char title[128];
  std::snprintf(title, sizeof(title), "Down-flow N_down |v_y<0| in the boxes (mean -+ std over %zu records)",
                2 * kDownflowHalfWindow + 1);
  LinePlot downflow{title, "dh (m)", "N_down |v_y| (m/s)", {}, {}, 1000, 600};
  for (const BoxSeries& box : boxSeries) {
    friction.series.push_back({box.label(), box.dh, box.effectiveFriction, LineStyle::Line, std::nullopt});
    if (box.box == "c") continue;
    const MovingStatistics moving = movingMeanStd(box.downflow, kDownflowHalfWindow);
    Series curve{box.label(), box.dh, moving.mean, LineStyle::Line, std::nullopt};
    for (std::size_t i = 0; i < moving.mean.size(); ++i) {
      curve.bandLow.push_back(moving.mean[i] - moving.std[i]);
      curve.bandHigh.push_back(moving.mean[i] + moving.std[i]);
    }
    downflow.series.push_back(std::move(curve));
  }
  plotLines(friction, figures / "mu_eff.png");
  plotLines(downflow, figures / "downflow.png");
  drawDirectionEvolution(boxSeries, figures / "direction_evolution.png");
  drawRoseFigures(config, fields, figures);
}

}  // namespace polydem::app
