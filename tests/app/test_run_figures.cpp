// The run's figures as the command line composes them (apps/polydem/run_figures.cpp):
// the box-location picture outlines exactly the sampling boxes of samplingBoxes,
// the roses of a run share one scale, the largest force of any box at any step, every
// figure of the boxes draws a box in its one colour, and the orientation phi is unwrapped.
#include "run_figures.hpp"

#include "figures/figures.hpp"
#include "geometry/convex_polygon.hpp"
#include "io/csv_table.hpp"
#include "io/files.hpp"
#include "measure/sampling_boxes.hpp"
#include "world/world.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace polydem::app {
namespace {

namespace fs = std::filesystem;

RecordSettings smallConfig() {
  RecordSettings config;
  config.boxWidth = 0.4;
  config.plateWidth = 0.1;  // s = 0.25: boxes of 0.025 m
  return config;
}

bool sameColour(Rgb a, Rgb b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

TEST(BoxColours, EveryBoxOfTheDefinitionHasItsOwnColour) {
  const auto boxes = samplingBoxes(smallConfig(), Vec2{0.0, 0.0}, Vec2{0.1, 0.01});
  ASSERT_EQ(boxes.size(), kBoxColours.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    EXPECT_EQ(kBoxColours[i].box, boxes[i].first);
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_FALSE(sameColour(kBoxColours[i].colour, kBoxColours[j].colour)) << i << " " << j;
    EXPECT_FALSE(sameColour(kBoxColours[i].colour, kUnknownBoxColour)) << i;
  }
  EXPECT_TRUE(sameColour(boxColour("2"), kBoxColours[1].colour));
  EXPECT_TRUE(sameColour(boxColour("not a box"), kUnknownBoxColour));
}

/// boxes.csv's series of every box of the definition, in an order other than theirs (so
/// that a colour by position would show), with a few rows of made-up values.
std::vector<BoxSeries> everyBoxSeries() {
  std::vector<BoxSeries> series;
  for (const char* name : {"b", "3", "c", "1", "2"}) {
    BoxSeries s;
    s.box = name;
    s.dh = {0.0, 0.001, 0.002};
    s.coordinationNumber = {3.0, 3.5, 4.0};
    s.grains = {30, 30, 30};
    s.effectiveFriction = {0.2, 0.4, 0.5};
    s.downflow = {0.0, 0.01, 0.02};
    s.contacts = {40, 40, 40};
    s.phiDeg = {10.0, 175.0, 5.0};
    s.elongation = {1.5, 2.4e5, 3.0};
    s.majorAxis = {10.0, 20.0, 30.0};
    series.push_back(std::move(s));
  }
  return series;
}

/// Each curve of `plot` is in the colour of the box its legend names ("box 1").
void expectBoxColours(const LinePlot& plot, std::size_t curves) {
  EXPECT_EQ(plot.series.size(), curves) << plot.title;
  for (const Series& s : plot.series) {
    ASSERT_TRUE(s.name.starts_with("box ")) << s.name;
    ASSERT_TRUE(s.colour.has_value()) << plot.title << ": " << s.name;
    EXPECT_TRUE(sameColour(*s.colour, boxColour(s.name.substr(4)))) << plot.title << ": " << s.name;
  }
}

TEST(BoxColours, EveryFigureOfTheBoxesDrawsEachBoxInItsColour) {
  const std::vector<BoxSeries> series = everyBoxSeries();
  expectBoxColours(coordinationPlot(series), 5);
  expectBoxColours(frictionPlot(series), 5);
  expectBoxColours(downflowPlot(series), 4);  // not box c
  for (const LinePlot& panel : directionEvolutionPanels(series)) expectBoxColours(panel, 5);
}

TEST(DirectionEvolution, OrientationIsUnwrappedByHalfTurnsAndCentredOnItsMedian) {
  const double nan = std::nan("");
  auto expectSeries = [](const std::vector<double>& got, const std::vector<double>& expected) {
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      if (std::isnan(expected[i]))
        EXPECT_TRUE(std::isnan(got[i])) << i;
      else
        EXPECT_NEAR(got[i], expected[i], 1e-12) << i;
    }
  };
  // Through 180/0 and back, across a gap: one curve; its median (182) moved into [0, 180).
  expectSeries(unwrappedOrientationDeg({170.0, 178.0, 3.0, 10.0, nan, 175.0, 2.0}),
               {-10.0, -2.0, 3.0, 10.0, nan, -5.0, 2.0});
  // Through 0 downwards: the median (2) is already in [0, 180).
  expectSeries(unwrappedOrientationDeg({5.0, 2.0, 179.0, 176.0}), {5.0, 2.0, -1.0, -4.0});
  // Steps below 90 degrees are turns of the axis, not wraps.
  expectSeries(unwrappedOrientationDeg({10.0, 50.0, 90.0, 130.0, 170.0}), {10.0, 50.0, 90.0, 130.0, 170.0});
  expectSeries(unwrappedOrientationDeg({nan, nan}), {nan, nan});
  EXPECT_TRUE(unwrappedOrientationDeg({}).empty());

  const std::vector<LinePlot> panels = directionEvolutionPanels(everyBoxSeries());
  ASSERT_EQ(panels.size(), 3u);
  expectSeries(panels[0].series[0].y, {10.0, -5.0, 5.0});  // 175 is -5 beside 10 and 5
  EXPECT_FALSE(panels[0].yRange.has_value());              // an unwrapped box may leave [0, 180]
  EXPECT_TRUE(panels[1].yLog);                             // e spans decades
  EXPECT_FALSE(panels[2].yLog);
}

TEST(RunFigures, BoxLocationPictureOutlinesEverySamplingBoxOfTheDefinition) {
  const RecordSettings config = smallConfig();
  WorldSettings settings;
  settings.gravity = {0.0, 0.0};
  World world(settings);
  world.addWall(rectangle({0.0, -0.02}, {0.4, 0.0}));
  const std::uint32_t plate = world.addDrivenBody(rectangle({0.15, 0.1}, {0.25, 0.11}), {0.0, 0.01});
  const ConvexPolygon square = rectangle({-0.005, -0.005}, {0.005, 0.005});
  const std::uint32_t first = world.addGrain(square, {0.1, 0.05}, 0.0, 1000.0);
  const std::uint32_t second = world.addGrain(square, {0.3, 0.15}, 0.0, 1000.0);

  // The pull start's grains table as the run writes it (measure/field_steps.hpp).
  const CsvTable table =
      CsvTable::parse("tag,x_m,y_m,vy_relative,rotation_rad,contacts\n" + std::to_string(first) +
                      ",0.1,0.05,0,0,0\n" + std::to_string(second) + ",0.3,0.15,0,0,0\n");
  const StepGrains grains =
      grainsAtStep(world, RotationReference::of(world), table, 0.0, std::numeric_limits<double>::infinity());
  const auto [lo, hi] = plateRectangle(world, plate);
  const GrainPicture picture = boxLocationPicture(grains, lo, hi, config);
  const auto boxes = samplingBoxes(config, world, plate);
  ASSERT_EQ(boxes.size(), 5u);
  ASSERT_EQ(picture.outlines.size(), boxes.size() + 1);  // and the dashed centre line
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const auto& [name, box] = boxes[i];
    const Outline& o = picture.outlines[i];
    EXPECT_EQ(o.label, name);
    EXPECT_TRUE(sameColour(o.colour, boxColour(name))) << name;
    ASSERT_EQ(o.corners.size(), 4u);
    for (const Vec2& c : o.corners) {
      EXPECT_TRUE(c.x == box.xMin || c.x == box.xMax) << name;
      EXPECT_TRUE(c.y == box.yMin || c.y == box.yMax) << name;
    }
    EXPECT_EQ(o.corners[0].x, box.xMin);
    EXPECT_EQ(o.corners[0].y, box.yMin);
    EXPECT_EQ(o.corners[2].x, box.xMax);
    EXPECT_EQ(o.corners[2].y, box.yMax);
  }
  // Box 1 sits on the plate's top right corner, box b on the bottom: the definitions.
  EXPECT_EQ(boxes[0].first, "1");
  EXPECT_DOUBLE_EQ(boxes[0].second.xMin, 0.25);
  EXPECT_DOUBLE_EQ(boxes[0].second.yMin, 0.11);
  EXPECT_DOUBLE_EQ(boxes[0].second.xMax, 0.275);
  EXPECT_EQ(boxes[4].first, "b");
  EXPECT_DOUBLE_EQ(boxes[4].second.yMin, 0.0);
  EXPECT_EQ(picture.polygons.size(), 2u);       // the grains
  EXPECT_EQ(picture.solidPolygons.size(), 2u);  // the wall and the plate
  EXPECT_FALSE(picture.colourBar);
}

