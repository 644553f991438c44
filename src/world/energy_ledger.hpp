// The energy ledger of a World: where the energy of a scene went, step by step.
//
// All energies are per unit depth (J/m; the model is two-dimensional), like the forces.
//
// Contact power. A pair's force on A is f = -F_N n + F_T t at the contact point C (B gets
// -f), so its power on both bodies together is f . u, u = v_A + w_A x r_A - v_B - w_B x r_B
// the relative velocity at C. The force is split into its parts, and each part's work
// is booked where that energy goes:
//   normal elastic       F_el = Y A / l          -> stored in the contact
//   normal damping       F_N - F_el (the damping term, its cap at 2 F_el and the
//                        clipping of F_N at 0 included)              -> dissipated (damping)
//   tangential spring    S, the Cundall-Strack spring                -> stored as S^2/(2 k_t)
//   tangential damping   F_T - S                                     -> dissipated (damping)
// The spring's energy is a state, S^2 / (2 k_t); what the spring's force did not give to
// or take from the bodies and yet left the spring is friction: when |S| is capped at
// mu F_N (Coulomb sliding) the capped-off energy is lost, and
//   friction dissipated in a step = -(work of S on the bodies) - (change of S^2 / (2 k_t)).
// The overlap-area law has no potential (F_el depends on the shape of the overlap, not
// only on a distance), so the stored normal energy is the accumulated work done against
// F_el by the live contact: it starts at zero when a contact closes (or when the ledger
// starts), and when the contact opens, what it still holds is the work the elastic
// force did not give back over that contact's life. That is booked as "elastic
// unreturned": a property of the law, not of the integration. It does not vanish with
// dt: two hexagons in an oblique elastic impact (gamma = mu = 0) lose 2.2 % of their
// kinetic energy to it at dt = 4e-6, 1e-6 and 2.5e-7 s alike, while a face-to-face
// impact returns all but 1.5e-4, 3e-6, 6e-7 (Verlet's error, which goes with dt^2).
//
// Integration. Velocity Verlet moves every body by dt v(n+1/2) and kicks with F(n) and
// F(n+1), so the exact change of the kinetic energy over a step is
//   (dt/2) (F(n) + F(n+1)) . v(n+1/2)  +  the change of dt^2 |F|^2 / (8 m),
// the trapezoid of the force against the midpoint velocity (the second term is Verlet's
// offset between its kinetic energy and the conserved "shadow" one; it is small and does
// not grow). Every work here is that trapezoid: a part's work in a step is
// (dt/2) (f_part(n) . u(n) + f_part(n+1) . u(n+1)), u at the contact point and arms of
// each evaluation and with the half-step velocities of the step. (Summed over steps,
// this gives each force dt times the mean of the half-step velocities before and after
// it: the "midpoint" and the "trapezoid of the half-step velocities" forms book the same
// work, half a step apart.) Gravity's work is m g . dx, the work of driven bodies minus
// the work of the contact forces on them.
//
// Balance. balance = kinetic + stored + dissipated + unreturned - initial - work of
// gravity - work of driven bodies is zero up to Verlet's kinetic-energy offset (zero
// whenever no force acts) and rounding; every sum runs in a fixed order
// (pairs in key order, bodies in tag order), so the ledger is bit-identical on any
// number of threads.
//
// Rejected: an energy from a potential of the overlap area (there is none for this law);
// a rectangle rule with the full-step velocities, F(n) . v(n) dt (it differs from what
// the integrator does by O(dt^2) per step, which adds up over a run; the trapezoid above
// is what it does, so the balance closes to the bounded offset).
#pragma once

#include <polydem/vec2.hpp>

namespace polydem {

/// The ledger as the World reports it (J per unit depth).
struct EnergyBalance {
  double kineticTranslational = 0.0;  ///< sum m v^2 / 2 over dynamic bodies
  double kineticRotational = 0.0;     ///< sum I w^2 / 2
  double elasticStored = 0.0;         ///< live contacts: accumulated normal elastic work + S^2 / (2 k_t)
  double workGravity = 0.0;           ///< work of gravity on the dynamic bodies since the start
  double workDriven = 0.0;            ///< work of the driven bodies on the others since the start
  double dissipatedDamping = 0.0;     ///< normal and tangential damping
  double dissipatedFriction = 0.0;    ///< Coulomb sliding of the tangential springs
  /// Normal elastic energy that contacts still held when they opened: the work the
  /// area law's elastic force did not give back (it has no potential).
  double elasticUnreturned = 0.0;
  double initial = 0.0;  ///< kinetic + stored when the ledger started

  double total() const { return kineticTranslational + kineticRotational + elasticStored; }
  /// The error of the balance, ideally 0: what is there, what was dissipated or not
  /// returned, minus what there was and what was put in.
  double balance() const {
    return total() + dissipatedDamping + dissipatedFriction + elasticUnreturned - initial - workGravity -
           workDriven;
  }
};

/// Running totals (state, serialized with the world).
struct EnergyTotals {
  double initial = 0.0;
  double workGravity = 0.0;
  double workDriven = 0.0;
  double dissipatedDamping = 0.0;
  double dissipatedFriction = 0.0;
  double elasticUnreturned = 0.0;  ///< normal energy left in contacts when they opened
};

/// One pair's force parts at the last force evaluation (magnitudes along -n and t, at
/// the arms r_A, r_B of that evaluation) and the normal work stored in it.
struct PairEnergy {
  double elasticNormal = 0.0;      ///< F_el (N), along -n on A
  double dampingNormal = 0.0;      ///< F_N - F_el (N)
  double spring = 0.0;             ///< S (N), along t on A
  double tangentialDamping = 0.0;  ///< F_T - S (N)
  Vec2 normal;                     ///< n, unit, A to B
  Vec2 armA, armB;                 ///< C - x_A, C - x_B (m)
  double springEnergy = 0.0;       ///< S^2 / (2 k_t) (J)
  double storedNormal = 0.0;       ///< accumulated work against F_el (J)
};

/// One pair's work in the step being accounted, by part (J).
struct PairStepWork {
  double elastic = 0.0;
  double damping = 0.0;  ///< normal and tangential damping (<= 0 up to the trapezoid's error)
  double spring = 0.0;
  double driven = 0.0;              ///< minus the work of the pair's force on a driven body
  double springEnergyChange = 0.0;  ///< S^2 / (2 k_t) after the step minus before
  double opened = 0.0;              ///< stored normal energy dropped because the contact opened
};

}  // namespace polydem
