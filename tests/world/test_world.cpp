// Behaviour of the World API: bodies of each motion kind, removal, validation.
#include "world_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace polydem {
namespace {

TEST(World, RejectsPolygonsThatAreNotConvexCounterClockwise) {
  World world{WorldSettings{}};
  ConvexPolygon clockwise = rectangle({0, 0}, {1, 1});
  std::reverse(clockwise.vertices.begin(), clockwise.vertices.end());
  EXPECT_THROW(world.addWall(clockwise), std::invalid_argument);
  const ConvexPolygon arrow{{{0, 0}, {2, 0}, {1, 0.2}, {2, 1}, {0, 1}}};
  EXPECT_THROW(world.addWall(arrow), std::invalid_argument);
  EXPECT_THROW(world.addGrain(regularPolygon(6, 0.005), {0, 0}, 0.0, -1.0), std::invalid_argument);
  WorldSettings noTime;
  noTime.timeStep = 0.0;
  EXPECT_THROW(World{noTime}, std::invalid_argument);
}

TEST(World, MassAndInertiaComeFromThePolygon) {
  World world{WorldSettings{}};
  const std::uint32_t tag = world.addGrain(rectangle({0, 0}, {0.02, 0.01}), {1.0, 2.0}, 0.3, 5000.0);
  const BodyState b = world.body(tag);
  EXPECT_DOUBLE_EQ(b.mass, 5000.0 * 0.02 * 0.01);
  EXPECT_NEAR(b.momentOfInertia, b.mass * (0.02 * 0.02 + 0.01 * 0.01) / 12.0, 1e-18);
  EXPECT_DOUBLE_EQ(b.position.x, 1.0);
  EXPECT_DOUBLE_EQ(b.angle, 0.3);
}

TEST(World, FreeFallFollowsGravityExactly) {
  World world{WorldSettings{}};
  const std::uint32_t tag = world.addGrain(regularPolygon(7, 0.005), {0.0, 1.0}, 0.0, 5000.0, {0.1, 0.0});
  world.advance(4000);
  const double t = world.time();
  const BodyState b = world.body(tag);
  // Velocity Verlet is exact for constant acceleration (up to rounding).
  EXPECT_NEAR(b.position.y, 1.0 - 0.5 * 9.81 * t * t, 1e-12);
  EXPECT_NEAR(b.position.x, 0.1 * t, 1e-14);
  EXPECT_NEAR(b.velocity.y, -9.81 * t, 1e-12);
}

TEST(World, DrivenBodyMovesAtItsVelocityAndFeelsTheGrains) {
  WorldSettings settings;
  settings.gravity = {0.0, 0.0};
  World world(settings);
  const std::uint32_t plate = world.addDrivenBody(rectangle({-0.05, -0.005}, {0.05, 0.005}), {0.0, 0.01});
  const std::uint32_t grain = world.addGrain(regularPolygon(6, 0.005), {0.0, 0.00935}, 0.0, 5000.0);
  world.advance(2000);
  const BodyState p = world.body(plate);
  EXPECT_NEAR(p.position.y, 0.01 * world.time(), 1e-15);
  EXPECT_EQ(p.position.x, 0.0);
  EXPECT_EQ(p.angle, 0.0);
  EXPECT_EQ(p.velocity.y, 0.01);
  const BodyState g = world.body(grain);
  EXPECT_GT(g.velocity.y, 0.0);  // pushed up
  // Whatever the grain felt last step, the plate felt the opposite.
  if (world.contactCount() > 0) {
    EXPECT_DOUBLE_EQ(p.force.y, -g.force.y);
    EXPECT_LT(p.force.y, 0.0);
  }
}

TEST(World, SettledGrainOnFloorLoadsTheWallWithItsWeight) {
  WorldSettings settings;
  World world(settings);
  const BoxWalls box = addBox(world, 0.1, 0.1, 0.02);
  const std::uint32_t grain = world.addGrain(rectangle({0, 0}, {0.01, 0.01}), {0.05, 0.00499}, 0.0, 5000.0);
  settle(world, {1e-14, 400000, 2000});
  const double weight = world.body(grain).mass * 9.81;
  EXPECT_NEAR(world.body(box.bottom).force.y, -weight, 1e-6 * weight);
  EXPECT_NEAR(world.body(grain).force.y, 0.0, 1e-6 * weight);
  // The square lies flat: the contact normal is vertical.
  const auto contacts = world.contacts();
  ASSERT_EQ(contacts.size(), 1U);
  EXPECT_NEAR(std::abs(contacts[0].normal.y), 1.0, 1e-12);
}

TEST(World, RemovingBodiesKeepsTheOthersAndTheirContacts) {
  World world = testing::densePacking(1, 200);
  const std::size_t before = world.bodyCount();
  const auto contactsBefore = world.contacts();
  world.removeBodiesIf([](std::uint32_t tag) { return tag % 10 == 3; });
  EXPECT_EQ(world.bodyCount(), before - 20);
  EXPECT_THROW(world.body(13), std::out_of_range);
  // Contacts between kept bodies keep their spring.
  std::size_t kept = 0;
  for (const ContactRecord& c : world.contacts()) {
    for (const ContactRecord& old : contactsBefore) {
      if (old.tagA == c.tagA && old.tagB == c.tagB) {
        EXPECT_EQ(old.tangentialSpring, c.tangentialSpring);
        ++kept;
      }
    }
  }
  EXPECT_GT(kept, 0U);
  world.advance(100);  // and the world steps on
  EXPECT_TRUE(std::isfinite(world.kineticEnergy()));
}

}  // namespace
}  // namespace polydem
