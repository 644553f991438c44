// Numerical blow-ups provoked one by one: a NaN or infinite state, a grain thrown at a
// huge speed into the floor (overlap above the limit), a grain through a wall that is
// too thin, an overlap limit stricter than a settled bed, a plate pulled too fast.
// Each is found with the step, the tags and the values, and blamed on the right
// setting; a quiet bed is no blow-up.
#include "io/presets.hpp"
#include "scenario/blow_up.hpp"
#include "scenario/packing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace polydem {
namespace {

/// The tiny preset's contact law and box, with one octagon of circum-radius 5 mm at
/// `position`, flat side down (its bottom 4.62 mm below its centre).
struct Scene {
  PulloutConfig config = *presetConfig("tiny");
  World world;
  std::uint32_t grain = 0;
  Scene(Vec2 position, Vec2 velocity, double wallThickness = 0.05) : world(settingsOf(config)) {
    config.box.wallThickness = wallThickness;
    addBox(world, config.box.width, config.box.height, wallThickness);
    grain = world.addGrain(regularPolygon(8, 0.005, std::numbers::pi / 8), position, 0.0,
                           config.grains.density, velocity);
  }
  static WorldSettings settingsOf(const PulloutConfig& c) {
    WorldSettings s;
    s.timeStep = c.time.dt;
    s.contact.normal.youngModulus = c.contact.normal.youngModulus;
    s.verletSkin = c.broadphase.skin;
    return s;
  }
  BlowUp check(bool pulling = false) const { return findBlowUp(world, blowUpSettingsOf(config, pulling)); }
};

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

constexpr double kResting = 0.0046194;  // centre height of the octagon on the floor (m)

TEST(BlowUp, AQuietGrainIsNoBlowUp) {
  Scene scene({0.06, kResting}, {0.0, 0.0});
  scene.world.advance(200);
  EXPECT_FALSE(scene.check()) << scene.check().what;
}

TEST(BlowUp, NotFiniteVelocityNamesTheGrainTheStepAndTheTimeStep) {
  Scene scene({0.06, 0.1}, {std::numeric_limits<double>::quiet_NaN(), 0.0});
  scene.world.advance(3);
  const NumericalProblem problem = scene.world.findNumericalProblem(0.2);
  ASSERT_EQ(problem.kind, NumericalProblem::Kind::NotFinite);
  EXPECT_EQ(problem.tagA, scene.grain);
  const BlowUp blowUp = scene.check();
  ASSERT_TRUE(blowUp);
  EXPECT_EQ(blowUp.step, 3);
  EXPECT_TRUE(contains(blowUp.what, "step 3 ")) << blowUp.what;
  EXPECT_TRUE(contains(blowUp.what, "body " + std::to_string(scene.grain) + " has a non-finite state"))
      << blowUp.what;
  EXPECT_TRUE(contains(blowUp.what, "velocity (nan")) << blowUp.what;
  EXPECT_EQ(blowUp.setting, "time.dt");
  EXPECT_TRUE(blowUp.changeableOnResume);
  EXPECT_TRUE(contains(blowUp.reason, "contact.youngs_modulus")) << blowUp.reason;
}

TEST(BlowUp, InfinitePositionIsFound) {
  Scene scene({0.06, 0.1}, {0.0, std::numeric_limits<double>::infinity()});
  scene.world.advance(1);
  const BlowUp blowUp = scene.check();
  ASSERT_TRUE(blowUp);
  EXPECT_TRUE(contains(blowUp.what, "non-finite")) << blowUp.what;
}

TEST(BlowUp, GrainThrownIntoTheFloorOverlapsBeyondTheLimitAndBlamesTheTimeStep) {
  // 300 m/s straight down, 1.5 mm per step: in a few steps it is deep in the floor.
  Scene scene({0.06, kResting + 1e-4}, {0.0, -300.0});
  BlowUp blowUp;
  for (int step = 0; step < 20 && !blowUp; ++step) {
    scene.world.step();
    blowUp = scene.check();
  }
  ASSERT_TRUE(blowUp);
  const NumericalProblem problem = scene.world.findNumericalProblem(scene.config.health.maxOverlapFraction);
  ASSERT_EQ(problem.kind, NumericalProblem::Kind::Overlap) << blowUp.what;
  EXPECT_GT(problem.overlapFraction, scene.config.health.maxOverlapFraction);
  EXPECT_TRUE(contains(blowUp.what, "bodies 1 and " + std::to_string(scene.grain) + " overlap"))
      << blowUp.what;
  EXPECT_TRUE(contains(blowUp.what, "(limit 20 %)")) << blowUp.what;
  EXPECT_EQ(blowUp.setting, "time.dt");
  EXPECT_EQ(blowUp.settingValue, "5e-06");
  EXPECT_EQ(blowUp.suggestedValue, "2.5e-06");
}

TEST(BlowUp, ThinWallsAreBlamed) {
  // A floor of 1 nm: the contact law's length l is measured to the wall's centre, just
  // under the surface, so l is tiny and the force explodes (or the grain goes through).
  Scene scene({0.06, kResting + 1e-4}, {0.0, -0.5}, 1e-9);
  BlowUp blowUp;
  for (int step = 0; step < 20000 && !blowUp; ++step) {
    scene.world.step();
    if (step % 100 == 0) blowUp = scene.check();
  }
  ASSERT_TRUE(blowUp);
  EXPECT_TRUE(contains(blowUp.what, "grain " + std::to_string(scene.grain) + " left the box at"))
      << blowUp.what;
  EXPECT_TRUE(contains(blowUp.what, "with velocity")) << blowUp.what;
  EXPECT_EQ(blowUp.setting, "box.wall_thickness") << blowUp.what;
  EXPECT_FALSE(blowUp.changeableOnResume);
}

TEST(BlowUp, GrainFarAboveTheBoxIsFound) {
  Scene scene({0.06, 1.5}, {0.0, 0.0});  // twice the wall height is 1 m
  const BlowUp blowUp = scene.check();
  ASSERT_TRUE(blowUp);
  EXPECT_TRUE(contains(blowUp.what, "left the box at (0.06, 1.5) m")) << blowUp.what;
  EXPECT_EQ(blowUp.setting, "time.dt");
  EXPECT_EQ(blowUp.settingValue, "5e-06");
}

TEST(BlowUp, SettingValueIsWrittenAsInRunToml) {
  // The shortest text that reads back exactly, as run.toml has it, not 6 digits.
  Scene scene({0.06, 1.5}, {0.0, 0.0});
  scene.config.time.dt = 1.0 / 3.0 * 1e-5;
  const BlowUp blowUp = scene.check();
  ASSERT_TRUE(blowUp);
  EXPECT_EQ(blowUp.setting, "time.dt");
  EXPECT_EQ(blowUp.settingValue, "3.3333333333333333e-06");
}

TEST(BlowUp, LimitStricterThanASettledBedBlamesTheLimit) {
  Scene scene({0.06, kResting - 1e-7}, {0.0, 0.0});
  scene.world.advance(200);  // resting on the floor: an overlap of ~1e-5 of its area
  scene.config.health.maxOverlapFraction = 1e-6;
  const BlowUp blowUp = scene.check();
  ASSERT_TRUE(blowUp);
  EXPECT_EQ(blowUp.setting, "health.max_overlap_fraction");
  EXPECT_TRUE(blowUp.changeableOnResume);
  EXPECT_EQ(blowUp.suggestedValue, "0.2");
}

TEST(BlowUp, PlatePulledFasterThanTheGrainsCanFollowBlamesThePlateVelocity) {
  Scene scene({0.06, 1.5}, {0.0, 0.0});
  scene.config.plate.velocity = 500.0;  // 2.5 mm per step
  const BlowUp blowUp = scene.check(true);
  ASSERT_TRUE(blowUp);
  EXPECT_EQ(blowUp.setting, "plate.velocity");
  EXPECT_FALSE(blowUp.changeableOnResume);
  EXPECT_TRUE(contains(blowUp.reason, "per step")) << blowUp.reason;
  // Not while the plate rests (deposition): then it is not the plate.
  EXPECT_EQ(scene.check(false).setting, "time.dt");
}

}  // namespace
}  // namespace polydem
