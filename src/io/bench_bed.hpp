// The bed that `polydem bench` times, for each caller that builds it (the command line's
// bench, the Python module's bench_bed), so that both step the same bodies bit for bit.
//
// A base bed deposited with the paper's grains and contact law (io/bed_cache: deposited
// once, then loaded), repeated side by side to reach about the requested size, friction
// 0.5; with the plate, a rectangle 0.4 of the width wide at a quarter of the height,
// moving up at 0.01 m/s, in place of the grains whose bounding circles meet it. Why side
// by side and not stacked: apps/polydem/bench_command.cpp.
#pragma once

#include "scenario/bed.hpp"

#include <cstdint>

namespace polydem {

struct BenchBedSettings {
  int grains = 12000;      ///< about this many grains: a whole number of copies of the base bed
  int baseGrains = 2000;   ///< grains of the deposited bed that is replicated
  bool plate = true;       ///< false: the bed alone (the LAMMPS comparison)
  std::uint64_t seed = 1;  ///< of the base bed's grains
};

/// The base bed's settings of `settings` (its cache key).
BedSettings benchBaseBed(const BenchBedSettings& settings);
/// The bench bed: the base bed from the cache (deposited and stored when missing),
/// replicated, friction 0.5, the plate. ConfigError for fewer than one grain.
Bed benchBed(const BenchBedSettings& settings, int threads);

}  // namespace polydem
