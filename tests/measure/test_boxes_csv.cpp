// boxes.csv: its rows (grain count per box, no always-zero columns, an empty cell for an
// undefined elongation), its reader, and the warnings for boxes with a handful of grains.
#include "geometry/convex_polygon.hpp"
#include "measure/field_steps.hpp"
#include "measure/record_computes.hpp"
#include "measure/sampling_boxes.hpp"
#include "world/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace polydem {
namespace {

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = line.find(',', begin);
    out.push_back(line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (comma == std::string::npos) return out;
    begin = comma + 1;
  }
}

std::size_t columnOf(const std::string& name) {
  const std::vector<std::string> header = cells(kBoxesHeader);
  return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
}

GrainSample grainAt(std::uint32_t tag, Vec2 centre, double half = 0.01) {
  return {tag, rectangle(centre - Vec2{half, half}, centre + Vec2{half, half}), centre};
}

TEST(BoxesCsv, HeaderCarriesTheGrainCountAndNoAlwaysZeroColumns) {
  const std::vector<std::string> header = cells(kBoxesHeader);
  EXPECT_LT(columnOf("grains"), header.size());
  EXPECT_LT(columnOf("grains_counted"), header.size());
  EXPECT_LT(columnOf("elongation"), header.size());
  EXPECT_EQ(columnOf("force_mean_x_N"), header.size());
  EXPECT_EQ(columnOf("force_mean_y_N"), header.size());
  // mu_eff and the down-flow close the row, in this order.
  ASSERT_GE(header.size(), 2u);
  EXPECT_EQ(header[header.size() - 2], "mu_eff");
  EXPECT_EQ(header.back(), "downflow_m_s");
}

TEST(BoxesCsv, RowCarriesEffectiveFrictionAndDownflow) {
  const Box box{0.0, 0.0, 0.1, 0.1};
  std::vector<GrainSample> grains{grainAt(1, {0.03, 0.05}), grainAt(2, {0.05, 0.05}),
                                  grainAt(3, {0.07, 0.05})};
  grains[0].velocity = {0.0, -0.125};
  grains[2].velocity = {0.0, -0.5};
  // Both contacts at the Coulomb limit of mu = 0.5.
  const std::vector<ContactSample> sliding{{1, 2, {0.04, 0.05}, {1.0, 0.0}, 2.0, -1.0},
                                           {2, 3, {0.06, 0.05}, {1.0, 0.0}, 4.0, 2.0}};
  const std::vector<std::string> row =
      cells(formatBoxRow(0.5, 0.01, "1", boxStatistics(box, grains, sliding, 0.5)));
  ASSERT_EQ(row.size(), cells(kBoxesHeader).size());
  EXPECT_EQ(row[columnOf("mu_eff")], "1");
  EXPECT_EQ(row[columnOf("downflow_m_s")], "0.625");
  // No loaded contact: mu_eff is an empty cell; nothing moving down: 0.
  const std::vector<std::string> none =
      cells(formatBoxRow(0.5, 0.01, "1", boxStatistics(box, {grainAt(1, {0.03, 0.05})}, {}, 0.5)));
  EXPECT_EQ(none[columnOf("mu_eff")], "");
  EXPECT_EQ(none[columnOf("downflow_m_s")], "0");
}

