// A pullout checkpoint cut at any length, with any byte changed, from another format
// version or of another kind is refused with a FormatError that says which; and a
// checkpoint resumed with another time step or friction follows them, keeping the
// simulated time of its stage (the records stay on their times, the pull lasts as
// planned).
#include "io/presets.hpp"
#include "scenario/pullout.hpp"
#include "world/byte_stream.hpp"
#include "world/fnv_hash.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

namespace polydem {
namespace {

PulloutConfig smallRun() {
  PulloutConfig c = *presetConfig("tiny");
  c.box.width = 0.06;
  c.plate.width = 0.02;
  c.deposition.grainsBelow = 12;
  c.deposition.grainsAbove = 8;
  c.deposition.maxSettleTime = 0.02;
  c.deposition.allowUnsettled = true;  // too short to settle: these tests are about the files
  c.deposition.relaxTime = 0.002;
  c.pull.duration = 0.004;
  c.pull.recordInterval = 0.0005;
  return c;
}

void runUntil(Pullout& run, PulloutStage stage) {
  while (run.stage() != stage && !run.done()) run.advance(1000);
}

/// The checkpoint of a small run in its pull, with records.
const std::vector<char>& pullCheckpoint() {
  static const std::vector<char> bytes = [] {
    Pullout run(smallRun(), 1);
    runUntil(run, PulloutStage::Pull);
    run.advance(300);
    return run.serialize();
  }();
  return bytes;
}

std::string errorOf(const std::vector<char>& bytes) {
  try {
    Pullout::deserialize(smallRun(), bytes.data(), bytes.size(), 1);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const char* part) { return text.find(part) != std::string::npos; }

TEST(CheckpointFile, IntactCheckpointLoads) {
  EXPECT_EQ(errorOf(pullCheckpoint()), "");
  EXPECT_GT(pullCheckpoint().size(), 2000U);
}

TEST(CheckpointFile, CutAtEveryLengthIsRefusedAsTruncated) {
  const std::vector<char>& bytes = pullCheckpoint();
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    const std::vector<char> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(length));
    const std::string error = errorOf(cut);
    ASSERT_TRUE(contains(error, "truncated")) << "cut to " << length << " bytes: '" << error << "'";
  }
}

TEST(CheckpointFile, EveryChangedByteIsRefused) {
  const std::vector<char>& bytes = pullCheckpoint();
  for (std::size_t offset = 0; offset < bytes.size(); ++offset) {
    for (int mask : {0x01, 0xff}) {
      std::vector<char> damaged = bytes;
      damaged[offset] = static_cast<char>(damaged[offset] ^ mask);
      const std::string error = errorOf(damaged);
      ASSERT_TRUE(contains(error, "damaged") || contains(error, "not a polydem checkpoint"))
          << "byte " << offset << " ^ " << mask << ": '" << error << "'";
    }
  }
}

TEST(CheckpointFile, AnotherFormatVersionIsNamedAsSuch) {
  std::vector<char> bytes = pullCheckpoint();
  const std::uint32_t version = 99;
  std::memcpy(bytes.data() + 8, &version, sizeof(version));
  Fnv1a checksum;
  checksum.add(bytes.data(), bytes.size() - 8);
  const std::uint64_t value = checksum.value();
  std::memcpy(bytes.data() + bytes.size() - 8, &value, sizeof(value));
  EXPECT_TRUE(contains(errorOf(bytes), "written by another version of polydem: checkpoint format version 99"))
      << errorOf(bytes);
}

TEST(CheckpointFile, OtherKindsOfFilesAreNamed) {
  Pullout run(smallRun(), 1);
  const std::vector<char> world = run.world().serialize();
  EXPECT_TRUE(contains(errorOf(world), "not a checkpoint but a world state")) << errorOf(world);
  const std::string text = "[run]\npreset = \"tiny\"\n# a configuration, not a checkpoint\n";
  EXPECT_TRUE(contains(errorOf({text.begin(), text.end()}), "not a polydem checkpoint"));
  EXPECT_TRUE(contains(errorOf({}), "truncated"));
}

TEST(CheckpointResume, SmallerTimeStepKeepsTheRecordTimesAndThePullDuration) {
  const PulloutConfig c = smallRun();
  const std::vector<char>& bytes = pullCheckpoint();
  PulloutConfig finer = c;
  finer.time.dt = 0.5 * c.time.dt;
  Pullout resumed = Pullout::deserialize(finer, bytes.data(), bytes.size(), 1);
  const std::vector<std::string> log = resumed.takeLog();
  ASSERT_FALSE(log.empty());
  EXPECT_TRUE(contains(log.front(), "time step changed from 5e-06 s to 2.5e-06 s")) << log.front();
  EXPECT_TRUE(resumed.settingsChangedOnResume());
  runUntil(resumed, PulloutStage::Done);
  const auto& records = resumed.records();
  ASSERT_EQ(static_cast<long>(records.size()), std::lround(c.pull.duration / c.pull.recordInterval) + 1);
  for (std::size_t i = 0; i < records.size(); ++i)
    EXPECT_NEAR(records[i].time, static_cast<double>(i) * c.pull.recordInterval, 1e-12) << "record " << i;
  EXPECT_NEAR(resumed.pullDisplacement(), c.plate.velocity * c.pull.duration, 1e-9);
}

TEST(CheckpointResume, LargerTimeStepInTheRelaxationDoesNotHang) {
  PulloutConfig c = smallRun();
  Pullout run(c, 1);
  runUntil(run, PulloutStage::Relax);
  run.advance(300);  // of 400 relaxation steps
  const std::vector<char> bytes = run.serialize();
  c.time.dt *= 3.0;  // 300 old steps are 100 new ones of 133
  Pullout resumed = Pullout::deserialize(c, bytes.data(), bytes.size(), 1);
  const double before = resumed.world().time();
  resumed.advance(20);
  EXPECT_EQ(resumed.stage(), PulloutStage::Relax);
  resumed.advance(1000);  // returns when the pull begins
  EXPECT_EQ(resumed.stage(), PulloutStage::Pull);
  EXPECT_NEAR(resumed.world().time() - before, 33 * c.time.dt, 1e-12);
}

TEST(CheckpointResume, FrictionOfTheRunTomlAppliesFromTheRelaxationOn) {
  const std::vector<char>& bytes = pullCheckpoint();
  PulloutConfig c = smallRun();
  EXPECT_EQ(
      Pullout::deserialize(c, bytes.data(), bytes.size(), 1).world().settings().contact.tangential.friction,
      c.contact.tangential.friction);
  c.contact.tangential.friction = 0.125;
  Pullout resumed = Pullout::deserialize(c, bytes.data(), bytes.size(), 1);
  EXPECT_EQ(resumed.world().settings().contact.tangential.friction, 0.125);
  EXPECT_TRUE(resumed.settingsChangedOnResume());
}

}  // namespace
}  // namespace polydem
