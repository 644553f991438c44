// Golden state hash: the dense packing of the world fixtures, built on 1 and on 2
// threads, must hash to the value in tests/golden/state_hash.txt, recorded there with the
// kEngineRevision it was made for. Any change of a bit anywhere in the step (overlap, law,
// integrator, gather order, candidate list) changes the hash; tests/golden/README.md says
// when that is allowed (POLYDEM_REGENERATE_GOLDEN=1 rewrites the file, as it does the
// forces golden).
#include "golden_support.hpp"
#include "world_fixtures.hpp"

#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <string>

namespace polydem {
namespace {

// 300 grains compacted for 12000 steps (0.24 s), friction 0.5: more than one contact per
// grain (asserted) and plenty of sliding (tests/world/world_fixtures.hpp).
constexpr int kGrains = 300;

std::string hex(std::uint64_t value) {
  char text[32];
  std::snprintf(text, sizeof text, "0x%016" PRIx64, value);
  return text;
}

/// The golden file's text for a hash: the revision line, then the hash.
std::string goldenText(std::uint64_t hash) {
  return "# polydem state hash golden, kEngineRevision " + std::to_string(kEngineRevision) +
         " (tests/golden/README.md)\ndense_packing " + hex(hash) + "\n";
}

TEST(GoldenState, DensePackingHashOnOneAndTwoThreads) {
  const World one = testing::densePacking(1, kGrains);
  const World two = testing::densePacking(2, kGrains);
  ASSERT_GT(2 * one.contactCount(), one.bodyCount());  // dense: > 1 contact per grain
  const std::uint64_t hash = one.stateHash();
  std::printf("%zu contacts, %ld candidate-list builds, hash %s\n", one.contactCount(),
              one.candidateListBuilds(), hex(hash).c_str());
  ASSERT_EQ(hash, two.stateHash()) << "1 and 2 threads disagree: a determinism bug, not a golden to update";
  // The revision line is part of the file: a golden recorded for another kEngineRevision
  // fails here until it is regenerated with the bump.
  testing::expectMatchesGoldenFile("state_hash.txt", goldenText(hash));
}

}  // namespace
}  // namespace polydem
