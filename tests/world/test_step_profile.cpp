// World::setStepProfile times the stages of the step and changes nothing else: the
// state of a profiled world is bit-identical to an unprofiled one (no timing is asserted).
#include "world_fixtures.hpp"

#include <gtest/gtest.h>

namespace polydem {
namespace {

TEST(StepProfile, TimesEveryStageAndLeavesTheStateBitIdentical) {
  const std::vector<char> snapshot = testing::densePacking(1, 100).serialize();
  World plain = World::deserialize(snapshot.data(), snapshot.size(), 2);
  World profiled = World::deserialize(snapshot.data(), snapshot.size(), 2);
  profiled.setThreads(2, 1);  // the parallel loops too
  StepProfile profile;
  profiled.setStepProfile(&profile);
  const long buildsBefore = profiled.candidateListBuilds();
  plain.advance(300);
  profiled.advance(300);
  EXPECT_EQ(plain.stateHash(), profiled.stateHash());
  EXPECT_EQ(profile.steps, 300);
  EXPECT_EQ(profile.rebuilds, profiled.candidateListBuilds() - buildsBefore);
  for (double stage : {profile.kickDrift, profile.worldVertices, profile.listCheck, profile.pairForces,
                       profile.gather, profile.kick})
    EXPECT_GT(stage, 0.0);
  EXPECT_GE(profile.listRebuild, 0.0);
  EXPECT_GT(profile.pairForces, 0.0);

  // Detached: the profile no longer moves.
  profiled.setStepProfile(nullptr);
  const StepProfile before = profile;
  profiled.advance(10);
  EXPECT_EQ(profile.steps, before.steps);
  EXPECT_EQ(profile.total(), before.total());
}

}  // namespace
}  // namespace polydem
