// ScenarioRun: a protocol of every stage kind run in order (a level, a second deposit on
// the placed body, friction switched, a hold, a drive with body records), a save/restore
// in the middle of the drive that continues bit for bit, a held unsettled deposit that
// goes on once allowed, and states refused by a protocol they do not belong to; the stage
// kinds found by the names they declare, and which of them take steps on the clock; a
// grain added between steps, which collides at once and is part of the state.
#include "scenario/scenario_run.hpp"
#include "world/byte_stream.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace polydem {
namespace {

constexpr double kWidth = 0.06;

SceneConfig box() {
  SceneConfig c;
  c.dt = 1e-5;
  c.skin = 1e-3;
  c.defaultContact.normal.youngModulus = 1e7;
  c.defaultContact.tangential.friction = 0.0;
  c.walls.push_back({rectangle({-0.01, -0.01}, {0.0, 0.3}), 0, "left"});
  c.walls.push_back({rectangle({0.0, -0.01}, {kWidth, 0.0}), 0, "bottom"});
  c.walls.push_back({rectangle({kWidth, -0.01}, {kWidth + 0.01, 0.3}), 0, "right"});
  return c;
}

DepositStage deposit(int grains, std::int64_t firstIndex) {
  DepositStage d;
  DepositSettings& s = d.settings;
  s.grains = grains;
  s.firstIndex = firstIndex;
  s.shape.meanRadius = 0.003;
  s.left = 0.0;
  s.right = kWidth;
  s.measure = SettleMeasure::EnergyRatio;
  s.settleThreshold = 1e-4;
  s.maxSettleTime = 0.03;
  return d;
}

/// deposit, level_and_place, deposit on the plate, set_friction, relax, drive up.
Protocol pullProtocol() {
  Protocol p;
  DepositStage above = deposit(20, 20);
  above.onTopOfDriven = 0;
  DriveStage drive;
  drive.duration = 0.004;
  DrivenMotion up;
  up.velocity = {{0.0}, {{0.0, 0.05}}, true};
  up.angularVelocity = {{0.0}, {0.0}, true};
  drive.motions = {up};
  drive.restAtEnd = true;
  p.stages = {deposit(20, 0),
              LevelAndPlaceStage{0.0, kWidth, 0.012, 0.02, 0.004, 0},
              above,
              SetFrictionStage{0.4},
              RelaxStage{0.002},
              drive};
  p.bodyRecords = BodyRecordSchedule{5, 0, 0.001};
  p.bedReport = BedReportSchedule{0.0, kWidth, 0.012, 0};
  return p;
}

void runToEnd(ScenarioRun& run) {
  while (!run.done()) run.advance(777);
}

TEST(Protocol, EveryStageKindIsFoundByTheNameItDeclares) {
  std::vector<std::string> names;
  forEachStageKind([&](auto kind) {
    using Kind = typename decltype(kind)::type;
    const std::optional<ProtocolStage> stage = stageOfKind(Kind::kName);
    ASSERT_TRUE(stage.has_value()) << Kind::kName;
    EXPECT_TRUE(std::holds_alternative<Kind>(*stage)) << Kind::kName;
    EXPECT_STREQ(stageKindName(*stage), Kind::kName);
    names.push_back(Kind::kName);
  });
  EXPECT_EQ(names, (std::vector<std::string>{"deposit", "level_and_place", "set_friction", "hold", "drive"}));
  EXPECT_FALSE(stageOfKind("drvie").has_value());
  EXPECT_FALSE(stageOfKind("").has_value());
}

TEST(Protocol, TheClockRunsThroughTheRelaxAndDriveStagesOnly) {
  for (const ProtocolStage& stage : pullProtocol().stages) {
    const bool clocked =
        std::holds_alternative<RelaxStage>(stage) || std::holds_alternative<DriveStage>(stage);
    const bool instant =
        std::holds_alternative<LevelAndPlaceStage>(stage) || std::holds_alternative<SetFrictionStage>(stage);
    EXPECT_EQ(isClocked(stage), clocked) << stageKindName(stage);
    EXPECT_EQ(isInstant(stage), instant) << stageKindName(stage);
    EXPECT_EQ(ScenarioRun::stepsOfClockedStage(stage, 1e-5) > 0, clocked) << stageKindName(stage);
  }
  EXPECT_EQ(clockedDuration(RelaxStage{0.002}), 0.002);
  EXPECT_EQ(clockedDuration(SetFrictionStage{0.4}), 0.0);
  EXPECT_EQ(ScenarioRun::stepsOfClockedStage(RelaxStage{0.002}, 1e-5), 200);
}

TEST(ScenarioRun, RunsEveryStageKindInOrder) {
  ScenarioRun run(box(), pullProtocol(), 1);
  EXPECT_EQ(run.stageIndex(), 0U);
  EXPECT_TRUE(run.drivenTags().empty());
  while (run.stageIndex() == 0) run.advance(100000);
  // level_and_place ran at once: the plate is the first driven body, the second deposit began.
  ASSERT_EQ(run.stageIndex(), 2U);
  ASSERT_EQ(run.drivenTags().size(), 1U);
  const BodyState plate = run.world().body(run.drivenTags()[0]);
  EXPECT_EQ(plate.motion, Motion::Driven);
  EXPECT_NEAR(plate.position.x, 0.5 * kWidth, 1e-12);
  // Every grain of the second deposit starts above the plate's top.
  for (std::uint32_t tag : run.world().tags()) {
    const BodyState b = run.world().body(tag);
    if (b.motion == Motion::Dynamic && run.sourceOf(tag) == "deposit[1]") {
      EXPECT_GT(b.position.y, plate.position.y + 0.002);
    }
  }
  while (run.stageIndex() == 2) run.advance(100000);
  // The deposits ended: the bed report is measured, the friction switched, the hold began.
  EXPECT_TRUE(run.bed().measured());
  EXPECT_GT(run.bed().packingFraction, 0.3);
  EXPECT_EQ(run.stageIndex(), 4U);
  EXPECT_TRUE(run.clockStarted());
  EXPECT_EQ(run.world().contactParams(0, 0).tangential.friction, 0.4);
  EXPECT_TRUE(run.records().empty());
  runToEnd(run);
  // Records at the drive's start and every millisecond of it: 0, 1, ..., 4 ms.
  ASSERT_EQ(run.records().size(), 5U);
  for (std::size_t k = 0; k < run.records().size(); ++k) {
    EXPECT_NEAR(run.records()[k].time, 1e-3 * static_cast<double>(k), 1e-12);
    EXPECT_NEAR(run.records()[k].dh, 0.05e-3 * static_cast<double>(k), 1e-12);
  }
  EXPECT_FALSE(run.rotationReference().empty());
  EXPECT_EQ(run.clockStepsDone(), run.clockStepsTotal());
  // rest_at_end: the plate stopped.
  EXPECT_EQ(run.world().body(run.drivenTags()[0]).velocity.y, 0.0);
}

TEST(ScenarioRun, ResumedInTheDriveEndsBitForBitOnAnyThreadCount) {
  ScenarioRun whole(box(), pullProtocol(), 1);
  runToEnd(whole);
  ScenarioRun first(box(), pullProtocol(), 1);
  while (first.stageIndex() < 5 || first.stageStepsDone() < 150) first.advance(50);
  const std::vector<char> state = first.serialize();
  ScenarioRun resumed = ScenarioRun::deserialize(box(), pullProtocol(), state.data(), state.size(), 2);
  EXPECT_FALSE(resumed.settingsChanged());
  runToEnd(resumed);
  EXPECT_EQ(resumed.world().stateHash(), whole.world().stateHash());
  ASSERT_EQ(resumed.records().size(), whole.records().size());
  for (std::size_t k = 0; k < whole.records().size(); ++k) {
    EXPECT_EQ(resumed.records()[k].forceY, whole.records()[k].forceY);
    EXPECT_EQ(resumed.records()[k].dForce, whole.records()[k].dForce);
  }
}

TEST(ScenarioRun, AGrainAddedInTheRelaxFallsOntoTheBedAndItsStateGoesOnBitForBit) {
  Protocol longRelax = pullProtocol();
  longRelax.stages[4] = RelaxStage{0.1};  // time to fall 2 cm and come to rest
  SceneConfig damped = box();
  damped.defaultContact.normal.damping = 5.0;
  ScenarioRun run(damped, longRelax, 1);
  while (run.stageIndex() < 4) run.advance(100000);
  const std::size_t grains = run.grainCount();
  const double top = run.world().highestGrainCentre();
  const ConvexPolygon square = rectangle({-0.002, -0.002}, {0.002, 0.002});
  const std::uint32_t tag = run.addGrain(square, {0.5 * kWidth, top + 0.02}, 0.3, 0, 2500.0, {}, 0.0);
  EXPECT_EQ(tag, run.world().tags().back());
  EXPECT_EQ(run.grainCount(), grains + 1);
  EXPECT_TRUE(run.isGrain(tag));
  EXPECT_DOUBLE_EQ(run.world().body(tag).mass, 2500.0 * 16e-6);
  EXPECT_THROW(run.addGrain(square, {0.0, 0.1}, 0.0, 3, 2500.0, {}, 0.0), std::out_of_range);

  run.advance(100);
  const std::vector<char> state = run.serialize();
  ScenarioRun resumed = ScenarioRun::deserialize(damped, longRelax, state.data(), state.size(), 2);
  while (run.stageIndex() < 5) run.advance(777);
  // It fell (from the next step on) and landed on the bed (which still settles), touching it.
  EXPECT_LT(run.world().body(tag).position.y, top + 0.01);
  std::size_t contacts = 0;
  for (const ContactRecord& c : run.world().contacts()) contacts += c.tagA == tag || c.tagB == tag ? 1 : 0;
  EXPECT_GT(contacts, 0u);
  runToEnd(run);
  runToEnd(resumed);
  EXPECT_EQ(resumed.world().stateHash(), run.world().stateHash());
}

TEST(ScenarioRun, AStateOfAnotherProtocolIsRefused) {
  ScenarioRun run(box(), pullProtocol(), 1);
  while (run.stageIndex() < 4) run.advance(100000);
  const std::vector<char> state = run.serialize();
  Protocol shorter = pullProtocol();
  shorter.stages.resize(2);
  shorter.bodyRecords.reset();
  EXPECT_THROW(ScenarioRun::deserialize(box(), shorter, state.data(), state.size(), 1), FormatError);
  Protocol noPlate = pullProtocol();
  noPlate.stages[1] = RelaxStage{0.001};  // no level_and_place: no driven body before stage 4
  EXPECT_THROW(ScenarioRun::deserialize(box(), noPlate, state.data(), state.size(), 1), FormatError);
}

TEST(ScenarioRun, AnUnsettledDepositHoldsTheRunUntilAllowed) {
  Protocol strict = pullProtocol();
  auto& first = std::get<DepositStage>(strict.stages[0]).settings;
  first.settleThreshold = 1e-30;  // never met
  first.maxSettleTime = 0.005;
  first.allowUnsettled = false;
  ScenarioRun run(box(), strict, 1);
  for (int k = 0; k < 10; ++k) run.advance(1000);
  ASSERT_TRUE(run.held());
  EXPECT_EQ(run.held().deposit, 0);
  EXPECT_EQ(run.stageIndex(), 0U);
  const long held = run.world().stepCount();
  run.advance(1000);
  EXPECT_EQ(run.world().stepCount(), held) << "a held run takes no step";
  // Resumed with the deposit allowed to go on, it leaves the stage.
  const std::vector<char> state = run.serialize();
  std::get<DepositStage>(strict.stages[0]).settings.allowUnsettled = true;
  ScenarioRun resumed = ScenarioRun::deserialize(box(), strict, state.data(), state.size(), 1);
  resumed.advance(1000);
  EXPECT_FALSE(resumed.held());
  EXPECT_EQ(resumed.stageIndex(), 2U);
  EXPECT_EQ(resumed.bed().settledBelow, 0U);
}

TEST(ScenarioRun, ANewTimeStepOnResumeKeepsTheStageTimes) {
  ScenarioRun run(box(), pullProtocol(), 1);
  while (run.stageIndex() < 5 || run.stageStepsDone() < 100) run.advance(50);
  const std::vector<char> state = run.serialize();
  SceneConfig finer = box();
  finer.dt = 0.5e-5;
  ScenarioRun resumed = ScenarioRun::deserialize(finer, pullProtocol(), state.data(), state.size(), 1);
  EXPECT_TRUE(resumed.settingsChanged());
  EXPECT_EQ(resumed.stageStepsDone(), 200);
  runToEnd(resumed);
  ASSERT_EQ(resumed.records().size(), 5U);
  EXPECT_NEAR(resumed.records().back().time, 0.004, 1e-12);
}

}  // namespace
}  // namespace polydem

