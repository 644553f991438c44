// Golden contact forces: each contact law, and the pair loop that applies them, on a
// fixed set of inputs drawn from a seed, written with %.17g (every bit of a double)
// and compared with tests/golden/contact_forces.txt exactly (the LAMMPS force-style
// tests' idea). POLYDEM_REGENERATE_GOLDEN=1 rewrites the file; tests/golden/README.md
// says when that is allowed.
//
// Three sections:
//   normal      OverlapAreaNormalLaw::evaluate on random (A, A_prev, dt, l, m, Y, gamma),
//               drawn so that closing, opening, the damping cap (F_diss > 2 F_el) and
//               the clamp to 0 all occur;
//   tangential  CundallStrackTangentialLaw::evaluate on random (S, v_t, F_N, m_t, ...),
//               with sticking, sliding (|S| and |F_T| clamped at mu F_N) and mu = 0;
//   pair        two random grains (or a grain and a wall or the driven plate) overlapping
//               and moving, a few steps of the world: the contact record (A, point, n,
//               F_N, F_T, S) and the gathered force and torques of both bodies.
#include "golden_support.hpp"

#include "geometry/convex_polygon.hpp"
#include "geometry/random.hpp"
#include "world/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace polydem {
namespace {

constexpr std::uint64_t kSeed = 20261214;
constexpr int kLawCases = 40;
constexpr int kPairCases = 36;

// Appends printf-formatted text to `out`.
void appendf(std::string& out, const char* format, ...) __attribute__((format(printf, 2, 3)));
void appendf(std::string& out, const char* format, ...) {
  char line[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(line, sizeof line, format, args);
  va_end(args);
  out += line;
}

void writeNormalLawCases(std::string& out) {
  out += "# normal: case area_m2 previous_area_m2 dt_s length_m reduced_mass_kg Y_N_per_m gamma -> F_N_N\n";
  for (int i = 0; i < kLawCases; ++i) {
    SplitMix64 rng = SplitMix64::forStream(kSeed, static_cast<std::uint64_t>(i));
    OverlapAreaNormalLaw::Params p;
    p.youngModulus = std::pow(10.0, rng.uniform(6.0, 10.0));
    p.damping = i % 5 == 0 ? 0.0 : rng.uniform(0.0, 2.0);
    const double area = rng.uniform(0.0, 4e-6);
    // Areas before the step from much smaller (a fast closing contact: the damping
    // cap) to larger (opening: F_N may clamp to 0).
    const double previousArea = area * rng.uniform(0.0, 1.5);
    const double dt = rng.uniform(1e-7, 1e-5);
    const double length = rng.uniform(1e-3, 1e-2);
    const double reducedMass = rng.uniform(0.01, 1.0);
    const double force = OverlapAreaNormalLaw::evaluate(p, area, previousArea, dt, length, reducedMass);
    appendf(out, "normal %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g -> %.17g\n", i, area, previousArea, dt,
            length, reducedMass, p.youngModulus, p.damping, force);
  }
}

void writeTangentialLawCases(std::string& out) {
  out += "# tangential: case S_N v_t_m_per_s dt_s F_N_N m_t_kg Y_N_per_m mu kappa c_t -> F_T_N S_new_N\n";
  for (int i = 0; i < kLawCases; ++i) {
    SplitMix64 rng = SplitMix64::forStream(kSeed + 1, static_cast<std::uint64_t>(i));
    CundallStrackTangentialLaw::Params p;
    p.friction = i % 7 == 0 ? 0.0 : rng.uniform(0.0, 1.2);
    p.stiffnessRatio = i % 3 == 0 ? 2.0 / 7.0 : rng.uniform(0.1, 1.0);
    p.tangentialDamping = rng.uniform(0.0, 1.0);
    const double normalForce = rng.uniform(0.0, 500.0);
    // Springs and sliding speeds from well inside the friction cone to far outside it.
    const double spring = rng.uniform(-1.5, 1.5) * p.friction * normalForce;
    const double slidingVelocity = rng.uniform(-1.0, 1.0) * std::pow(10.0, rng.uniform(-4.0, 0.0));
    const double dt = rng.uniform(1e-7, 1e-5);
    const double tangentialMass = rng.uniform(0.01, 1.0);
    const double youngModulus = std::pow(10.0, rng.uniform(6.0, 10.0));
    const CundallStrackTangentialLaw::Result r = CundallStrackTangentialLaw::evaluate(
        p, spring, slidingVelocity, dt, normalForce, tangentialMass, youngModulus);
    appendf(out, "tangential %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g -> %.17g %.17g\n", i,
            spring, slidingVelocity, dt, normalForce, tangentialMass, youngModulus, p.friction,
            p.stiffnessRatio, p.tangentialDamping, r.force, r.spring);
  }
}

// Largest extent of `shape` (body frame, turned by `angle`) along `u` (m).
double support(const ConvexPolygon& shape, double angle, Vec2 u) {
  double best = -1e300;
  for (const Vec2 v : transformed(shape, angle, {}).vertices) best = std::max(best, dot(v, u));
  return best;
}

// True when the convex polygons overlap: no edge normal of either separates them
// (separating axis theorem). Kept apart from the engine's overlap kernel so that the
// cases do not move when the kernel does.
bool overlapping(const ConvexPolygon& a, const ConvexPolygon& b) {
  for (const ConvexPolygon* edges : {&a, &b}) {
    const std::vector<Vec2>& v = edges->vertices;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const Vec2 axis = perpendicular(v[(i + 1) % v.size()] - v[i]);
      double loA = 1e300, hiA = -1e300, loB = 1e300, hiB = -1e300;
      for (const Vec2 p : a.vertices) loA = std::min(loA, dot(p, axis)), hiA = std::max(hiA, dot(p, axis));
      for (const Vec2 p : b.vertices) loB = std::min(loB, dot(p, axis)), hiB = std::max(hiB, dot(p, axis));
      if (hiA < loB || hiB < loA) return false;
    }
  }
  return true;
}

// Distance along u at which B (turned by angleB) just touches A (turned by angleA, at
// the origin), by bisection between 0 and the sum of their extents along u (m).
double touchingDistance(const ConvexPolygon& shapeA, double angleA, const ConvexPolygon& shapeB,
                        double angleB, Vec2 u) {
  const ConvexPolygon a = transformed(shapeA, angleA, {});
  double inside = 0.0, outside = support(shapeA, angleA, u) + support(shapeB, angleB, -u) + 1e-9;
  for (int i = 0; i < 60; ++i) {
    const double middle = 0.5 * (inside + outside);
    (overlapping(a, transformed(shapeB, angleB, middle * u)) ? inside : outside) = middle;
  }
  return inside;
}

void appendBody(std::string& out, const char* name, const BodyState& b) {
  appendf(out, "  %s tag %u x %.17g %.17g angle %.17g v %.17g %.17g omega %.17g F %.17g %.17g torque %.17g\n",
          name, b.tag, b.position.x, b.position.y, b.angle, b.velocity.x, b.velocity.y, b.angularVelocity,
          b.force.x, b.force.y, b.torque);
}

/// Cases of the pair loop; viscosity > 0 runs them with the Haff-Werner law of that
/// gamma_t instead of Cundall-Strack (the same bodies, drawn from the same streams).
void writePairCases(std::string& out, double viscosity = 0.0) {
  out += "# pair: case kind steps Y gamma mu; then per contact: tags, A, point, n, F_N, F_T, S;\n";
  out += "#       then both bodies after the steps: position, angle, velocity, omega, force, torque\n";
  constexpr double kDensity = 5000.0;  // kg/m^2, the paper's
  const GrainShapeSettings shapes;
  int touching = 0;
  for (int i = 0; i < kPairCases; ++i) {
    const auto index = static_cast<std::uint64_t>(i);
    SplitMix64 rng = SplitMix64::forStream(kSeed + 2, index);
    // Every sixth case a grain on a fixed wall, every sixth a grain under the driven
    // plate; the rest grain on grain.
    const char* kind = i % 6 == 4 ? "wall" : (i % 6 == 5 ? "plate" : "grains");
    WorldSettings settings;
    settings.gravity = {0.0, 0.0};  // the body forces are the contact's alone
    settings.contact.normal.youngModulus = 1e7;
    settings.contact.normal.damping = i % 4 == 0 ? 0.0 : rng.uniform(0.1, 1.0);
    // mu from 0.003 to 1: a few steps build a spring of k_t v_t dt steps ~ 5 N, so the
    // small ones slide and the large ones stick.
    settings.contact.tangential.friction = i % 9 == 0 ? 0.0 : std::pow(10.0, rng.uniform(-2.5, 0.0));
    settings.timeStep = 2e-6;  // ~0.01 of the Verlet bound 2 sqrt(m / Y) of these grains
    if (viscosity > 0.0) {
      settings.contact.tangentialLaw = TangentialLawKind::HaffWerner;
      settings.contact.viscous.viscosity = viscosity;
    }
    World world(settings);
    const ConvexPolygon shapeA = randomGrain(shapes, kSeed, 2 * index);
    const double direction = 2.0 * std::numbers::pi * rng.uniform();
    const Vec2 u{std::cos(direction), std::sin(direction)};
    const double angleA = 2.0 * std::numbers::pi * rng.uniform();
    // Overlap depth along u: 0.1 to 5 % of r_mean.
    const double depth = rng.uniform(0.001, 0.05) * shapes.meanRadius;
    const Vec2 velocityA = rng.uniform(0.0, 0.2) * Vec2{rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)};
    const double omegaA = rng.uniform(-20.0, 20.0);
    const std::uint32_t a = world.addGrain(shapeA, {0.0, 0.0}, angleA, kDensity, velocityA, omegaA);
    std::uint32_t b = 0;
    if (std::string(kind) == "grains") {
      const ConvexPolygon shapeB = randomGrain(shapes, kSeed, 2 * index + 1);
      const double angleB = 2.0 * std::numbers::pi * rng.uniform();
      const double distance = touchingDistance(shapeA, angleA, shapeB, angleB, u) - depth;
      const Vec2 velocityB = rng.uniform(0.0, 0.2) * Vec2{rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)};
      b = world.addGrain(shapeB, distance * u, angleB, kDensity, velocityB, rng.uniform(-20.0, 20.0));
    } else {
      // A slab below the grain (wall) or above it (plate, moving up and sideways).
      const double sign = std::string(kind) == "wall" ? -1.0 : 1.0;
      const double face = sign * (support(shapeA, angleA, {0.0, sign}) - depth);
      const double thickness = 0.01;
      const ConvexPolygon slab = sign < 0.0 ? rectangle({-0.05, face - thickness}, {0.05, face})
                                            : rectangle({-0.05, face}, {0.05, face + thickness});
      b = sign < 0.0 ? world.addWall(slab)
                     : world.addDrivenBody(slab, {rng.uniform(-0.1, 0.1), rng.uniform(0.0, 0.05)});
    }
    const long steps = 1 + rng.uniformInt(0, 4);
    world.advance(steps);
    const std::vector<ContactRecord> contacts = world.contacts();
    touching += contacts.empty() ? 0 : 1;
    appendf(out, "pair %d %s steps %ld Y %.17g gamma %.17g mu %.17g contacts %zu\n", i, kind, steps,
            settings.contact.normal.youngModulus, settings.contact.normal.damping,
            settings.contact.tangential.friction, contacts.size());
    for (const ContactRecord& c : contacts)
      appendf(out, "  contact %u %u A %.17g point %.17g %.17g n %.17g %.17g F_N %.17g F_T %.17g S %.17g\n",
              c.tagA, c.tagB, c.area, c.point.x, c.point.y, c.normal.x, c.normal.y, c.normalForce,
              c.tangentialForce, c.tangentialSpring);
    appendBody(out, "A", world.body(a));
    appendBody(out, "B", world.body(b));
  }
  // The file is only worth its name if most cases are in contact.
  EXPECT_GE(touching, kPairCases - 2) << "too few cases in contact: the case generator needs a look";
}

