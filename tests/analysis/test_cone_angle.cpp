// The cone angle alpha on hand-built piles whose answer is known by construction.
//
// A pile is R rows of squares of side s = 2^-7 m (dyadic, so every corner and every
// corner-height / binHeight is exact and no corner falls on the wrong side of a bin
// boundary by rounding), stacked in columns on a plate with top y = 0 and centre x = 0:
// row j holds the squares centred at x = i s, i = -mLeft_j .. mRight_j (one square
// straddles the centre line, so no corner lies on it), and spans y in [j s, (j+1) s].
// The contacts are listed by hand: horizontal and vertical neighbours, and row 0 with
// the plate. With binHeight = s the lowest bin holds exactly the bottom corners of row 0
// (y = 0) and the highest bin exactly the top corners of row R-1 (y = R s).
//
// Exact answer. On the right side a row with m squares right of the central one has its
// bottom (or top) corners at x = s/2 (central square) and (i -+ 1/2) s, i = 1..m, so
//     M(m) = s (0.5 + m (m + 1)) / (2 m + 1) = w/2 + s / (4 (2 m + 1)),  w = (m + 1/2) s
// (w the outer edge); mirrored on the left. The paper's alpha of a side is therefore
// atan((M(m_0) - M(m_top)) / (R s)) exactly, + inward (tested to 1e-9 deg).
//
// Nominal slope. The sides are built to lean at a nominal angle beta: the top row's
// outer edge is dm = round(R tan beta) squares inside (or outside) the bottom row's.
// The surface estimate 2 M - c then has tan = (dm + d) / R with d = (1/(2(2 m_top + 1))
// - 1/(2(2 m_0 + 1))), so |tan(edge) - tan(beta)| <= (1/2 + 1/(2(2 m_min + 1))) / R:
// half a square of stair rounding plus the centre-square term, over R rows. That bound
// (in radians, since |d atan| <= |d tan|) is the tolerance of the nominal-angle checks:
// the binning cannot resolve a slope better than one grain over the pile's height.
// The paper's alpha itself is about atan(tan(beta) / 2) (the mean of a filled side is
// half way to its surface, see cone_angle.hpp), checked with half that tolerance.
#include "analysis/cone_angle.hpp"
#include "world/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

namespace polydem {
namespace {

constexpr double kSide = 1.0 / 128.0;  // m
constexpr double kPlateVelocity = 0.01;
constexpr double kDeg = 180.0 / std::numbers::pi;

struct Pile {
  std::vector<ConeGrain> grains;
  std::vector<ConeContact> contacts;
  ConePlate plate;
  std::map<std::pair<long, long>, std::uint32_t> tagAt;  ///< (column i, row j) -> tag
  std::uint32_t nextTag = 1;

