// The deposition protocol and the pull, on a small version of the tiny preset.
#include "io/config_toml.hpp"
#include "io/presets.hpp"
#include "measure/record_measurements.hpp"
#include "scenario/pullout.hpp"
#include "world/byte_stream.hpp"
#include "world/fnv_hash.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace polydem {
namespace {

PulloutConfig smallTiny() {
  PulloutConfig c = *presetConfig("tiny");
  c.box.width = 0.08;
  c.plate.width = 0.03;
  c.deposition.grainsBelow = 40;
  c.deposition.grainsAbove = 80;
  c.deposition.maxSettleTime = 1.5;
  c.pull.duration = 0.02;
  validateConfig(c);
  return c;
}

/// Runs until the given stage begins.
void runUntil(Pullout& run, PulloutStage stage) {
  while (run.stage() != stage && !run.done()) run.advance(5000);
}

TEST(Pullout, DepositionBuildsADenseBedWithTheCentredPlateInside) {
  const PulloutConfig c = smallTiny();
  Pullout run(c, 1);
  runUntil(run, PulloutStage::Relax);
  ASSERT_TRUE(run.atDepositedBed());
  const World& world = run.world();
  const BodyState plate = world.body(run.plateTag());
  // Centred, level, of the configured size, at rest until the pull.
  EXPECT_DOUBLE_EQ(plate.position.x, 0.5 * c.box.width);
  EXPECT_EQ(plate.angle, 0.0);
  EXPECT_EQ(plate.velocity.y, 0.0);
  const ConvexPolygon shape = world.worldShape(run.plateTag());
  EXPECT_NEAR(shape.vertices[1].x - shape.vertices[0].x, c.plate.width, 1e-12);
  EXPECT_NEAR(shape.vertices[2].y - shape.vertices[1].y, c.plate.thickness, 1e-12);

  // All grains dropped on the plate are kept, a few below it were removed to flatten.
  std::size_t below = 0, above = 0;
  double grainArea = 0.0, top = 0.0;
  for (std::uint32_t tag : world.tags()) {
    const BodyState b = world.body(tag);
    if (b.motion != Motion::Dynamic) continue;
    (b.position.y < plate.position.y - 0.5 * c.plate.thickness ? below : above) += 1;
    grainArea += b.area;
    top = std::max(top, b.position.y);
    ASSERT_GT(b.position.y, 0.0);
    ASSERT_LT(b.position.x, c.box.width);
    ASSERT_GT(b.position.x, 0.0);
  }
  const auto dropped = static_cast<std::size_t>(c.deposition.grainsBelow + c.deposition.grainsAbove);
  EXPECT_EQ(run.grainCount(), below + above);
  EXPECT_LE(below + above, dropped);
  EXPECT_GE(below + above, dropped * 9 / 10);
  // Grains of the second drop that fall beside the plate end up below its bottom.
  EXPECT_GE(above, static_cast<std::size_t>(c.deposition.grainsAbove * 8 / 10));
  // Packing fraction of the bed up to its top grain centre, plate excluded. The top
  // layer is half empty and this short deposition is not fully settled, so this is
  // below the ~0.8 of a settled polygon bed.
  const double bedArea = c.box.width * (top + c.grains.meanRadius) - c.plate.width * c.plate.thickness;
  const double fraction = grainArea / bedArea;
  EXPECT_GT(fraction, 0.55);
  EXPECT_LT(fraction, 0.92);
  std::printf("grains below %zu above %zu, packing fraction %.3f, plate at %.4f m, top %.4f m\n", below,
              above, fraction, plate.position.y, top);
}

TEST(Pullout, PullMovesThePlateAtItsVelocityAndRecordsTheForce) {
  const PulloutConfig c = smallTiny();
  Pullout run(c, 1);
  runUntil(run, PulloutStage::Done);
  const auto& records = run.records();
  const long expected = std::lround(c.pull.duration / c.pull.recordInterval) + 1;
  ASSERT_EQ(static_cast<long>(records.size()), expected);
  for (std::size_t i = 0; i < records.size(); ++i) {
    EXPECT_NEAR(records[i].time, static_cast<double>(i) * c.pull.recordInterval, 1e-12);
    EXPECT_NEAR(records[i].dh, c.plate.velocity * records[i].time, 1e-12);
    EXPECT_GE(records[i].dForce, 0.0);
    EXPECT_LE(records[i].dForce, 1.5);
  }
  // Pulling against the overburden: the bed resists with more than its weight above.
  EXPECT_GT(records.back().forceY, 0.0);
  EXPECT_GT(records.back().contacts, 0);
}

TEST(Pullout, CheckpointRoundTripContinuesBitIdentically) {
  const PulloutConfig c = smallTiny();
  Pullout straight(c, 1);
  runUntil(straight, PulloutStage::Pull);
  const std::vector<char> bytes = straight.serialize();
  Pullout resumed = Pullout::deserialize(c, bytes.data(), bytes.size(), 2);
  runUntil(straight, PulloutStage::Done);
  runUntil(resumed, PulloutStage::Done);
  ASSERT_EQ(straight.records().size(), resumed.records().size());
  for (std::size_t i = 0; i < straight.records().size(); ++i) {
    const DrivenBodyRecord& a = straight.records()[i];
    const DrivenBodyRecord& b = resumed.records()[i];
    EXPECT_EQ(a.forceY, b.forceY) << "record " << i;
    EXPECT_EQ(a.forceX, b.forceX) << "record " << i;
    EXPECT_EQ(a.dh, b.dh) << "record " << i;
    EXPECT_EQ(a.dForce, b.dForce) << "record " << i;
    EXPECT_EQ(a.contacts, b.contacts) << "record " << i;
  }
  EXPECT_EQ(straight.world().stateHash(), resumed.world().stateHash());
}

TEST(Pullout, SettledBedReportsItsHeightDepthAndPacking) {
  const PulloutConfig c = smallTiny();
  Pullout run(c, 1);
  runUntil(run, PulloutStage::Relax);
  const BedReport& bed = run.bed();
  ASSERT_TRUE(bed.measured());
  // Both stages met the criterion (kinetic energy below 1e-4 m g r_mean per grain).
  EXPECT_TRUE(bed.settled());
  EXPECT_LT(bed.energyRatioBelow, c.deposition.settleEnergyRatio);
  EXPECT_LT(bed.energyRatioAbove, c.deposition.settleEnergyRatio);
  EXPECT_LT(bed.settleSecondsBelow, c.deposition.maxSettleTime);
  EXPECT_EQ(bed.grains, static_cast<std::int64_t>(run.grainCount()));
  // The mean surface lies between the highest grain centre minus a grain and plus one.
  const double plateY = run.world().body(run.plateTag()).position.y;
  EXPECT_GT(bed.bedHeight, bed.highestGrainCentre - 2.0 * c.grains.meanRadius);
  EXPECT_LT(bed.bedHeight, bed.highestGrainCentre + 1.5 * c.grains.meanRadius);
  EXPECT_DOUBLE_EQ(bed.plateDepth, bed.bedHeight - plateY);
  EXPECT_DOUBLE_EQ(bed.plateHeightFraction, plateY / bed.bedHeight);
  // A settled frictionless polygon bed: dense, though its walls and surface loosen it.
  EXPECT_GT(bed.packingFraction, 0.75);
  EXPECT_LT(bed.packingFraction, 0.9);
  // The report travels with the state, so a run from a cached bed has it too.
  const std::vector<char> bytes = run.serialize();
  const Pullout cached = Pullout::fromDepositedBed(c, bytes.data(), bytes.size(), 1);
  EXPECT_EQ(std::memcmp(&cached.bed(), &bed, sizeof(BedReport)), 0);
}

TEST(Pullout, TinyPresetSettlesBothStagesWithinItsLimit) {
  // A preset must pull a bed at rest: both stages meet the criterion, each well before
  // deposition.max_settle_time (the default preset does the same: 0.82 s and 0.87 s of
  // its 1.5 s, measured by hand; too long a deposition for the unit tests).
  const PulloutConfig c = *presetConfig("tiny");
  Pullout run(c, 2);
  runUntil(run, PulloutStage::Relax);
  ASSERT_TRUE(run.heldReason().empty()) << run.heldReason();
  EXPECT_TRUE(run.bed().settled());
  EXPECT_LT(run.bed().settleSecondsBelow, 0.8 * c.deposition.maxSettleTime);
  EXPECT_LT(run.bed().settleSecondsAbove, 0.8 * c.deposition.maxSettleTime);
}

TEST(Pullout, UnsettledBedStopsBeforeThePullAndGoesOnWhenAllowedOrGivenTime) {
  PulloutConfig c = smallTiny();
  c.deposition.maxSettleTime = 0.02;  // far too short for the grains to come to rest
  Pullout run(c, 1);
  for (int i = 0; i < 100 && run.heldReason().empty(); ++i) run.advance(5000);
  ASSERT_FALSE(run.heldReason().empty());
  EXPECT_NE(run.heldReason().find("did not settle"), std::string::npos) << run.heldReason();
  EXPECT_NE(run.heldReason().find("max_settle_time"), std::string::npos) << run.heldReason();
  EXPECT_EQ(run.stage(), PulloutStage::DepositBelow);
  // Held: more calls change nothing.
  const long held = run.world().stepCount();
  run.advance(5000);
  EXPECT_EQ(run.world().stepCount(), held);
  EXPECT_FALSE(run.heldReason().empty());
  const std::vector<char> bytes = run.serialize();

  // Resumed with unsettled beds allowed: the stage ends where it stood, and the bed
  // report says it did not settle.
  PulloutConfig allowed = c;
  allowed.deposition.allowUnsettled = true;
  Pullout pulled = Pullout::deserialize(allowed, bytes.data(), bytes.size(), 1);
  pulled.advance(1);
  EXPECT_EQ(pulled.stage(), PulloutStage::DepositAbove);
  runUntil(pulled, PulloutStage::Relax);
  EXPECT_FALSE(pulled.bed().settled());
  EXPECT_EQ(pulled.bed().settledBelow, 0u);

  // Resumed with a longer limit: settling goes on, and the bed is bit for bit the one
  // that limit gives from the start.
  PulloutConfig longer = c;
  longer.deposition.maxSettleTime = 1.5;
  Pullout resumed = Pullout::deserialize(longer, bytes.data(), bytes.size(), 1);
  Pullout straight(longer, 1);
  runUntil(resumed, PulloutStage::Relax);
  runUntil(straight, PulloutStage::Relax);
  EXPECT_TRUE(resumed.bed().settled());
  EXPECT_EQ(resumed.world().stateHash(), straight.world().stateHash());
  EXPECT_EQ(resumed.world().stepCount(), straight.world().stepCount());

  // A cached bed that did not settle is held at the start of the relaxation too.
  runUntil(pulled, PulloutStage::Relax);
  ASSERT_TRUE(pulled.atDepositedBed());
  const std::vector<char> unsettledBed = pulled.serialize();
  Pullout fromCache = Pullout::fromDepositedBed(c, unsettledBed.data(), unsettledBed.size(), 1);
  fromCache.advance(1000);
  EXPECT_FALSE(fromCache.heldReason().empty());
  EXPECT_TRUE(fromCache.atDepositedBed());
}

// The rotation field is the turn since the pull started: zero for every grain at the
// first record, although the grains' absolute angles (placement angle and spin during
// deposition) are far from zero then.
TEST(Pullout, RotationFieldIsZeroAtTheFirstRecordOfThePull) {
  PulloutConfig c = smallTiny();
  c.analysis.fieldStepsDh = {0.0};  // step I at the first record (dh = 0; the file format requires > 0)
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("polydem_rotation_" + std::to_string(::getpid()));
  std::filesystem::remove_all(folder);
  Pullout run(c, 1);
  RecordMeasurements measurements(recordSettingsOf(c), folder);
  measurements.setRotationReference(&run.rotationReference());
  double largestAngle = 0.0;
  std::size_t grainsSeen = 0;
  run.setRecordObserver([&](const World& world, std::uint32_t plate, DrivenBodyRecord& record) {
    if (run.records().empty()) {
      for (std::uint32_t tag : world.tags()) {
        const BodyState b = world.body(tag);
        if (b.motion != Motion::Dynamic) continue;
        ++grainsSeen;
        largestAngle = std::max(largestAngle, std::abs(b.angle));
        ASSERT_TRUE(run.rotationReference().rotation(tag, b.angle).has_value()) << "tag " << tag;
        EXPECT_EQ(*run.rotationReference().rotation(tag, b.angle), 0.0) << "tag " << tag;
      }
    }
    measurements.measure(world, plate, record, c.plate.velocity);
  });
  runUntil(run, PulloutStage::Pull);
  ASSERT_EQ(run.records().size(), 1U);
  EXPECT_EQ(grainsSeen, run.grainCount());
  EXPECT_GT(largestAngle, 1.0) << "the absolute angles hold the placement angles: not a test of anything";

  std::ifstream in(folder / "step-I-grains.csv");
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "tag,x_m,y_m,vy_relative,rotation_rad,contacts");
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream row(line);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    ASSERT_EQ(fields.size(), 6U) << line;
    EXPECT_EQ(std::stod(fields[4]), 0.0) << line;
    ++rows;
  }
  EXPECT_EQ(rows, run.grainCount());
  std::filesystem::remove_all(folder);
}

