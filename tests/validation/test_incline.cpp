// Validation: a block on an incline slides exactly when tan(theta) > mu, with
// the kinetic friction of Coulomb's law, a = g (sin theta - mu cos theta); with the
// Haff-Werner law it creeps at its viscous terminal speed below that angle.
//
// Set-up: a square block (side 0.01 m, 0.5 kg) on a long fixed plane wall (1 m long,
// 0.5 m thick so that its centroid is far away and l ~ 4 |r_block|, as for any long wall).
// Two equivalent ways to tilt: (a) keep the wall horizontal and turn gravity by theta
// (exact, normal along +y); (b) turn the wall and the block by -theta under vertical
// gravity (exercises a contact normal off the axes). Both are the same system seen in
// frames turned by beta = 0 and beta = -theta.
//
// Stiffness and step: Y = 1e7 N/m (the friction threshold and the sliding
// acceleration do not depend on Y; only the elastic creep F/k_t does, and it shrinks
// with Y). Normal stiffness k = Y h / l ~ 1e7 * 0.01 / 0.0196 = 5.1e6 N/m, omega =
// sqrt(k/m) ~ 3.2e3 rad/s; dt = 1e-5 s is 0.022 of the Verlet bound 2 sqrt(m/Y) =
// 4.5e-4 s (omega dt = 0.032). gamma = 0.5 damps the normal bounce of the placement.
#include "validation_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace polydem::validation {
namespace {

constexpr double kY = 1e7;
constexpr double kDt = 1e-5;
constexpr double kG = 9.81;
constexpr double kMu = 0.5;
constexpr double kSide = 0.01;

Vec2 rotate(Vec2 v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x - s * v.y, s * v.x + c * v.y};
}

struct InclineResult {
  double theta = 0.0;
  double displacement = 0.0;        // along the slope (down positive) over the measuring window (m)
  double fittedAcceleration = 0.0;  // least-squares slope of v(t) along the slope (m/s^2)
  double expectedAcceleration = 0.0;
  double maxTangentialDownSlope = -1e300;        // max over samples of F_T(on block) . down (N)
  double minNormalForce = 1e300;                 // over the samples (N)
  double maxSlidingVelocityTimesForce = -1e300;  // max of v . F_T(on block), sliding only
  double maxAbsAngleChange = 0.0;                // rotation of the block over the window (rad)
  double creepBound = 0.0;                       // m g sin(theta) / k_t (m)
  double drift = 0.0;         // mean position along the slope, second half of the window minus first (m)
  double meanVelocity = 0.0;  // displacement / the window's time (m/s)
  double mass = 0.0;          // kg (per metre of depth)
  int samples = 0;
  int samplesWithoutContact = 0;
};

