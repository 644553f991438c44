// The one settle loop of polydem: a deposit of grains falls under gravity until its
// kinetic energy says it is at rest, or a step limit says it is not going to be soon.
// The pullout's two deposition stages, each deposit of a scene and the test beds
// (packing's settle) follow it, each with its own measure of the energy:
//
//   the pullout        kinetic energy per grain / (m_mean g r_mean), below
//                      deposition.settle_energy_ratio
//   a scene's deposit  kinetic energy per grain (J), below its settle_energy
//   a test bed         kinetic energy per grain (J), below SettleCriterion's
//
// The measure is taken at checks, every checkInterval steps from the stage's start and at
// limitSteps (it costs a pass over the bodies); the stage is settled at the first check
// from firstCountingCheck on with the measure below the threshold, and ends unsettled at
// limitSteps (or, after a resume that lowered the limit, at the next check). Rejected: checking every step (a
// sum over every body each step, for nothing), and counting the first checks: grains that have barely started
// to fall have little kinetic energy too.
#pragma once

#include "world/world.hpp"

namespace polydem {

struct SettleRule {
  double threshold = 1e-7;      ///< settled when the stage's measure is below this
  long limitSteps = 2'000'000;  ///< ends unsettled at the first check from here on
  long checkInterval = 1000;    ///< steps between checks, counted from the stage's start
  long firstCountingCheck = 0;  ///< a check before this many steps never counts as settled
};

enum class SettleVerdict {
  Settling,  ///< go on
  Settled,   ///< the measure fell below the threshold
  AtLimit,   ///< the limit passed first
};

/// Steps between the checks of a deposit (the pullout's stages, a scene's deposits).
inline constexpr long kDepositCheckInterval = 1000;

/// The rule of a deposit: checked every kDepositCheckInterval steps, the first check
/// never counting (the grains have barely started to fall).
inline SettleRule depositSettleRule(double threshold, long limitSteps) {
  return {threshold, limitSteps, kDepositCheckInterval, 2 * kDepositCheckInterval};
}

/// Advances a settling stage that has run `stageSteps` steps by up to `maxSteps` steps,
/// never past its next check; returns the steps done.
long advanceSettling(World& world, long stageSteps, long maxSteps, const SettleRule& rule);

/// Whether a stage that has run `stageSteps` steps is at one of its checks: a multiple
/// of the interval, or the limit itself.
inline bool atSettleCheck(long stageSteps, const SettleRule& rule) {
  return stageSteps > 0 && (stageSteps % rule.checkInterval == 0 || stageSteps == rule.limitSteps);
}

/// The verdict of the check at `stageSteps` (atSettleCheck) with the measure `measure`.
SettleVerdict judgeSettling(long stageSteps, double measure, const SettleRule& rule);

/// Kinetic energy per dynamic body (J per unit depth; 0 without any).
double kineticEnergyPerGrain(const World& world);

}  // namespace polydem