TEST(BoxesCsv, RowHasTheGrainCountAndAnEmptyCellForAnUndefinedElongation) {
  const Box box{0.0, 0.0, 0.1, 0.1};
  const std::vector<GrainSample> grains{grainAt(1, {0.03, 0.05}), grainAt(2, {0.05, 0.05}),
                                        grainAt(3, {0.07, 0.05})};
  // One contact at an awkward angle: +F and -F lie on one line, so the ellipse has no
  // minor axis: the cell is empty, not the elongation of 1e8 that lambdaMin ~ eps lambdaMax
  // from rounding would give.
  const double angle = 0.3 * std::numbers::pi + 0.1;
  const Vec2 normal{std::cos(angle), std::sin(angle)};
  const std::vector<ContactSample> one{{1, 2, {0.04, 0.05}, normal, 3.7}};
  const BoxStatistics single = boxStatistics(box, grains, one);
  EXPECT_TRUE(std::isinf(single.fit.elongation)) << single.fit.elongation;
  const std::vector<std::string> row = cells(formatBoxRow(0.5, 0.01, "2", single));
  ASSERT_EQ(row.size(), cells(kBoxesHeader).size());
  EXPECT_EQ(row[columnOf("box")], "2");
  EXPECT_EQ(row[columnOf("grains")], "3");
  EXPECT_EQ(row[columnOf("contacts")], "1");
  EXPECT_EQ(row[columnOf("elongation")], "");

  // Two contacts at right angles with forces 2 and 1: e = 2.
  const std::vector<ContactSample> two{{1, 2, {0.04, 0.05}, {1.0, 0.0}, 2.0},
                                       {2, 3, {0.06, 0.05}, {0.0, 1.0}, 1.0}};
  const std::vector<std::string> defined =
      cells(formatBoxRow(0.5, 0.01, "2", boxStatistics(box, grains, two)));
  EXPECT_EQ(defined[columnOf("elongation")], "2");

  // No contacts at all: still a row, elongation empty.
  const std::vector<std::string> none = cells(formatBoxRow(0.5, 0.01, "b", boxStatistics(box, grains, {})));
  EXPECT_EQ(none[columnOf("elongation")], "");
  EXPECT_EQ(none[columnOf("coordination_number")], "0");
}

TEST(BoxesCsv, ReaderFindsColumnsByNameAndSkipsACutRow) {
  const std::string text = std::string(kBoxesHeader) +
                           "\n"
                           "0,0,1,25,20,3.5,0.2,40,10,1.5,2,0.75,0.125\n"
                           "0,0,b,4,2,2,0.3,3,0,,1,,0\n"
                           "0.1,0.001,1,30,28,3.75,0.2,40,10,1.5,2,0.5,0.25\n"
                           "0.1,0.001,b,11,9,2.5,0.3,3,0,,1,0.25,0\n"
                           "0.2,0.002,1,3";  // cut short by a kill
  const std::vector<BoxSeries> series = parseBoxesCsv(text);
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0].box, "1");
  EXPECT_EQ(series[0].dh, (std::vector<double>{0.0, 0.001}));
  EXPECT_EQ(series[0].coordinationNumber, (std::vector<double>{3.5, 3.75}));
  EXPECT_EQ(series[0].minGrains(), 25u);
  EXPECT_FALSE(series[0].fewGrains());
  EXPECT_EQ(series[0].label(), "box 1");
  EXPECT_EQ(series[1].box, "b");
  EXPECT_EQ(series[1].minGrains(), 4u);
  EXPECT_EQ(series[1].maxGrains(), 11u);
  EXPECT_TRUE(series[1].fewGrains());
  EXPECT_EQ(series[1].label(), "box b (4-11 grains)");
  EXPECT_EQ(series[0].effectiveFriction, (std::vector<double>{0.75, 0.5}));
  EXPECT_EQ(series[0].downflow, (std::vector<double>{0.125, 0.25}));
  ASSERT_EQ(series[1].effectiveFriction.size(), 2u);
  EXPECT_TRUE(std::isnan(series[1].effectiveFriction[0]));  // the empty cell
  EXPECT_EQ(series[1].effectiveFriction[1], 0.25);
  EXPECT_EQ(series[1].downflow, (std::vector<double>{0.0, 0.0}));

  // The force ellipse: phi and the long axis where the box has >= 2 contacts, e where
  // its cell is not empty (b: 3 contacts but an undefined elongation).
  EXPECT_EQ(series[0].phiDeg, (std::vector<double>{10.0, 10.0}));
  EXPECT_EQ(series[0].elongation, (std::vector<double>{1.5, 1.5}));
  EXPECT_EQ(series[0].majorAxis, (std::vector<double>{2.0, 2.0}));
  EXPECT_EQ(series[1].contacts, (std::vector<std::size_t>{3, 3}));
  EXPECT_EQ(series[1].phiDeg, (std::vector<double>{0.0, 0.0}));
  EXPECT_TRUE(std::isnan(series[1].elongation[0]) && std::isnan(series[1].elongation[1]));
  const std::vector<BoxSeries> one =
      parseBoxesCsv(std::string(kBoxesHeader) + "\n0,0,3,2,0,0,0.5,1,0,,0,,0\n");
  ASSERT_EQ(one.size(), 1u);  // one contact: no ellipse
  EXPECT_TRUE(std::isnan(one[0].phiDeg[0]) && std::isnan(one[0].elongation[0]) &&
              std::isnan(one[0].majorAxis[0]));

  // The old layout (with the mean force columns) reads alike: columns go by name.
  const std::vector<BoxSeries> old = parseBoxesCsv(
      "time_s,dh_m,box,grains,grains_counted,coordination_number,porosity,contacts,force_mean_x_N,force_mean_"
      "y_N,"
      "phi_deg,elongation,major_axis_N\n0,0.5,c,7,5,3,0.2,4,0,0,10,-1,2\n");
  ASSERT_EQ(old.size(), 1u);
  EXPECT_EQ(old[0].grains, (std::vector<std::size_t>{7}));
  ASSERT_EQ(old[0].downflow.size(), 1u);  // columns it did not have yet: NaN
  EXPECT_TRUE(std::isnan(old[0].downflow[0]) && std::isnan(old[0].effectiveFriction[0]));
  EXPECT_TRUE(parseBoxesCsv("").empty());
  EXPECT_TRUE(parseBoxesCsv("a,b\n1,2\n").empty());
}