/// tanRatio = tan(theta) / mu; beta = turn of the whole system (0: tilted gravity);
/// viscosity > 0: the Haff-Werner law with that gamma_t instead of Cundall-Strack.
InclineResult runIncline(double tanRatio, bool turnedWall, double viscosity = 0.0) {
  InclineResult r;
  r.theta = std::atan(tanRatio * kMu);
  const double beta = turnedWall ? -r.theta : 0.0;
  const Vec2 down = rotate({1.0, 0.0}, beta);    // down the slope
  const Vec2 normal = rotate({0.0, 1.0}, beta);  // out of the plane
  const Vec2 gravity = turnedWall ? Vec2{0.0, -kG} : Vec2{kG * std::sin(r.theta), -kG * std::cos(r.theta)};

  WorldSettings settings = makeSettings(kDt, gravity, kY, /*gamma=*/0.5, kMu);
  if (viscosity > 0.0) {
    settings.contact.tangentialLaw = TangentialLawKind::HaffWerner;
    settings.contact.viscous.viscosity = viscosity;
  }
  World world(settings);
  const std::uint32_t wall = world.addWall(transformed(rectangle({-0.5, -0.5}, {0.5, 0.0}), beta, {}));
  // Light contact: the block's face sunk by the equilibrium depth d0 = F_N l / (Y h),
  // F_N = m g cos(theta), l = 4 |r_A||r_B|/(|r_A|+|r_B|) with |r_A| ~ h/2, |r_B| ~ 0.25 m.
  const double mass = kDensity * kSide * kSide;
  const double l = 4.0 * 0.005 * 0.25 / 0.255;
  const double d0 = mass * kG * std::cos(r.theta) * l / (kY * kSide);
  const ConvexPolygon square = rectangle({-0.5 * kSide, -0.5 * kSide}, {0.5 * kSide, 0.5 * kSide});
  const std::uint32_t block = world.addGrain(square, (0.5 * kSide - d0) * normal, beta, kDensity);
  EXPECT_LE(kDt, 0.1 * verletStabilityBound(mass, kY));
  r.expectedAcceleration = kG * (std::sin(r.theta) - kMu * std::cos(r.theta));
  const double kt = world.settings().contact.tangential.stiffnessRatio * kY;
  r.creepBound = mass * kG * std::sin(r.theta) / kt;

  // Settle 0.05 s (~25 normal periods, ~20 decay times of the tangential mode), then
  // measure over 0.2 s.
  world.advance(5000);
  const BodyState start = world.body(block);
  const double startTime = world.time();
  std::vector<double> times, velocities, positions;
  for (int sample = 0; sample < 200; ++sample) {
    world.advance(100);
    const BodyState s = world.body(block);
    times.push_back(world.time());
    velocities.push_back(dot(s.velocity, down));
    positions.push_back(dot(s.position, down));
    r.maxAbsAngleChange = std::max(r.maxAbsAngleChange, std::abs(s.angle - start.angle));
    ++r.samples;
    bool touching = false;
    for (const ContactRecord& c : world.contacts()) {
      if (c.tagA != block && c.tagB != block) continue;
      EXPECT_TRUE(c.tagA == wall || c.tagB == wall);
      touching = true;
      const Vec2 friction = tangentialForceOn(c, block);
      r.maxTangentialDownSlope = std::max(r.maxTangentialDownSlope, dot(friction, down));
      r.minNormalForce = std::min(r.minNormalForce, c.normalForce);
      if (std::abs(dot(s.velocity, down)) > 1e-3)
        r.maxSlidingVelocityTimesForce = std::max(r.maxSlidingVelocityTimesForce, dot(s.velocity, friction));
    }
    if (!touching) ++r.samplesWithoutContact;
  }
  r.displacement = dot(world.body(block).position - start.position, down);
  r.meanVelocity = r.displacement / (world.time() - startTime);
  r.mass = mass;
  double firstHalf = 0.0, secondHalf = 0.0;
  for (std::size_t k = 0; k < positions.size(); ++k)
    (2 * k < positions.size() ? firstHalf : secondHalf) += positions[k];
  r.drift = (secondHalf - firstHalf) / (0.5 * static_cast<double>(positions.size()));
  // Least squares v = v0 + a t over the window (after the 0.05 s transient).
  double mt = 0.0, mv = 0.0;
  for (std::size_t k = 0; k < times.size(); ++k) mt += times[k], mv += velocities[k];
  mt /= static_cast<double>(times.size());
  mv /= static_cast<double>(times.size());
  double stv = 0.0, stt = 0.0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    stv += (times[k] - mt) * (velocities[k] - mv);
    stt += (times[k] - mt) * (times[k] - mt);
  }
  r.fittedAcceleration = stv / stt;
  return r;
}

std::string caseName(double tanRatio, bool turnedWall) {
  std::string ratio = std::to_string(tanRatio).substr(0, 4);
  return std::string(turnedWall ? "turned_wall" : "tilted_gravity") + "_tan_over_mu_" + ratio;
}

void reportCase(const InclineResult& r, const std::string& name) {
  report(name + "_theta_deg", r.theta * 180.0 / 3.14159265358979323846);
  report(name + "_displacement_m", r.displacement);
  report(name + "_acceleration_fit", r.fittedAcceleration);
  report(name + "_acceleration_expected", r.expectedAcceleration);
  report(name + "_rotation_rad", r.maxAbsAngleChange);
  report(name + "_drift_m", r.drift);
}

// Static: tan(theta) = 0.5, 0.8 and 0.95 mu. The Cundall-Strack spring lets the block
// move elastically by m g sin(theta) / k_t ~ 6e-7 m while it loads (plus a slip of a
// few 1e-6 m in the first ~15 ms, when the weakly damped spring overshoots mu F_N),
// all before the window. Then the block rests tilted onto its downslope edge (~2.4e-4
// rad: the normal force's centroid must move downslope to balance the friction's
// torque) and rocks about that rest in a slowly decaying mode (the area-based normal
// damping hardly sees rocking), +-1e-7 m at most: no drift. Bounds: displacement
// 1e-3 of the block size over 0.2 s (the slowest sliding case covers 7e-3 m), and the
// mean position of the window's second half within 1e-5 of the block size of the
// first half's.
class InclineStatic : public ::testing::TestWithParam<std::tuple<double, bool>> {};