namespace polydem {
namespace {

Protocol freePlateProtocol() {
  Protocol p = pullProtocol();
  std::get<LevelAndPlaceStage>(p.stages[1]).free = true;
  return p;
}

TEST(ScenarioRun, AFreePlateRestsOnTheBedUntilTheDriveDrivesIt) {
  ScenarioRun run(box(), freePlateProtocol(), 1);
  while (run.stageIndex() < 2) run.advance(100000);
  const std::uint32_t plate = run.drivenTags()[0];
  const BodyState laid = run.world().body(plate);
  // Free: a rigid body of its material's density (the default material's, 5000 kg/m^2).
  EXPECT_EQ(laid.motion, Motion::Dynamic);
  EXPECT_NEAR(laid.mass, 5000.0 * 0.02 * 0.004, 1e-12);
  const std::size_t grains = run.grainCount();
  while (run.stageIndex() == 2) run.advance(100000);
  // The plate is no grain in the bed report or the counts, though it is dynamic.
  EXPECT_EQ(run.grainCount(), grains);  // the second deposit's grains were dropped as it began
  EXPECT_EQ(run.bed().grains, static_cast<std::int64_t>(run.grainCount()));
  // It sank into the bed below under its weight and that of the grains dropped on it (a
  // held plate stays where it was laid, exactly).
  const BodyState resting = run.world().body(plate);
  EXPECT_EQ(resting.motion, Motion::Dynamic);
  EXPECT_LT(resting.position.y, laid.position.y - 1e-6);
  // Through the hold it stays free; the drive drives it at the table's velocity.
  while (run.stageIndex() < 5) run.advance(1000);
  EXPECT_EQ(run.world().body(plate).motion, Motion::Driven);
  const double start = run.world().body(plate).position.y;
  runToEnd(run);
  EXPECT_NEAR(run.world().body(plate).position.y - start, 0.05 * 0.004, 1e-9);
  ASSERT_EQ(run.records().size(), 5U);
  EXPECT_NEAR(run.records().back().dh, 0.05 * 0.004, 1e-9);
}

TEST(ScenarioRun, AFreePlateResumesBitForBitFromItsFreeState) {
  ScenarioRun whole(box(), freePlateProtocol(), 1);
  runToEnd(whole);
  ScenarioRun first(box(), freePlateProtocol(), 1);
  while (first.stageIndex() < 4 || first.stageStepsDone() < 50) first.advance(25);
  ASSERT_EQ(first.world().body(first.drivenTags()[0]).motion, Motion::Dynamic);
  const std::vector<char> state = first.serialize();
  ScenarioRun resumed = ScenarioRun::deserialize(box(), freePlateProtocol(), state.data(), state.size(), 2);
  runToEnd(resumed);
  EXPECT_EQ(resumed.world().stateHash(), whole.world().stateHash());
  // A held plate's protocol refuses the state with a free (dynamic) plate.
  EXPECT_THROW(ScenarioRun::deserialize(box(), pullProtocol(), state.data(), state.size(), 1), FormatError);
}

}  // namespace
}  // namespace polydem
