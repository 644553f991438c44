// The energy ledger of World (equations and choices in world/energy_ledger.hpp).
//
// Runs after the pair loop and outside it, from what the loop leaves in the pair arrays
// (overlap area, contact point, normal, F_N, F_T, the spring S) and the positions and
// velocities of that evaluation: the pair loop itself does not change with the ledger.
// Per pair in parallel into its own record, then one sum in key order (pairs) and tag
// order (bodies): bit-identical on any number of threads.
#include "world/thread_pool.hpp"
#include "world/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace polydem {
namespace {

/// Velocity of the material point at `arm` from the centre of a body (m/s).
inline Vec2 pointVelocity(Vec2 velocity, double angularVelocity, Vec2 arm) {
  return velocity + crossScalar(angularVelocity, arm);
}

/// The pair's force on A from its parts.
inline Vec2 forceOnA(const PairEnergy& e) {
  return (e.spring + e.tangentialDamping) * perpendicular(e.normal) -
         (e.elasticNormal + e.dampingNormal) * e.normal;
}

}  // namespace

void World::enableEnergyLedger() {
  if (!forcesCurrent_) {
    // What the first step would do anyway; afterwards the forces of the present state
    // are known and the ledger starts from them.
    updateWorldVertices();
    StageClock unprofiled(nullptr);
    computeForces(unprofiled);
  }
  energyLedgerOn_ = true;
  energyTotals_ = EnergyTotals{};
  pairEnergy_.assign(pairA_.size(), PairEnergy{});
  recordEnergyParts();
  energyTotals_.initial = energyBalance().total();
}

PairEnergy World::energyPartsOf(std::size_t p) const {
  PairEnergy e;
  const ContactInfo& c = pairInfo_[p];
  if (!(c.area > 0.0)) return e;  // open: no force (F_N and F_T in pairInfo_ are stale then)
  const std::uint32_t a = pairA_[p];
  const std::uint32_t b = pairB_[p];
  const ContactParams& params = contactTable_[material_[a] * materialCount_ + material_[b]];
  e.armA = c.point - Vec2{x_[a], y_[a]};
  e.armB = c.point - Vec2{x_[b], y_[b]};
  const double lengthA = length(e.armA);
  const double lengthB = length(e.armB);
  const double l = characteristicLength(lengthA, lengthB);  // as the pair loop computes it
  e.normal = c.normal;
  e.elasticNormal = OverlapAreaNormalLaw::elasticForce(params.normal, c.area, l);
  e.dampingNormal = c.normalForce - e.elasticNormal;
  e.spring = pairHistory_[p].spring;
  e.tangentialDamping = c.tangentialForce - e.spring;
  const double stiffness = params.tangential.stiffnessRatio * params.normal.youngModulus;
  e.springEnergy = stiffness > 0.0 ? e.spring * e.spring / (2.0 * stiffness) : 0.0;
  return e;
}

void World::recordEnergyParts() {
  // The parts of the forces just evaluated: the start of the next step's trapezoid.
  parallelFor(pool_.get(), settings_.minParallelIterations, static_cast<std::int64_t>(pairA_.size()),
              [&](std::int64_t p) {
                const double stored = pairInfo_[p].area > 0.0 ? pairEnergy_[p].storedNormal : 0.0;
                pairEnergy_[p] = energyPartsOf(static_cast<std::size_t>(p));
                pairEnergy_[p].storedNormal = stored;
              });
}

void World::accountStepEnergy() {
  computeStepWork();
  for (std::size_t p = 0; p < pairStepWork_.size(); ++p) bookPairWork(energyTotals_, pairStepWork_[p]);
  for (std::uint32_t tag = 0; tag < indexOfTag_.size(); ++tag) {
    const std::uint32_t i = indexOfTag_[tag];
    if (i == kNoIndex || motion_[i] != Motion::Dynamic) continue;
    energyTotals_.workGravity += gravityWorkOf(i);
  }
}

void World::bookPairWork(EnergyTotals& t, const PairStepWork& w) {
  t.dissipatedDamping -= w.damping;
  // Friction: what left the spring without being the spring's work on the bodies.
  t.dissipatedFriction -= w.spring + w.springEnergyChange;
  t.workDriven += w.driven;
  t.elasticUnreturned += w.opened;
}