TEST(BoxesCsv, OneWarningPerBoxWithFewGrainsNamingItsRange) {
  std::string text = std::string(kBoxesHeader) + "\n";
  for (int record = 0; record < 50; ++record) {
    const std::string dh = std::to_string(0.001 * record);
    text += "0," + dh + ",1,40,35,3.5,0.2,40,10,1.5,2,0.5,0\n";
    text += "0," + dh + ",2," + std::to_string(19 + record % 3) + ",15,3,0.2,30,10,1.5,2,0.5,0\n";  // 19-21
    text += "0," + dh + ",b," + std::to_string(4 + record % 8) + ",2,2,0.3,3,0,,1,,0\n";            // 4-11
  }
  const std::vector<std::string> warnings = fewGrainWarnings(parseBoxesCsv(text));
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("box 2 "), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find(" 19 to 21 grains"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[1].find("box b "), std::string::npos) << warnings[1];
  EXPECT_NE(warnings[1].find(" 4 to 11 grains"), std::string::npos) << warnings[1];
  EXPECT_EQ(warnings[1].find('\n'), std::string::npos);
}

TEST(BoxesCsv, BoxForcesFileGivesEachBoxItsRoseVectors) {
  const auto roses =
      parseBoxForcesCsv(std::string(kBoxForcesHeader) + "\n1,3,-4\n1,-3,4\nc,0.5,2\nc,x,1\n1,1,2\n");
  ASSERT_EQ(roses.size(), 2u);
  EXPECT_EQ(roses[0].first, "1");
  ASSERT_EQ(roses[0].second.size(), 3u);
  EXPECT_EQ(roses[0].second[1].x, -3.0);
  EXPECT_EQ(roses[0].second[1].y, 4.0);
  EXPECT_EQ(roses[1].first, "c");
  EXPECT_EQ(roses[1].second.size(), 1u);  // the row that does not parse is skipped
  EXPECT_TRUE(parseBoxForcesCsv("box,x\n1,2\n").empty());
  EXPECT_TRUE(readBoxForcesCsv("no-such-file.csv").empty());
}

