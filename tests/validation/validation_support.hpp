// Small helpers shared by the physics validation tests.
//
// Stiffness and time step. The validated physics (energy balance of a collision,
// restitution, friction threshold, momentum, weight balance) does not depend on Y, so
// most tests use Y = 1e7 N/m instead of the paper's 1e9 N/m: 10x larger time steps for
// the same resolution of a contact, hence fast tests (also under sanitizers). The time
// step is always chosen as a stated fraction of the stability bound of velocity Verlet
// for the stiffest contact, dt_c = 2 sqrt(m_min / Y) (a contact's stiffness is at most
// ~Y: k = Y * chord / l with chord <~ l), and every test asserts dt <= 0.1 dt_c.
#pragma once

#include "geometry/convex_polygon.hpp"
#include "world/world.hpp"

#include <polydem/vec2.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <sstream>
#include <string>

namespace polydem::validation {

inline constexpr double kDensity = 5000.0;  ///< rho of the paper (kg/m^2)

/// Stability bound of velocity Verlet, 2/omega, for the stiffest contact k ~ Y on the
/// lightest body (s).
inline double verletStabilityBound(double lightestMass, double youngModulus) {
  return 2.0 * std::sqrt(lightestMass / youngModulus);
}

inline WorldSettings makeSettings(double dt, Vec2 gravity, double youngModulus, double damping, double mu) {
  WorldSettings s;
  s.timeStep = dt;
  s.gravity = gravity;
  s.contact.normal.youngModulus = youngModulus;
  s.contact.normal.damping = damping;
  s.contact.tangential.friction = mu;
  s.threads = 1;
  return s;
}

/// The force that contact `c` exerts on body `tag` (one of its two bodies):
/// on A: -F_N n + F_T t, on B the opposite (Matuttis & Chen 2014), t = n turned +90 deg.
inline Vec2 contactForceOn(const ContactRecord& c, std::uint32_t tag) {
  const Vec2 onA = c.tangentialForce * perpendicular(c.normal) - c.normalForce * c.normal;
  return tag == c.tagA ? onA : -onA;
}

/// Tangential part of the force that contact `c` exerts on body `tag`.
inline Vec2 tangentialForceOn(const ContactRecord& c, std::uint32_t tag) {
  const Vec2 onA = c.tangentialForce * perpendicular(c.normal);
  return tag == c.tagA ? onA : -onA;
}

/// Prints a measured number and records it as a GoogleTest property (it lands in
/// the XML report with --gtest_output=xml).
inline void report(const std::string& key, double value) {
  std::ostringstream text;
  text.precision(10);
  text << value;
  std::cout << "  [measured] " << key << " = " << text.str() << '\n';
  ::testing::Test::RecordProperty(key, text.str());
}

}  // namespace polydem::validation
