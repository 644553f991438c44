// The cell list must find exactly the pairs the brute-force finder finds.
#include "broadphase/candidate_pairs.hpp"
#include "geometry/random.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <vector>

namespace polydem {
namespace {

struct Circles {
  std::vector<double> x, y, r;
  CircleSet view() const { return {x.data(), y.data(), r.data(), static_cast<std::uint32_t>(x.size())}; }
};

Circles randomCircles(std::uint64_t seed, int count, double boxSize, double rMin, double rMax) {
  SplitMix64 rng(seed);
  Circles c;
  for (int i = 0; i < count; ++i) {
    c.x.push_back(rng.uniform(0.0, boxSize));
    c.y.push_back(rng.uniform(0.0, boxSize));
    c.r.push_back(rng.uniform(rMin, rMax));
  }
  return c;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> sorted(const std::vector<CandidatePair>& pairs) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> result;
  for (const CandidatePair& p : pairs) {
    EXPECT_LT(p.first, p.second);
    result.emplace_back(p.first, p.second);
  }
  std::sort(result.begin(), result.end());
  return result;
}

TEST(CandidatePairs, CellListMatchesBruteForceOnRandomPackings) {
  CellList cells;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    // Dense (packing fraction ~0.8 in circles) to sparse, grain sizes as in the paper.
    const double box = 0.05 + 0.02 * static_cast<double>(seed);
    const Circles c = randomCircles(seed, 400, box, 0.0025, 0.0075);
    for (double margin : {0.0, 5e-4, 2e-3}) {
      std::vector<CandidatePair> fromCells, fromBruteForce;
      cells.findPairs(c.view(), margin, fromCells);
      findPairsBruteForce(c.view(), margin, fromBruteForce);
      const auto a = sorted(fromCells);
      const auto b = sorted(fromBruteForce);
      ASSERT_EQ(a, b) << "seed " << seed << " margin " << margin;
      ASSERT_TRUE(std::adjacent_find(a.begin(), a.end()) == a.end()) << "duplicate pair";
    }
  }
}

TEST(CandidatePairs, RowsVisitedInSharesFindEachPairOnce) {
  // What threads share at a list rebuild: the rows of one sort, in any cut.
  const Circles c = randomCircles(7, 600, 0.2, 0.0025, 0.0075);
  CellList cells;
  std::vector<CandidatePair> whole;
  cells.findPairs(c.view(), 5e-4, whole);
  cells.sort(c.view(), 5e-4);
  ASSERT_GT(cells.rows(), 3U);
  for (std::uint32_t shares : {2U, 3U, cells.rows()}) {
    std::vector<CandidatePair> pieces;
    for (std::uint32_t k = 0; k < shares; ++k) {
      const std::uint32_t begin = k * cells.rows() / shares;
      const std::uint32_t end = (k + 1) * cells.rows() / shares;
      cells.forEachPairInRows(begin, end, [&](std::uint32_t i, std::uint32_t j) {
        pieces.push_back({i, j});
      });
    }
    EXPECT_EQ(sorted(pieces), sorted(whole)) << shares << " shares";
  }
}

TEST(CandidatePairs, FarOutlierDoesNotBreakTheGrid) {
  // One grain thrown far away must neither lose pairs nor allocate a huge grid.
  Circles c = randomCircles(3, 300, 0.2, 0.0025, 0.0075);
  c.x.push_back(1e4);
  c.y.push_back(-1e4);
  c.r.push_back(0.005);
  CellList cells;
  std::vector<CandidatePair> fromCells, fromBruteForce;
  cells.findPairs(c.view(), 1e-3, fromCells);
  findPairsBruteForce(c.view(), 1e-3, fromBruteForce);
  EXPECT_EQ(sorted(fromCells), sorted(fromBruteForce));
}

TEST(CandidatePairs, NonFiniteCentresPairWithNothingAndKeepTheOthersPairs) {
  // A blown-up grain (NaN or infinite centre, huge finite ones) between two checks of
  // the run must neither break the grid (a NaN size) nor lose the other grains' pairs.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{
           {nan, 0.1}, {0.1, nan}, {inf, 0.1}, {-inf, -inf}, {1.7e308, -1.7e308}, {nan, inf}}) {
    Circles c = randomCircles(5, 200, 0.2, 0.0025, 0.0075);
    const Circles finite = c;
    c.x.push_back(x);
    c.y.push_back(y);
    c.r.push_back(0.005);
    c.x.push_back(-1.7e308);  // with the one above: an extent that overflows
    c.y.push_back(1.7e308);
    c.r.push_back(0.005);
    CellList cells;
    std::vector<CandidatePair> fromCells, fromFinite;
    cells.findPairs(c.view(), 1e-3, fromCells);
    findPairsBruteForce(finite.view(), 1e-3, fromFinite);
    EXPECT_EQ(sorted(fromCells), sorted(fromFinite)) << "extra centre (" << x << ", " << y << ")";
  }
}

TEST(CandidatePairs, TouchingBoundaryIsExclusive) {
  // Circles exactly R_i + R_j + margin apart are not candidates (strict inequality).
  Circles c;
  c.x = {0.0, 0.25};
  c.y = {0.0, 0.0};
  c.r = {0.125, 0.125};
  std::vector<CandidatePair> pairs;
  findPairsBruteForce(c.view(), 0.0, pairs);
  EXPECT_TRUE(pairs.empty());
  CellList cells;
  cells.findPairs(c.view(), 0.0, pairs);
  EXPECT_TRUE(pairs.empty());
  cells.findPairs(c.view(), 1e-9, pairs);
  EXPECT_EQ(pairs.size(), 1U);
}

}  // namespace
}  // namespace polydem