  std::uint32_t addSquare(double cx, double cy, double vy) {
    const double h = 0.5 * kSide;
    ConeGrain g;
    g.tag = nextTag++;
    g.shape = rectangle({cx - h, cy - h}, {cx + h, cy + h});
    g.centroid = {cx, cy};
    g.velocity = {0.0, vy};
    grains.push_back(g);
    return g.tag;
  }
};

struct PileShape {
  int rows = 26;
  int leftBottom = 25;  ///< m_0 on the left
  int leftInset = 15;   ///< dm: top row's edge this many squares inward (negative: outward)
  int rightBottom = 25;
  int rightInset = 15;
};

int widthOfRow(int bottom, int inset, int rows, int j) {
  if (rows < 2) return bottom;
  return bottom - static_cast<int>(std::lround(static_cast<double>(j) * inset / (rows - 1)));
}

Pile buildPile(const PileShape& p) {
  Pile pile;
  pile.plate = {0, 0.0, 0.0, (std::max(p.leftBottom, p.rightBottom) + 0.5) * kSide, kPlateVelocity};
  for (int j = 0; j < p.rows; ++j) {
    const int left = widthOfRow(p.leftBottom, p.leftInset, p.rows, j);
    const int right = widthOfRow(p.rightBottom, p.rightInset, p.rows, j);
    for (int i = -left; i <= right; ++i)
      pile.tagAt[{i, j}] = pile.addSquare(i * kSide, (j + 0.5) * kSide, kPlateVelocity);
  }
  for (const auto& [key, tag] : pile.tagAt) {
    const auto [i, j] = key;
    if (j == 0) pile.contacts.push_back({0, tag});
    if (const auto it = pile.tagAt.find({i + 1, j}); it != pile.tagAt.end())
      pile.contacts.push_back({tag, it->second});
    if (const auto it = pile.tagAt.find({i, j + 1}); it != pile.tagAt.end())
      pile.contacts.push_back({tag, it->second});
  }
  return pile;
}

double meanOfSide(int m) { return kSide * (0.5 + m * (m + 1.0)) / (2.0 * m + 1.0); }

/// The exact paper alpha of one side (degrees).
double exactSide(int bottom, int inset, int rows) {
  const int top = widthOfRow(bottom, inset, rows, rows - 1);
  return kDeg * std::atan2(meanOfSide(bottom) - meanOfSide(top), rows * kSide);
}

/// Tolerance of the nominal-angle check (degrees), see the header comment.
double nominalTolerance(const PileShape& p) {
  const int mMin =
      std::min({p.leftBottom, p.rightBottom, widthOfRow(p.leftBottom, p.leftInset, p.rows, p.rows - 1),
                widthOfRow(p.rightBottom, p.rightInset, p.rows, p.rows - 1)});
  return kDeg * (0.5 + 0.5 / (2.0 * mMin + 1.0)) / p.rows;
}

ConeAngleSettings binsOfOneSquare() {
  ConeAngleSettings s;
  s.binHeight = kSide;
  return s;
}

ConeAngleResult run(const Pile& pile, const ConeAngleSettings& settings = binsOfOneSquare()) {
  return computeConeAngle(pile.grains, pile.contacts, pile.plate, settings);
}

void expectSameResult(const ConeAngleResult& a, const ConeAngleResult& b) {
  EXPECT_EQ(a.valid, b.valid);
  EXPECT_EQ(a.alphaDeg, b.alphaDeg);
  EXPECT_EQ(a.surfaceAlphaDeg, b.surfaceAlphaDeg);
  EXPECT_EQ(a.edgeAlphaDeg, b.edgeAlphaDeg);
  EXPECT_EQ(a.grainsKept, b.grainsKept);
  EXPECT_EQ(a.keptTags, b.keptTags);
  ASSERT_EQ(a.left.size(), b.left.size());
  ASSERT_EQ(a.right.size(), b.right.size());
  for (std::size_t k = 0; k < a.left.size(); ++k) EXPECT_EQ(a.left[k].meanX, b.left[k].meanX);
  for (std::size_t k = 0; k < a.right.size(); ++k) EXPECT_EQ(a.right[k].meanX, b.right[k].meanX);
}

void checkPile(const PileShape& shape, double nominalLeftDeg, double nominalRightDeg) {
  const Pile pile = buildPile(shape);
  const ConeAngleResult r = run(pile);
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.grainsKept, pile.grains.size());
  EXPECT_EQ(r.grainsCoMoving, pile.grains.size());
  // One bin per corner level: rows + 1 levels on each side, from y = 0 to y = R s.
  ASSERT_EQ(r.left.size(), static_cast<std::size_t>(shape.rows + 1));
  ASSERT_EQ(r.right.size(), static_cast<std::size_t>(shape.rows + 1));
  EXPECT_EQ(r.left.front().meanY, 0.0);
  EXPECT_EQ(r.right.back().meanY, shape.rows * kSide);
  EXPECT_NEAR(r.right.front().meanX, meanOfSide(shape.rightBottom), 1e-15);
  EXPECT_NEAR(r.left.front().meanX, -meanOfSide(shape.leftBottom), 1e-15);

