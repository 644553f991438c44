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

/// The deposit's grains fill the box's width (left and right are set from it); they
/// settle by packing's settle() with `deposit.settleThreshold` as its kinetic energy per
/// grain (J), checked every settleCheckInterval steps up to settleMaxSteps: a test bed
/// counts its limit in steps, as its cache key always has (deposit.maxSettleTime,
/// measure and allowUnsettled are not read).
struct BedSettings {
  DepositSettings deposit = [] {
    DepositSettings d;
    d.grains = 2000;
    return d;
  }();
  double aspectRatio = 1.0;         ///< settled bed height / box width (estimated)
  double packingFraction = 0.82;    ///< expected settled packing fraction, sizes the box
  double density = 5000.0;          ///< kg/m^2
  WorldSettings world;              ///< contact law, dt, gravity, skin (threads ignored)
  double depositionFriction = 0.5;  ///< mu while settling
  long settleMaxSteps = 2'000'000;
  long settleCheckInterval = 2000;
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
