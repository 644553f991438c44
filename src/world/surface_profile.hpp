// The top of a bed of grains in vertical columns: what levelling and the bed report
// measure (scenario), and the backfill below the plate and the heap on the surface
// (analysis/surface_shape).
#pragma once

#include "world/world.hpp"

#include <cstdint>
#include <limits>
#include <vector>

namespace polydem {

/// The column (of `columns` across [left, left + width]) that holds x; a grain outside
/// the region (or a non-finite x, which the blow-up check reports) counts in the nearest
/// edge column. Clamped as a double: converting an out-of-range double to int is undefined.
int surfaceColumn(double x, double left, double width, int columns);

/// The top of the grains in columns across [left, right] (the highest grain corner in
/// each, 0 for a column without a grain) and each grain's top, by tag.
struct SurfaceProfile {
  std::vector<double> columnTop;
  std::vector<double> topOfTag;
  /// The x of column `i`'s centre.
  double columnCentre(std::size_t i, double left, double right) const {
    return left + (static_cast<double>(i) + 0.5) * (right - left) / static_cast<double>(columnTop.size());
  }
};

/// `columnWidth` shrunk by a part in 1e12, so that a region a whole number of columns
/// wide gets that many columns (in doubles 0.12 / 0.01 is 11.999..., which would make one
/// column fewer and each one wider).
inline double wholeColumnWidth(double columnWidth) { return columnWidth * (1.0 - 1e-12); }

/// The profile over [left, right] in as many whole columns about `columnWidth` wide as fit
/// (at least one; the width is shared out evenly). Every grain counts, one outside
/// [left, right] in the nearest edge column (levelling a box: none may stand above the level),
/// except the dynamic bodies of `excluded` (driven bodies set free, which are no grains).
SurfaceProfile surfaceProfile(const World& world, double left, double right, double columnWidth,
                              const std::vector<std::uint32_t>& excluded = {});

/// The same of only the grains whose centre lies in [left, right) and below `ceiling`: the
/// surface under the plate, without the grains on top of it or beside it.
SurfaceProfile surfaceProfileBelow(const World& world, double left, double right, double columnWidth,
                                   double ceiling);

}  // namespace polydem
