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
  /// The same search in two parts, so that threads can share it: `sort` bins the circles
  /// into the grid (serial, O(N)), then forEachPairInRows visits the pairs whose first
  /// circle lies in grid rows [rowBegin, rowEnd); the rows of one sort may be visited
  /// concurrently, each pair in exactly one row. `circles` must outlive the visits.
  void sort(const CircleSet& circles, double margin);
  std::uint32_t rows() const { return cellsY_; }
  template <class Visit>
  void forEachPairInRows(std::uint32_t rowBegin, std::uint32_t rowEnd, Visit&& visit) const;
  /// Gives the buffers' memory back (the next build allocates them again).
  void release();

 private:
  CircleSet circles_;
  double margin_ = 0.0;
  std::uint32_t cellsX_ = 0;
  std::uint32_t cellsY_ = 0;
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
  sort(circles, margin);
  forEachPairInRows(0, cellsY_, visit);
}

template <class Visit>
void CellList::forEachPairInRows(std::uint32_t rowBegin, std::uint32_t rowEnd, Visit&& visit) const {
  if (circles_.count < 2) return;
  const CircleSet& circles = circles_;
  const double margin = margin_;
  const std::uint32_t cellsX = cellsX_;
  const std::uint32_t cellsY = cellsY_;
  // Half stencil: the cell itself (pairs within it once) and four of its neighbours.
  constexpr int kStencil[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (std::uint32_t cy = rowBegin; cy < rowEnd; ++cy) {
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
