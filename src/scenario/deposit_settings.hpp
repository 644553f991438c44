// A deposit: random grains of the paper's kind laid in rows into [left, right] and
// settled under gravity by a kinetic-energy criterion. One struct for every place that
// describes one: the rows that packing's addGrainsInRows lays, a scene's [[deposit]] and
// its [[stage]] of kind "deposit" (io/scene_keys reads both into it), the pullout's two
// deposition stages (scenario/pullout), the test beds and their cache key (scenario/bed,
// io/bed_cache). Where one needs more (a protocol stage's place relative to a driven
// body, a test bed's box and world), it holds a DepositSettings as a member.
//
// The grains' density is not here: it is their material's (a scene's materials, a test
// bed's density), passed to addGrainsInRows beside the settings.
// Rejected: one struct per user (the rows, the bed, the scene's deposit, the stage), as
// it was: four copies of the same fields, filled field by field from one another.
#pragma once

#include "geometry/convex_polygon.hpp"

#include <cstdint>

namespace polydem {

/// What a deposit's settle criterion measures.
enum class SettleMeasure : std::uint8_t {
  EnergyPerGrain = 0,  ///< kinetic energy per dynamic body (J per metre of depth)
  EnergyRatio = 1,     ///< kinetic energy / (M g r_mean): M all dynamic mass, r_mean the deposit's
};

struct DepositSettings {
  int grains = 100;
  std::int64_t seed = 1;
  std::int64_t firstIndex = 0;  ///< grain i gets shape stream firstIndex + i
  GrainShapeSettings shape;
  double left = 0.0;            ///< m, the region the rows fill
  double right = 0.1;           ///< m
  double bottom = 0.0;          ///< m, lower edge of the first row
  double gap = 1e-4;            ///< m, clearance between neighbouring bounding circles
  double velocityJitter = 0.0;  ///< m/s, random initial speed up to this
  std::uint32_t material = 0;   ///< the grains' material (a scene's material index)
  SettleMeasure measure = SettleMeasure::EnergyPerGrain;
  double settleThreshold = 1e-6;  ///< settled below this value of the measure
  double maxSettleTime = 1.0;     ///< s (simulated)
  bool allowUnsettled = true;     ///< go on after max_settle_time; false: the run is held

  double width() const { return right - left; }
};

}  // namespace polydem
