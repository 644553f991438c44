// Validation: the signs of the contact forces: the normal force pushes the bodies apart
// and friction opposes sliding, and both signs are shown.
//
// Checked on the engine's own outputs: body(tag).force (the gathered force of the last
// step) and world.contacts() (the per-contact record), not on the law alone.
//
// Stiffness and step: Y = 1e7 N/m (signs do not depend on it), dt = 0.04 of the Verlet
// bound 2 sqrt(m_min / Y) for the random grains (as in test_collision.cpp), dt = 1e-5 s
// = 0.022 of the bound for the 0.5 kg block.
#include "validation_support.hpp"

#include "geometry/random.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

namespace polydem::validation {
namespace {

constexpr double kY = 1e7;

// Two random grains approach head-on along a random direction (their corners make
// the contact oblique), with damping and friction. Every step in contact: the normal
// points from A to B, F_N >= 0, the force on A has a component -F_N along n (pushes A
// away from B), the forces on A and B are opposite, and the gathered body force equals
// the contact record's. Afterwards the grains fly apart.
TEST(ForceSigns, NormalForcePushesTheBodiesApart) {
  GrainShapeSettings shapeSettings;
  int contactSteps = 0;
  double maxPushViolation = -1e300;   // max of F_A . n over steps with F_N > 0 (must be < 0)
  double maxRecordMismatch = 0.0;     // |body(A).force - record force on A| / F_N
  double maxActionReaction = 0.0;     // |body(A).force + body(B).force| / F_N
  double minSeparationSpeed = 1e300;  // (v_B - v_A) . u after the contact
  double minPushOnB = 1e300;          // min of F_B . n / F_N (must be > 0)
  for (int pair = 0; pair < 8; ++pair) {
    const auto index = static_cast<std::uint64_t>(pair);
    const ConvexPolygon shapeA = randomGrain(shapeSettings, 99, 2 * index);
    const ConvexPolygon shapeB = randomGrain(shapeSettings, 99, 2 * index + 1);
    SplitMix64 rng = SplitMix64::forStream(77, index);
    const double direction = 2.0 * std::numbers::pi * rng.uniform();
    const Vec2 u{std::cos(direction), std::sin(direction)};
    const double mMin = kDensity * std::min(massProperties(shapeA).area, massProperties(shapeB).area);
    const double dt = 0.04 * verletStabilityBound(mMin, kY);
    World world(makeSettings(dt, {0.0, 0.0}, kY, /*gamma=*/0.3, /*mu=*/0.3));
    const double distance = boundingRadius(shapeA, {}) + boundingRadius(shapeB, {}) + 1e-5;
    const std::uint32_t a =
        world.addGrain(shapeA, {0.0, 0.0}, 2.0 * std::numbers::pi * rng.uniform(), kDensity, 0.1 * u);
    const std::uint32_t b =
        world.addGrain(shapeB, distance * u, 2.0 * std::numbers::pi * rng.uniform(), kDensity, -0.1 * u);
    bool touched = false, separated = false;
    for (long s = 0; s < 200000 && !separated; ++s) {
      world.step();
      const std::vector<ContactRecord> contacts = world.contacts();
      if (contacts.empty()) {
        separated = touched;
        continue;
      }
      touched = true;
      ASSERT_EQ(contacts.size(), 1U);
      const ContactRecord& c = contacts.front();
      ASSERT_EQ(c.tagA, a);
      const BodyState bodyA = world.body(a);
      const BodyState bodyB = world.body(b);
      EXPECT_GT(dot(c.normal, bodyB.position - bodyA.position), 0.0);
      EXPECT_GE(c.normalForce, 0.0);
      if (!(c.normalForce > 0.0)) continue;  // damping may clamp F_N to 0 while the overlap opens
      ++contactSteps;
      maxPushViolation = std::max(maxPushViolation, dot(bodyA.force, c.normal) / c.normalForce);
      maxRecordMismatch =
          std::max(maxRecordMismatch, length(bodyA.force - contactForceOn(c, a)) / c.normalForce);
      maxActionReaction = std::max(maxActionReaction, length(bodyA.force + bodyB.force) / c.normalForce);
      minPushOnB = std::min(minPushOnB, dot(bodyB.force, c.normal) / c.normalForce);
    }
    ASSERT_TRUE(separated) << "pair " << pair;
    minSeparationSpeed =
        std::min(minSeparationSpeed, dot(world.body(b).velocity - world.body(a).velocity, u));
  }
  report("normal_sign_contact_steps", contactSteps);
  report("normal_sign_max_FA_dot_n_over_FN", maxPushViolation);
  report("normal_sign_min_FB_dot_n_over_FN", minPushOnB);
  report("normal_sign_max_record_mismatch", maxRecordMismatch);
  report("normal_sign_max_action_reaction", maxActionReaction);
  report("normal_sign_min_separation_speed", minSeparationSpeed);
  ASSERT_GT(contactSteps, 100);
  // F_A . n = -F_N exactly (F_T acts along t, perpendicular to n): pushes A away from B.
  EXPECT_NEAR(maxPushViolation, -1.0, 1e-9);
  EXPECT_NEAR(minPushOnB, 1.0, 1e-9);  // and B away from A
  // The gathered force is the record's, to rounding; Newton's third law likewise.
  EXPECT_LT(maxRecordMismatch, 1e-12);
  EXPECT_LT(maxActionReaction, 1e-12);
  // The contact repels: after it the grains move apart along the line they came on.
  EXPECT_GT(minSeparationSpeed, 0.0);
}

// A block (side 0.01 m) sliding on a fixed horizontal wall under gravity, launched at
// +-0.2 m/s, mu = 0.3. While it slides the friction on the block (record and body force)
// points against its velocity, and it decelerates at mu g (Coulomb) until it stops
// after v0^2 / (2 mu g) = 6.8 mm; then it stays.
class FrictionSign : public ::testing::TestWithParam<double> {};

TEST_P(FrictionSign, FrictionOpposesSliding) {
  constexpr double g = 9.81, mu = 0.3, side = 0.01, dt = 1e-5;
  const double v0 = GetParam();
  World world(makeSettings(dt, {0.0, -g}, kY, /*gamma=*/0.5, mu));
  const std::uint32_t wall = world.addWall(rectangle({-0.5, -0.5}, {0.5, 0.0}));
  const double mass = kDensity * side * side;
  const double l = 4.0 * 0.005 * 0.25 / 0.255;      // l ~ 4 |r_block| (wall centroid 0.25 m down)
  const double depth = mass * g * l / (kY * side);  // equilibrium sinking of the face
  const std::uint32_t block = world.addGrain(rectangle({-0.5 * side, -0.5 * side}, {0.5 * side, 0.5 * side}),
                                             {0.0, 0.5 * side - depth}, 0.0, kDensity, {v0, 0.0});
  EXPECT_LE(dt, 0.1 * verletStabilityBound(mass, kY));

  int slidingSamples = 0;
  double maxRecordFrictionAlongVelocity = -1e300;  // F_T(on block) . v / |v| (must be < 0)
  double maxBodyForceAlongVelocity = -1e300;       // body(block).force.x * sign(v)
  std::vector<double> times, speeds;
  double stopTime = -1.0;
  for (long s = 0; s < 20000; ++s) {
    world.step();
    const BodyState st = world.body(block);
    const double v = st.velocity.x;
    if (stopTime < 0.0 && std::abs(v) < 1e-3) stopTime = world.time();
    if (std::abs(v) < 0.02 || s % 10 != 0) continue;  // sliding phase, away from the stop
    for (const ContactRecord& c : world.contacts()) {
      ASSERT_TRUE((c.tagA == block && c.tagB == wall) || (c.tagA == wall && c.tagB == block));
      const Vec2 friction = tangentialForceOn(c, block);
      maxRecordFrictionAlongVelocity =
          std::max(maxRecordFrictionAlongVelocity, friction.x * (v > 0 ? 1.0 : -1.0));
    }
    maxBodyForceAlongVelocity = std::max(maxBodyForceAlongVelocity, st.force.x * (v > 0 ? 1.0 : -1.0));
    ++slidingSamples;
    times.push_back(world.time());
    speeds.push_back(std::abs(v));
  }
  const BodyState restStart = world.body(block);
  world.advance(5000);
  const BodyState restEnd = world.body(block);

  // Least-squares deceleration over the sliding samples.
  double mt = 0.0, mv = 0.0;
  for (std::size_t k = 0; k < times.size(); ++k) mt += times[k], mv += speeds[k];
  mt /= static_cast<double>(times.size());
  mv /= static_cast<double>(times.size());
  double stv = 0.0, stt = 0.0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    stv += (times[k] - mt) * (speeds[k] - mv);
    stt += (times[k] - mt) * (times[k] - mt);
  }
  const double deceleration = -stv / stt;
  const double travel = std::abs(restStart.position.x);
  const std::string name = v0 > 0 ? "friction_sign_positive" : "friction_sign_negative";
  report(name + "_sliding_samples", slidingSamples);
  report(name + "_max_friction_along_velocity_N", maxRecordFrictionAlongVelocity);
  report(name + "_max_body_force_along_velocity_N", maxBodyForceAlongVelocity);
  report(name + "_deceleration", deceleration);
  report(name + "_deceleration_expected", mu * g);
  report(name + "_stop_time_s", stopTime);
  report(name + "_travel_m", travel);
  report(name + "_travel_expected_m", v0 * v0 / (2.0 * mu * g));
  report(name + "_drift_after_stop_m", restEnd.position.x - restStart.position.x);