TEST(RunFigures, FieldStepsRebuildEachStepsGrainsFromTodaysShapesOnOneForceScale) {
  const RecordSettings config = smallConfig();
  WorldSettings settings;
  settings.gravity = {0.0, 0.0};
  World world(settings);
  world.addWall(rectangle({0.0, -0.02}, {0.4, 0.0}));
  world.addDrivenBody(rectangle({0.15, 0.1}, {0.25, 0.11}), {0.0, 0.01});
  const std::uint32_t grain =
      world.addGrain(rectangle({-0.005, -0.005}, {0.005, 0.005}), {0.1, 0.15}, 0.0, 1000.0);
  const RotationReference reference = RotationReference::of(world);  // rotation now: 0
  const fs::path fields = fs::temp_directory_path() / ("polydem_field_steps_" + std::to_string(::getpid()));
  fs::create_directories(fields);
  // Step I (dh 1 mm): the grain elsewhere, turned by 45 degrees since; step II (dh 3 mm,
  // now) where it is. Chains of 10 N and 40 N: one width scale, 40 N the widest.
  writeFileAtomically(fields / "steps.csv",
                      "step,nominal_dh_m,dh_m,time_s\nI,0.001,0.001,0.1\nII,0.003,0.003,0.3\n");
  writeFileAtomically(fields / "step-I-grains.csv", "tag,x_m,y_m,vy_relative,rotation_rad,contacts\n" +
                                                        std::to_string(grain) +
                                                        ",0.2,0.14,1.5,0.785398163397,1\n");
  writeFileAtomically(fields / "step-II-grains.csv", "tag,x_m,y_m,vy_relative,rotation_rad,contacts\n" +
                                                         std::to_string(grain) + ",0.1,0.15,0.5,0,1\n");
  writeFileAtomically(
      fields / "step-I-chains.csv",
      "xa_m,ya_m,x_contact_m,y_contact_m,xb_m,yb_m,normal_force_N\n0.2,0.04,0.2,0.035,0.2,0.035,10\n");
  writeFileAtomically(
      fields / "step-II-chains.csv",
      "xa_m,ya_m,x_contact_m,y_contact_m,xb_m,yb_m,normal_force_N\n0.1,0.05,0.1,0.045,0.1,0.045,40\n");
  const double now = 0.003;  // the plate's dh now: that of step II
  const GrainPanels figure = fieldStepsFigure(world, config, now, reference, fields);
  ASSERT_EQ(figure.panels.size(), 2u);
  const GrainPicture& first = figure.panels[0];
  EXPECT_EQ(first.title, "I: Δh = 1 mm");
  ASSERT_EQ(first.polygons.size(), 1u);
  EXPECT_DOUBLE_EQ(first.values[0], 1.5);
  double right = -1.0;
  for (const Vec2& c : first.polygons[0]) right = std::max(right, c.x);
  EXPECT_NEAR(right, 0.2 + 0.005 * std::sqrt(2.0), 1e-9);  // a square turned by 45 degrees
  // The plate 2 mm lower at step I than now (and below the ceiling the walls are cut at).
  double plateTop = -1.0;
  for (const auto& solid : first.solidPolygons)
    for (const Vec2& c : solid)
      if (c.x > 0.14 && c.x < 0.26) plateTop = std::max(plateTop, c.y);
  EXPECT_NEAR(plateTop, 0.108, 1e-12);
  // One force scale: 40 N of step II is the widest line of both panels, and both keys agree.
  // Each chain ends at a wall (recorded as the contact point itself): one segment each.
  ASSERT_EQ(first.segments.size(), 1u);
  ASSERT_EQ(figure.panels[1].segments.size(), 1u);
  EXPECT_LT(first.segments[0].widthPt, figure.panels[1].segments[0].widthPt);
  ASSERT_TRUE(first.segmentKey && figure.panels[1].segmentKey);
  EXPECT_EQ(first.segmentKey->samples.back().second, "40 N");
  EXPECT_DOUBLE_EQ(figure.panels[1].segmentKey->samples.back().first, figure.panels[1].segments[0].widthPt);
  drawFieldStepsFigure(world, config, now, reference, fields, fields / "fields_steps.png");
  EXPECT_TRUE(fs::exists(fields / "fields_steps.png"));
  EXPECT_TRUE(fs::exists(fields / "fields_steps.pdf"));
  EXPECT_TRUE(fs::exists(fields / "fields_steps.svg"));
  std::error_code ignored;
  fs::remove_all(fields, ignored);
}

