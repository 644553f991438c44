// The shape of the bed's free surfaces during the pull (docs/measurements.md, "Backfill
// and heap"): the backfill below the plate, which the paper says follows the angle of
// repose and steepens with mu, and the heap that forms on the bed's surface above the
// uplift zone. Both read the top of the grains in columns (world/surface_profile).
//
// Backfill slope, per side of the plate centre c: the profile of the grains whose centre
// lies below the plate's bottom, in columns about one mean grain diameter wide across
// [plate left edge, c] and [c, plate right edge]; a least-squares line through each
// column's top at its centre; the angle of that line from the horizontal, signed so that
// a surface descending from the plate edge towards the centre (grains that flowed in
// round the edge and slid towards the middle) is positive, on both sides alike. NaN on
// both sides while dh is under one mean grain diameter: no cavity has opened yet.
//
// Heap, over the whole box in columns about one mean grain diameter wide: the mean
// column top is the surface height; the heap height is the highest column top minus the
// surface height at the pull's start (the first record). The heap is the run of adjacent
// columns around the highest one whose tops stand more than one mean grain diameter above
// that starting surface (one diameter: the roughness of a flat bed of grains); each of
// its two flanks is the summit column and the heap's columns on one side of it, and the
// flank's slope is the angle from the horizontal of the least-squares line through their
// tops. The heap slope is the mean of the flanks that span two columns or more; NaN
// without a heap.
//
// Co-moving zone at the surface (summary.json comoving_surface_width_m, at the steps
// I-V): the grains by their centres in columns about one mean grain diameter wide across
// the box; a column's top layer is its grains whose centre lies within two mean grain
// diameters of the column's highest centre; a column moves with the plate when the mean
// v_y / v_plate of its top layer is at least 1/2 (half the plate's speed: the grains of a
// block lifted with the plate read about 1, those at rest beside it about 0). The width
// is the number of such columns times the column width.
#pragma once

#include "polydem/vec2.hpp"
#include "world/surface_profile.hpp"
#include "world/world.hpp"

#include <limits>
#include <vector>

namespace polydem {

/// The backfill's two sides (degrees from the horizontal, positive: descending from the
/// plate edge towards the centre).
struct BackfillSlopes {
  double leftDeg = std::numeric_limits<double>::quiet_NaN();
  double rightDeg = std::numeric_limits<double>::quiet_NaN();
};

/// Least-squares slope dy/dx of the points (x[i], y[i]); NaN for fewer than two points
/// or all at one x.
double lineSlope(const std::vector<double>& x, const std::vector<double>& y);

/// The backfill below the plate whose rectangle is [plateLo, plateHi], `dh` above its
/// start, in columns about `columnWidth` wide (one mean grain diameter).
BackfillSlopes backfillSlopes(const World& world, Vec2 plateLo, Vec2 plateHi, double dh, double columnWidth);

/// The surface of the bed across [left, right].
struct SurfaceHeap {
  double meanHeight = 0.0;                                     ///< m: the mean column top
  double maxHeight = 0.0;                                      ///< m: the highest column top
  double slopeDeg = std::numeric_limits<double>::quiet_NaN();  ///< the heap's slope; NaN without a heap
};

/// The heap of `profile` (columns across [left, right]) over a surface that stood at
/// `startHeight` when the pull started, with a heap standing more than `threshold` above it.
SurfaceHeap surfaceHeap(const SurfaceProfile& profile, double left, double right, double startHeight,
                        double threshold);

/// A grain as the co-moving width reads it: its centre and v_y / v_plate.
struct SurfaceGrain {
  double x = 0.0;
  double y = 0.0;
  double vyRelative = 0.0;
};

/// The width (m) of the co-moving zone at the surface of `grains` over [left, right], in
/// columns about `columnWidth` wide with a top layer `layerDepth` deep.
double comovingSurfaceWidth(const std::vector<SurfaceGrain>& grains, double left, double right,
                            double columnWidth, double layerDepth);

}  // namespace polydem
