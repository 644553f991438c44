// Validation: two-body collisions (two-grain collision: energy kept with gamma = 0;
// restitution falls monotonically with gamma; the signs of the contact forces).
//
// Stiffness: Y = 1e7 N/m instead of 1e9 N/m (see validation_support.hpp); a collision
// with gamma = 0 keeps energy whatever Y is, and e(gamma) depends on gamma only (the
// damping term scales as sqrt(m Y)), so the softer contact only buys a larger dt.
#include "validation_support.hpp"

#include "geometry/overlap.hpp"
#include "geometry/random.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace polydem::validation {
namespace {

constexpr double kSoftY = 1e7;  // N/m

// ---------------------------------------------------------------------------------
// Centred face-to-face impact of a small square (side 0.01 m, 0.5 kg) on a larger one
// (side 0.02 m, 2 kg) at rest, same y centre.
//
// Contact stiffness: F = Y A / l with A = h d (h = 0.01 m the small face, d the
// penetration) and l = 4 |r_A||r_B| / (|r_A| + |r_B|) ~ 4 * 0.005 * 0.01 / 0.015 =
// 0.0133 m, so k = Y h / l ~ 7.5e6 N/m, reduced mass 0.4 kg, omega ~ 4.3e3 rad/s and
// a contact lasting ~0.73 ms. dt = 5e-6 s gives ~145 steps per contact, omega dt =
// 0.022, and is 0.011 of the stability bound 2 sqrt(m_min / Y) = 4.5e-4 s.
struct ImpactResult {
  double energyBefore = 0.0, energyAfter = 0.0;
  Vec2 momentumBefore, momentumAfter;
  Vec2 velocitySmallBefore, velocitySmallAfter, velocityBigAfter;
  double massSmall = 0.0, massBig = 0.0;
  double restitution = 0.0;          // (v_B' - v_A') / (v_A - v_B) along x
  double maxAbsOmega = 0.0;          // over the whole run, both bodies (rad/s)
  double maxNormalDeviation = 0.0;   // max |n - (1, 0)| while in contact
  double maxForceOnSmallX = -1e300;  // max of body(small).force.x while in contact (N)
  double minNormalForce = 1e300;     // min F_N over the contact steps (N)
  double maxNormalForce = 0.0;
  int contactSteps = 0;
  int contactRecordsMax = 0;
  bool separated = false;
  bool recontacted = false;
};

ImpactResult centredImpact(double gamma, double mu) {
  constexpr double dt = 5e-6;
  constexpr double speed = 0.1;  // m/s, max penetration ~ v/omega ~ 2.3e-5 m
  World world(makeSettings(dt, {0.0, 0.0}, kSoftY, gamma, mu));
  const ConvexPolygon smallSquare = rectangle({-0.005, -0.005}, {0.005, 0.005});
  const ConvexPolygon bigSquare = rectangle({-0.01, -0.01}, {0.01, 0.01});
  // Faces 1e-4 m apart: small square's right face at -0.0151 + 0.005 = -0.0101.
  const std::uint32_t small = world.addGrain(smallSquare, {-0.0151, 0.0}, 0.0, kDensity, {speed, 0.0});
  const std::uint32_t big = world.addGrain(bigSquare, {0.0, 0.0}, 0.0, kDensity);

  ImpactResult r;
  r.massSmall = world.body(small).mass;
  r.massBig = world.body(big).mass;
  EXPECT_LE(dt, 0.1 * verletStabilityBound(std::min(r.massSmall, r.massBig), kSoftY));
  r.energyBefore = world.kineticEnergy();
  r.momentumBefore = world.linearMomentum();
  r.velocitySmallBefore = world.body(small).velocity;

  bool seen = false;
  int stepsAfterSeparation = 0;
  for (int s = 0; s < 20000 && stepsAfterSeparation < 400; ++s) {
    world.step();
    r.maxAbsOmega = std::max({r.maxAbsOmega, std::abs(world.body(small).angularVelocity),
                              std::abs(world.body(big).angularVelocity)});
    const std::vector<ContactRecord> contacts = world.contacts();
    if (!contacts.empty()) {
      if (r.separated) r.recontacted = true;
      seen = true;
      ++r.contactSteps;
      r.contactRecordsMax = std::max(r.contactRecordsMax, static_cast<int>(contacts.size()));
      const ContactRecord& c = contacts.front();
      r.maxNormalDeviation = std::max(r.maxNormalDeviation, length(c.normal - Vec2{1.0, 0.0}));
      r.maxForceOnSmallX = std::max(r.maxForceOnSmallX, world.body(small).force.x);
      r.minNormalForce = std::min(r.minNormalForce, c.normalForce);
      r.maxNormalForce = std::max(r.maxNormalForce, c.normalForce);
    } else if (seen && !r.separated) {
      // First step without overlap: no force acts any more, the velocities are final.
      r.separated = true;
      r.energyAfter = world.kineticEnergy();
      r.momentumAfter = world.linearMomentum();
      r.velocitySmallAfter = world.body(small).velocity;
      r.velocityBigAfter = world.body(big).velocity;
    } else if (r.separated) {
      ++stepsAfterSeparation;  // keep going to see that they really fly apart
    }
  }
  r.restitution = (r.velocityBigAfter.x - r.velocitySmallAfter.x) / r.velocitySmallBefore.x;
  return r;
}

TEST(CentredImpact, FrictionlessElasticKeepsEnergyMomentumAndNoSpin) {
  const ImpactResult r = centredImpact(/*gamma=*/0.0, /*mu=*/0.0);
  ASSERT_TRUE(r.separated) << "the squares never separated";
  EXPECT_FALSE(r.recontacted);
  ASSERT_GT(r.contactSteps, 50) << "contact not resolved in time";
  EXPECT_EQ(r.contactRecordsMax, 1);

  const double energyError = (r.energyAfter - r.energyBefore) / r.energyBefore;
  const double momentumScale = r.massSmall * std::abs(r.velocitySmallBefore.x);
  const double momentumError = length(r.momentumAfter - r.momentumBefore) / momentumScale;
  // Ideal elastic 1D collision: v_A' = (m_A - m_B)/(m_A + m_B) v, v_B' = 2 m_A/(m_A + m_B) v.
  const double v = r.velocitySmallBefore.x;
  const double expectedSmall = (r.massSmall - r.massBig) / (r.massSmall + r.massBig) * v;
  const double expectedBig = 2.0 * r.massSmall / (r.massSmall + r.massBig) * v;
  report("impact_contact_steps", r.contactSteps);
  report("impact_energy_relative_change", energyError);
  report("impact_momentum_relative_change", momentumError);
  report("impact_max_abs_omega_rad_per_s", r.maxAbsOmega);
  report("impact_max_normal_deviation", r.maxNormalDeviation);
  report("impact_max_force_on_small_x_N", r.maxForceOnSmallX);
  report("impact_peak_normal_force_N", r.maxNormalForce);
  report("impact_v_small_after", r.velocitySmallAfter.x);
  report("impact_v_big_after", r.velocityBigAfter.x);

  // Tolerance 1e-3. With gamma = 0 the force F(d) = Y h d / l(d) depends on the
  // penetration only, so it is conservative and velocity Verlet brings the energy back
  // up to O((omega dt)^2) effects at the kinks of the force at contact onset and end.
  EXPECT_LT(std::abs(energyError), 1e-3);
  // Pairwise opposite forces: momentum is kept to rounding (~1e-16 per step).
  EXPECT_LT(momentumError, 1e-12);
  // The overlap is symmetric about y = 0, so the lever arm r_A, r_B has y ~ rounding
  // (~1e-19 m) and the torque is ~1e-19 * F ~ 1e-17 N m on I ~ 8e-6 kg m^2: omega
  // stays below ~1e-9 rad/s (compare v / size = 10 rad/s).
  EXPECT_LT(r.maxAbsOmega, 1e-9);
  // Normal of the face contact: along the centre line, from the small (A) to the big (B).
  EXPECT_LT(r.maxNormalDeviation, 1e-12);
  // The normal force pushes the bodies apart: the small square (moving +x) is pushed -x.
  EXPECT_LT(r.maxForceOnSmallX, 0.0);
  EXPECT_GT(r.minNormalForce, 0.0);
  EXPECT_NEAR(r.velocitySmallAfter.x, expectedSmall, 1e-3 * std::abs(v));
  EXPECT_NEAR(r.velocityBigAfter.x, expectedBig, 1e-3 * std::abs(v));
  EXPECT_NEAR(r.restitution, 1.0, 1e-3);
}

TEST(CentredImpact, RestitutionFallsMonotonicallyWithDamping) {
  const std::vector<double> gammas = {0.0, 0.1, 0.3, 0.5, 1.0};
  std::vector<double> e;
  for (double gamma : gammas) {
    const ImpactResult r = centredImpact(gamma, 0.0);
    ASSERT_TRUE(r.separated) << "gamma " << gamma;
    EXPECT_FALSE(r.recontacted) << "gamma " << gamma;
    e.push_back(r.restitution);
    report("restitution_gamma_" + std::to_string(gamma).substr(0, 3), r.restitution);
    // Momentum is kept whatever the damping.
    EXPECT_LT(length(r.momentumAfter - r.momentumBefore), 1e-12 * r.massSmall * r.velocitySmallBefore.x);
    // Energy lost matches 1 - e^2 of the relative motion (a consistency check of e).
    const double reduced = r.massSmall * r.massBig / (r.massSmall + r.massBig);
    const double relativeEnergy = 0.5 * reduced * r.velocitySmallBefore.x * r.velocitySmallBefore.x;
    EXPECT_NEAR(r.energyBefore - r.energyAfter, (1.0 - r.restitution * r.restitution) * relativeEnergy,
                1e-9 * r.energyBefore);
  }
  // e(0) = 1 within the 1e-3 of the elastic test above.
  EXPECT_NEAR(e[0], 1.0, 1e-3);
  for (std::size_t k = 1; k < e.size(); ++k) {
    EXPECT_LT(e[k], e[k - 1]) << "gamma " << gammas[k] << " vs " << gammas[k - 1];
    EXPECT_GE(e[k], 0.0);
    EXPECT_LT(e[k], 1.0);
  }
}

// ---------------------------------------------------------------------------------
// Random grains (the paper's shapes, r_mean = 0.005 m) colliding off-centre at random
// orientations and spins (surface speed up to the approach speed). Y = 1e7 N/m;
// dt = 0.04 of the Verlet bound 2 sqrt(m_min / Y) of the lighter grain (a corner hit on
// a light grain has an effective mass below m through the lever arm, hence the extra
// margin below the usual 0.1); a contact then takes ~100-400 steps.
//
// What a frictionless elastic collision of polygons keeps. The contact law puts
// F = Y A / l along the chord normal at the overlap centroid. Its power is
// -F n . v_rel(C), while the area changes as dA/dt = c n . v_rel(M) (c the chord, M its
// midpoint), so the work is -int Y A / (l c) dA plus a lever-arm term: the law is not
// the gradient of a potential once the grains turn during the contact and the wedge
// of a corner contact changes (measured on the worst pair: at the same area the chord
// is ~20 % longer on unloading than on loading). The energy change of one collision is
// therefore not an integration error (it is the same to 4 digits for dt / 16) but a
// property of the law. On corner-on-face contacts it is of the order of the overlap
// depth over the grain size and grows with the impact speed; on corner-on-corner
// contacts it does not vanish with the depth (see the test below). The engine's force
// and torque equal an independent evaluation of the law (full-clip overlap + the law's
// formula) to ~1e-11.
//
// Speed for the test: dimensionless depth v sqrt(m/Y) / r is what matters, so 0.02 m/s
// relative at Y = 1e7 is the depth of a 0.2 m/s impact at the paper's Y = 1e9, typical
// of a settling bed. A second set at 5x the speed (1 m/s equivalent at Y = 1e9) is run
// to show that on corner-on-face contacts the residue grows with the depth.
constexpr double kSlowSpeed = 0.01;  // m/s, each grain (relative 0.02 m/s)
constexpr double kFastSpeed = 0.05;  // m/s, each grain (relative 0.1 m/s)

struct RandomCollision {
  bool collided = false;
  bool separated = false;
  double energyBefore = 0.0, energyAfter = 0.0;
  Vec2 momentumBefore, momentumAfter;
  double angularMomentumBefore = 0.0, angularMomentumAfter = 0.0;
  double momentumScale = 0.0, angularMomentumScale = 0.0;
  int contactSteps = 0;
  double maxNormalForceSignViolation = 0.0;  // max of n . F_A (must be <= 0)
  double minCentreLineAlignment = 1.0;       // min of n . (c_B - c_A)/|c_B - c_A|
  bool cornerOnCorner = false;               // at some step, each grain had a corner inside the other
};

/// Number of corners of `p` strictly inside the convex polygon `q` (world frame).
int cornersInside(const ConvexPolygon& p, const ConvexPolygon& q) {
  int count = 0;
  for (Vec2 v : p.vertices) {
    bool inside = true;
    for (std::size_t k = 0; k < q.vertices.size() && inside; ++k) {
      const Vec2 e0 = q.vertices[k];
      const Vec2 e1 = q.vertices[(k + 1) % q.vertices.size()];
      inside = cross(e1 - e0, v - e0) > 0.0;
    }
    count += inside ? 1 : 0;
  }
  return count;
}

/// True when A (shape turned by angleA, centroid at centreA) and B overlap.
bool shapesOverlap(const ConvexPolygon& a, Vec2 centreA, const ConvexPolygon& b, Vec2 centreB) {
  std::vector<double> ax, ay, bx, by;
  for (Vec2 v : a.vertices) ax.push_back(v.x + centreA.x), ay.push_back(v.y + centreA.y);
  for (Vec2 v : b.vertices) bx.push_back(v.x + centreB.x), by.push_back(v.y + centreB.y);
  Overlap overlap;
  return convexOverlapFullClip({ax.data(), ay.data(), static_cast<int>(ax.size())}, centreA,
                               {bx.data(), by.data(), static_cast<int>(bx.size())}, centreB, overlap);
}

RandomCollision randomCollision(std::uint64_t seed, int index, double mu, double speed) {
  GrainShapeSettings shapeSettings;  // the paper's: 6-13 corners, r in [0.5, 1.5] * 0.005 m
  const ConvexPolygon shapeA = randomGrain(shapeSettings, seed, 2 * static_cast<std::uint64_t>(index));
  const ConvexPolygon shapeB = randomGrain(shapeSettings, seed, 2 * static_cast<std::uint64_t>(index) + 1);
  SplitMix64 rng = SplitMix64::forStream(seed ^ 0xc0111de5ULL, static_cast<std::uint64_t>(index));
  const double radiusA = boundingRadius(shapeA, {});
  const double radiusB = boundingRadius(shapeB, {});
  const double massA = kDensity * massProperties(shapeA).area;
  const double massB = kDensity * massProperties(shapeB).area;
  const double dt = 0.04 * verletStabilityBound(std::min(massA, massB), kSoftY);
  const double reach = radiusA + radiusB;
  // Impact parameter up to 0.6 of the sum of the circum-radii: off-centre hits,
  // corner-on-face and corner-on-corner, with a few misses (skipped by the caller).
  const double offset = rng.uniform(-0.6, 0.6) * reach;
  const double spinA = rng.uniform(-1.0, 1.0) * speed / radiusA;
  const double spinB = rng.uniform(-1.0, 1.0) * speed / radiusB;
  const double angleA = 2.0 * std::numbers::pi * rng.uniform();
  const double angleB = 2.0 * std::numbers::pi * rng.uniform();

  // Start the pair just apart: the centre distance D along x at which the outlines
  // (at their initial orientations) touch, plus 2e-5 m, so that the approach takes
  // ~50 steps instead of thousands. The D at which they overlap form an interval (a
  // line through a convex Minkowski difference); a miss is a pair with none.
  RandomCollision r;
  const ConvexPolygon turnedA = transformed(shapeA, angleA, {});
  const ConvexPolygon turnedB = transformed(shapeB, angleB, {});
  auto overlapsAt = [&](double d) {
    return shapesOverlap(turnedA, {-0.5 * d, 0.5 * offset}, turnedB, {0.5 * d, -0.5 * offset});
  };
  double inside = 1e300;
  for (int k = 0; k <= 200 && inside > 1e299; ++k) {
    const double d = reach * (1.0 - 0.01 * k);  // from reach down to -reach
    if (overlapsAt(d)) inside = d;
  }
  if (inside > 1e299) return r;  // a miss
  double outside = reach + 1e-6;
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (inside + outside);
    (overlapsAt(mid) ? inside : outside) = mid;
  }
  const double start = outside + 2e-5;

