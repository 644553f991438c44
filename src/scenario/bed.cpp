#include "scenario/bed.hpp"

#include <cmath>

namespace polydem {
namespace {

constexpr double kWallThickness = 0.05;  // m; thick enough that no grain tunnels through

}  // namespace

Bed depositBed(const BedSettings& settings, int threads) {
  WorldSettings worldSettings = settings.world;
  worldSettings.threads = threads;
  DepositSettings deposit = settings.deposit;
  const double grainArea = meanGrainArea(deposit.shape, static_cast<std::uint64_t>(deposit.seed));
  const double width =
      std::sqrt(deposit.grains * grainArea / (settings.packingFraction * settings.aspectRatio));
  // The loose rows stand about twice as tall as the settled bed; the walls reach above.
  const double wallHeight = 3.0 * settings.aspectRatio * width + 0.1;
  Bed bed{World(worldSettings), {}, width};
  bed.walls = addBox(bed.world, width, wallHeight, kWallThickness);
  deposit.left = 0.0;
  deposit.right = width;
  addGrainsInRows(bed.world, deposit, settings.density);
  const double friction = worldSettings.contact.tangential.friction;
  bed.world.setFriction(settings.depositionFriction);
  settle(bed.world, {deposit.settleThreshold, settings.settleMaxSteps, settings.settleCheckInterval});
  bed.world.setFriction(friction);
  return bed;
}

Bed replicateBed(const Bed& bed, int copies, int threads) {
  WorldSettings worldSettings = bed.world.settings();
  worldSettings.threads = threads;
  const double wallHeight = bed.world.body(bed.walls.left).position.y * 2.0 + kWallThickness;
  Bed result{World(worldSettings), {}, bed.width * copies};
  // Room for every copy at once; an upper bound, since each copy counts the base's few
  // walls too.
  const auto copiesCount = static_cast<std::size_t>(copies);
  constexpr std::size_t kWallRoom = 8;  // the box's walls, four corners each
  result.world.reserve(kWallRoom + copiesCount * bed.world.bodyCount(),
                       4 * kWallRoom + copiesCount * bed.world.cornerCount());
  result.walls = addBox(result.world, result.width, wallHeight, kWallThickness);
  for (int copy = 0; copy < copies; ++copy) {
    const Vec2 shift{copy * bed.width, 0.0};
    for (std::uint32_t tag : bed.world.grainTags()) {
      const BodyState b = bed.world.body(tag);
      result.world.addGrain(bed.world.localShape(tag), b.position + shift, b.angle, b.mass / b.area,
                            b.velocity, b.angularVelocity);
    }
  }
  return result;
}

}  // namespace polydem