class RoseFigures : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("polydem_rose_figures_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  fs::path dir_;
};

TEST_F(RoseFigures, AllBoxesAndStepsShareTheLargestForceOfTheRun) {
  const RecordSettings config = smallConfig();
  // Step 0: box 1 has F up to 30 N; step II: box c has the run's largest, |F_y| = 250 N;
  // steps I, III-V were not reached (no file).
  writeFileAtomically(dir_ / "step-0-box-forces.csv", "box,fx_N,fy_N\n1,30,-10\n1,-30,10\n2,5,5\n2,-5,-5\n");
  writeFileAtomically(dir_ / "step-II-box-forces.csv",
                      "box,fx_N,fy_N\nc,20,250\nc,-20,-250\n3,1,2\n3,-1,-2\n");
  writeFileAtomically(dir_ / "steps.csv", "step,nominal_dh_m,dh_m,time_s\nII,0.0025,0.0026,0.26\n");
  const std::vector<RoseGrid> grids = roseFigures(config, dir_);
  ASSERT_EQ(grids.size(), 5u);  // boxes 1, 2, 3, c, b
  std::vector<RosePlot> all;
  for (const RoseGrid& grid : grids) {
    ASSERT_EQ(grid.panels.size(), 6u);  // steps 0, I..V
    all.insert(all.end(), grid.panels.begin(), grid.panels.end());
  }
  // The largest is the ellipse's reach or 250 N, whichever is more, plus 10 %.
  const double expected = commonRoseExtent(all);
  EXPECT_GE(expected, 1.1 * 250.0);
  for (const RoseGrid& grid : grids) {
    EXPECT_DOUBLE_EQ(grid.extent, expected);
    EXPECT_NE(grid.title.find("one scale"), std::string::npos) << grid.title;
  }
  // Box 1 at step 0 holds its two vectors; box c at step II its two; step I not reached.
  EXPECT_EQ(grids[0].panels[0].vectors.size(), 2u);
  EXPECT_EQ(grids[3].panels[2].vectors.size(), 2u);
  EXPECT_EQ(grids[3].panels[2].title, "II: Δh = 2.6 mm");
  EXPECT_TRUE(grids[0].panels[1].vectors.empty());
  EXPECT_EQ(grids[0].panels[1].emptyNote, "not reached");
  EXPECT_EQ(grids[4].panels[0].emptyNote, "no contacts in the box");  // b at step 0
  // Each box's points in its colour, in every panel.
  const auto boxes = samplingBoxes(config, Vec2{0.0, 0.0}, Vec2{0.0, 0.0});
  for (std::size_t i = 0; i < grids.size(); ++i)
    for (const RosePlot& rose : grids[i].panels)
      EXPECT_TRUE(sameColour(rose.colour, boxColour(boxes[i].first))) << boxes[i].first;

  drawRoseFigures(config, dir_, dir_ / "figures");
  for (const char* name : {"1", "2", "3", "c", "b"}) {
    const fs::path png = dir_ / "figures" / ("rose_box_" + std::string(name) + ".png");
    EXPECT_GT(fs::file_size(png), 1000u);
    EXPECT_GT(fs::file_size(pdfBeside(png)), 1000u);
    EXPECT_GT(fs::file_size(svgBeside(png)), 1000u);
  }
}