  // The paper's alpha, exactly.
  const double left = exactSide(shape.leftBottom, shape.leftInset, shape.rows);
  const double right = exactSide(shape.rightBottom, shape.rightInset, shape.rows);
  EXPECT_NEAR(r.alphaLeftDeg, left, 1e-9);
  EXPECT_NEAR(r.alphaRightDeg, right, 1e-9);
  EXPECT_NEAR(r.alphaDeg, 0.5 * (left + right), 1e-9);
  // The surface estimate recovers the nominal slope; the paper's alpha is atan(tan/2).
  const double tol = nominalTolerance(shape);
  EXPECT_NEAR(r.surfaceAlphaLeftDeg, nominalLeftDeg, tol);
  EXPECT_NEAR(r.surfaceAlphaRightDeg, nominalRightDeg, tol);
  EXPECT_NEAR(r.surfaceAlphaDeg, 0.5 * (nominalLeftDeg + nominalRightDeg), tol);
  const auto half = [](double deg) { return kDeg * std::atan(0.5 * std::tan(deg / kDeg)); };
  EXPECT_NEAR(r.alphaLeftDeg, half(nominalLeftDeg), 0.5 * tol);
  EXPECT_NEAR(r.alphaRightDeg, half(nominalRightDeg), 0.5 * tol);

  // The edge variant, exactly: the lowest bin's outermost corner is row 0's outer
  // bottom corner, x = -+(m_0 + 1/2) s at y = 0, the highest bin's the top row's,
  // x = -+(m_top + 1/2) s at y = R s, so tan = (m_0 - m_top) / R = inset / R: the
  // stair's own slope, with no factor of two and no centre-square term.
  ASSERT_EQ(r.leftEdge.size(), r.left.size());
  ASSERT_EQ(r.rightEdge.size(), r.right.size());
  EXPECT_EQ(r.rightEdge.front().x, (shape.rightBottom + 0.5) * kSide);
  EXPECT_EQ(r.rightEdge.front().y, 0.0);
  EXPECT_EQ(r.leftEdge.back().x, -(shape.leftBottom - shape.leftInset + 0.5) * kSide);
  EXPECT_EQ(r.leftEdge.back().y, shape.rows * kSide);
  const double edgeLeft = kDeg * std::atan2(shape.leftInset, shape.rows);
  const double edgeRight = kDeg * std::atan2(shape.rightInset, shape.rows);
  EXPECT_NEAR(r.edgeAlphaLeftDeg, edgeLeft, 1e-9);
  EXPECT_NEAR(r.edgeAlphaRightDeg, edgeRight, 1e-9);
  EXPECT_NEAR(r.edgeAlphaDeg, 0.5 * (edgeLeft + edgeRight), 1e-9);
  EXPECT_NEAR(r.edgeAlphaLeftDeg, nominalLeftDeg, tol);
}

TEST(ConeAngle, InwardTrapezoid30Degrees) {
  // dm = round(26 tan 30) = 15; the stair's tan is 15/26 (29.98 deg). tol = 1.15 deg.
  checkPile({26, 25, 15, 25, 15}, 30.0, 30.0);
  const ConeAngleResult r = run(buildPile({26, 25, 15, 25, 15}));
  EXPECT_GT(r.alphaDeg, 15.0);  // ~16.1 = atan(tan(30)/2)
}

TEST(ConeAngle, OutwardWedgeIsNegative) {
  checkPile({26, 10, -15, 10, -15}, -30.0, -30.0);
  const ConeAngleResult r = run(buildPile({26, 10, -15, 10, -15}));
  EXPECT_LT(r.alphaLeftDeg, 0.0);
  EXPECT_LT(r.alphaRightDeg, 0.0);
}

TEST(ConeAngle, VerticalSidesGiveZero) {
  const ConeAngleResult r = run(buildPile({20, 12, 0, 12, 0}));
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.alphaDeg, 0.0, 1e-12);
  EXPECT_NEAR(r.alphaLeftDeg, 0.0, 1e-12);
  EXPECT_NEAR(r.alphaRightDeg, 0.0, 1e-12);
  EXPECT_NEAR(r.surfaceAlphaDeg, 0.0, 1e-12);
  EXPECT_NEAR(r.edgeAlphaDeg, 0.0, 1e-12);
}

