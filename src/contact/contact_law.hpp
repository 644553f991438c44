// The contact law of the paper (Matuttis & Chen 2014, sections 7.3-7.4), by role.
//
// Normal:     F_el   = Y A / l,            l = 4 |r_A||r_B| / (|r_A| + |r_B|)
//             F_diss = gamma sqrt(m Y) (dA/dt) / l,   1/m = 1/m_A + 1/m_B
//             dA/dt is the backward difference of the area over one step. When a
//             contact closes fast the damping term would jump; the monograph caps it:
//             a damping force above 2 F_el is replaced by F_el.
//             F_N = max(0, F_el + F_diss): never attractive.
// Tangential: Cundall-Strack spring S <- S - k_t v_t dt, |S| <= mu F_N (sign kept),
//             acting force F_T = S - c_t sqrt(k_t m_t) v_t, |F_T| <= mu F_N,
//             1/m_t = 1/m_A + 1/m_B + |r_A|^2/I_A + |r_B|^2/I_B, k_t = kappa Y;
//             or Haff-Werner F_T = -min(gamma_t |v_t|, mu F_N) sign(v_t), chosen per world.
//
// Each role is a small value type with its Params (units on every field) and an
// `evaluate` that is inlined into the pair loop; no virtual call per contact. A body of
// infinite mass (wall, driven plate) enters with inverse mass and inertia 0.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace polydem {

struct OverlapAreaNormalLaw {
  struct Params {
    double youngModulus = 1e9;  ///< Y (N/m; 2D: force per unit depth per unit strain)
    double damping = 0.5;       ///< gamma (dimensionless)
  };

  /// The elastic part Y A / l alone (N); the energy ledger splits F_N with it.
  static double elasticForce(const Params& p, double area, double length) {
    return p.youngModulus * area / length;
  }

  /// Normal force magnitude (N), >= 0.
  /// area, previousArea in m^2; length l in m; reducedMass in kg; dt in s.
  static double evaluate(const Params& p, double area, double previousArea, double dt, double length,
                         double reducedMass) {
    const double elastic = p.youngModulus * area / length;
    const double areaRate = (area - previousArea) / dt;
    double dissipative = p.damping * std::sqrt(reducedMass * p.youngModulus) * areaRate / length;
    if (dissipative > 2.0 * elastic) dissipative = elastic;
    return std::max(0.0, elastic + dissipative);
  }
};

struct CundallStrackTangentialLaw {
  struct Params {
    double friction = 0.5;              ///< mu (dimensionless)
    double stiffnessRatio = 2.0 / 7.0;  ///< k_t / Y (dimensionless)
    double tangentialDamping = 0.25;    ///< c_t in c_t sqrt(k_t m_t) (dimensionless)
  };

  struct Result {
    double force;   ///< F_T (N), along t
    double spring;  ///< updated S (N)
  };

  /// spring: S(t - dt) in N; slidingVelocity v_t in m/s; normalForce F_N in N;
  /// tangentialMass m_t in kg; youngModulus in N/m.
  static Result evaluate(const Params& p, double spring, double slidingVelocity, double dt,
                         double normalForce, double tangentialMass, double youngModulus) {
    const double stiffness = p.stiffnessRatio * youngModulus;
    const double limit = p.friction * normalForce;
    double s = spring - stiffness * slidingVelocity * dt;
    s = std::clamp(s, -limit, limit);
    double f = s - p.tangentialDamping * std::sqrt(stiffness * tangentialMass) * slidingVelocity;
    f = std::clamp(f, -limit, limit);
    return {f, s};
  }
};

/// Viscous-regularised Coulomb friction (Haff & Werner 1986): no spring, no memory,
/// F_T = -min(gamma_t |v_t|, mu F_N) sign(v_t). Below the regularising speed
/// mu F_N / gamma_t a contact creeps instead of sticking; above it, it slides as Coulomb.
/// mu is the friction role's (CundallStrackTangentialLaw::Params::friction), so that
/// set_friction and the pullout's switch act on either law.
struct HaffWernerTangentialLaw {
  struct Params {
    double viscosity = 0.0;  ///< gamma_t (N s/m^2: force per unit depth per m/s of sliding)
  };

  /// slidingVelocity v_t in m/s; normalForce F_N in N; friction mu. The spring stays 0.
  static CundallStrackTangentialLaw::Result evaluate(const Params& p, double friction, double slidingVelocity,
                                                     double normalForce) {
    const double limit = friction * normalForce;
    const double viscous = p.viscosity * std::abs(slidingVelocity);
    return {-std::copysign(std::min(viscous, limit), slidingVelocity), 0.0};
  }
};

/// Which tangential law the contacts of a world use: one per world, so the pair loop is
/// compiled once per law with no branch per contact. 8 bytes wide, so that ContactParams
/// has no padding (the contact table is compared with memcmp).
enum class TangentialLawKind : std::uint64_t {
  CundallStrack = 0,
  HaffWerner = 1,
};

struct ContactParams {
  OverlapAreaNormalLaw::Params normal;
  CundallStrackTangentialLaw::Params tangential;  ///< mu for every law; k_t, c_t for Cundall-Strack
  HaffWernerTangentialLaw::Params viscous;        ///< gamma_t for Haff-Werner
  TangentialLawKind tangentialLaw = TangentialLawKind::CundallStrack;
};
static_assert(sizeof(ContactParams) == 7 * sizeof(double), "ContactParams must have no padding");

}  // namespace polydem
