#include "io/bench_bed.hpp"

#include "geometry/convex_polygon.hpp"
#include "io/bed_cache.hpp"
#include "io/config_error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace polydem {
namespace {

/// The plate: grains whose bounding circle meets its rectangle make room for it.
void addPlate(Bed& bed) {
  World& world = bed.world;
  const double top = world.highestGrainCentre();
  const Vec2 lo{0.3 * bed.width, 0.25 * top};
  const Vec2 hi{0.7 * bed.width, 0.25 * top + 0.02};
  world.removeBodiesIf([&](std::uint32_t tag) {
    const BodyState b = world.body(tag);
    if (b.motion != Motion::Dynamic) return false;
    const double dx = std::max({lo.x - b.position.x, 0.0, b.position.x - hi.x});
    const double dy = std::max({lo.y - b.position.y, 0.0, b.position.y - hi.y});
    return dx * dx + dy * dy < b.boundingRadius * b.boundingRadius;
  });
  world.addDrivenBody(rectangle(lo, hi), {0.0, 0.01});
}

}  // namespace

BedSettings benchBaseBed(const BenchBedSettings& settings) {
  BedSettings base;
  base.deposit.grains = settings.baseGrains;
  base.deposit.seed = static_cast<std::int64_t>(settings.seed);
  return base;
}

Bed benchBed(const BenchBedSettings& settings, int threads) {
  if (settings.grains < 1 || settings.baseGrains < 1)
    throw ConfigError("the bench bed needs at least one grain (grains " + std::to_string(settings.grains) +
                      ", base grains " + std::to_string(settings.baseGrains) + ")");
  const BedCache cache;
  Bed base = loadOrDepositBed(benchBaseBed(settings), cache, threads);
  const int copies =
      std::max(1, static_cast<int>(std::lround(static_cast<double>(settings.grains) / settings.baseGrains)));
  Bed bed = copies == 1 ? std::move(base) : replicateBed(base, copies, threads);
  base = Bed{World(WorldSettings{}), {}, 0.0};  // the copies are made: free the original
  bed.world.setFriction(0.5);
  if (settings.plate) addPlate(bed);
  return bed;
}

}  // namespace polydem