  ASSERT_GT(slidingSamples, 100);
  // Friction opposes the velocity: strictly, in every sample, on the record and on the
  // gathered force (gravity has no x component here). At full slip it is mu m g ~ 1.47 N.
  EXPECT_LT(maxRecordFrictionAlongVelocity, -0.9 * mu * mass * g);
  EXPECT_LT(maxBodyForceAlongVelocity, -0.9 * mu * mass * g);
  // Coulomb: |F_T| = mu F_N while sliding, F_N = m g on average: deceleration mu g.
  // 1 % allows for the normal bounce of the placement (gamma = 0.5 damps it in ms).
  EXPECT_NEAR(deceleration, mu * g, 0.01 * mu * g);
  EXPECT_NEAR(stopTime, std::abs(v0) / (mu * g), 0.03 * std::abs(v0) / (mu * g));
  EXPECT_NEAR(travel, v0 * v0 / (2.0 * mu * g), 0.02 * v0 * v0 / (2.0 * mu * g));
  // Stopped, it stays (static friction; elastic creep F/k_t is 0 here, no load).
  EXPECT_LT(std::abs(restEnd.position.x - restStart.position.x), 1e-3 * side);
}

INSTANTIATE_TEST_SUITE_P(BothDirections, FrictionSign, ::testing::Values(0.2, -0.2));

}  // namespace
}  // namespace polydem::validation
