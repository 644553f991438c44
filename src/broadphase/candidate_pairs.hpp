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

#include <cstdint>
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

 private:
  std::vector<std::uint32_t> cellStart_;
  std::vector<std::uint32_t> cellOfCircle_;
  std::vector<std::uint32_t> cellCursor_;
  std::vector<std::uint32_t> sortedCircles_;
};

/// All pairs by the O(N^2) test; reference for tests only.
void findPairsBruteForce(const CircleSet& circles, double margin, std::vector<CandidatePair>& pairs);

}  // namespace polydem
