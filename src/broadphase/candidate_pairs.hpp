// Broad phase: which pairs of grains may touch.
//
// A pair is a candidate when the bounding circles (about the centres of mass, so they
// do not change when a grain turns) come closer than `margin`:
//     |c_i - c_j| < R_i + R_j + margin.
// The engine uses the cell list with margin = Verlet skin and keeps the list until some
// body has moved more than half the skin. The brute-force finder is its test twin.
//
// Output order is unspecified; the engine sorts the pairs by their tag key, which is
// what makes the result independent of the storage order and of the thread count.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace polydem {

struct CandidatePair {
  std::uint32_t first;  ///< storage index, first < second
  std::uint32_t second;
};

struct CircleSet {
  const double* x = nullptr;       ///< centre x (m)
  const double* y = nullptr;       ///< centre y (m)
  const double* radius = nullptr;  ///< bounding radius (m)
  std::uint32_t count = 0;
};

/// Uniform grid of square cells no smaller than the largest diameter plus the margin,
/// so that only the 3x3 neighbourhood of a cell has to be searched. Buffers are kept
/// between builds: no allocation once the grid has reached its size.
class CellList {
 public:
  void findPairs(const CircleSet& circles, double margin, std::vector<CandidatePair>& pairs);
  /// The same pairs, in the same order, handed to visit(first, second) as they are found
  /// instead of stored: the engine turns them into keys at once, so that no list of index
  /// pairs is held next to its list of keys while the candidate list is rebuilt.
  template <class Visit>
  void forEachPair(const CircleSet& circles, double margin, Visit&& visit);
  /// Gives the buffers' memory back (the next build allocates them again).
  void release();

 private:
  std::vector<std::uint32_t> cellStart_;
  std::vector<std::uint32_t> cellOfCircle_;
  std::vector<std::uint32_t> cellCursor_;
  std::vector<std::uint32_t> sortedCircles_;
};

namespace detail {

inline bool circlesClose(const CircleSet& c, std::uint32_t i, std::uint32_t j, double margin) {
  const double dx = c.x[j] - c.x[i];
  const double dy = c.y[j] - c.y[i];
  const double reach = c.radius[i] + c.radius[j] + margin;
  return dx * dx + dy * dy < reach * reach;
}

}  // namespace detail

template <class Visit>
void CellList::forEachPair(const CircleSet& circles, double margin, Visit&& visit) {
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
          if (detail::circlesClose(circles, i, j, margin)) visit(std::min(i, j), std::max(i, j));
        }
        for (const auto& offset : kStencil) {
          const auto nx = static_cast<std::int64_t>(cx) + offset[0];
          const auto ny = static_cast<std::int64_t>(cy) + offset[1];
          if (nx < 0 || ny < 0 || nx >= cellsX || ny >= cellsY) continue;
          const std::size_t other = static_cast<std::size_t>(ny) * cellsX + static_cast<std::size_t>(nx);
          for (std::uint32_t t = cellStart_[other]; t < cellStart_[other + 1]; ++t) {
            const std::uint32_t j = sortedCircles_[t];
            if (detail::circlesClose(circles, i, j, margin)) visit(std::min(i, j), std::max(i, j));
          }
        }
      }
    }
  }
}

/// All pairs by the O(N^2) test; reference for tests only.
void findPairsBruteForce(const CircleSet& circles, double margin, std::vector<CandidatePair>& pairs);

}  // namespace polydem
