// boxes.csv: its rows (grain count per box, no always-zero columns, an empty cell for an
// undefined elongation), its reader, and the warnings for boxes with a handful of grains.
#include "geometry/convex_polygon.hpp"
#include "io/pullout_measurements.hpp"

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
  const std::vector<std::string> header = cells(PulloutMeasurements::kBoxesHeader);
  return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
}

GrainSample grainAt(std::uint32_t tag, Vec2 centre, double half = 0.01) {
  return {tag, rectangle(centre - Vec2{half, half}, centre + Vec2{half, half}), centre};
}

TEST(BoxesCsv, HeaderCarriesTheGrainCountAndNoAlwaysZeroColumns) {
  const std::vector<std::string> header = cells(PulloutMeasurements::kBoxesHeader);
  EXPECT_LT(columnOf("grains"), header.size());
  EXPECT_LT(columnOf("grains_counted"), header.size());
  EXPECT_LT(columnOf("elongation"), header.size());
  EXPECT_EQ(columnOf("force_mean_x_N"), header.size());
  EXPECT_EQ(columnOf("force_mean_y_N"), header.size());
}

TEST(BoxesCsv, RowHasTheGrainCountAndAnEmptyCellForAnUndefinedElongation) {
  const Box box{0.0, 0.0, 0.1, 0.1};
  const std::vector<GrainSample> grains{grainAt(1, {0.03, 0.05}), grainAt(2, {0.05, 0.05}),
                                        grainAt(3, {0.07, 0.05})};
  // One contact at an awkward angle: +F and -F lie on one line, so the ellipse has no
  // minor axis. Rounding used to leave lambdaMin ~ eps lambdaMax, an elongation of 1e8.
  const double angle = 0.3 * std::numbers::pi + 0.1;
  const Vec2 normal{std::cos(angle), std::sin(angle)};
  const std::vector<ContactSample> one{{1, 2, {0.04, 0.05}, normal, 3.7}};
  const BoxStatistics single = boxStatistics(box, grains, one);
  EXPECT_TRUE(std::isinf(single.fit.elongation)) << single.fit.elongation;
  const std::vector<std::string> row = cells(PulloutMeasurements::formatBoxRow(0.5, 0.01, "2", single));
  ASSERT_EQ(row.size(), cells(PulloutMeasurements::kBoxesHeader).size());
  EXPECT_EQ(row[columnOf("box")], "2");
  EXPECT_EQ(row[columnOf("grains")], "3");
  EXPECT_EQ(row[columnOf("contacts")], "1");
  EXPECT_EQ(row[columnOf("elongation")], "");

  // Two contacts at right angles with forces 2 and 1: e = 2.
  const std::vector<ContactSample> two{{1, 2, {0.04, 0.05}, {1.0, 0.0}, 2.0},
                                       {2, 3, {0.06, 0.05}, {0.0, 1.0}, 1.0}};
  const std::vector<std::string> defined =
      cells(PulloutMeasurements::formatBoxRow(0.5, 0.01, "2", boxStatistics(box, grains, two)));
  EXPECT_EQ(defined[columnOf("elongation")], "2");

  // No contacts at all: still a row, elongation empty.
  const std::vector<std::string> none =
      cells(PulloutMeasurements::formatBoxRow(0.5, 0.01, "b", boxStatistics(box, grains, {})));
  EXPECT_EQ(none[columnOf("elongation")], "");
  EXPECT_EQ(none[columnOf("coordination_number")], "0");
}

TEST(BoxesCsv, ReaderFindsColumnsByNameAndSkipsACutRow) {
  const std::string text = std::string(PulloutMeasurements::kBoxesHeader) +
                           "\n"
                           "0,0,1,25,20,3.5,0.2,40,10,1.5,2\n"
                           "0,0,b,4,2,2,0.3,3,0,,1\n"
                           "0.1,0.001,1,30,28,3.75,0.2,40,10,1.5,2\n"
                           "0.1,0.001,b,11,9,2.5,0.3,3,0,,1\n"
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

  // The old layout (with the mean force columns) reads alike: columns go by name.
  const std::vector<BoxSeries> old = parseBoxesCsv(
      "time_s,dh_m,box,grains,grains_counted,coordination_number,porosity,contacts,force_mean_x_N,force_mean_"
      "y_N,"
      "phi_deg,elongation,major_axis_N\n0,0.5,c,7,5,3,0.2,4,0,0,10,-1,2\n");
  ASSERT_EQ(old.size(), 1u);
  EXPECT_EQ(old[0].grains, (std::vector<std::size_t>{7}));
  EXPECT_TRUE(parseBoxesCsv("").empty());
  EXPECT_TRUE(parseBoxesCsv("a,b\n1,2\n").empty());
}

TEST(BoxesCsv, OneWarningPerBoxWithFewGrainsNamingItsRange) {
  std::string text = std::string(PulloutMeasurements::kBoxesHeader) + "\n";
  for (int record = 0; record < 50; ++record) {
    const std::string dh = std::to_string(0.001 * record);
    text += "0," + dh + ",1,40,35,3.5,0.2,40,10,1.5,2\n";
    text += "0," + dh + ",2," + std::to_string(19 + record % 3) + ",15,3,0.2,30,10,1.5,2\n";  // 19-21
    text += "0," + dh + ",b," + std::to_string(4 + record % 8) + ",2,2,0.3,3,0,,1\n";         // 4-11
  }
  const std::vector<std::string> warnings = fewGrainWarnings(parseBoxesCsv(text));
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("box 2 "), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find(" 19 to 21 grains"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[1].find("box b "), std::string::npos) << warnings[1];
  EXPECT_NE(warnings[1].find(" 4 to 11 grains"), std::string::npos) << warnings[1];
  EXPECT_EQ(warnings[1].find('\n'), std::string::npos);
}

}  // namespace
}  // namespace polydem
