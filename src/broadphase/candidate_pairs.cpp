#include "broadphase/candidate_pairs.hpp"

namespace polydem {

void CellList::findPairs(const CircleSet& circles, double margin, std::vector<CandidatePair>& pairs) {
  pairs.clear();
  forEachPair(circles, margin, [&pairs](std::uint32_t i, std::uint32_t j) { pairs.push_back({i, j}); });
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