double World::gravityWorkOf(std::size_t i) const {
  const Vec2 g = settings_.gravity;
  const double dt = settings_.timeStep;
  return mass_[i] * (g.x * (dt * vx_[i]) + g.y * (dt * vy_[i]));
}

void World::computeStepWork() {
  // Called right after the force evaluation of a step: positions are x(n+1), the
  // velocities still v(n+1/2), and pairEnergy_ holds the parts of F(n).
  const double halfDt = 0.5 * settings_.timeStep;
  const std::size_t pairs = pairA_.size();
  pairStepWork_.resize(pairs);
  parallelFor(
      pool_.get(), settings_.minParallelIterations, static_cast<std::int64_t>(pairs), [&](std::int64_t p) {
        const std::uint32_t a = pairA_[p];
        const std::uint32_t b = pairB_[p];
        const Vec2 velocityA{vx_[a], vy_[a]};
        const Vec2 velocityB{vx_[b], vy_[b]};
        const PairEnergy before = pairEnergy_[p];
        const PairEnergy after = energyPartsOf(static_cast<std::size_t>(p));
        // Velocities of the contact point on A and on B, at the arms of each evaluation.
        const Vec2 pointA0 = pointVelocity(velocityA, omega_[a], before.armA);
        const Vec2 pointB0 = pointVelocity(velocityB, omega_[b], before.armB);
        const Vec2 pointA1 = pointVelocity(velocityA, omega_[a], after.armA);
        const Vec2 pointB1 = pointVelocity(velocityB, omega_[b], after.armB);
        // Power of a unit force on A along -n and along t.
        const double normalPower0 = -dot(before.normal, pointA0 - pointB0);
        const double tangentPower0 = dot(perpendicular(before.normal), pointA0 - pointB0);
        const double normalPower1 = -dot(after.normal, pointA1 - pointB1);
        const double tangentPower1 = dot(perpendicular(after.normal), pointA1 - pointB1);

        PairStepWork& w = pairStepWork_[p];
        w.elastic = halfDt * (before.elasticNormal * normalPower0 + after.elasticNormal * normalPower1);
        w.damping =
            halfDt * (before.dampingNormal * normalPower0 + after.dampingNormal * normalPower1 +
                      before.tangentialDamping * tangentPower0 + after.tangentialDamping * tangentPower1);
        w.spring = halfDt * (before.spring * tangentPower0 + after.spring * tangentPower1);
        w.springEnergyChange = after.springEnergy - before.springEnergy;
        // A driven body works on the others against the pair's force on it (f on A, -f on B).
        w.driven = 0.0;
        if (motion_[a] == Motion::Driven)
          w.driven -= halfDt * (dot(forceOnA(before), pointA0) + dot(forceOnA(after), pointA1));
        if (motion_[b] == Motion::Driven)
          w.driven += halfDt * (dot(forceOnA(before), pointB0) + dot(forceOnA(after), pointB1));
        const double stored = before.storedNormal - w.elastic;
        const bool open = !(pairInfo_[p].area > 0.0);
        w.opened = open ? stored : 0.0;  // an opened contact's remaining normal energy is dropped
        pairEnergy_[p] = after;
        pairEnergy_[p].storedNormal = open ? 0.0 : stored;
      });
}

EnergyBalance World::energyBalance() const {
  EnergyBalance e;
  if (!energyLedgerOn_) return e;
  for (std::uint32_t tag = 0; tag < indexOfTag_.size(); ++tag) {
    const std::uint32_t i = indexOfTag_[tag];
    if (i == kNoIndex || motion_[i] != Motion::Dynamic) continue;
    e.kineticTranslational += 0.5 * mass_[i] * (vx_[i] * vx_[i] + vy_[i] * vy_[i]);
    e.kineticRotational += 0.5 * inertia_[i] * omega_[i] * omega_[i];
  }
  for (const PairEnergy& p : pairEnergy_) e.elasticStored += p.storedNormal + p.springEnergy;
  e.workGravity = energyTotals_.workGravity;
  e.workDriven = energyTotals_.workDriven;
  e.dissipatedDamping = energyTotals_.dissipatedDamping;
  e.dissipatedFriction = energyTotals_.dissipatedFriction;
  e.initial = energyTotals_.initial;
  e.elasticUnreturned = energyTotals_.elasticUnreturned;
  return e;
}

}  // namespace polydem
