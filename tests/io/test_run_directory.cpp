// The run directory's snapshot index (io/run_directory): times.csv written by
// writeSnapshot and read back by the one reader that writeSnapshot, the HDF5 export and
// the report share, the state files listed oldest first and their steps; pullout.csv
// written from its column table.
#include "io/run_directory.hpp"

#include "formats/record_columns.hpp"
#include "io/files.hpp"
#include "scenario/packing.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace polydem {
namespace {

namespace fs = std::filesystem;

class SnapshotIndex : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("polydem_snapshot_index_" + std::to_string(::getpid()));
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

TEST_F(SnapshotIndex, TimesReadBackNewestRowOfAStepWinning) {
  World world{WorldSettings{}};
  addBox(world, 0.1, 0.1, 0.01);
  {
    RunDirectory dir = RunDirectory::create(root_, true);
    dir.writeSnapshot(20, SnapshotTime{0.2}, world, VtkFormat::Binary);
    dir.writeSnapshot(10, SnapshotTime{0.1}, world, VtkFormat::Ascii);
    dir.writeSnapshot(30, SnapshotTime{0.3, 0.05, 0.001}, world, VtkFormat::Binary);
    dir.writeSnapshot(20, SnapshotTime{0.25, 0.0, 0.0}, world, VtkFormat::Binary);  // replaces the first
  }
  // Read without the lock; a row cut by a crash is left out.
  std::ofstream(root_ / "snapshots" / "times.csv", std::ios::app) << "40";
  const std::map<long, SnapshotTime> times = readSnapshotTimes(root_);
  ASSERT_EQ(times.size(), 3u);
  EXPECT_EQ(times.at(10).time, 0.1);
  EXPECT_TRUE(std::isnan(times.at(10).pullTime));
  EXPECT_TRUE(std::isnan(times.at(10).dh));
  EXPECT_EQ(times.at(20).time, 0.25);
  EXPECT_EQ(times.at(20).pullTime, 0.0);
  EXPECT_EQ(times.at(30).pullTime, 0.05);
  EXPECT_EQ(times.at(30).dh, 0.001);

  const std::vector<fs::path> states = snapshotStatesIn(root_);
  ASSERT_EQ(states.size(), 3u);
  EXPECT_EQ(snapshotStateStep(states[0]), 10);
  EXPECT_EQ(snapshotStateStep(states[2]), 30);
  EXPECT_THROW(snapshotStateStep(root_ / "snapshots" / "state-12x.pdw"), FileError);
  EXPECT_THROW(snapshotStateStep(root_ / "snapshots" / "grains-000000000010.vtp"), FileError);
  EXPECT_TRUE(readSnapshotTimes(root_ / "no-such-run").empty());
}

TEST_F(SnapshotIndex, PulloutCsvIsItsColumnTableHeaderAndRows) {
  std::vector<DrivenBodyRecord> records(3);
  for (std::size_t i = 0; i < records.size(); ++i) {
    records[i].time = 0.01 * static_cast<double>(i);
    records[i].contacts = static_cast<std::int64_t>(i);
  }
  {
    RunDirectory dir = RunDirectory::create(root_, true);
    dir.rewritePullout({records[0]});
    dir.appendPullout(records, 1);
  }
  std::ifstream in(root_ / "pullout.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, csvHeader(columnsOf<DrivenBodyRecord>()));
  for (const DrivenBodyRecord& record : records) {
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_EQ(line, csvRow(columnsOf<DrivenBodyRecord>(), record));
  }
  EXPECT_FALSE(std::getline(in, line));
}

}  // namespace
}  // namespace polydem
