// Settled beds of grains in a box, for tests and benchmarks, and their on-disk cache.
//
// depositBed drops grains placed in rows into an open box (left, bottom and right
// walls) and lets them settle under gravity until a kinetic-energy criterion holds.
// replicateBed puts copies of a bed side by side in one wider box (as the LAMMPS
// reference benchmark does), which gives a large dense bed at the cost of a small one.
// io/bed_cache keeps deposited beds under a key of every setting that shapes them, so
// the same request deposits once.
#pragma once

#include "scenario/packing.hpp"
#include "world/world.hpp"

#include <cstdint>

namespace polydem {

struct BedSettings {
  int grains = 2000;
  std::uint64_t seed = 1;
  double aspectRatio = 1.0;       ///< settled bed height / box width (estimated)
  double packingFraction = 0.82;  ///< expected settled packing fraction, sizes the box
  GrainShapeSettings shape;
  double density = 5000.0;          ///< kg/m^2
  WorldSettings world;              ///< contact law, dt, gravity, skin (threads ignored)
  double depositionFriction = 0.5;  ///< mu while settling
  SettleCriterion settle{1e-6, 2'000'000, 2000};
};

struct Bed {
  World world;
  BoxWalls walls;
  double width = 0.0;  ///< inner width of the box (m)
};

Bed depositBed(const BedSettings& settings, int threads);

/// `copies` copies of `bed` side by side in one box `copies` times as wide; grain
/// states (positions, velocities) copied, contact history starts afresh.
Bed replicateBed(const Bed& bed, int copies, int threads);

}  // namespace polydem
