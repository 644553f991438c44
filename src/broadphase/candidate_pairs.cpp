#include "broadphase/candidate_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace polydem {

void CellList::findPairs(const CircleSet& circles, double margin, std::vector<CandidatePair>& pairs) {
  pairs.clear();
  forEachPair(circles, margin, [&pairs](std::uint32_t i, std::uint32_t j) { pairs.push_back({i, j}); });
}

void CellList::sort(const CircleSet& circles, double margin) {
  circles_ = circles;
  margin_ = margin;
  cellsX_ = cellsY_ = 0;
  const std::uint32_t n = circles.count;
  if (n < 2) return;
  // The grid spans the finite centres only. A grain that has blown up (a NaN or
  // infinite position, which the blow-up check reports after this chunk of steps)
  // must not make the grid's size NaN: it goes into an edge cell and, its distances
  // not being finite, pairs with nothing. For finite centres nothing changes.
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  double xMin = kInfinity, xMax = -kInfinity, yMin = kInfinity, yMax = -kInfinity;
  double rMax = 0.0;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (std::isfinite(circles.x[i])) xMin = std::min(xMin, circles.x[i]), xMax = std::max(xMax, circles.x[i]);
    if (std::isfinite(circles.y[i])) yMin = std::min(yMin, circles.y[i]), yMax = std::max(yMax, circles.y[i]);
    rMax = std::max(rMax, circles.radius[i]);
  }
  if (!(xMin <= xMax)) xMin = xMax = 0.0;
  if (!(yMin <= yMax)) yMin = yMax = 0.0;
  const double cellSize = 2.0 * rMax + margin;
  // Cap the grid at ~4 cells per circle: a few circles far away (a grain thrown out of
  // the bed) must not blow up the memory; larger cells stay correct, just slower.
  const double extentX = xMax - xMin;
  const double extentY = yMax - yMin;
  double size = cellSize;
  while (std::isfinite(size) && (extentX / size + 1.0) * (extentY / size + 1.0) > 4.0 * n + 16.0) size *= 2.0;
  // Cells along an axis; one when the extent overflowed (centres near +-1e308).
  auto cellsAlong = [size](double extent) -> std::uint32_t {
    const double cells = extent / size;
    return cells < 4.0e9 ? static_cast<std::uint32_t>(cells) + 1 : 1;
  };
  cellsX_ = cellsAlong(extentX);
  cellsY_ = cellsAlong(extentY);
  const std::size_t cellCount = static_cast<std::size_t>(cellsX_) * cellsY_;
  // Cell of an offset from the grid's corner, in cells: the last cell for offsets
  // beyond it, the first for negative ones and NaN (non-finite centres).
  auto cellOf = [](double offset, std::uint32_t cells) -> std::uint32_t {
    if (!(offset < static_cast<double>(cells - 1))) return std::isnan(offset) ? 0 : cells - 1;
    return offset > 0.0 ? static_cast<std::uint32_t>(offset) : 0;
  };

  // Counting sort of the circles by cell (row-major), stable in storage order.
  cellStart_.assign(cellCount + 1, 0);
  cellOfCircle_.resize(n);
  sortedCircles_.resize(n);
  const double inverseSize = 1.0 / size;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t cx = cellOf((circles.x[i] - xMin) * inverseSize, cellsX_);
    const std::uint32_t cy = cellOf((circles.y[i] - yMin) * inverseSize, cellsY_);
    cellOfCircle_[i] = cy * cellsX_ + cx;
    ++cellStart_[cellOfCircle_[i] + 1];
  }
  for (std::size_t c = 0; c < cellCount; ++c) cellStart_[c + 1] += cellStart_[c];
  cellCursor_.assign(cellStart_.begin(), cellStart_.end() - 1);
  for (std::uint32_t i = 0; i < n; ++i) sortedCircles_[cellCursor_[cellOfCircle_[i]]++] = i;
}

void CellList::release() {
  for (auto* buffer : {&cellStart_, &cellOfCircle_, &cellCursor_, &sortedCircles_})
    std::vector<std::uint32_t>().swap(*buffer);
}

void findPairsBruteForce(const CircleSet& circles, double margin, std::vector<CandidatePair>& pairs) {
  pairs.clear();
  for (std::uint32_t i = 0; i < circles.count; ++i)
    for (std::uint32_t j = i + 1; j < circles.count; ++j)
      if (detail::circlesClose(circles, i, j, margin)) pairs.push_back({i, j});
}

}  // namespace polydem
