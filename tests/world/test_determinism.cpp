// Bit-identity: thread count, storage order and a save/restore round trip must not
// change a single bit of the state: every parallel loop writes only its own
// iteration's results, and every sum runs in a fixed order.
#include "world_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

namespace polydem {
namespace {

constexpr long kSteps = 400;

TEST(Determinism, OneAndTwoThreadsGiveIdenticalStateHashes) {
  World reference = testing::densePacking(1);
  const std::vector<char> snapshot = reference.serialize();
  ASSERT_GT(2 * reference.contactCount(), reference.bodyCount());  // dense: > 1 contact per grain
  World one = World::deserialize(snapshot.data(), snapshot.size(), 1);
  World two = World::deserialize(snapshot.data(), snapshot.size(), 2);
  two.setThreads(2, 1);  // every loop in parallel, however short
  for (long s = 0; s < kSteps; s += 50) {
    one.advance(50);
    two.advance(50);
    ASSERT_EQ(one.stateHash(), two.stateHash()) << "after " << s + 50 << " steps";
  }
  std::printf("contacts after %ld steps: %zu for %zu bodies\n", kSteps, one.contactCount(), one.bodyCount());
}

TEST(Determinism, BuildingWithTwoThreadsFromScratchMatchesOneThread) {
  World one = testing::densePacking(1, 200);
  World two = testing::densePacking(2, 200);
  EXPECT_EQ(one.stateHash(), two.stateHash());
}

TEST(Determinism, ListRebuildsSharedByThreeThreadsGiveTheSameBytes) {
  // Grains falling in rows rebuild the candidate list every few dozen steps; the
  // rebuild's search, sort and merge are cut into blocks per thread (12 on 3 threads):
  // the list, every pair's history and the state come out the same bytes.
  World one = testing::densePacking(1, 200);
  World three = testing::densePacking(3, 200);
  ASSERT_GT(one.candidateListBuilds(), 20);
  EXPECT_EQ(one.candidateListBuilds(), three.candidateListBuilds());
  EXPECT_EQ(one.candidatePairCount(), three.candidatePairCount());
  EXPECT_EQ(one.serialize(), three.serialize());
}

TEST(Determinism, StorageOrderChangesNothing) {
  World straight = testing::densePacking(1, 200);
  const std::vector<char> snapshot = straight.serialize();
  World shuffled = World::deserialize(snapshot.data(), snapshot.size(), 1);
  std::vector<std::uint32_t> order = shuffled.tags();
  std::reverse(order.begin(), order.end());
  std::rotate(order.begin(), order.begin() + 77, order.end());
  shuffled.reorderStorage(order);
  EXPECT_EQ(straight.stateHash(), shuffled.stateHash());
  straight.advance(kSteps);
  shuffled.advance(kSteps);
  EXPECT_EQ(straight.stateHash(), shuffled.stateHash());
  EXPECT_EQ(shuffled.tags(), order);  // storage keeps the order it was given
}

TEST(Determinism, SaveAndRestoreContinuesBitIdentically) {
  World uninterrupted = testing::densePacking(1, 200);
  const std::vector<char> snapshot = uninterrupted.serialize();
  uninterrupted.advance(kSteps);
  World restored = World::deserialize(snapshot.data(), snapshot.size(), 2);
  restored.setThreads(2, 1);
  restored.advance(kSteps);
  EXPECT_EQ(uninterrupted.stateHash(), restored.stateHash());
}

}  // namespace
}  // namespace polydem
