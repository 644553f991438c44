// Behaviour of the World API: bodies of each motion kind, removal, validation.
#include "world_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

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
  std::vector<std::pair<std::uint32_t, ConvexPolygon>> shapesBefore;
  for (std::uint32_t tag : world.tags())
    if (tag % 10 != 3) shapesBefore.emplace_back(tag, world.localShape(tag));
  world.removeBodiesIf([](std::uint32_t tag) { return tag % 10 == 3; });
  EXPECT_EQ(world.bodyCount(), before - 20);
  EXPECT_THROW(world.body(13), std::out_of_range);
  // The corner arrays are compacted in place: every kept body keeps its corners, also
  // after a body is added into the room the removed ones left.
  const std::uint32_t added = world.addGrain(regularPolygon(7, 0.004), {0.0, 0.5}, 0.3, 2600.0);
  EXPECT_EQ(world.localShape(added).vertices.size(), 7U);
  for (const auto& [tag, shape] : shapesBefore) {
    const ConvexPolygon now = world.localShape(tag);
    ASSERT_EQ(now.vertices.size(), shape.vertices.size()) << "tag " << tag;
    for (std::size_t k = 0; k < now.vertices.size(); ++k) {
      EXPECT_EQ(now.vertices[k].x, shape.vertices[k].x) << "tag " << tag;
      EXPECT_EQ(now.vertices[k].y, shape.vertices[k].y) << "tag " << tag;
    }
  }
  world.removeBodiesIf([added](std::uint32_t tag) { return tag == added; });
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

TEST(World, ReservingRoomChangesNoResult) {
  const auto build = [](bool reserve) {
    World world{WorldSettings{}};
    if (reserve) world.reserve(60, 60 * 9);
    addBox(world, 0.2, 0.4, 0.02);
    for (int k = 0; k < 50; ++k)
      world.addGrain(regularPolygon(6 + k % 5, 0.008), {0.02 + 0.035 * (k % 5), 0.02 + 0.02 * (k / 5)},
                     0.1 * k, 2600.0);
    world.advance(300);
    return world.stateHash();
  };
  EXPECT_EQ(build(true), build(false));
}

TEST(World, ContactTableMustBeSymmetricAndCoverEveryMaterial) {
  World world{WorldSettings{}};
  const std::uint32_t grain = world.addGrain(regularPolygon(6, 0.005), {0, 0}, 0.0, 5000.0);
  EXPECT_EQ(world.materialCount(), 1U);
  EXPECT_EQ(world.material(grain), 0U);
  EXPECT_THROW(world.setMaterial(grain, 1), std::invalid_argument);
  ContactParams sticky;
  sticky.tangential.friction = 0.9;
  EXPECT_THROW(world.setContactTable(2, {ContactParams{}, sticky}), std::invalid_argument);  // 2 of 4
  EXPECT_THROW(world.setContactTable(2, {ContactParams{}, sticky, ContactParams{}, ContactParams{}}),
               std::invalid_argument);  // not symmetric
  world.setContactTable(2, {ContactParams{}, sticky, sticky, ContactParams{}});
  world.setMaterial(grain, 1);
  EXPECT_EQ(world.contactParams(0, 1).tangential.friction, 0.9);
  EXPECT_EQ(world.contactParams(1, 1).tangential.friction, ContactParams{}.tangential.friction);
  EXPECT_THROW(world.setContactTable(1, {ContactParams{}}), std::invalid_argument);  // grain is material 1
}

TEST(World, FrictionOfEachPairOfMaterialsDecidesWhetherABlockSlides) {
  // Two blocks on one plane under gravity tilted by tan(theta) = 0.5: the pair (plane,
  // rough) has mu = 0.8 and holds its block, the pair (plane, smooth) has mu = 0.2.
  const double theta = std::atan(0.5);
  WorldSettings settings;
  settings.timeStep = 1e-5;
  settings.gravity = {9.81 * std::sin(theta), -9.81 * std::cos(theta)};
  settings.contact.normal.youngModulus = 1e7;
  World world(settings);
  ContactParams rough, smooth, none;
  rough.normal.youngModulus = smooth.normal.youngModulus = none.normal.youngModulus = 1e7;
  rough.tangential.friction = 0.8;
  smooth.tangential.friction = 0.2;
  // Materials: 0 plane, 1 rough block, 2 smooth block; blocks never meet.
  world.setContactTable(3, {none, rough, smooth, rough, none, none, smooth, none, none});
  world.addWall(rectangle({-0.5, -0.5}, {0.5, 0.0}));
  // Sunk by the equilibrium depth F_N l / (Y h), l ~ 4 (h/2) 0.25 / (h/2 + 0.25).
  const double sink = 5000.0 * 1e-4 * 9.81 * std::cos(theta) * (4.0 * 0.005 * 0.25 / 0.255) / (1e7 * 0.01);
  const ConvexPolygon square = rectangle({-0.005, -0.005}, {0.005, 0.005});
  const std::uint32_t roughBlock = world.addGrain(square, {-0.2, 0.005 - sink}, 0.0, 5000.0);
  const std::uint32_t smoothBlock = world.addGrain(square, {0.1, 0.005 - sink}, 0.0, 5000.0);
  world.setMaterial(roughBlock, 1);
  world.setMaterial(smoothBlock, 2);
  world.advance(5000);
  const Vec2 roughStart = world.body(roughBlock).position;
  const Vec2 smoothStart = world.body(smoothBlock).position;
  const Vec2 smoothVelocity = world.body(smoothBlock).velocity;
  world.advance(20000);
  EXPECT_LT(std::abs(world.body(roughBlock).position.x - roughStart.x), 1e-5);
  const double a = 9.81 * (std::sin(theta) - 0.2 * std::cos(theta));
  const double expected = smoothVelocity.x * 0.2 + 0.5 * a * 0.2 * 0.2;
  EXPECT_NEAR(world.body(smoothBlock).position.x - smoothStart.x, expected, 0.02 * expected);
}