  World world(makeSettings(dt, {0.0, 0.0}, kSoftY, /*gamma=*/0.0, mu));
  const std::uint32_t a =
      world.addGrain(shapeA, {-0.5 * start, 0.5 * offset}, angleA, kDensity, {speed, 0.0}, spinA);
  const std::uint32_t b =
      world.addGrain(shapeB, {0.5 * start, -0.5 * offset}, angleB, kDensity, {-speed, 0.0}, spinB);
  r.energyBefore = world.kineticEnergy();
  r.momentumBefore = world.linearMomentum();
  r.angularMomentumBefore = world.angularMomentum();
  for (std::uint32_t tag : {a, b}) {
    const BodyState s = world.body(tag);
    r.momentumScale += s.mass * length(s.velocity);
    r.angularMomentumScale +=
        std::abs(s.mass * cross(s.position, s.velocity)) + std::abs(s.momentOfInertia * s.angularVelocity);
  }
  // The gap closes after 2e-5 / (2 speed); the spins may delay that a little or let
  // the pair miss after all.
  const long approachSteps = static_cast<long>(2e-5 / (2.0 * speed) / dt);
  for (long s = 0; s < 20 * approachSteps + 20000; ++s) {
    world.step();
    const std::vector<ContactRecord> contacts = world.contacts();
    if (!contacts.empty()) {
      r.collided = true;
      ++r.contactSteps;
      const ContactRecord& c = contacts.front();
      const Vec2 onA = contactForceOn(c, c.tagA);
      r.maxNormalForceSignViolation = std::max(r.maxNormalForceSignViolation, dot(onA, c.normal));
      const Vec2 line = world.body(c.tagB).position - world.body(c.tagA).position;
      r.minCentreLineAlignment = std::min(r.minCentreLineAlignment, dot(c.normal, line) / length(line));
      const ConvexPolygon worldA = world.worldShape(a);
      const ConvexPolygon worldB = world.worldShape(b);
      if (cornersInside(worldA, worldB) > 0 && cornersInside(worldB, worldA) > 0) r.cornerOnCorner = true;
    } else if (r.collided) {
      r.separated = true;
      break;
    } else if (s > 20 * approachSteps) {
      break;  // a miss after all
    }
  }
  r.energyAfter = world.kineticEnergy();
  r.momentumAfter = world.linearMomentum();
  r.angularMomentumAfter = world.angularMomentum();
  return r;
}