TEST(ConeAngle, EdgeVariantFollowsTheOutermostCornersOnly) {
  // Vertical sides, then one extra co-moving square on top of the right side's outer
  // column, one square further out: the highest bin's mean moves a little (one square
  // among the top row's corners), its outermost corner a whole square.
  const PileShape shape{20, 12, 0, 12, 0};
  Pile pile = buildPile(shape);
  const ConeAngleResult before = run(pile);
  const std::uint32_t top = pile.tagAt.at({12, shape.rows - 1});
  const std::uint32_t extra = pile.addSquare(13 * kSide, (shape.rows - 0.5) * kSide, kPlateVelocity);
  pile.contacts.push_back({top, extra});
  const ConeAngleResult after = run(pile);
  ASSERT_TRUE(after.valid);
  // The line from (12.5 s, 0) to (13.5 s, R s): outward by one square over R rows.
  EXPECT_NEAR(after.edgeAlphaRightDeg, -kDeg * std::atan2(1.0, shape.rows), 1e-9);
  EXPECT_NEAR(after.edgeAlphaLeftDeg, 0.0, 1e-12);
  EXPECT_EQ(after.edgeAlphaLeftDeg, before.edgeAlphaLeftDeg);
  EXPECT_LT(after.alphaRightDeg, 0.0);
  EXPECT_GT(after.alphaRightDeg, after.edgeAlphaRightDeg);  // the mean moves less than the edge
}

TEST(ConeAngle, StableAngleIsTheMeanAndSampleStdPastTheThreshold) {
  // Records every 0.01 m; before 0.05 m the angle is far off (phases 1-2), from it on it
  // is 20, 22, NaN (not measurable), 24, 18 deg: mean 21, sample variance
  // (1 + 1 + 9 + 9) / 3 = 20/3.
  const std::vector<double> dh{0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09};
  const double nan = ConeAngleResult::kNaN;
  const std::vector<double> alpha{-40.0, -30.0, -20.0, 0.0, 10.0, 20.0, 22.0, nan, 24.0, 18.0};
  const StableAngle s = stableAngle(dh, alpha, 0.05);
  EXPECT_EQ(s.count, 4u);
  EXPECT_NEAR(s.meanDeg, 21.0, 1e-12);
  EXPECT_NEAR(s.stdDeg, std::sqrt(20.0 / 3.0), 1e-12);

  // A constant angle has no spread.
  const StableAngle constant = stableAngle(dh, std::vector<double>(dh.size(), 30.0), 0.05);
  EXPECT_EQ(constant.meanDeg, 30.0);
  EXPECT_EQ(constant.stdDeg, 0.0);
  // One finite angle: a mean, no standard deviation; none: neither.
  const StableAngle one = stableAngle(dh, alpha, 0.085);
  EXPECT_EQ(one.count, 1u);
  EXPECT_EQ(one.meanDeg, 18.0);
  EXPECT_TRUE(std::isnan(one.stdDeg));
  const StableAngle none = stableAngle(dh, alpha, 0.5);
  EXPECT_EQ(none.count, 0u);
  EXPECT_TRUE(std::isnan(none.meanDeg));
  EXPECT_TRUE(std::isnan(none.stdDeg));
  EXPECT_THROW(stableAngle(dh, {1.0}, 0.05), std::invalid_argument);
}