TEST(Pullout, PullStartAnglesSurviveACheckpointBitForBit) {
  const PulloutConfig c = smallTiny();
  Pullout run(c, 1);
  EXPECT_TRUE(run.rotationReference().empty());
  EXPECT_TRUE(std::isnan(run.pullTime()));
  runUntil(run, PulloutStage::Pull);
  EXPECT_TRUE(run.atPullStart());
  EXPECT_EQ(run.pullTime(), 0.0);
  EXPECT_EQ(run.pullStartTime(), run.world().time());
  run.advance(1000);
  const std::vector<char> bytes = run.serialize();
  const Pullout resumed = Pullout::deserialize(c, bytes.data(), bytes.size(), 2);
  const RotationReference& a = run.rotationReference();
  const RotationReference& b = resumed.rotationReference();
  ASSERT_EQ(a.tags, b.tags);
  ASSERT_EQ(a.angles.size(), b.angles.size());
  EXPECT_EQ(a.tags.size(), run.grainCount());
  EXPECT_EQ(std::memcmp(a.angles.data(), b.angles.data(), a.angles.size() * sizeof(double)), 0);
  const double startA = run.pullStartTime(), startB = resumed.pullStartTime();
  EXPECT_EQ(std::memcmp(&startA, &startB, sizeof(double)), 0);
  EXPECT_EQ(run.pullTime(), resumed.pullTime());
}

TEST(Pullout, CheckpointOfTheFormerFormatIsRefusedAsAnotherVersion) {
  const PulloutConfig c = smallTiny();
  Pullout run(c, 1);
  std::vector<char> bytes = run.serialize();
  const std::uint32_t former = 2;  // records without the backfill, surface and heap
  std::memcpy(bytes.data() + 8, &former, sizeof(former));
  Fnv1a checksum;
  checksum.add(bytes.data(), bytes.size() - sizeof(std::uint64_t));
  const std::uint64_t value = checksum.value();
  std::memcpy(bytes.data() + bytes.size() - sizeof(value), &value, sizeof(value));
  try {
    (void)Pullout::deserialize(c, bytes.data(), bytes.size(), 1);
    FAIL() << "a checkpoint of format version 2 was read";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("written by another version of polydem"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace polydem