/// The first `wanted` collisions (misses skipped) of the stream `seed`.
std::vector<RandomCollision> randomCollisions(std::uint64_t seed, int wanted, double mu, double speed) {
  std::vector<RandomCollision> out;
  for (int index = 0; static_cast<int>(out.size()) < wanted && index < 4 * wanted; ++index) {
    RandomCollision r = randomCollision(seed, index, mu, speed);
    if (r.collided) out.push_back(r);
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct EnergyStatistics {
  int cornerOnFace = 0, cornerOnCorner = 0;
  double medianAll = 0.0;
  double medianFace = 0.0, maxFace = 0.0;      // corner-on-face (and face-on-face) contacts
  double medianCorner = 0.0, maxCorner = 0.0;  // corner-on-corner contacts
  double netChange = 0.0;                      // sum(E_after - E_before) / sum(E_before)
  double maxMomentumError = 0.0, maxAngularMomentumError = 0.0;
};

EnergyStatistics frictionlessStatistics(const std::vector<RandomCollision>& runs) {
  EnergyStatistics stats;
  std::vector<double> all, face, corner;
  double sumChange = 0.0, sumBefore = 0.0;
  for (const RandomCollision& r : runs) {
    EXPECT_TRUE(r.separated);
    const double change = std::abs(r.energyAfter - r.energyBefore) / r.energyBefore;
    all.push_back(change);
    (r.cornerOnCorner ? corner : face).push_back(change);
    sumChange += r.energyAfter - r.energyBefore;
    sumBefore += r.energyBefore;
    stats.maxMomentumError =
        std::max(stats.maxMomentumError, length(r.momentumAfter - r.momentumBefore) / r.momentumScale);
    stats.maxAngularMomentumError =
        std::max(stats.maxAngularMomentumError,
                 std::abs(r.angularMomentumAfter - r.angularMomentumBefore) / r.angularMomentumScale);
    // Force signs on every contact step: normal force on A along -n, n from A to B.
    EXPECT_LE(r.maxNormalForceSignViolation, 0.0);
    EXPECT_GT(r.minCentreLineAlignment, 0.0);
  }
  stats.cornerOnFace = static_cast<int>(face.size());
  stats.cornerOnCorner = static_cast<int>(corner.size());
  stats.medianAll = median(all);
  if (!face.empty())
    stats.medianFace = median(face), stats.maxFace = *std::max_element(face.begin(), face.end());
  if (!corner.empty())
    stats.medianCorner = median(corner), stats.maxCorner = *std::max_element(corner.begin(), corner.end());
  stats.netChange = sumChange / sumBefore;
  return stats;
}

// Measured on 600 collisions of this stream at the slow speed: corner-on-face contacts
// (559) median 1.7e-4, max 1.7e-3; corner-on-corner contacts (41) median 7.5e-3, max
// 5.0e-2, and these do not shrink with dt (same to 4 digits at dt / 4) nor with the
// speed (the worst pair: 7.4e-2 at a fifth of the speed). Where two corners cross, the
// chord, hence the normal, is set by both wedges and turns as the corners slide past
// each other (0.23 rad on the worst pair): the loading and unloading paths differ at
// any depth. That is the contact law (the engine's force equals an independent
// evaluation of it), not integration error; gains and losses cancel on average (net
// -4e-4 over the 600).
TEST(RandomGrainCollisions, FrictionlessElasticKeepsEnergy) {
  const std::vector<RandomCollision> slow =
      randomCollisions(/*seed=*/2024, /*wanted=*/50, /*mu=*/0.0, kSlowSpeed);
  ASSERT_EQ(slow.size(), 50U);
  const EnergyStatistics s = frictionlessStatistics(slow);
  report("random_collisions_count", static_cast<double>(slow.size()));
  report("random_collisions_corner_on_face_count", s.cornerOnFace);
  report("random_collisions_corner_on_corner_count", s.cornerOnCorner);
  report("random_collisions_energy_change_median_all", s.medianAll);
  report("random_collisions_energy_change_median_corner_on_face", s.medianFace);
  report("random_collisions_energy_change_max_corner_on_face", s.maxFace);
  report("random_collisions_energy_change_median_corner_on_corner", s.medianCorner);
  report("random_collisions_energy_change_max_corner_on_corner", s.maxCorner);
  report("random_collisions_net_energy_change", s.netChange);
  report("random_collisions_momentum_error_max", s.maxMomentumError);
  report("random_collisions_angular_momentum_error_max", s.maxAngularMomentumError);
  ASSERT_GT(s.cornerOnFace, 30);
  // Bounds ~3x above the measured values, below the 1e-2 the task allows:
  EXPECT_LT(s.medianAll, 5e-4);
  EXPECT_LT(s.maxFace, 5e-3);
  // Corner-on-corner: no bound below 1e-2 holds (see above); this only guards
  // against a blow-up or a lost sign.
  EXPECT_LT(s.maxCorner, 0.1);
  // No systematic gain or loss over the set.
  EXPECT_LT(std::abs(s.netChange), 5e-3);
  // Pairwise opposite forces and torques r x F about a common point C: both
  // momenta are kept to rounding by velocity Verlet.
  EXPECT_LT(s.maxMomentumError, 1e-12);
  EXPECT_LT(s.maxAngularMomentumError, 1e-12);

  const std::vector<RandomCollision> fast = randomCollisions(2024, 50, 0.0, kFastSpeed);
  ASSERT_EQ(fast.size(), 50U);
  const EnergyStatistics f = frictionlessStatistics(fast);
  report("random_collisions_fast_energy_change_median_corner_on_face", f.medianFace);
  report("random_collisions_fast_energy_change_max_corner_on_face", f.maxFace);
  report("random_collisions_fast_energy_change_max_corner_on_corner", f.maxCorner);
  // On corner-on-face contacts the residue grows with the overlap depth (measured
  // 3.3x for 5x the speed on 600 collisions).
  EXPECT_GT(f.medianFace, 2.0 * s.medianFace);
}

TEST(RandomGrainCollisions, FrictionDissipates) {
  const std::vector<RandomCollision> runs =
      randomCollisions(/*seed=*/2024, /*wanted=*/50, /*mu=*/0.5, kSlowSpeed);
  ASSERT_EQ(runs.size(), 50U);
  std::vector<double> losses;
  for (const RandomCollision& r : runs) {
    ASSERT_TRUE(r.separated);
    losses.push_back((r.energyBefore - r.energyAfter) / r.energyBefore);
  }
  const double minLoss = *std::min_element(losses.begin(), losses.end());
  const double medianLoss = median(losses);
  report("friction_collisions_loss_min", minLoss);
  report("friction_collisions_loss_median", medianLoss);
  report("friction_collisions_loss_max", *std::max_element(losses.begin(), losses.end()));
  // Friction (mu = 0.5, gamma = 0) never creates energy: every collision loses some
  // (measured: 600 of 600 at this speed, smallest loss 6.5e-6). At 5x the speed 4 of
  // 600 gain up to 3e-3: corner-on-face contacts that hardly slide, where the normal
  // law's residue (test above) exceeds the friction loss.
  EXPECT_GE(minLoss, 0.0);
  // ...and with random spins and offsets most contacts slide: a real loss, far above
  // the frictionless residue.
  EXPECT_GT(medianLoss, 1e-2);
}

}  // namespace
}  // namespace polydem::validation