// A stationary AR(1) series x_t = phi x_(t-1) + e_t (e normal, sd 1) has variance
// 1 / (1 - phi^2) and, for n >> the correlation time, a mean with standard error
// sqrt(var / n) sqrt((1 + phi) / (1 - phi)). The batch-means error must find that, not
// the std / sqrt(n) of independent records; on white noise the two agree.
TEST(ConeAngle, StableAngleStandardErrorAllowsForCorrelatedRecords) {
  auto series = [](double phi, std::size_t n, std::uint64_t seed) {
    std::uint64_t state = seed;
    auto uniform = [&state]() {  // splitmix64: the same numbers on every platform
      state += 0x9e3779b97f4a7c15ULL;
      std::uint64_t z = state;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      return (static_cast<double>((z ^ (z >> 31)) >> 11) + 0.5) * 0x1.0p-53;
    };
    std::vector<double> x(n);
    double previous = 0.0;
    for (std::size_t t = 0; t < n; ++t) {
      const double e = std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * std::numbers::pi * uniform());
      previous = phi * previous + e;
      x[t] = 20.0 + previous;
    }
    return x;
  };
  const std::size_t n = 200000;
  const std::vector<double> dh(n, 1.0);
  for (const double phi : {0.0, 0.9}) {
    // The error of a single batch-means estimate scatters by ~24 % (9 degrees of
    // freedom): its mean over several independent series is compared.
    double semSum = 0.0;
    const int seriesCount = 8;
    for (int k = 0; k < seriesCount; ++k) {
      const StableAngle s = stableAngle(dh, series(phi, n, 1234 + static_cast<std::uint64_t>(k)), 0.5);
      ASSERT_EQ(s.count, n);
      EXPECT_EQ(s.batches, kStableAngleBatches);
      semSum += s.semDeg;
      // The spread of single records is the process's own sd, whatever the correlation.
      EXPECT_NEAR(s.stdDeg, std::sqrt(1.0 / (1.0 - phi * phi)), 0.05 * std::sqrt(1.0 / (1.0 - phi * phi)));
    }
    const double expected =
        std::sqrt(1.0 / (1.0 - phi * phi) / static_cast<double>(n)) * std::sqrt((1.0 + phi) / (1.0 - phi));
    EXPECT_NEAR(semSum / seriesCount, expected, 0.15 * expected) << "phi = " << phi;
  }
  // Too few records for batches of two: no standard error.
  const StableAngle few = stableAngle(std::vector<double>(19, 1.0), std::vector<double>(19, 3.0), 0.5);
  EXPECT_EQ(few.count, 19u);
  EXPECT_TRUE(std::isnan(few.semDeg));
  EXPECT_EQ(few.batches, 0u);
  const StableAngle enough = stableAngle(std::vector<double>(20, 1.0), std::vector<double>(20, 3.0), 0.5);
  EXPECT_EQ(enough.semDeg, 0.0);
}

// The main text's reading: from each upper plate corner to the highest bin's mean. On
// the pile the plate's corners are at -+ halfWidth, top 0; the highest bin holds the top
// row's top corners, at height rows * side, whose mean |x| is meanOfSide(top row).
TEST(ConeAngle, PlateCornerReadingRunsFromThePlatesCornersToTheHighestMean) {
  for (const PileShape& shape :
       {PileShape{26, 25, 15, 25, 15}, PileShape{20, 25, 0, 25, 0}, PileShape{24, 20, -12, 25, 5}}) {
    const Pile pile = buildPile(shape);
    const ConeAngleResult r = run(pile);
    ASSERT_TRUE(r.valid);
    const double height = shape.rows * kSide;
    auto expected = [&](int bottom, int inset) {
      const int top = widthOfRow(bottom, inset, shape.rows, shape.rows - 1);
      return kDeg * std::atan2(pile.plate.halfWidth - meanOfSide(top), height);
    };
    EXPECT_NEAR(r.plateAlphaLeftDeg, expected(shape.leftBottom, shape.leftInset), 1e-9);
    EXPECT_NEAR(r.plateAlphaRightDeg, expected(shape.rightBottom, shape.rightInset), 1e-9);
    EXPECT_NEAR(r.plateAlphaDeg, 0.5 * (r.plateAlphaLeftDeg + r.plateAlphaRightDeg), 1e-12);
  }
  // Vertical sides on the plate: the reading leans inward by about atan((w/4) / H), where
  // the appendix's alpha is 0.
  const ConeAngleResult column = run(buildPile({20, 25, 0, 25, 0}));
  EXPECT_NEAR(column.alphaDeg, 0.0, 1e-9);
  EXPECT_GT(column.plateAlphaDeg, 0.0);
  // A strongly outward side reads negative: its top mean lies outside the plate's corner.
  const ConeAngleResult outward = run(buildPile({24, 20, -30, 20, -30}));
  EXPECT_LT(outward.plateAlphaLeftDeg, 0.0);
  EXPECT_LT(outward.plateAlphaRightDeg, 0.0);
}

TEST(ConeAngle, AsymmetricSidesAverage) {
  // R = 25: 25 tan 20 = 9.10 -> 9, 25 tan 40 = 20.98 -> 21 (19.8 and 40.0 deg). tol = 1.27 deg.
  checkPile({25, 25, 9, 25, 21}, 20.0, 40.0);
}

