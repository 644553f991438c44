// convexOverlapCached against convexOverlap: the cache may only ever change the speed.
//
// Pairs of random grains move against each other in small steps, as in a dense bed, from
// apart through light and deep contact; at every step the cached kernel (one cache per
// pair, carried along) and the plain kernel must agree bit for bit. A cache filled with
// arbitrary features, or remembering another pair, must not change a bit either: the
// cached facts are proved before use, never trusted.
#include "geometry/convex_polygon.hpp"
#include "geometry/overlap.hpp"
#include "geometry/random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <vector>

namespace polydem {
namespace {

constexpr double kPi = std::numbers::pi;

struct Outline {
  std::vector<double> xs, ys;
  explicit Outline(const ConvexPolygon& polygon) {
    for (const Vec2& p : polygon.vertices) xs.push_back(p.x), ys.push_back(p.y);
  }
  PolygonView view() const { return {xs.data(), ys.data(), static_cast<int>(xs.size())}; }
};

bool sameBits(const Overlap& l, const Overlap& r) {
  const double lv[] = {l.area, l.centroid.x, l.centroid.y, l.normal.x, l.normal.y};
  const double rv[] = {r.area, r.centroid.x, r.centroid.y, r.normal.x, r.normal.y};
  return std::memcmp(lv, rv, sizeof(lv)) == 0 && l.hasCrossings == r.hasCrossings;
}

/// One pair: A at rest at `placeA` (bed coordinates), B approaching it along a random
/// direction, turning slowly; `steps` evaluations of both kernels.
struct Trial {
  int agreeing = 0;
  int touching = 0;
  int cachedTouching = 0;   ///< steps whose cache held the features of a generic overlap
  int cachedSeparated = 0;  ///< steps whose cache held a separating edge
};

Trial approachAndPass(std::uint64_t seed, Vec2 placeA, int steps) {
  const GrainShapeSettings shapes;
  const ConvexPolygon a = transformed(centredOnCentroid(randomGrain(shapes, seed, 0)), 0.3, placeA);
  const ConvexPolygon shapeB = centredOnCentroid(randomGrain(shapes, seed, 1));
  SplitMix64 rng = SplitMix64::forStream(seed, 7);
  const double direction = 2.0 * kPi * rng.uniform();
  const Vec2 unit{std::cos(direction), std::sin(direction)};
  const Vec2 side = perpendicular(unit);
  const double offset = (rng.uniform() - 0.5) * 0.006;
  const double turnRate = (rng.uniform() - 0.5) * 0.02;
  const Outline outlineA(a);
  const Vec2 centreA = placeA;
  OverlapCache cache;
  Trial trial;
  for (int s = 0; s < steps; ++s) {
    // From 1.6 r_mean apart to 0.4 r_mean deep and back out, so that every kind of
    // contact, and the transitions between them, happen.
    const double phase = static_cast<double>(s) / steps;
    const double distance = 0.016 - 0.024 * std::sin(kPi * phase);
    const Vec2 centreB = placeA + distance * unit + offset * side;
    const ConvexPolygon b = transformed(shapeB, turnRate * s, centreB);
    const Outline outlineB(b);
    Overlap plain;
    Overlap cached;
    trial.cachedTouching += cache.kind == OverlapCache::kTouching;
    trial.cachedSeparated +=
        cache.kind == OverlapCache::kSeparatedByEdgeOfA || cache.kind == OverlapCache::kSeparatedByEdgeOfB;
    const bool foundPlain = convexOverlap(outlineA.view(), centreA, outlineB.view(), centreB, plain);
    const bool foundCached =
        convexOverlapCached(outlineA.view(), centreA, outlineB.view(), centreB, cache, cached);
    trial.touching += foundPlain;
    if (foundPlain == foundCached && (!foundPlain || sameBits(plain, cached))) ++trial.agreeing;
  }
  return trial;
}

TEST(ConvexOverlapCached, AgreesBitForBitAlongApproachingPaths) {
  int agreeing = 0, total = 0, touching = 0, cachedTouching = 0, cachedSeparated = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    const Trial t = approachAndPass(seed, {0.37 + 0.001 * static_cast<double>(seed), 0.21}, 400);
    agreeing += t.agreeing, total += 400, touching += t.touching;
    cachedTouching += t.cachedTouching, cachedSeparated += t.cachedSeparated;
  }
  EXPECT_EQ(agreeing, total);
  // The paths spend about half their steps in contact; the cache must be doing the work.
  EXPECT_GT(touching, total / 4);
  EXPECT_GT(cachedTouching, touching * 8 / 10);
  EXPECT_GT(cachedSeparated, (total - touching) * 8 / 10);
}

TEST(ConvexOverlapCached, ArbitraryCacheContentsNeverChangeTheResult) {
  const GrainShapeSettings shapes;
  SplitMix64 rng = SplitMix64::forStream(42, 0);
  int checked = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const ConvexPolygon a = centredOnCentroid(randomGrain(shapes, 9, static_cast<std::uint64_t>(2 * trial)));
    const double angle = 2.0 * kPi * rng.uniform();
    const double distance = 0.004 + 0.008 * rng.uniform();
    const Vec2 centreB{distance * std::cos(angle), distance * std::sin(angle)};
    const ConvexPolygon b =
        transformed(centredOnCentroid(randomGrain(shapes, 9, static_cast<std::uint64_t>(2 * trial + 1))),
                    rng.uniform(), centreB);
    const Outline oa(a), ob(b);
    Overlap plain;
    const bool foundPlain = convexOverlap(oa.view(), {0.0, 0.0}, ob.view(), centreB, plain);
    for (int k = 0; k < 20; ++k) {
      OverlapCache cache;
      cache.kind = static_cast<std::uint8_t>(1 + rng.next() % 3);
      const auto pickA = [&] { return static_cast<std::uint8_t>(rng.next() % a.vertices.size()); };
      const auto pickB = [&] { return static_cast<std::uint8_t>(rng.next() % b.vertices.size()); };
      cache.entryA = pickA(), cache.exitA = pickA(), cache.entryB = pickB(), cache.exitB = pickB();
      if (cache.kind == OverlapCache::kSeparatedByEdgeOfA) {
        cache.edge = pickA(), cache.support = pickB();
      } else {
        cache.edge = pickB(), cache.support = pickA();
      }
      Overlap cached;
      const bool foundCached = convexOverlapCached(oa.view(), {0.0, 0.0}, ob.view(), centreB, cache, cached);
      ASSERT_EQ(foundPlain, foundCached) << "trial " << trial;
      if (foundPlain) {
        ASSERT_TRUE(sameBits(plain, cached)) << "trial " << trial;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 60000);
}

TEST(ConvexOverlapCached, CornerIntoEdgeIsCachedAsGenericAndDegenerateIsNot) {
  // A square's corner pushed into a big square's top edge: generic (two crossings).
  const ConvexPolygon big = rectangle({0.0, 0.0}, {1.0, 1.0});
  const ConvexPolygon diamond = transformed(regularPolygon(4, 0.1), 0.0, {0.5, 1.09});
  const Outline ob(big), od(diamond);
  OverlapCache cache;
  Overlap o;
  ASSERT_TRUE(convexOverlapCached(od.view(), {0.5, 1.09}, ob.view(), {0.5, 0.5}, cache, o));
  EXPECT_EQ(cache.kind, OverlapCache::kTouching);
  EXPECT_NEAR(o.area, 0.01 * 0.01, 1e-15);
  EXPECT_NEAR(o.normal.y, -1.0, 1e-15);
  // Two equal squares overlapping in x: their top and bottom edges coincide, so the
  // outlines do not cross at interior points; not cached as generic, same answer.
  const ConvexPolygon left = rectangle({0.0, 0.0}, {1.0, 1.0});
  const ConvexPolygon right = rectangle({0.9, 0.0}, {1.9, 1.0});
  const Outline ol(left), orr(right);
  OverlapCache degenerate;
  Overlap plain, cached;
  ASSERT_TRUE(convexOverlap(ol.view(), {0.5, 0.5}, orr.view(), {1.4, 0.5}, plain));
  ASSERT_TRUE(convexOverlapCached(ol.view(), {0.5, 0.5}, orr.view(), {1.4, 0.5}, degenerate, cached));
  EXPECT_NE(degenerate.kind, OverlapCache::kTouching);
  EXPECT_TRUE(sameBits(plain, cached));
}

}  // namespace
}  // namespace polydem
