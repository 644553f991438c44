// summary.json's stable cone angle: the mean and sample standard deviation of alpha and
// of its edge variant over the records at dh >= 0.05 m scaled by plate width / 0.4 m, on
// a synthetic record series whose answer is known; null where no record there has one.
#include "io/run_directory.hpp"
#include "io/summary_json.hpp"
#include "measure/field_steps.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace polydem {
namespace {

namespace fs = std::filesystem;

class SummaryJson : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("polydem_summary_" + std::to_string(::getpid()));
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  /// summary.json of `records` for a plate `plateWidth` wide.
  std::string summaryOf(const std::vector<DrivenBodyRecord>& records, double plateWidth) {
    {
      RunDirectory dir = RunDirectory::create(root_, true);
      RunSummary summary;
      summary.plateWidth = plateWidth;
      dir.writeSummary(summary, records);
    }
    std::ifstream in(root_ / "summary.json");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }

  /// The value text of `"key": ...` up to the comma or line end.
  static std::string valueOf(const std::string& json, const std::string& key) {
    const std::size_t at = json.find("\"" + key + "\": ");
    if (at == std::string::npos) return "<missing>";
    const std::size_t begin = at + key.size() + 4;
    return json.substr(begin, json.find_first_of(",\n", begin) - begin);
  }

  fs::path root_;
};

DrivenBodyRecord record(double dh, double alpha, double alphaEdge) {
  DrivenBodyRecord r;
  r.dh = dh;
  r.alphaDeg = alpha;
  r.alphaEdgeDeg = alphaEdge;
  return r;
}

TEST_F(SummaryJson, StableAlphaOverTheScaledRange) {
  // Plate 0.2 m wide: stable from dh = 0.025 m. Before it the angles are far off; from it
  // alpha is 10, 14, NaN, 12 (mean 12, sample std 2) and the edge variant 20, 22, 24, NaN
  // (mean 22).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<DrivenBodyRecord> records{record(0.0, -50.0, -60.0), record(0.02, -30.0, -40.0),
                                              record(0.025, 10.0, 20.0), record(0.03, 14.0, 22.0),
                                              record(0.035, nan, 24.0),  record(0.04, 12.0, nan)};
  const std::string json = summaryOf(records, 0.2);
  EXPECT_EQ(std::stod(valueOf(json, "alpha_stable_from_dh_m")), 0.025) << json;
  EXPECT_NEAR(std::stod(valueOf(json, "alpha_stable_deg")), 12.0, 1e-9) << json;
  EXPECT_NEAR(std::stod(valueOf(json, "alpha_stable_std_deg")), 2.0, 1e-9) << json;
  EXPECT_EQ(valueOf(json, "alpha_stable_records"), "3") << json;
  // Three records make no batches: no standard error of the mean.
  EXPECT_EQ(valueOf(json, "alpha_stable_sem_deg"), "null") << json;
  EXPECT_EQ(valueOf(json, "alpha_stable_sem_batches"), "0") << json;
  EXPECT_NEAR(std::stod(valueOf(json, "alpha_edge_stable_deg")), 22.0, 1e-9) << json;
}

TEST_F(SummaryJson, StableAlphaIsNullWithoutAFiniteAngleInTheRange) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // The paper's plate: stable from 0.05 m, which these records never reach (or reach
  // without a measurable angle).
  const std::string json =
      summaryOf({record(0.0, 5.0, 6.0), record(0.04, 7.0, 8.0), record(0.05, nan, nan)}, 0.4);
  EXPECT_EQ(std::stod(valueOf(json, "alpha_stable_from_dh_m")), 0.05) << json;
  EXPECT_EQ(valueOf(json, "alpha_stable_deg"), "null") << json;
  EXPECT_EQ(valueOf(json, "alpha_stable_std_deg"), "null") << json;
  EXPECT_EQ(valueOf(json, "alpha_stable_records"), "0") << json;
  EXPECT_EQ(valueOf(json, "alpha_edge_stable_deg"), "null") << json;
  // No records at all: the same keys, null.
  EXPECT_EQ(valueOf(summaryOf({}, 0.4), "alpha_stable_deg"), "null");
}

// The co-moving width at the surface from the steps' grains: step II's file holds a bed
// 0.5 m wide whose top two layers over [0.1, 0.3] move with the plate; step I's file is
// there but empty of grains, and steps III-V were not reached.
TEST_F(SummaryJson, ComovingSurfaceWidthPerFieldStep) {
  RunDirectory dir = RunDirectory::create(root_, true);
  fs::create_directories(root_ / "fields");
  {
    std::ofstream grains(root_ / "fields" / "step-II-grains.csv");
    grains << "tag,x_m,y_m,vy_relative,rotation_rad,contacts\n";
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 50; ++i) {
        const double x = (i + 0.5) * 0.01, y = (j + 0.5) * 0.01;
        grains << i + 50 * j << "," << x << "," << y << "," << (j >= 4 && x > 0.1 && x < 0.3 ? 1.02 : -0.01)
               << ",0,2\n";
      }
    std::ofstream(root_ / "fields" / "step-I-grains.csv")
        << "tag,x_m,y_m,vy_relative,rotation_rad,contacts\n";
  }
  RunSummary summary;
  summary.fieldSteps = {"I", "II", "III", "IV", "V"};
  for (const std::string& step : summary.fieldSteps)
    summary.comovingSurfaceWidths.push_back(
        comovingSurfaceWidthAtStep(root_ / "fields" / ("step-" + step + "-grains.csv"), 0.5, 0.005));
  dir.writeSummary(summary, {});
  std::ifstream in(root_ / "summary.json");
  std::ostringstream text;
  text << in.rdbuf();
  const Json json = Json::parse(text.str());
  EXPECT_EQ(json.at("comoving_surface_width_steps"), Json({"I", "II", "III", "IV", "V"})) << json;
  const Json& widths = json.at("comoving_surface_width_m");
  ASSERT_EQ(widths.size(), 5u) << json;
  EXPECT_TRUE(widths[0].is_null()) << json;  // step I: no grains in its file
  EXPECT_NEAR(widths[1].get<double>(), 0.2, 1e-9) << json;
  for (std::size_t i = 2; i < 5; ++i) EXPECT_TRUE(widths[i].is_null()) << json;  // not reached
}

}  // namespace
}  // namespace polydem