TEST(ConeAngle, SlowerGrainsAreRemoved) {
  const PileShape shape{26, 25, 15, 25, 15};
  const Pile base = buildPile(shape);
  const ConeAngleResult expected = run(base);

  // A flank on the right: one extra square outside the edge of every row, moving
  // slower than the plate, and beyond it a fast square reached only through the slow one.
  Pile pile = base;
  for (int j = 0; j < shape.rows; ++j) {
    const int edge = widthOfRow(shape.rightBottom, shape.rightInset, shape.rows, j);
    const std::uint32_t slow = pile.addSquare((edge + 1) * kSide, (j + 0.5) * kSide, kPlateVelocity - 1e-3);
    const std::uint32_t fast = pile.addSquare((edge + 2) * kSide, (j + 0.5) * kSide, kPlateVelocity + 1e-3);
    pile.contacts.push_back({pile.tagAt.at({edge, j}), slow});
    pile.contacts.push_back({slow, fast});
    if (j == 0) pile.contacts.push_back({0, slow});
  }
  const ConeAngleResult r = run(pile);
  expectSameResult(r, expected);
  EXPECT_EQ(r.grainsAbovePlate, pile.grains.size());
  EXPECT_EQ(r.grainsCoMoving, base.grains.size() + static_cast<std::size_t>(shape.rows));

  // With a velocity tolerance above the deficit the flank belongs to the structure.
  ConeAngleSettings tolerant = binsOfOneSquare();
  tolerant.velocityTolerance = 2e-3;
  const ConeAngleResult t = run(pile, tolerant);
  EXPECT_EQ(t.grainsKept, pile.grains.size());
  EXPECT_GT(t.right.front().meanX, expected.right.front().meanX);  // the flank moves the mean out
}

TEST(ConeAngle, DisconnectedClusterIsIgnored) {
  const Pile base = buildPile({26, 25, 15, 25, 15});
  Pile pile = base;
  // A 4 x 4 block of fast squares high up on the right, touching each other only.
  std::map<std::pair<int, int>, std::uint32_t> block;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      block[{i, j}] = pile.addSquare((40 + i) * kSide, (30 + j + 0.5) * kSide, kPlateVelocity);
  for (const auto& [key, tag] : block) {
    if (const auto it = block.find({key.first + 1, key.second}); it != block.end())
      pile.contacts.push_back({tag, it->second});
    if (const auto it = block.find({key.first, key.second + 1}); it != block.end())
      pile.contacts.push_back({tag, it->second});
  }
  const ConeAngleResult r = run(pile);
  expectSameResult(r, run(base));
  EXPECT_EQ(r.grainsCoMoving, pile.grains.size());
}

TEST(ConeAngle, GrainsBelowThePlateTopAreIgnored) {
  const Pile base = buildPile({26, 25, 15, 25, 15});
  Pile pile = base;
  // Fast squares beside the plate, centroids below its top, touching the plate and the
  // bottom row's outer squares; and one above a below-plate square reached only through it.
  const std::uint32_t belowLeft = pile.addSquare(-26 * kSide, -0.5 * kSide, kPlateVelocity + 1e-3);
  const std::uint32_t belowRight = pile.addSquare(26 * kSide, -0.5 * kSide, kPlateVelocity + 1e-3);
  const std::uint32_t belowFar = pile.addSquare(40 * kSide, -0.5 * kSide, kPlateVelocity + 1e-3);
  const std::uint32_t aboveFar = pile.addSquare(40 * kSide, 0.5 * kSide, kPlateVelocity + 1e-3);
  pile.contacts.push_back({0, belowLeft});
  pile.contacts.push_back({0, belowRight});
  pile.contacts.push_back({0, belowFar});
  pile.contacts.push_back({belowLeft, pile.tagAt.at({-25, 0})});
  pile.contacts.push_back({belowRight, pile.tagAt.at({25, 0})});
  pile.contacts.push_back({belowFar, aboveFar});
  const ConeAngleResult r = run(pile);
  expectSameResult(r, run(base));
  EXPECT_EQ(r.grainsAbovePlate, base.grains.size() + 1);
}

