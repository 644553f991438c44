#include "scenario/packing.hpp"

#include "scenario/settling.hpp"

#include "geometry/random.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace polydem {

BoxWalls addBox(World& world, double width, double height, double thickness) {
  BoxWalls walls;
  walls.left = world.addWall(rectangle({-thickness, -thickness}, {0.0, height}));
  walls.bottom = world.addWall(rectangle({0.0, -thickness}, {width, 0.0}));
  walls.right = world.addWall(rectangle({width, -thickness}, {width + thickness, height}));
  return walls;
}

namespace {

struct RowSlot {
  ConvexPolygon shape;
  Vec2 centre;
};

/// Walks the row layout, calling place(slot) for each grain; returns the top of the
/// highest row.
template <class Place>
double layRows(const DepositSettings& settings, Place place) {
  const double width = settings.width();
  const auto seed = static_cast<std::uint64_t>(settings.seed);
  double x = 0.0;
  double rowBottom = settings.bottom;
  double rowHeight = 0.0;
  for (int i = 0; i < settings.grains; ++i) {
    const std::uint64_t index =
        static_cast<std::uint64_t>(settings.firstIndex) + static_cast<std::uint64_t>(i);
    RowSlot slot{randomGrain(settings.shape, seed, index), {}};
    const double reach = 2.0 * boundingRadius(slot.shape, {}) + settings.gap;
    if (x + reach > width && x > 0.0) {
      rowBottom += rowHeight;
      x = 0.0;
      rowHeight = 0.0;
    }
    slot.centre = {settings.left + x + 0.5 * reach, rowBottom + 0.5 * reach};
    x += reach;
    rowHeight = std::max(rowHeight, reach);
    place(index, slot);
  }
  return rowBottom + rowHeight;
}

}  // namespace

double rowsTop(const DepositSettings& settings) {
  return layRows(settings, [](std::uint64_t, const RowSlot&) {});
}

std::vector<std::uint32_t> addGrainsInRows(World& world, const DepositSettings& settings, double density) {
  // Orientation and velocity draws come from a stream separate from the shapes'.
  constexpr std::uint64_t kPlacementStream = 0x5eed0fa11ULL;
  std::vector<std::uint32_t> tags;
  tags.reserve(static_cast<std::size_t>(settings.grains));
  // A dry run counts the corners, so that the world's arrays are allocated once.
  std::size_t corners = 0;
  layRows(settings, [&](std::uint64_t, const RowSlot& slot) { corners += slot.shape.vertices.size(); });
  world.reserve(world.bodyCount() + static_cast<std::size_t>(settings.grains), world.cornerCount() + corners);
  layRows(settings, [&](std::uint64_t index, const RowSlot& slot) {
    SplitMix64 rng =
        SplitMix64::forStream(static_cast<std::uint64_t>(settings.seed) ^ kPlacementStream, index);
    const double angle = 2.0 * std::numbers::pi * rng.uniform();
    const double speed = settings.velocityJitter * rng.uniform();
    const double direction = 2.0 * std::numbers::pi * rng.uniform();
    tags.push_back(world.addGrain(slot.shape, slot.centre, angle, density,
                                  {speed * std::cos(direction), speed * std::sin(direction)}));
  });
  return tags;
}

SettleResult settle(World& world, const SettleCriterion& criterion) {
  const SettleRule rule{criterion.kineticEnergyPerGrain, criterion.maxSteps, criterion.checkInterval, 0};
  SettleResult result;
  while (result.steps < criterion.maxSteps) {
    result.steps += advanceSettling(world, result.steps, criterion.maxSteps - result.steps, rule);
    if (!atSettleCheck(result.steps, rule)) continue;
    result.kineticEnergyPerGrain = kineticEnergyPerGrain(world);
    const SettleVerdict verdict = judgeSettling(result.steps, result.kineticEnergyPerGrain, rule);
    result.settled = verdict == SettleVerdict::Settled;
    if (verdict != SettleVerdict::Settling) break;
  }
  return result;
}

double meanGrainArea(const GrainShapeSettings& shape, std::uint64_t seed, int samples) {
  double sum = 0.0;
  for (int i = 0; i < samples; ++i)
    sum += massProperties(randomGrain(shape, seed, static_cast<std::uint64_t>(i))).area;
  return sum / samples;
}

}  // namespace polydem