TEST_P(InclineStatic, BlockStaysAtRest) {
  const auto [ratio, turned] = GetParam();
  const InclineResult r = runIncline(ratio, turned);
  reportCase(r, caseName(ratio, turned));
  report(caseName(ratio, turned) + "_creep_bound_m", r.creepBound);
  EXPECT_EQ(r.samplesWithoutContact, 0);
  EXPECT_LT(std::abs(r.displacement), 1e-3 * kSide);
  EXPECT_LT(std::abs(r.drift), 1e-5 * kSide);
  EXPECT_LT(std::abs(r.fittedAcceleration), 1e-3 * kG);
  // Static friction holds the block: it points up the slope on the block.
  EXPECT_LT(r.maxTangentialDownSlope, 0.0);
  EXPECT_GT(r.minNormalForce, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Incline, InclineStatic,
                         ::testing::Combine(::testing::Values(0.5, 0.8, 0.95), ::testing::Bool()));

// Sliding: tan(theta) = 1.05, 1.2 and 1.5 mu. Kinetic friction is mu F_N exactly once
// the spring is at its limit, and F_N averages m g cos(theta), so the acceleration
// fitted over 0.2 s after a 0.05 s transient must match g (sin - mu cos) within the
// 5 % asked for (measured: better than 0.1 %).
class InclineSliding : public ::testing::TestWithParam<std::tuple<double, bool>> {};

TEST_P(InclineSliding, BlockSlidesWithCoulombAcceleration) {
  const auto [ratio, turned] = GetParam();
  const InclineResult r = runIncline(ratio, turned);
  reportCase(r, caseName(ratio, turned));
  EXPECT_EQ(r.samplesWithoutContact, 0);
  EXPECT_GT(r.displacement, 0.1 * kSide);
  EXPECT_NEAR(r.fittedAcceleration, r.expectedAcceleration, 0.05 * r.expectedAcceleration);
  // Kinetic friction opposes the sliding: up the slope on the block, against its velocity.
  EXPECT_LT(r.maxTangentialDownSlope, 0.0);
  EXPECT_LT(r.maxSlidingVelocityTimesForce, 0.0);
  // It slides, it does not tip (tan theta <= 0.75 < 1 = width / height).
  EXPECT_LT(r.maxAbsAngleChange, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Incline, InclineSliding,
                         ::testing::Combine(::testing::Values(1.05, 1.2, 1.5), ::testing::Bool()));

// Haff-Werner (gamma_t = 1000 N s/m^2): no spring, so below the friction angle the block
// does not stick but creeps at the speed where the viscous force balances the slope,
// v* = m g sin(theta) / gamma_t (1.2e-3 m/s at tan theta = 0.5 mu, 1.8e-3 at 0.8 mu,
// reached within m / gamma_t = 0.5 ms), always below the Coulomb limit's speed
// mu m g cos(theta) / gamma_t (because tan theta < mu). Above the friction angle the
// viscous force reaches mu F_N at about 2e-3 m/s, within the transient, and the block
// slides with Coulomb's acceleration as with the spring law.
constexpr double kViscosity = 1000.0;

class InclineHaffWernerCreep : public ::testing::TestWithParam<std::tuple<double, bool>> {};

TEST_P(InclineHaffWernerCreep, BlockCreepsAtTheViscousTerminalSpeed) {
  const auto [ratio, turned] = GetParam();
  const InclineResult r = runIncline(ratio, turned, kViscosity);
  const double terminal = r.mass * kG * std::sin(r.theta) / kViscosity;
  reportCase(r, "haff_werner_" + caseName(ratio, turned));
  report("haff_werner_" + caseName(ratio, turned) + "_terminal_speed_m_s", terminal);
  report("haff_werner_" + caseName(ratio, turned) + "_mean_speed_m_s", r.meanVelocity);
  EXPECT_EQ(r.samplesWithoutContact, 0);
  EXPECT_NEAR(r.meanVelocity, terminal, 0.02 * terminal);
  EXPECT_LT(std::abs(r.fittedAcceleration), 1e-3 * kG);
  EXPECT_LT(r.maxTangentialDownSlope, 0.0);  // the viscous force holds it back, up the slope
}

INSTANTIATE_TEST_SUITE_P(Incline, InclineHaffWernerCreep,
                         ::testing::Combine(::testing::Values(0.5, 0.8), ::testing::Bool()));

class InclineHaffWernerSliding : public ::testing::TestWithParam<std::tuple<double, bool>> {};

TEST_P(InclineHaffWernerSliding, BlockSlidesWithCoulombAcceleration) {
  const auto [ratio, turned] = GetParam();
  const InclineResult r = runIncline(ratio, turned, kViscosity);
  reportCase(r, "haff_werner_" + caseName(ratio, turned));
  EXPECT_EQ(r.samplesWithoutContact, 0);
  EXPECT_GT(r.displacement, 0.1 * kSide);
  EXPECT_NEAR(r.fittedAcceleration, r.expectedAcceleration, 0.05 * r.expectedAcceleration);
  EXPECT_LT(r.maxSlidingVelocityTimesForce, 0.0);
  EXPECT_LT(r.maxAbsAngleChange, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Incline, InclineHaffWernerSliding,
                         ::testing::Combine(::testing::Values(1.2, 1.5), ::testing::Bool()));

}  // namespace
}  // namespace polydem::validation