TEST(World, MaterialsSurviveRemovalReorderingAndSerialization) {
  World world = testing::densePacking(1, 100);
  ContactParams soft = world.settings().contact;
  ContactParams slippery = soft;
  slippery.tangential.friction = 0.1;
  world.setContactTable(2, {soft, slippery, slippery, soft});
  for (std::uint32_t tag : world.tags())
    if (tag % 3 == 0) world.setMaterial(tag, 1);
  world.removeBodiesIf([](std::uint32_t tag) { return tag % 7 == 5; });
  std::vector<std::uint32_t> order = world.tags();
  std::reverse(order.begin(), order.end());
  world.reorderStorage(order);
  const std::vector<char> bytes = world.serialize();
  const World copy = World::deserialize(bytes.data(), bytes.size(), 1);
  for (std::uint32_t tag : copy.tags()) EXPECT_EQ(copy.material(tag), tag % 3 == 0 ? 1U : 0U) << tag;
  EXPECT_EQ(copy.contactParams(0, 1).tangential.friction, 0.1);
}

}  // namespace
}  // namespace polydem

namespace polydem {
namespace {

TEST(World, AReleasedDrivenBodyFallsAndADrivenOneStopsResponding) {
  World world{WorldSettings{}};
  world.enableEnergyLedger();
  const ConvexPolygon shape = rectangle({-0.02, 0.995}, {0.02, 1.005});
  const std::uint32_t plate = world.addDrivenBody(shape, {0.0, 0.1});
  world.advance(100);
  EXPECT_THROW(world.driveBody(plate), std::invalid_argument);  // already driven
  // Released: the mass and inertia of its shape at the density, falling from its velocity.
  world.releaseDrivenBody(plate, 5000.0);
  const BodyState released = world.body(plate);
  EXPECT_EQ(released.motion, Motion::Dynamic);
  EXPECT_NEAR(released.mass, 5000.0 * 0.04 * 0.01, 1e-12);
  EXPECT_NEAR(released.momentOfInertia, released.mass * (0.04 * 0.04 + 0.01 * 0.01) / 12.0, 1e-15);
  const double y0 = released.position.y, t0 = world.time();
  world.advance(2000);
  const double t = world.time() - t0;
  EXPECT_NEAR(world.body(plate).position.y, y0 + 0.1 * t - 0.5 * 9.81 * t * t, 1e-12);
  // Driven again: it keeps its velocity until told otherwise, and gravity no longer acts.
  const double vy = world.body(plate).velocity.y;
  world.driveBody(plate);
  EXPECT_EQ(world.body(plate).motion, Motion::Driven);
  EXPECT_EQ(world.body(plate).force.y, 0.0);  // no contacts, and no weight any more
  world.advance(1000);
  EXPECT_DOUBLE_EQ(world.body(plate).velocity.y, vy);
  // The ledger books what the driver handed over and took back: it still balances.
  const EnergyBalance e = world.energyBalance();
  EXPECT_EQ(e.kineticTranslational, 0.0);
  EXPECT_NEAR(e.balance(), 0.0, 1e-9 * std::abs(e.workGravity));
  EXPECT_THROW(world.releaseDrivenBody(plate, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace polydem

namespace polydem {
namespace {

/// Three grains tumbling into a narrow box and onto each other, frictionless.
World frictionlessPile(double stiffnessRatio, double tangentialDamping) {
  WorldSettings settings;
  settings.contact.tangential.friction = 0.0;
  settings.contact.tangential.stiffnessRatio = stiffnessRatio;
  settings.contact.tangential.tangentialDamping = tangentialDamping;
  World world(settings);
  world.addWall(rectangle({-0.02, -0.01}, {0.02, 0.0}));
  world.addWall(rectangle({-0.03, -0.01}, {-0.02, 0.1}));
  world.addWall(rectangle({0.02, -0.01}, {0.03, 0.1}));
  world.addGrain(regularPolygon(6, 0.005), {0.0, 0.006}, 0.1, 5000.0, {0.05, 0.0}, 3.0);
  world.addGrain(regularPolygon(7, 0.004), {0.003, 0.018}, 0.4, 5000.0, {-0.1, -0.2}, -5.0);
  world.addGrain(regularPolygon(9, 0.006), {-0.004, 0.031}, 0.0, 5000.0, {0.0, -0.3}, 1.0);
  world.advance(100000);
  return world;
}

TEST(World, FrictionlessContactsIgnoreTheTangentialLaw) {
  // The bed cache leaves k_t and c_t out of a frictionless deposit's key on this.
  const World reference = frictionlessPile(2.0 / 7.0, 0.25);
  // Held up by the floor and by each other (in free fall they would be 0.3 m lower).
  for (std::uint32_t tag : reference.tags()) {
    if (reference.body(tag).motion == Motion::Dynamic) {
      EXPECT_GT(reference.body(tag).position.y, 0.0);
    }
  }
  for (const auto& [ratio, damping] : {std::pair{1.0 / 7.0, 0.0}, std::pair{4.0 / 7.0, 0.5}}) {
    const World other = frictionlessPile(ratio, damping);
    for (std::uint32_t tag : reference.tags()) {
      const BodyState a = reference.body(tag), b = other.body(tag);
      EXPECT_EQ(a.position.x, b.position.x);
      EXPECT_EQ(a.position.y, b.position.y);
      EXPECT_EQ(a.angle, b.angle);
      EXPECT_EQ(a.angularVelocity, b.angularVelocity);
    }
  }
}

}  // namespace
}  // namespace polydem
