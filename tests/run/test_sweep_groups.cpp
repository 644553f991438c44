// The groups of ranks of a sweep (run/sweep_groups.hpp) in one process, as the Python
// module and `polydem sweep --ranks-per-run 1` without mpirun meet them: one group, the
// meetings each with itself; more ranks per run than the process's one refused. Under
// mpirun: tests/cli/test_mpi_sweep.sh.
#include "io/config_error.hpp"
#include "polydem/error.hpp"
#include "run/sweep_groups.hpp"

#include <gtest/gtest.h>

#include <string>

namespace polydem {
namespace {

TEST(SweepGroups, OneProcessIsOneGroup) {
  const SweepGroup none = sweepGroupOf(0);
  EXPECT_FALSE(none.grouped);
  EXPECT_EQ(none.count, 1);
  const SweepGroup one = sweepGroupOf(1);
  EXPECT_TRUE(one.grouped);
  EXPECT_EQ(one.index, 0);
  EXPECT_EQ(one.count, 1);
}

TEST(SweepGroups, MoreRanksPerRunThanTheProcessIsRefused) {
  try {
    sweepGroupOf(2);
    FAIL() << "--ranks-per-run 2 in one process was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("start the sweep with mpirun -np N, N a multiple of 2"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(splitSweepRanks(0), ConfigError);
  EXPECT_THROW(splitSweepRanks(2), ConfigError);  // 2 does not divide the one rank
}

TEST(SweepGroups, OneProcessMeetsItselfAndAStopIsTheSweeps) {
  EXPECT_TRUE(meetPlanned(true));
  EXPECT_TRUE(meetPlanned(false)) << "a second call answers as the first";
  EXPECT_EQ(meetFinished(128 + 15), 128 + 15);
  EXPECT_EQ(meetFinished(kExitOk), 128 + 15) << "a second call answers as the first";
  EXPECT_EQ(endSweepGroup(128 + 15), 128 + 15);
}

}  // namespace
}  // namespace polydem
