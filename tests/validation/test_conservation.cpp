// Validation: momentum is kept in an isolated system, and a settled column's wall forces
// carry its weight.
//
// Stiffness: Y = 1e7 N/m (momentum balance and the weight balance hold for any Y),
// dt = 0.1 (column) or 0.05 (the faster cluster impacts) of the Verlet stability bound
// 2 sqrt(m_min / Y) of the lightest grain; both are asserted.
#include "validation_support.hpp"

#include "geometry/random.hpp"
#include "scenario/packing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <set>
#include <vector>

namespace polydem::validation {
namespace {

constexpr double kY = 1e7;

// ---------------------------------------------------------------------------------
// An isolated, wall-free cluster of 100 random grains around the origin, packed in
// rows as addGrainsInRows does (each grain in its own strip, bounding circles 1e-4 m
// apart) but centred on the origin, thrown together: velocity -1 m/s * x / R_c
// (R_c the cluster's half-width) plus a random 0.2 m/s and a random spin of surface
// speed up to 0.2 m/s. gamma = 0.5, mu = 0.5, no gravity: many dissipative, frictional
// contacts. Every pair force is applied as +F / -F at one point C with torques r x F,
// so sum F = 0 and sum (x_i x F_i + tau_i) = C x F - C x F = 0 exactly; velocity Verlet
// then keeps P and L (about any point) to rounding: kicks change them by dt/2 times
// those sums, the drift x += v dt adds m v x v = 0.
TEST(Conservation, IsolatedClusterKeepsLinearAndAngularMomentum) {
  GrainShapeSettings shape;
  constexpr int kGrains = 100;
  constexpr double kWidth = 0.1;
  constexpr double kGap = 1e-4;
  constexpr std::uint64_t kSeed = 31;
  std::vector<ConvexPolygon> shapes;
  std::vector<Vec2> centres;
  double x = 0.0, rowBottom = 0.0, rowHeight = 0.0, massMin = 1e300;
  for (int i = 0; i < kGrains; ++i) {
    shapes.push_back(randomGrain(shape, kSeed, static_cast<std::uint64_t>(i)));
    massMin = std::min(massMin, kDensity * massProperties(shapes.back()).area);
    const double reach = 2.0 * boundingRadius(shapes.back(), {}) + kGap;
    if (x + reach > kWidth && x > 0.0) rowBottom += rowHeight, x = 0.0, rowHeight = 0.0;
    centres.push_back({x + 0.5 * reach, rowBottom + 0.5 * reach});
    x += reach;
    rowHeight = std::max(rowHeight, reach);
  }
  Vec2 mean;
  for (Vec2 c : centres) mean += c;
  mean *= 1.0 / kGrains;
  double clusterRadius = 0.0;
  for (Vec2& c : centres) c -= mean, clusterRadius = std::max(clusterRadius, length(c));

  const double dt = 0.05 * verletStabilityBound(massMin, kY);
  World world(makeSettings(dt, {0.0, 0.0}, kY, /*gamma=*/0.5, /*mu=*/0.5));
  for (int i = 0; i < kGrains; ++i) {
    SplitMix64 rng = SplitMix64::forStream(kSeed ^ 0xabcdefULL, static_cast<std::uint64_t>(i));
    const double direction = 2.0 * std::numbers::pi * rng.uniform();
    const double radius = boundingRadius(shapes[static_cast<std::size_t>(i)], {});
    const Vec2 velocity = (-1.0 / clusterRadius) * centres[static_cast<std::size_t>(i)] +
                          0.2 * rng.uniform() * Vec2{std::cos(direction), std::sin(direction)};
    world.addGrain(shapes[static_cast<std::size_t>(i)], centres[static_cast<std::size_t>(i)],
                   2.0 * std::numbers::pi * rng.uniform(), kDensity, velocity,
                   rng.uniform(-0.2, 0.2) / radius);
  }
  const std::vector<std::uint32_t> tags = world.tags();
  auto scales = [&](double& momentumScale, double& angularScale) {
    momentumScale = angularScale = 0.0;
    for (std::uint32_t tag : tags) {
      const BodyState s = world.body(tag);
      momentumScale += s.mass * length(s.velocity);
      angularScale +=
          std::abs(s.mass * cross(s.position, s.velocity)) + std::abs(s.momentOfInertia * s.angularVelocity);
    }
  };
  double momentumScale0 = 0.0, angularScale0 = 0.0;
  scales(momentumScale0, angularScale0);
  const Vec2 p0 = world.linearMomentum();
  const double l0 = world.angularMomentum();
  const double energy0 = world.kineticEnergy();

  constexpr long kSteps = 6000;
  double maxMomentumError = 0.0, maxAngularError = 0.0;
  std::size_t maxContacts = 0;
  long contactSteps = 0;
  std::set<std::uint64_t> touchingPairs;
  for (long s = 0; s < kSteps; ++s) {
    world.step();
    maxMomentumError = std::max(maxMomentumError, length(world.linearMomentum() - p0));
    maxAngularError = std::max(maxAngularError, std::abs(world.angularMomentum() - l0));
    const std::size_t contacts = world.contactCount();
    maxContacts = std::max(maxContacts, contacts);
    contactSteps += static_cast<long>(contacts);
    if (s % 20 == 0)
      for (const ContactRecord& c : world.contacts())
        touchingPairs.insert((static_cast<std::uint64_t>(c.tagA) << 32) | c.tagB);
  }
  double momentumScale1 = 0.0, angularScale1 = 0.0;
  scales(momentumScale1, angularScale1);
  report("cluster_dt_s", dt);
  report("cluster_steps", kSteps);
  report("cluster_max_simultaneous_contacts", static_cast<double>(maxContacts));
  report("cluster_distinct_touching_pairs", static_cast<double>(touchingPairs.size()));
  report("cluster_contact_steps", static_cast<double>(contactSteps));
  report("cluster_energy_dissipated_fraction", 1.0 - world.kineticEnergy() / energy0);
  report("cluster_momentum_scale_initial", momentumScale0);
  report("cluster_momentum_scale_final", momentumScale1);
  report("cluster_linear_momentum_relative_error", maxMomentumError / momentumScale0);
  report("cluster_angular_momentum_relative_error", maxAngularError / angularScale0);
  report("cluster_linear_momentum_relative_error_vs_final_scale", maxMomentumError / momentumScale1);
  report("cluster_angular_momentum_relative_error_vs_final_scale", maxAngularError / angularScale1);

  EXPECT_LE(dt, 0.1 * verletStabilityBound(massMin, kY));
  // Many contacts, and a really colliding, dissipating system.
  EXPECT_GT(maxContacts, 50U);
  EXPECT_GT(touchingPairs.size(), 150U);
  EXPECT_GT(1.0 - world.kineticEnergy() / energy0, 0.1);
  // 1e-10 relative, also against the (smaller) final sums: rounding of ~1e-16 per
  // operation accumulated over 4000 steps of 100 grains stays many orders below.
  EXPECT_LT(maxMomentumError, 1e-10 * std::min(momentumScale0, momentumScale1));
  EXPECT_LT(maxAngularError, 1e-10 * std::min(angularScale0, angularScale1));
}

// ---------------------------------------------------------------------------------
// 250 random grains dropped in rows into a box 0.1 m wide, gravity 9.81, mu = 0.5,
// gamma = 0.5, settled with the kinetic-energy criterion of scenario/packing (1e-7 J
// per grain, the default). Then the vertical forces on the three walls together must
// carry the weight sum(m g) within 1 %.
//
// Averaged over a window. At any one step sum(F_wall,y) = -W - dP_y/dt, and a settled
// packing still rings at its contact frequencies (~1e4 rad/s): at 1e-7 J/grain the
// instantaneous sum is off by ~1 %. The average over T is off by dP_y/T only, and
// |P_y| <= sqrt(2 M KE) (Cauchy-Schwarz), so |<F> - W| <= 2 sqrt(2 M KE_max) / T, which
// the test evaluates and asserts too. T = 4000 steps = 0.053 s, ~2.5 periods of the
// column's slowest (first axial) mode.
TEST(Conservation, SettledColumnWallForcesCarryTheWeight) {
  DepositSettings fill;
  fill.grains = 250;
  fill.seed = 7;
  fill.gap = 1e-4;
  fill.right = 0.1;
  constexpr double density = 5000.0;
  double massMin = 1e300;
  for (int i = 0; i < fill.grains; ++i)
    massMin = std::min(massMin,
                       density * massProperties(randomGrain(fill.shape, static_cast<std::uint64_t>(fill.seed),
                                                            static_cast<std::uint64_t>(i)))
                                     .area);
  const double dt = 0.1 * verletStabilityBound(massMin, kY);
  constexpr double g = 9.81;
  World world(makeSettings(dt, {0.0, -g}, kY, /*gamma=*/0.5, /*mu=*/0.5));
  const BoxWalls walls = addBox(world, 0.1, 1.0, 0.02);
  const std::vector<std::uint32_t> grains = addGrainsInRows(world, fill, density);
  double weight = 0.0, totalMass = 0.0;
  for (std::uint32_t tag : grains) totalMass += world.body(tag).mass;
  weight = totalMass * g;

  SettleCriterion criterion;  // 1e-7 J per grain, checked every 1000 steps
  criterion.maxSteps = 400'000;
  const auto wallStart = std::chrono::steady_clock::now();
  const SettleResult settled = settle(world, criterion);
  const double settleSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  ASSERT_TRUE(settled.settled) << "not settled after " << settled.steps << " steps";

  auto wallForceY = [&] {
    return world.body(walls.left).force.y + world.body(walls.bottom).force.y +
           world.body(walls.right).force.y;
  };
  const double instantaneous = -wallForceY() / weight - 1.0;
  // Trapezoidal average: velocity Verlet advances P by dt/2 (F(n) + F(n+1)), so
  // dt * sum_trapezoid(F_wall,y + W) = -(P_y(end) - P_y(start)) to rounding.
  constexpr long kWindow = 4000;
  const double momentumStart = world.linearMomentum().y;
  double sum = 0.5 * wallForceY(), bottom = 0.0, sides = 0.0, maxEnergy = world.kineticEnergy();
  for (long s = 0; s < kWindow; ++s) {
    world.step();
    sum += (s + 1 == kWindow ? 0.5 : 1.0) * wallForceY();
    bottom += world.body(walls.bottom).force.y;
    sides += world.body(walls.left).force.y + world.body(walls.right).force.y;
    maxEnergy = std::max(maxEnergy, world.kineticEnergy());
  }
  const double window = kWindow * dt;
  const double averaged = -sum / kWindow / weight - 1.0;
  const double momentumChange = (world.linearMomentum().y - momentumStart) / window / weight;
  const double momentumBound = 2.0 * std::sqrt(2.0 * totalMass * maxEnergy) / window / weight;
  report("column_grains", static_cast<double>(grains.size()));
  report("column_dt_s", dt);
  report("column_settle_steps", static_cast<double>(settled.steps));
  report("column_settle_time_s", static_cast<double>(settled.steps) * dt);
  report("column_settle_wall_seconds", settleSeconds);
  report("column_settle_kinetic_energy_per_grain_J", settled.kineticEnergyPerGrain);
  report("column_contacts", static_cast<double>(world.contactCount()));
  report("column_weight_N", weight);
  report("column_wall_force_relative_error_instantaneous", instantaneous);
  report("column_wall_force_relative_error_averaged", averaged);
  report("column_momentum_change_over_window_per_weight", momentumChange);
  report("column_wall_force_error_bound_from_momentum", momentumBound);
  report("column_bottom_share", -bottom / kWindow / weight);
  report("column_side_walls_share", -sides / kWindow / weight);

  EXPECT_LE(dt, 0.1 * verletStabilityBound(massMin, kY) * (1.0 + 1e-12));
  EXPECT_GT(world.contactCount(), grains.size());  // a packing, not a gas
  EXPECT_LT(std::abs(averaged), 0.01);
  // The walls balance the grains' momentum exactly: <F_wall,y> + W = -dP_y/T, i.e.
  // averaged = -<F_wall,y>/W - 1 = dP_y / (T W), to rounding.
  EXPECT_NEAR(averaged, momentumChange, 1e-9);
  // ...and dP_y is bounded by the kinetic energy left: the average is off by no more.
  EXPECT_LT(std::abs(averaged), momentumBound);
  EXPECT_LT(momentumBound, 0.01);
}

}  // namespace
}  // namespace polydem::validation
