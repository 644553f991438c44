// The free surfaces on beds whose answers are known by construction: columns of grains
// whose tops follow straight lines of known slope below a plate (the backfill), a
// triangular heap of known height and slope on a flat bed, and a surface layer moving with
// the plate over a known width.
#include "analysis/surface_shape.hpp"

#include "geometry/convex_polygon.hpp"
#include "world/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

namespace polydem {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kColumn = 0.01;  // one mean grain diameter of these beds (m)

World emptyWorld() {
  WorldSettings settings;
  settings.gravity = {0.0, 0.0};
  return World(settings);
}

/// One tall grain per column across [left, right] (columns kColumn wide, each grain 80 %
/// of its column wide, standing on y = 0) whose top is top(x) at the column's centre.
void addColumns(World& world, double left, double right, const std::function<double(double)>& top) {
  const int columns = static_cast<int>(std::lround((right - left) / kColumn));
  for (int i = 0; i < columns; ++i) {
    const double x = left + (i + 0.5) * kColumn;
    const double y = top(x);
    const ConvexPolygon shape = rectangle({x - 0.4 * kColumn, 0.0}, {x + 0.4 * kColumn, y});
    world.addGrain(shape, {x, 0.5 * y}, 0.0, 1000.0);
  }
}

// The plate spans [0.2, 0.6] x [0.5, 0.52]; below it the backfill rises from the centre
// (0.4, 0.3) to both edges, at 30 degrees on the left and 20 on the right.
TEST(Backfill, SlopesOfAVShapedFillBelowThePlate) {
  World world = emptyWorld();
  const Vec2 lo{0.2, 0.5}, hi{0.6, 0.52};
  world.addDrivenBody(rectangle(lo, hi), {0.0, 0.02});
  addColumns(world, 0.2, 0.6, [](double x) {
    return 0.3 + (x < 0.4 ? (0.4 - x) * std::tan(30.0 * kDeg) : (x - 0.4) * std::tan(20.0 * kDeg));
  });
  // Grains on the plate are not backfill: they would read as a surface at 0.56 m.
  world.addGrain(rectangle({0.0, 0.0}, {0.008, 0.02}), {0.25, 0.53}, 0.0, 1000.0);
  world.addGrain(rectangle({0.0, 0.0}, {0.008, 0.02}), {0.55, 0.53}, 0.0, 1000.0);
  const BackfillSlopes slopes = backfillSlopes(world, lo, hi, 0.05, kColumn);
  EXPECT_NEAR(slopes.leftDeg, 30.0, 1e-9);
  EXPECT_NEAR(slopes.rightDeg, 20.0, 1e-9);
}

TEST(Backfill, AFillHighestInTheMiddleReadsNegative) {
  World world = emptyWorld();
  const Vec2 lo{0.2, 0.5}, hi{0.6, 0.52};
  world.addDrivenBody(rectangle(lo, hi), {0.0, 0.02});
  addColumns(world, 0.2, 0.6, [](double x) { return 0.45 - std::abs(x - 0.4) * std::tan(15.0 * kDeg); });
  const BackfillSlopes slopes = backfillSlopes(world, lo, hi, 0.05, kColumn);
  EXPECT_NEAR(slopes.leftDeg, -15.0, 1e-9);
  EXPECT_NEAR(slopes.rightDeg, -15.0, 1e-9);
}

TEST(Backfill, NoCavityBeforeTheFirstGrainDiameter) {
  World world = emptyWorld();
  const Vec2 lo{0.2, 0.5}, hi{0.6, 0.52};
  world.addDrivenBody(rectangle(lo, hi), {0.0, 0.02});
  addColumns(world, 0.2, 0.6, [](double) { return 0.49; });
  const BackfillSlopes early = backfillSlopes(world, lo, hi, 0.5 * kColumn, kColumn);
  EXPECT_TRUE(std::isnan(early.leftDeg));
  EXPECT_TRUE(std::isnan(early.rightDeg));
  const BackfillSlopes flat = backfillSlopes(world, lo, hi, kColumn, kColumn);
  EXPECT_NEAR(flat.leftDeg, 0.0, 1e-9);
  EXPECT_NEAR(flat.rightDeg, 0.0, 1e-9);
}

// A flat bed 0.3 m high across 1 m with a triangular heap of 25 degree flanks, 0.05 m
// high, its summit on the column centred at x = 0.505 m.
TEST(Heap, HeightAndSlopeOfATriangularHeap) {
  World world = emptyWorld();
  const double slope = std::tan(25.0 * kDeg);
  addColumns(world, 0.0, 1.0,
             [&](double x) { return 0.3 + std::max(0.0, 0.05 - std::abs(x - 0.505) * slope); });
  const SurfaceProfile profile = surfaceProfile(world, 0.0, 1.0, wholeColumnWidth(kColumn));
  ASSERT_EQ(profile.columnTop.size(), 100U);
  const SurfaceHeap heap = surfaceHeap(profile, 0.0, 1.0, 0.3, kColumn);
  EXPECT_NEAR(heap.maxHeight - 0.3, 0.05, 1e-12);
  EXPECT_NEAR(heap.slopeDeg, 25.0, 1e-9);
  // The mean surface: the flat bed plus the heap's area spread over the box, its columns
  // summed as the profile samples them.
  double expectedMean = 0.0;
  for (int i = 0; i < 100; ++i)
    expectedMean += 0.3 + std::max(0.0, 0.05 - std::abs(i * 0.01 + 0.005 - 0.505) * slope);
  EXPECT_NEAR(heap.meanHeight, expectedMean / 100.0, 1e-12);
}

TEST(Heap, NoHeapOnABedRougherThanItsThreshold) {
  World world = emptyWorld();
  // Tops alternate by half a grain diameter: roughness, not a heap.
  addColumns(world, 0.0, 1.0, [](double x) { return 0.3 + (static_cast<int>(x / kColumn) % 2) * 0.005; });
  const SurfaceHeap heap =
      surfaceHeap(surfaceProfile(world, 0.0, 1.0, wholeColumnWidth(kColumn)), 0.0, 1.0, 0.3, kColumn);
  EXPECT_NEAR(heap.maxHeight, 0.305, 1e-12);
  EXPECT_TRUE(std::isnan(heap.slopeDeg));
}

// A bed 1 m wide, ten layers of grains one diameter apart; the top two layers over
// [0.3, 0.7] move with the plate, everything else rests, except the bottom layer, which
// moves with the plate everywhere (it is not at the surface, so it must not count).
TEST(ComovingSurface, WidthOfTheLiftedPartOfTheSurface) {
  std::vector<SurfaceGrain> grains;
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 100; ++i) {
      const double x = (i + 0.5) * kColumn, y = (j + 0.5) * kColumn;
      const bool lifted = j == 0 || (j >= 8 && x > 0.3 && x < 0.7);
      grains.push_back({x, y, lifted ? 1.0 : 0.0});
    }
  EXPECT_NEAR(comovingSurfaceWidth(grains, 0.0, 1.0, kColumn, 2.0 * kColumn), 0.4, 1e-12);
  // Slower than half the plate's speed: not co-moving.
  for (SurfaceGrain& g : grains)
    if (g.vyRelative == 1.0) g.vyRelative = 0.4;
  EXPECT_EQ(comovingSurfaceWidth(grains, 0.0, 1.0, kColumn, 2.0 * kColumn), 0.0);
}

TEST(LineSlope, LeastSquaresAndDegenerateCases) {
  EXPECT_NEAR(lineSlope({0.0, 1.0, 2.0}, {1.0, 3.1, 4.9}), 1.95, 1e-12);
  EXPECT_TRUE(std::isnan(lineSlope({1.0}, {2.0})));
  EXPECT_TRUE(std::isnan(lineSlope({1.0, 1.0}, {2.0, 3.0})));
}

}  // namespace
}  // namespace polydem
