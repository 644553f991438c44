// Golden state hash: the dense packing of the world fixtures, built on 1 and on 2
// threads, must hash to the value recorded here for this kEngineRevision. Any change
// of a bit anywhere in the step (overlap, law, integrator, gather order, candidate
// list) changes the hash; tests/golden/README.md says when that is allowed and how the
// two constants below are then updated together (POLYDEM_REGENERATE_GOLDEN=1 rewrites
// them in this file).
#include "golden_support.hpp"
#include "world_fixtures.hpp"

#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <regex>
#include <string>

namespace polydem {
namespace {

// The golden: recorded for this engine revision (written by the regenerate mode).
constexpr std::uint32_t kGoldenEngineRevision = 2;
constexpr std::uint64_t kGoldenDensePackingHash = 0x2f2d1e739b54d27b;

// 300 grains compacted for 12000 steps (0.24 s), friction 0.5: more than one contact per
// grain (asserted) and plenty of sliding (tests/world/world_fixtures.hpp).
constexpr int kGrains = 300;

std::string hex(std::uint64_t value) {
  char text[32];
  std::snprintf(text, sizeof text, "0x%016" PRIx64, value);
  return text;
}

// Rewrites the two constants above in this source file (regenerate mode).
void rewriteGoldenConstants(std::uint64_t hash) {
  const std::string path = std::string(POLYDEM_GOLDEN_DIR) + "/../world/test_golden_state.cpp";
  std::string source = testing::readWholeFile(path);
  ASSERT_FALSE(source.empty()) << "cannot read " << path;
  source = std::regex_replace(source, std::regex("(kGoldenEngineRevision = )[0-9]+;"),
                              "$01" + std::to_string(kEngineRevision) + ";");
  source = std::regex_replace(source, std::regex("(kGoldenDensePackingHash = )0x[0-9a-f]+;"),
                              "$01" + hex(hash) + ";");
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << source;
  out.close();
  ASSERT_TRUE(out) << "could not write " << path;
  std::printf("golden regenerated: %s (revision %u, hash %s)\n", path.c_str(), kEngineRevision,
              hex(hash).c_str());
}

TEST(GoldenState, RecordedForThisEngineRevision) {
  if (testing::regeneratingGoldens()) GTEST_SKIP() << "regenerating";
  EXPECT_EQ(kEngineRevision, kGoldenEngineRevision)
      << "the golden hash was recorded for another kEngineRevision: regenerate the goldens "
         "(tests/golden/README.md) and commit them with the revision bump";
}

TEST(GoldenState, DensePackingHashOnOneAndTwoThreads) {
  const World one = testing::densePacking(1, kGrains);
  const World two = testing::densePacking(2, kGrains);
  ASSERT_GT(2 * one.contactCount(), one.bodyCount());  // dense: > 1 contact per grain
  const std::uint64_t hash = one.stateHash();
  std::printf("%zu contacts, %ld candidate-list builds, hash %s\n", one.contactCount(),
              one.candidateListBuilds(), hex(hash).c_str());
  ASSERT_EQ(hash, two.stateHash()) << "1 and 2 threads disagree: a determinism bug, not a golden to update";
  if (testing::regeneratingGoldens()) {
    rewriteGoldenConstants(hash);
    return;
  }
  EXPECT_EQ(hex(hash), hex(kGoldenDensePackingHash))
      << "the state after " << one.stepCount() << " steps changed (tests/golden/README.md says what to do)";
}

}  // namespace
}  // namespace polydem