TEST(ConeAngle, CornersSlightlyBelowTheTopCountInTheLowestBin) {
  Pile pile = buildPile({10, 8, 0, 8, 0});
  // Lower the whole pile by a tenth of a square: centroids stay above the top.
  for (ConeGrain& g : pile.grains) {
    for (Vec2& v : g.shape.vertices) v.y -= 0.1 * kSide;
    g.centroid.y -= 0.1 * kSide;
  }
  const ConeAngleResult r = run(pile);
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.grainsKept, pile.grains.size());
  // Bin 0 now holds row 0's bottom corners (y = -0.1 s, clamped from bin -1) and the
  // corners at y = 0.9 s (row 0's top, row 1's bottom), in equal numbers per level.
  EXPECT_EQ(r.left.front().bin, 0);
  EXPECT_NEAR(r.left.front().meanY, (-0.1 + 0.9 + 0.9) / 3.0 * kSide, 1e-15);
  EXPECT_EQ(r.left.size(), 10u);  // levels -0.1 s .. 9.9 s fall into bins 0 .. 9
  EXPECT_NEAR(r.alphaDeg, 0.0, 1e-12);
}

TEST(ConeAngle, DegenerateInputsAreNotValid) {
  const ConePlate plate{0, 0.0, 0.0, 0.1, kPlateVelocity};
  const ConeAngleResult empty = computeConeAngle({}, {}, plate);
  EXPECT_FALSE(empty.valid);
  EXPECT_TRUE(std::isnan(empty.alphaDeg));
  EXPECT_TRUE(std::isnan(empty.alphaLeftDeg));
  EXPECT_TRUE(std::isnan(empty.surfaceAlphaDeg));
  EXPECT_TRUE(std::isnan(empty.edgeAlphaDeg));
  EXPECT_EQ(empty.grainsKept, 0u);
  EXPECT_TRUE(empty.left.empty());

  // A pile with no contact to the plate: nothing survives.
  Pile floating = buildPile({10, 8, 2, 8, 2});
  std::erase_if(floating.contacts, [](const ConeContact& c) { return c.tagA == 0 || c.tagB == 0; });
  const ConeAngleResult noPath = run(floating);
  EXPECT_FALSE(noPath.valid);
  EXPECT_EQ(noPath.grainsKept, 0u);
  EXPECT_EQ(noPath.grainsCoMoving, floating.grains.size());

  // Only the right side has a structure: the left has no line.
  Pile oneSided;
  oneSided.plate = plate;
  const std::uint32_t a = oneSided.addSquare(2 * kSide, 0.5 * kSide, kPlateVelocity);
  const std::uint32_t b = oneSided.addSquare(2 * kSide, 1.5 * kSide, kPlateVelocity);
  oneSided.contacts = {{0, a}, {a, b}};
  const ConeAngleResult side = run(oneSided);
  EXPECT_FALSE(side.valid);
  EXPECT_TRUE(std::isnan(side.alphaDeg));
  EXPECT_TRUE(std::isnan(side.alphaLeftDeg));
  EXPECT_NEAR(side.alphaRightDeg, 0.0, 1e-12);
  EXPECT_EQ(side.grainsKept, 2u);

  // A single bin per side (one row, bins taller than the row): no line either.
  ConeAngleSettings tall;
  tall.binHeight = 4 * kSide;
  const ConeAngleResult flat = run(buildPile({1, 5, 0, 5, 0}), tall);
  EXPECT_FALSE(flat.valid);
  EXPECT_EQ(flat.left.size(), 1u);
}

TEST(ConeAngle, RejectsBadArguments) {
  const Pile pile = buildPile({4, 3, 0, 3, 0});
  ConeAngleSettings bad;
  bad.binHeight = 0.0;
  EXPECT_THROW(run(pile, bad), std::invalid_argument);
  bad.binHeight = std::nan("");
  EXPECT_THROW(run(pile, bad), std::invalid_argument);
  bad = {};
  bad.velocityTolerance = -1.0;
  EXPECT_THROW(run(pile, bad), std::invalid_argument);
  Pile duplicate = pile;
  duplicate.grains.push_back(duplicate.grains.front());
  EXPECT_THROW(run(duplicate), std::invalid_argument);
  Pile plateTag = pile;
  plateTag.grains.front().tag = 0;
  EXPECT_THROW(run(plateTag), std::invalid_argument);
}

