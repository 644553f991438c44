// The energy ledger (world/energy_ledger.hpp): every joule accounted for, in impacts,
// sliding, a settling column and under a driven body; never a change of the motion;
// bit-identical on any thread count and across a save/restore.
//
// Measured (this file prints them as [measured] lines): the balance stays within
// 1.6e-6 of the initial energy during a contact (Verlet's kinetic-energy offset
// dt^2 |F|^2 / 8m at omega dt ~ 3e-3) and returns to rounding (1e-15) once the
// bodies are apart; a column of 60 grains dropped into a box stays within 2e-5 of
// the work of gravity while it falls and collides (omega dt ~ 0.1 there) and closes
// to 1e-8 once settled. The tolerances below keep a factor of about 10 on those.
#include "../validation/validation_support.hpp"
#include "scenario/packing.hpp"
#include "world_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace polydem {
namespace {

using validation::report;

constexpr double kDensity = 5000.0;

WorldSettings softSettings(double dt, double damping, double mu, Vec2 gravity = {0.0, 0.0}) {
  WorldSettings s;
  s.timeStep = dt;
  s.gravity = gravity;
  s.contact.normal.youngModulus = 1e7;
  s.contact.normal.damping = damping;
  s.contact.tangential.friction = mu;
  return s;
}

/// Two hexagons (circum-radius 1 cm) meeting off-centre, the second spinning.
World hexagonImpact(double damping, double mu, double spin, int threads = 1) {
  WorldSettings s = softSettings(1e-6, damping, mu);
  s.threads = threads;
  s.minParallelIterations = 1;
  World world(s);
  const ConvexPolygon hexagon = regularPolygon(6, 0.01);
  world.addGrain(hexagon, {-0.0105, 0.003}, 0.1, kDensity, {1.0, 0.0}, 0.0);
  world.addGrain(hexagon, {0.0105, -0.003}, 0.0, kDensity, {-1.0, 0.2}, spin);
  world.enableEnergyLedger();
  return world;
}

/// Largest |balance| over `steps` steps, relative to `scale`.
double worstBalance(World& world, long steps, double scale) {
  double worst = 0.0;
  for (long s = 0; s < steps; ++s) {
    world.step();
    worst = std::max(worst, std::abs(world.energyBalance().balance()));
  }
  return worst / scale;
}

TEST(EnergyLedger, ElasticFrictionlessImpactDissipatesNothingAndCloses) {
  World world = hexagonImpact(0.0, 0.0, 0.0);
  const double initial = world.energyBalance().initial;
  const double worst = worstBalance(world, 4000, initial);
  const EnergyBalance e = world.energyBalance();
  report("elastic_impact_worst_balance_over_E0", worst);
  report("elastic_impact_unreturned_over_E0", e.elasticUnreturned / initial);
  EXPECT_EQ(world.contactCount(), 0U);  // apart again
  EXPECT_EQ(e.dissipatedDamping, 0.0);
  EXPECT_EQ(e.dissipatedFriction, 0.0);
  EXPECT_EQ(e.elasticStored, 0.0);
  EXPECT_LT(worst, 2e-5);
  EXPECT_LT(std::abs(e.balance()), 1e-12 * initial);
  // The energy lost is exactly what the area law did not return: the kinetic energy
  // after the impact is the initial minus that.
  EXPECT_NEAR(e.total(), initial - e.elasticUnreturned, 1e-12 * initial);
}

TEST(EnergyLedger, DampedFrictionalSpinningImpactCloses) {
  World world = hexagonImpact(0.5, 0.5, 50.0);
  const double initial = world.energyBalance().initial;
  const double worst = worstBalance(world, 4000, initial);
  const EnergyBalance e = world.energyBalance();
  report("damped_impact_worst_balance_over_E0", worst);
  report("damped_impact_damping_over_E0", e.dissipatedDamping / initial);
  report("damped_impact_friction_over_E0", e.dissipatedFriction / initial);
  EXPECT_GT(e.kineticRotational, 0.0);
  EXPECT_GT(e.dissipatedDamping, 0.1 * initial);
  EXPECT_GT(e.dissipatedFriction, 0.0);
  EXPECT_LT(worst, 2e-5);
  EXPECT_LT(std::abs(e.balance()), 1e-12 * initial);
}

/// A square sliding down a slope of tan(theta) = 1.5 mu (gravity tilted, the wall flat)
/// for 0.2 s after 0.05 s of settling, the ledger started between: its balance and the
/// distance slid. viscosity > 0: the Haff-Werner law with that gamma_t.
struct SlidingBlock {
  EnergyBalance energy;
  double distance = 0.0;  // m down the slope
  double worst = 0.0;     // largest |balance| over the run, over E0
  double mass = 0.0;
  double theta = 0.0;
};

constexpr double kSlidingMu = 0.5;

SlidingBlock slideBlock(double viscosity = 0.0) {
  SlidingBlock r;
  r.theta = std::atan(1.5 * kSlidingMu);
  const double g = 9.81;
  WorldSettings s = softSettings(1e-5, 0.5, kSlidingMu, {g * std::sin(r.theta), -g * std::cos(r.theta)});
  if (viscosity > 0.0) {
    s.contact.tangentialLaw = TangentialLawKind::HaffWerner;
    s.contact.viscous.viscosity = viscosity;
  }
  World world(s);
  world.addWall(rectangle({-0.5, -0.5}, {0.5, 0.0}));
  const double side = 0.01;
  r.mass = kDensity * side * side;
  const double l = 4.0 * 0.005 * 0.25 / 0.255;
  const double sink = r.mass * g * std::cos(r.theta) * l / (1e7 * side);
  const std::uint32_t block =
      world.addGrain(rectangle({-0.005, -0.005}, {0.005, 0.005}), {0.0, 0.005 - sink}, 0.0, kDensity);
  world.advance(5000);  // the placement's bounce dies out and sliding sets in
  world.enableEnergyLedger();
  const double x0 = world.body(block).position.x;
  r.worst = worstBalance(world, 20000, world.energyBalance().initial);
  r.energy = world.energyBalance();
  r.distance = world.body(block).position.x - x0;
  return r;
}

TEST(EnergyLedger, SlidingBlockDissipatesCoulombFrictionTimesDistance) {
  // Friction dissipates mu m g cos(theta) per metre of sliding, gravity gives
  // m g sin(theta) per metre.
  const SlidingBlock r = slideBlock();
  const EnergyBalance& e = r.energy;
  const double g = 9.81;
  report("sliding_distance_m", r.distance);
  report("sliding_friction_J", e.dissipatedFriction);
  report("sliding_friction_expected_J", kSlidingMu * r.mass * g * std::cos(r.theta) * r.distance);
  report("sliding_worst_balance_over_E0", r.worst);
  EXPECT_GT(r.distance, 0.01);
  EXPECT_NEAR(e.workGravity, r.mass * g * std::sin(r.theta) * r.distance, 1e-3 * e.workGravity);
  EXPECT_NEAR(e.dissipatedFriction, kSlidingMu * r.mass * g * std::cos(r.theta) * r.distance,
              0.01 * e.dissipatedFriction);
  EXPECT_LT(std::abs(e.balance()), 1e-6 * e.workGravity);
}

TEST(EnergyLedger, HaffWernerSlidingClosesWithItsFrictionBookedAsDamping) {
  // The Haff-Werner law has no spring: its whole tangential force is the "tangential
  // damping" part, so what Coulomb sliding dissipates is booked there, and the friction
  // line (the spring's capped-off energy) stays 0.
  const SlidingBlock r = slideBlock(1000.0);
  const EnergyBalance& e = r.energy;
  const double g = 9.81;
  report("haff_werner_sliding_worst_balance_over_E0", r.worst);
  EXPECT_GT(r.distance, 0.01);
  EXPECT_EQ(e.dissipatedFriction, 0.0);
  EXPECT_NEAR(e.dissipatedDamping, kSlidingMu * r.mass * g * std::cos(r.theta) * r.distance,
              0.02 * e.dissipatedDamping);
  EXPECT_LT(std::abs(e.balance()), 1e-6 * e.workGravity);
}

TEST(EnergyLedger, SettlingColumnClosesAgainstTheWorkOfGravity) {
  WorldSettings s = softSettings(2e-5, 0.5, 0.5, {0.0, -9.81});
  s.verletSkin = 1e-3;
  World world(s);
  addBox(world, 0.06, 0.4, 0.05);
  DepositSettings fill;
  fill.grains = 60;
  fill.right = 0.06;
  addGrainsInRows(world, fill, 5000.0);
  world.enableEnergyLedger();
  double worst = 0.0;
  for (int chunk = 0; chunk < 100; ++chunk) {
    world.advance(200);
    worst = std::max(worst, std::abs(world.energyBalance().balance()));
  }
  const EnergyBalance e = world.energyBalance();
  report("column_worst_balance_over_work_of_gravity", worst / e.workGravity);
  report("column_unreturned_over_work_of_gravity", e.elasticUnreturned / e.workGravity);
  EXPECT_GT(e.workGravity, 1.0);
  EXPECT_LT(e.total(), 0.01 * e.workGravity);  // settled: nearly all of it dissipated
  EXPECT_GT(e.elasticStored, 0.0);             // the bed carries its weight on compressed contacts
  EXPECT_LT(worst, 2e-4 * e.workGravity);
  EXPECT_LT(std::abs(e.balance()), 1e-6 * e.workGravity);
}

TEST(EnergyLedger, DrivenBodyWorkIsMinusTheForceOnItAlongItsPath) {
  // A driven square pushes a resting grain at 0.5 m/s (no gravity): the work the
  // driven body does is the trapezoid of -(force of the grains on it) . v over the steps.
  World world(softSettings(1e-6, 0.5, 0.5));
  const Vec2 v{0.5, 0.1};
  const std::uint32_t pusher = world.addDrivenBody(rectangle({-0.03, -0.01}, {-0.01, 0.01}), v, 2.0);
  world.addGrain(regularPolygon(7, 0.008), {0.0, 0.002}, 0.0, kDensity);
  world.enableEnergyLedger();
  double expected = 0.0;
  BodyState before = world.body(pusher);
  double worst = 0.0;
  for (int s = 0; s < 20000; ++s) {
    world.step();
    const BodyState after = world.body(pusher);
    const double power0 = dot(before.force, v) + before.torque * 2.0;
    const double power1 = dot(after.force, v) + after.torque * 2.0;
    expected -= 0.5 * 1e-6 * (power0 + power1);
    before = after;
    worst = std::max(worst, std::abs(world.energyBalance().balance()));
  }
  const EnergyBalance e = world.energyBalance();
  report("driven_work_J", e.workDriven);
  report("driven_worst_balance_over_work", worst / e.workDriven);
  EXPECT_GT(e.workDriven, 0.0);
  EXPECT_GT(e.kineticTranslational, 0.0);
  EXPECT_NEAR(e.workDriven, expected, 1e-6 * e.workDriven);
  EXPECT_LT(worst, 1e-4 * e.workDriven);
}

TEST(EnergyLedger, NeverChangesTheMotion) {
  World with = hexagonImpact(0.5, 0.5, 50.0);
  WorldSettings s = softSettings(1e-6, 0.5, 0.5);
  World without(s);
  const ConvexPolygon hexagon = regularPolygon(6, 0.01);
  without.addGrain(hexagon, {-0.0105, 0.003}, 0.1, kDensity, {1.0, 0.0}, 0.0);
  without.addGrain(hexagon, {0.0105, -0.003}, 0.0, kDensity, {-1.0, 0.2}, 50.0);
  with.advance(3000);
  without.advance(3000);
  for (std::uint32_t tag : with.tags()) {
    const BodyState a = with.body(tag);
    const BodyState b = without.body(tag);
    EXPECT_EQ(std::memcmp(&a, &b, sizeof(a)), 0) << "body " << tag;
  }
  EXPECT_FALSE(without.energyLedgerEnabled());
  EXPECT_EQ(without.energyBalance().total(), 0.0);
}

void expectSameBalance(const EnergyBalance& a, const EnergyBalance& b) {
  EXPECT_EQ(std::memcmp(&a, &b, sizeof(a)), 0);
  EXPECT_EQ(a.balance(), b.balance());
}

TEST(EnergyLedger, BitIdenticalOnTwoThreadsAndAcrossSaveAndRestore) {
  World dense = testing::densePacking(1, 200);
  dense.enableEnergyLedger();
  dense.advance(100);
  const std::vector<char> snapshot = dense.serialize();
  World one = World::deserialize(snapshot.data(), snapshot.size(), 1);
  World two = World::deserialize(snapshot.data(), snapshot.size(), 2);
  two.setThreads(2, 1);
  ASSERT_TRUE(two.energyLedgerEnabled());
  one.advance(300);
  two.advance(300);
  dense.advance(300);
  EXPECT_EQ(one.stateHash(), two.stateHash());
  EXPECT_EQ(one.stateHash(), dense.stateHash());
  expectSameBalance(one.energyBalance(), two.energyBalance());
  expectSameBalance(one.energyBalance(), dense.energyBalance());
}

}  // namespace
}  // namespace polydem
