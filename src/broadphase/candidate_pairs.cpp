#include "broadphase/candidate_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace polydem {
namespace {

inline bool circlesClose(const CircleSet& c, std::uint32_t i, std::uint32_t j, double margin) {
  const double dx = c.x[j] - c.x[i];
  const double dy = c.y[j] - c.y[i];
  const double reach = c.radius[i] + c.radius[j] + margin;
  return dx * dx + dy * dy < reach * reach;
}

}  // namespace

void CellList::findPairs(const CircleSet& circles, double margin, std::vector<CandidatePair>& pairs) {
  pairs.clear();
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
  const std::uint32_t cellsX = cellsAlong(extentX);
  const std::uint32_t cellsY = cellsAlong(extentY);
  const std::size_t cellCount = static_cast<std::size_t>(cellsX) * cellsY;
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
    const std::uint32_t cx = cellOf((circles.x[i] - xMin) * inverseSize, cellsX);
    const std::uint32_t cy = cellOf((circles.y[i] - yMin) * inverseSize, cellsY);
    cellOfCircle_[i] = cy * cellsX + cx;
    ++cellStart_[cellOfCircle_[i] + 1];
  }
  for (std::size_t c = 0; c < cellCount; ++c) cellStart_[c + 1] += cellStart_[c];
  cellCursor_.assign(cellStart_.begin(), cellStart_.end() - 1);
  for (std::uint32_t i = 0; i < n; ++i) sortedCircles_[cellCursor_[cellOfCircle_[i]]++] = i;

  // Half stencil: the cell itself (pairs within it once) and four of its neighbours.
  constexpr int kStencil[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (std::uint32_t cy = 0; cy < cellsY; ++cy) {
    for (std::uint32_t cx = 0; cx < cellsX; ++cx) {
      const std::size_t cell = static_cast<std::size_t>(cy) * cellsX + cx;
      const std::uint32_t begin = cellStart_[cell];
      const std::uint32_t end = cellStart_[cell + 1];
      for (std::uint32_t s = begin; s < end; ++s) {
        const std::uint32_t i = sortedCircles_[s];
        for (std::uint32_t t = s + 1; t < end; ++t) {
          const std::uint32_t j = sortedCircles_[t];
          if (circlesClose(circles, i, j, margin)) pairs.push_back({std::min(i, j), std::max(i, j)});
        }
        for (const auto& offset : kStencil) {
          const auto nx = static_cast<std::int64_t>(cx) + offset[0];
          const auto ny = static_cast<std::int64_t>(cy) + offset[1];
          if (nx < 0 || ny < 0 || nx >= cellsX || ny >= cellsY) continue;
          const std::size_t other = static_cast<std::size_t>(ny) * cellsX + static_cast<std::size_t>(nx);
          for (std::uint32_t t = cellStart_[other]; t < cellStart_[other + 1]; ++t) {
            const std::uint32_t j = sortedCircles_[t];
            if (circlesClose(circles, i, j, margin)) pairs.push_back({std::min(i, j), std::max(i, j)});
          }
        }
      }
    }
  }
}

void findPairsBruteForce(const CircleSet& circles, double margin, std::vector<CandidatePair>& pairs) {
  pairs.clear();
  for (std::uint32_t i = 0; i < circles.count; ++i)
    for (std::uint32_t j = i + 1; j < circles.count; ++j)
      if (circlesClose(circles, i, j, margin)) pairs.push_back({i, j});
}

}  // namespace polydem