TEST_F(RoseFigures, ForceDisplacementIsAgainstDhInMillimetresInThreeFormats) {
  std::vector<double> dh, force;
  for (int i = 0; i <= 100; ++i) {
    dh.push_back(0.002 * i);  // m
    force.push_back(3000.0 * (1.0 - std::exp(-dh.back() / 0.01)) + 8000.0 * dh.back());
  }
  const fs::path png = dir_ / "force_displacement.png";
  drawForceDisplacement(dh, force, ForceCurveReport{}, png, {{"I", 0.01}, {"II", 0.05}});
  ASSERT_TRUE(fs::exists(png));
  const std::vector<char> pdf = readFile(pdfBeside(png));
  EXPECT_TRUE(std::string(pdf.begin(), pdf.end()).starts_with("%PDF-"));
  const std::vector<char> bytes = readFile(svgBeside(png));
  const std::string svg(bytes.begin(), bytes.end());
  // The x axis' label names millimetres (no "(x10^-2)" factor on metres), in the SVG's
  // description of its axes; the figure is one journal column wide.
  const std::size_t desc = svg.find("<desc>");
  ASSERT_NE(desc, std::string::npos);
  const std::string description = svg.substr(desc, svg.find("</desc>") - desc);
  EXPECT_NE(description.find("x: Δh (mm)"), std::string::npos) << description;
  EXPECT_NE(description.find("y: F_y (N)"), std::string::npos) << description;
  EXPECT_NE(svg.find("width=\"241pt\""), std::string::npos);
}

TEST_F(RoseFigures, NoStepFileNoRoses) {
  EXPECT_TRUE(roseFigures(smallConfig(), dir_).empty());
  drawRoseFigures(smallConfig(), dir_, dir_ / "figures");
  EXPECT_FALSE(fs::exists(dir_ / "figures"));
}

}  // namespace
}  // namespace polydem::app
