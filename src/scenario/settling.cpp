#include "scenario/settling.hpp"

#include <algorithm>

namespace polydem {

long advanceSettling(World& world, long stageSteps, long maxSteps, const SettleRule& rule) {
  long nextCheck = (stageSteps / rule.checkInterval + 1) * rule.checkInterval;
  if (stageSteps < rule.limitSteps) nextCheck = std::min(nextCheck, rule.limitSteps);
  const long chunk = std::min(maxSteps, nextCheck - stageSteps);
  if (chunk <= 0) return 0;
  world.advance(chunk);
  return chunk;
}

SettleVerdict judgeSettling(long stageSteps, double measure, const SettleRule& rule) {
  if (measure < rule.threshold && stageSteps >= rule.firstCountingCheck) return SettleVerdict::Settled;
  if (stageSteps >= rule.limitSteps) return SettleVerdict::AtLimit;
  return SettleVerdict::Settling;
}

double kineticEnergyPerGrain(const World& world) {
  return world.kineticEnergy() / static_cast<double>(std::max<std::size_t>(world.grainCount(), 1));
}

}  // namespace polydem
