// Packings used by tests, benchmarks and (later) the deposition protocol: a box of
// fixed walls, grains placed on a grid without overlap, and settling under gravity
// until a kinetic-energy criterion holds.
#pragma once

#include "geometry/convex_polygon.hpp"
#include "scenario/deposit_settings.hpp"
#include "world/world.hpp"

#include <cstdint>
#include <vector>

namespace polydem {

struct BoxWalls {
  std::uint32_t left = 0;
  std::uint32_t bottom = 0;
  std::uint32_t right = 0;
};

/// Left, bottom and right walls around the open region [0, width] x [0, height]
/// (m), each `thickness` thick, as fixed bodies.
BoxWalls addBox(World& world, double width, double height, double thickness);

/// Places the grains of `deposit` in rows from its bottom up within [left, right], each in
/// its own strip of the row (bounding circles never overlap), at random orientations,
/// with the areal density `density` (kg/m^2: their material's). Rows are as tall as
/// their largest grain, so the loose packing is about half as dense as a settled one.
/// Returns the tags in creation order. The deposit's settle criterion is not read here.
std::vector<std::uint32_t> addGrainsInRows(World& world, const DepositSettings& deposit, double density);

/// The top of the highest row (m) that addGrainsInRows would lay, placing nothing:
/// used to check that the loose grains fit below the top of the walls.
double rowsTop(const DepositSettings& deposit);

struct SettleCriterion {
  double kineticEnergyPerGrain = 1e-7;  ///< J per unit depth, per dynamic body
  long maxSteps = 2'000'000;
  long checkInterval = 1000;
};

struct SettleResult {
  long steps = 0;
  double kineticEnergyPerGrain = 0.0;
  bool settled = false;
};

/// Advances until the mean kinetic energy per dynamic body falls below the criterion
/// (checked every checkInterval steps) or maxSteps have passed.
SettleResult settle(World& world, const SettleCriterion& criterion);

/// Mean grain area for the paper's shape distribution, estimated from `samples` draws (m^2).
double meanGrainArea(const GrainShapeSettings& shape, std::uint64_t seed, int samples = 2000);

}  // namespace polydem
