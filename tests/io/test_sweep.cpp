// The sweep's plan and table (io/sweep): lists of values split as --set gives them, the
// grid and its directory names, the --part shares, and summary.json as RunDirectory
// writes it read back into sweep.csv and the spread of sweep.md.
#include "io/sweep.hpp"

#include "io/config_toml.hpp"
#include "io/run_directory.hpp"
#include "io/summary_json.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace polydem {
namespace {

namespace fs = std::filesystem;

TEST(SweepAxis, SplitsAtTopLevelCommasOnly) {
  const SweepAxis mu = parseSweepAxis("contact.mu = 0.1, 0.25,0.5 ,1.0", "--set");
  EXPECT_EQ(mu.key, "contact.mu");
  EXPECT_EQ(mu.values, (std::vector<std::string>{"0.1", "0.25", "0.5", "1.0"}));
  const SweepAxis steps = parseSweepAxis("analysis.field_steps_dh=[0.01, 0.02],[0.03]", "--set");
  EXPECT_EQ(steps.values, (std::vector<std::string>{"[0.01, 0.02]", "[0.03]"}));
  const SweepAxis shape = parseSweepAxis("grains.shape=\"ellipse\",\"a,b\"", "--set");
  EXPECT_EQ(shape.values, (std::vector<std::string>{"\"ellipse\"", "\"a,b\""}));
}

TEST(SweepAxis, BadListsNameTheOptionAndTheReason) {
  auto message = [](const char* text, const char* option) {
    try {
      parseSweepAxis(text, option);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(
      message("contact.muu=0.1,0.2", "--set").find("--set contact.muu=0.1,0.2: unknown key 'contact.muu'"),
      std::string::npos);
  EXPECT_NE(message("contact.muu=0.1,0.2", "--set").find("did you mean 'contact.mu'"), std::string::npos);
  EXPECT_NE(message("contact.mu=", "--set").find("empty list"), std::string::npos);
  EXPECT_NE(message("contact.mu=0.1,", "--set").find("value 2 of the list is empty"), std::string::npos);
  EXPECT_NE(message("contact.mu=0.1,0.1", "--set").find("given twice"), std::string::npos);
  EXPECT_NE(message("contact.mu", "--set").find("expected KEY=VALUE"), std::string::npos);
  EXPECT_NE(message("run.seed=", "--seeds").find("--seeds"), std::string::npos);
}

TEST(SweepPoints, GridFirstAxisOutermostNamedByValues) {
  std::vector<SweepAxis> axes{parseSweepAxis("contact.mu=0.1,0.25", "--set"),
                              parseSweepAxis("run.seed=1,2,3", "--seeds")};
  const std::vector<SweepPoint> points = sweepPoints(axes);
  ASSERT_EQ(points.size(), 6U);
  EXPECT_EQ(points[0].name, "mu=0.1_seed=1");
  EXPECT_EQ(points[2].name, "mu=0.1_seed=3");
  EXPECT_EQ(points[3].name, "mu=0.25_seed=1");
  EXPECT_EQ(points[5].index, 5U);
  EXPECT_EQ(points[4].assignments(axes), (std::vector<std::string>{"contact.mu=0.25", "run.seed=2"}));
}

TEST(SweepPoints, AmbiguousShortNamesUseTheWholeKeyAndUnsafeCharactersGo) {
  std::vector<SweepAxis> axes{parseSweepAxis("contact.damping=0.1,0.5", "--set"),
                              parseSweepAxis("contact.tangential_damping=0.25,0.5", "--set"),
                              parseSweepAxis("grains.shape=\"ellipse\",\"random-angles\"", "--set")};
  const std::vector<SweepPoint> points = sweepPoints(axes);
  EXPECT_EQ(points[0].name, "damping=0.1_tangential_damping=0.25_shape=ellipse");
  std::vector<SweepAxis> same{parseSweepAxis("box.width=1,2", "--set"),
                              parseSweepAxis("plate.width=1,2", "--set")};
  EXPECT_EQ(sweepPoints(same)[1].name, "box.width=1_plate.width=2");
  std::vector<SweepAxis> clash{parseSweepAxis("analysis.field_steps_dh=[0.01],(0.01)", "--set")};
  EXPECT_THROW(sweepPoints(clash), ConfigError);  // both "-0.01-"
}

TEST(SweepPart, SharesAreRoundRobinAndCoverEveryPointOnce) {
  std::vector<SweepAxis> axes{parseSweepAxis("contact.mu=0.1,0.25,0.5,1.0", "--set"),
                              parseSweepAxis("run.seed=1,2,3", "--seeds")};
  const std::vector<SweepPoint> points = sweepPoints(axes);
  for (int n = 1; n <= 5; ++n) {
    std::multiset<std::size_t> seen;
    for (int k = 1; k <= n; ++k) {
      const SweepPart part = parseSweepPart(std::to_string(k) + "/" + std::to_string(n));
      for (const SweepPoint& p : points)
        if (part.holds(p)) seen.insert(p.index);
    }
    EXPECT_EQ(seen.size(), points.size()) << n;
    EXPECT_EQ(std::set<std::size_t>(seen.begin(), seen.end()).size(), points.size()) << n;
  }
  EXPECT_TRUE(parseSweepPart("2/3").holds(points[4]));
  for (const char* bad : {"0/2", "3/2", "1/0", "a/b", "1", "1/2/3", "-1/2", "", "1/ 2"})
    EXPECT_THROW(parseSweepPart(bad), ConfigError) << bad;
}

TEST(FlattenJson, NestedObjectsArraysAndWords) {
  const auto json =
      flattenJson(R"({"a": 1.5e-3, "b": {"c": null, "d": [1, 2]}, "e": "x\"y", "f": true})", "t");
  EXPECT_EQ(json.at("a"), "0.0015");  // numbers to ten significant digits
  EXPECT_EQ(json.at("b.c"), "null");
  EXPECT_EQ(json.at("b.d.1"), "2");
  EXPECT_EQ(json.at("e"), "x\"y");
  EXPECT_EQ(json.at("f"), "true");
  EXPECT_THROW(flattenJson("{\"a\": 1", "t"), std::exception);
  EXPECT_THROW(flattenJson("{\"a\": bogus}", "t"), std::exception);
}

/// summary.json as a finished run writes it, read back by the sweep's table.
TEST(SweepTable, ReadsSummaryJsonAsRunDirectoryWritesIt) {
  const fs::path root = fs::temp_directory_path() / ("polydem_sweep_" + std::to_string(::getpid()));
  fs::remove_all(root);
  std::vector<SweepAxis> axes{parseSweepAxis("contact.mu=0.25,0.5,1.0", "--set")};
  const std::vector<SweepPoint> points = sweepPoints(axes);
  std::vector<RunResult> results;
  for (std::size_t i = 0; i < 2; ++i) {
    RunDirectory dir = RunDirectory::create(root / points[i].name, false);
    std::vector<DrivenBodyRecord> records;
    for (int r = 0; r <= 300; ++r) {
      DrivenBodyRecord record;
      record.dh = 0.001 * r;
      record.forceY = 1000.0 * static_cast<double>(i + 1) - 500.0 * record.dh + (r == 7 ? 400.0 : 0.0);
      record.alphaDeg = 10.0 + static_cast<double>(i);
      records.push_back(record);
    }
    RunSummary summary;
    summary.finished = true;
    const ForceCurveReport report = analyseRecords(records, 0.4, 0.1);
    dir.writeSummary(summary, records, &report);
    results.push_back(readRunResult(dir.root()));
  }
  results.push_back(readRunResult(root / points[2].name));  // never started
  fs::remove_all(root);

  EXPECT_EQ(results[0].status, RunResult::Status::Finished);
  EXPECT_EQ(results[2].status, RunResult::Status::Pending);
  EXPECT_EQ(results[0].values.at("peak_force_N"), "1396.5");
  EXPECT_EQ(results[1].values.at("peak_dh_m"), "0.007");
  EXPECT_EQ(results[1].values.at("alpha_stable_deg"), "11");
  EXPECT_TRUE(results[0].values.contains("fit_slope_N_per_m"));
  EXPECT_TRUE(results[0].values.contains("fit_slope_error_N_per_m"));

  const std::string csv = sweepCsv(axes, points, results);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "point,contact.mu,status,peak_force_N,peak_dh_m,dh_1_to_2_m,dh_2_to_3_m,fit_slope_N_per_m,"
            "fit_slope_error_N_per_m,fit_intercept_N,fit_intercept_error_N,fit_points,alpha_stable_deg,"
            "alpha_stable_std_deg,alpha_stable_sem_deg");
  EXPECT_NE(csv.find("\nmu=0.5,0.5,finished,2396.5,0.007,"), std::string::npos);
  EXPECT_NE(csv.find("\nmu=1.0,1.0,pending,,,,,,,,,,,,\n"), std::string::npos);
  const std::string md = sweepMarkdown(axes, points, results);
  // Peaks 1396.5 and 2396.5: mean 1896.5, sample std 1000/sqrt(2) = 707.11.
  EXPECT_NE(md.find("| peak F (N) | 1896.5 +- 707.11 | 1396.5 | 2396.5 | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("2 of 3 runs finished"), std::string::npos);
}

}  // namespace
}  // namespace polydem