void writeHaffWernerLawCases(std::string& out) {
  out += "# haff-werner: case v_t_m_per_s F_N_N mu gamma_t -> F_T_N\n";
  for (int i = 0; i < kLawCases; ++i) {
    SplitMix64 rng = SplitMix64::forStream(kSeed + 3, static_cast<std::uint64_t>(i));
    const double friction = i % 7 == 0 ? 0.0 : rng.uniform(0.0, 1.2);
    HaffWernerTangentialLaw::Params p;
    p.viscosity = std::pow(10.0, rng.uniform(1.0, 5.0));
    const double normalForce = rng.uniform(0.0, 500.0);
    // Sliding speeds on both sides of the regularising speed mu F_N / gamma_t, and 0.
    const double slidingVelocity =
        i % 11 == 0 ? 0.0 : rng.uniform(-1.0, 1.0) * std::pow(10.0, rng.uniform(-4.0, 0.0));
    const double force = HaffWernerTangentialLaw::evaluate(p, friction, slidingVelocity, normalForce).force;
    appendf(out, "haff-werner %d %.17g %.17g %.17g %.17g -> %.17g\n", i, slidingVelocity, normalForce,
            friction, p.viscosity, force);
  }
}

TEST(GoldenContactForces, LawsAndPairLoopMatchTheGoldenFile) {
  std::string text;
  appendf(text, "# polydem contact forces golden, kEngineRevision %u (tests/golden/README.md)\n",
          kEngineRevision);
  writeNormalLawCases(text);
  writeTangentialLawCases(text);
  writePairCases(text);
  testing::expectMatchesGoldenFile("contact_forces.txt", text);
}

TEST(GoldenContactForces, HaffWernerLawAndPairLoopMatchTheirGoldenFile) {
  // The second tangential law beside the first, whose file it leaves as it is.
  std::string text;
  appendf(text, "# polydem Haff-Werner contact forces golden, kEngineRevision %u (tests/golden/README.md)\n",
          kEngineRevision);
  writeHaffWernerLawCases(text);
  writePairCases(text, 2000.0);  // gamma_t: regularising speeds mu F_N / gamma_t of 1e-4 to 1e-2 m/s
  testing::expectMatchesGoldenFile("contact_forces_haff_werner.txt", text);
}

}  // namespace
}  // namespace polydem
