// The time step's two derived quantities, shared by the pullout and the scene: the
// critical (stable) step of the contact law, which both validations check dt against
// and the blow-up diagnosis measures dt by, and the whole steps of an interval given in
// seconds, which every output interval of both run kinds is counted in.
#pragma once

#include <algorithm>
#include <cmath>

namespace polydem {

/// The largest stable time step (s) for the lightest grain, `smallestGrainMass` (kg),
/// in a contact of the stiffest material, `youngModulus` (N/m): an elastic contact of
/// stiffness ~Y on a mass m oscillates at omega = sqrt(Y / m), and velocity Verlet needs
/// dt < 2 / omega; the bound keeps a factor 2, dt <= sqrt(m_min / Y).
inline double stableTimeStep(double smallestGrainMass, double youngModulus) {
  return std::sqrt(smallestGrainMass / youngModulus);
}

/// Whole steps of `dt` in `seconds` (at least one): every interval of a run is counted
/// in steps, so that outputs land on the same steps in any session.
inline long stepsFor(double seconds, double dt) { return std::max(1L, std::lround(seconds / dt)); }

}  // namespace polydem
