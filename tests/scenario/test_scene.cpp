// The Scene state machine: deposits before the clock, driven bodies on their tables,
// the ledger from the clock's start, and a save/restore that continues bit for bit on
// any thread count.
#include "scenario/scene.hpp"
#include "world/byte_stream.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace polydem {
namespace {

/// A driven plate under a deposit of 40 grains in a box, then lifted: every feature.
SceneConfig smallPull() {
  SceneConfig c;
  c.duration = 0.02;
  c.dt = 1e-5;
  c.skin = 1e-3;
  c.defaultContact.normal.youngModulus = 1e7;
  c.materials = {{"sand", 5000.0}, {"steel", 7800.0}};
  SceneContactPair slippery;
  slippery.materialA = 0;
  slippery.materialB = 1;
  slippery.params = c.defaultContact;
  slippery.params.tangential.friction = 0.1;
  c.contactPairs.push_back(slippery);
  c.walls.push_back({rectangle({-0.01, -0.01}, {0.0, 0.3}), 1, "left"});
  c.walls.push_back({rectangle({0.0, -0.01}, {0.06, 0.0}), 1, "bottom"});
  c.walls.push_back({rectangle({0.06, -0.01}, {0.07, 0.3}), 1, "right"});
  SceneDriven plate;
  plate.shape = rectangle({0.02, 0.01}, {0.04, 0.015});
  plate.velocity = {{0.0, 0.01}, {{0.0, 0.0}, {0.0, 0.5}}, true};  // 0 to 0.5 m/s in 10 ms, then held
  plate.angularVelocity = {{0.0}, {0.0}, true};
  plate.material = 1;
  c.driven.push_back(plate);
  DepositSettings d;
  d.grains = 40;
  d.shape.meanRadius = 0.003;
  d.left = 0.0;
  d.right = 0.06;
  d.bottom = 0.02;
  d.settleThreshold = 1e-4;
  d.maxSettleTime = 0.05;
  c.deposits.push_back(d);
  return c;
}

void runToEnd(Scene& s) {
  while (!s.done()) s.advance(700);
}

TEST(Scene, DepositsSettleBeforeTheClockThenTheDrivenBodyFollowsItsTable) {
  Scene scene(smallPull(), 1);
  EXPECT_EQ(scene.stage(), SceneStage::Deposit);
  EXPECT_EQ(scene.clockStepsDone(), 0);
  EXPECT_EQ(scene.grainCount(), 40U);
  while (!scene.running()) scene.advance(10000);
  EXPECT_EQ(scene.clockStepsDone(), 0);
  EXPECT_TRUE(scene.world().energyLedgerEnabled());
  EXPECT_EQ(scene.sourceOf(scene.world().tags().back()), "deposit[0]");
  const double y0 = scene.world().body(scene.drivenTags()[0]).position.y;
  runToEnd(scene);
  EXPECT_EQ(scene.clockStepsDone(), 2000);
  // Midpoint velocities integrate the ramp exactly: 0.5 * 0.01 * 0.5 + 0.01 * 0.5 m.
  EXPECT_NEAR(scene.world().body(scene.drivenTags()[0]).position.y - y0, 0.0075, 1e-12);
  const EnergyBalance e = scene.world().energyBalance();
  EXPECT_GT(e.workDriven, 0.0);
  // Verlet's offset dt^2 |F|^2 / 8m of the contacts still loaded: 9.5e-6 measured.
  EXPECT_LT(std::abs(e.balance()), 3e-5 * (e.workDriven + std::abs(e.workGravity)));
}

TEST(Scene, SaveAndRestoreContinuesBitIdenticallyOnAnyThreadCount) {
  const SceneConfig c = smallPull();
  Scene straight(c, 1);
  straight.advance(3000);  // in the deposit
  const std::vector<char> inDeposit = straight.serialize();
  while (!straight.running()) straight.advance(5000);
  straight.advance(600);
  const std::vector<char> inRun = straight.serialize();
  runToEnd(straight);

  for (const std::vector<char>* state : {&inDeposit, &inRun}) {
    Scene resumed = Scene::deserialize(c, state->data(), state->size(), 2);
    runToEnd(resumed);
    EXPECT_EQ(resumed.world().stateHash(), straight.world().stateHash());
    const EnergyBalance a = resumed.world().energyBalance();
    const EnergyBalance b = straight.world().energyBalance();
    EXPECT_EQ(std::memcmp(&a, &b, sizeof(a)), 0);
  }
}

TEST(Scene, ForeignOrMismatchedStatesAreRefused) {
  const SceneConfig c = smallPull();
  const Scene scene(c, 1);
  std::vector<char> bytes = scene.serialize();
  SceneConfig other = c;
  other.driven.clear();
  EXPECT_THROW(Scene::deserialize(other, bytes.data(), bytes.size(), 1), FormatError);
  bytes[bytes.size() / 2] ^= 1;
  EXPECT_THROW(Scene::deserialize(c, bytes.data(), bytes.size(), 1), FormatError);
  const std::vector<char> world = scene.world().serialize();
  EXPECT_THROW(Scene::deserialize(c, world.data(), world.size(), 1), FormatError);
}

// A resumed scene follows its run.toml (resume --set scene.dt=... after a blow-up): the
// scene's clock goes on from the same time in steps of the new dt, and the driven body
// keeps to its table.
TEST(Scene, AResumeWithAnotherTimeStepKeepsTheScenesClock) {
  const SceneConfig c = smallPull();
  Scene scene(c, 1);
  while (!scene.running()) scene.advance(10000);
  scene.advance(400);
  ASSERT_EQ(scene.clockStepsDone(), 400);
  const std::vector<char> bytes = scene.serialize();
  SceneConfig finer = c;
  finer.dt = 0.5 * c.dt;
  Scene resumed = Scene::deserialize(finer, bytes.data(), bytes.size(), 1);
  EXPECT_EQ(resumed.world().settings().timeStep, finer.dt);
  EXPECT_EQ(resumed.clockStepsDone(), 800);
  EXPECT_DOUBLE_EQ(resumed.sceneTime(), scene.sceneTime());
  bool logged = false;
  for (const std::string& line : resumed.takeLog())
    logged |= line.find("time step changed") != std::string::npos;
  EXPECT_TRUE(logged);
  // On the table's ramp the plate's speed is the table's at the middle of each new step.
  const double y0 = resumed.world().body(resumed.drivenTags()[0]).position.y;
  resumed.advance(200);
  const double t0 = scene.sceneTime();
  const double t1 = t0 + 200 * finer.dt;
  const double expected = 0.5 * 50.0 * (t1 * t1 - t0 * t0);  // v = 50 t on the ramp: the exact displacement
  EXPECT_NEAR(resumed.world().body(resumed.drivenTags()[0]).position.y - y0, expected, 1e-12);
  // Same time step: nothing changes and nothing is logged.
  Scene same = Scene::deserialize(c, bytes.data(), bytes.size(), 1);
  EXPECT_EQ(same.clockStepsDone(), 400);
  EXPECT_TRUE(same.takeLog().empty());
}

}  // namespace
}  // namespace polydem