// The paper's boxes on its 0.4 m plate: 2 is 0.1 m wide at the plate's right end, c the
// middle 0.2 m, so the two touch. They must touch at any box side (the half preset's
// 0.06 m on a 0.2 m plate made c 0.12 m wide and overlap 2 by 0.02 m).
TEST(SamplingBoxes, BoxCAndBoxTwoAreAdjacentAtAnyBoxSide) {
  for (const auto& [plateWidth, side] :
       {std::pair{0.4, 0.0}, std::pair{0.2, 0.06}, std::pair{0.2, 0.03}, std::pair{0.08, 0.0}}) {
    PulloutConfig config;
    config.box.width = 1.0;
    config.plate.width = plateWidth;
    config.analysis.boxSide = side;
    const double s = side > 0.0 ? side : 0.1 * plateWidth / 0.4;
    const Vec2 lo{0.5 - 0.5 * plateWidth, 0.3}, hi{0.5 + 0.5 * plateWidth, 0.31};
    const auto boxes = samplingBoxes(recordSettingsOf(config), lo, hi);
    auto named = [&](const char* name) {
      return std::find_if(boxes.begin(), boxes.end(), [&](const auto& b) { return b.first == name; })->second;
    };
    const Box c = named("c"), two = named("2"), one = named("1");
    EXPECT_NEAR(c.xMax, two.xMin, 1e-12) << "plate " << plateWidth << ", side " << side;
    EXPECT_NEAR(c.xMin, lo.x + s, 1e-12);
    EXPECT_NEAR(0.5 * (c.xMin + c.xMax), 0.5, 1e-12);  // centred on the plate
    EXPECT_NEAR(two.xMax - two.xMin, s, 1e-12);
    EXPECT_NEAR(one.xMin, hi.x, 1e-12);
    EXPECT_NEAR(c.yMax - c.yMin, s, 1e-12);
  }
  // At the paper's side c is half the plate.
  PulloutConfig paper;
  const double w = paper.plate.width;
  const auto boxes = samplingBoxes(recordSettingsOf(paper), {0.3, 0.2}, {0.3 + w, 0.2 + 0.02});
  const Box c =
      std::find_if(boxes.begin(), boxes.end(), [](const auto& b) { return b.first == "c"; })->second;
  EXPECT_NEAR(c.xMax - c.xMin, 0.5 * w, 1e-12);
}

}  // namespace
}  // namespace polydem

namespace polydem {
namespace {

// The side walls' horizontal force: a grain pressed into the left wall pushes it outward
// (towards -x) by the contact's normal force, which the left wall reports positive; the
// right wall, touched by nothing, carries nothing; a box without a right wall has none.
TEST(SideWalls, ForceOfTheGrainsOnEachSideWallOutwardPositive) {
  const double width = 0.2, height = 0.2, thickness = 0.02;
  WorldSettings settings;
  settings.gravity = {0.0, 0.0};
  World world(settings);
  world.addWall(rectangle({-thickness, -thickness}, {0.0, height}));
  world.addWall(rectangle({0.0, -thickness}, {width, 0.0}));
  const std::uint32_t right = world.addWall(rectangle({width, -thickness}, {width + thickness, height}));
  const ConvexPolygon square = rectangle({-0.005, -0.005}, {0.005, 0.005});
  // Centre 4.9 mm from the left wall: 0.1 mm into it, clear of the floor.
  world.addGrain(square, {0.0049, 0.1}, 0.0, 1000.0);
  world.step();
  const std::vector<ContactRecord> contacts = world.contacts();
  ASSERT_EQ(contacts.size(), 1u);
  ASSERT_GT(contacts[0].normalForce, 0.0);
  EXPECT_NEAR(std::abs(contacts[0].normal.x), 1.0, 1e-9);  // a face-to-face contact: the normal is horizontal

  const SideWallForces walls = sideWallForces(world, width);
  EXPECT_NEAR(walls.left, contacts[0].normalForce, 1e-9 * contacts[0].normalForce);
  EXPECT_EQ(walls.right, 0.0);

  // Without the right wall that side has no force at all.
  world.removeBodiesIf([right](std::uint32_t tag) { return tag == right; });
  world.step();
  const SideWallForces one = sideWallForces(world, width);
  EXPECT_GT(one.left, 0.0);
  EXPECT_TRUE(std::isnan(one.right));
}

}  // namespace
}  // namespace polydem