TEST(ConeAngle, DefaultBinIsOneGrainDiameter) { EXPECT_EQ(ConeAngleSettings{}.binHeight, 0.01); }

TEST(ConeAngle, WorldOverloadAgreesWithPlainData) {
  WorldSettings settings;
  settings.gravity = {0.0, 0.0};
  World world(settings);
  const std::uint32_t plate =
      world.addDrivenBody(rectangle({-0.05, -0.01}, {0.05, 0.0}), {0.0, kPlateVelocity});
  world.addWall(rectangle({-0.2, -0.2}, {0.2, -0.19}));
  // A pyramid of 5 + 3 + 1 squares (side 0.01 + 2e-7 m at pitch 0.01 m: they overlap
  // their neighbours by 2e-7 m and the plate by 1e-7 m, so every touching pair carries a
  // small force), all moving with the plate, plus one far away.
  const ConvexPolygon square = rectangle({0, 0}, {0.0100002, 0.0100002});
  for (int j = 0; j < 3; ++j)
    for (int i = -(2 - j); i <= 2 - j; ++i)
      world.addGrain(square, {0.01 * i, 0.005 + 0.01 * j}, 0.0, 2600.0, {0.0, kPlateVelocity});
  const std::uint32_t far = world.addGrain(square, {0.15, 0.05}, 0.0, 2600.0, {0.0, kPlateVelocity});
  world.step();

  // The plain inputs, built here from the World's accessors independently of the overload.
  std::vector<ConeGrain> grains;
  for (const std::uint32_t tag : world.tags()) {
    const BodyState b = world.body(tag);
    if (b.motion == Motion::Dynamic) grains.push_back({tag, world.worldShape(tag), b.position, b.velocity});
  }
  std::vector<ConeContact> contacts;
  for (const ContactRecord& c : world.contacts())
    if (c.normalForce > 0.0) contacts.push_back({c.tagA, c.tagB});
  double plateTop = -1.0;
  for (const Vec2 v : world.worldShape(plate).vertices) plateTop = std::max(plateTop, v.y);
  const ConePlate plain{plate, 0.0, plateTop, 0.05, world.body(plate).velocity.y};
  ASSERT_EQ(grains.size(), 10u);

  // One step of contact forces moves the grains' velocities a little off v_plate
  // either way; a tolerance keeps them all co-moving for this comparison.
  ConeAngleSettings s;
  s.velocityTolerance = 0.05;
  const ConeAngleResult fromWorld = computeConeAngle(world, plate, s);
  const ConeAngleResult fromPlain = computeConeAngle(grains, contacts, plain, s);
  const ConeInputs inputs = coneInputsFromWorld(world, plate);
  EXPECT_EQ(inputs.plate.topY, plateTop);
  EXPECT_NEAR(plateTop, 0.0, 1e-6);  // moved by v_plate dt
  EXPECT_NEAR(inputs.plate.centreX, 0.0, 1e-12);
  EXPECT_NEAR(inputs.plate.halfWidth, 0.05, 1e-12);
  EXPECT_EQ(inputs.plate.velocityY, kPlateVelocity);
  EXPECT_EQ(inputs.grains.size(), 10u);

  ASSERT_TRUE(fromWorld.valid);
  EXPECT_EQ(fromWorld.grainsKept, 9u);
  EXPECT_FALSE(std::binary_search(fromWorld.keptTags.begin(), fromWorld.keptTags.end(), far));
  EXPECT_GT(fromWorld.alphaDeg, 10.0);  // a pyramid leans inward
  EXPECT_NEAR(fromWorld.alphaDeg, fromPlain.alphaDeg, 1e-9);
  EXPECT_NEAR(fromWorld.surfaceAlphaDeg, fromPlain.surfaceAlphaDeg, 1e-9);
  EXPECT_NEAR(fromWorld.edgeAlphaDeg, fromPlain.edgeAlphaDeg, 1e-9);
  EXPECT_EQ(fromWorld.keptTags, fromPlain.keptTags);
  EXPECT_EQ(fromWorld.left.size(), fromPlain.left.size());
}

}  // namespace
}  // namespace polydem
