// Unit tests of src/geometry/convex_polygon: mass properties against closed forms and
// Boost.Geometry, and the random grain shapes (docs/deposition.md, "Grains").
//
// Same setting as test_overlap.cpp (both files are one executable: the Boost templates
// must be instantiated with the same configuration in both translation units).
#define BOOST_GEOMETRY_NO_ROBUSTNESS
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>

#include "geometry/convex_polygon.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <set>
#include <vector>

namespace polydem {
namespace {

namespace bg = boost::geometry;
using BoostPoint = bg::model::d2::point_xy<double>;
using BoostPolygon = bg::model::polygon<BoostPoint, /*ClockWise=*/false, /*Closed=*/true>;

constexpr double kPi = std::numbers::pi;
constexpr double kMeanRadius = 0.005;  // GrainShapeSettings default (m)

BoostPolygon toBoost(const ConvexPolygon& polygon) {
  BoostPolygon result;
  for (const Vec2& p : polygon.vertices) bg::append(result.outer(), BoostPoint(p.x, p.y));
  bg::append(result.outer(), BoostPoint(polygon.vertices.front().x, polygon.vertices.front().y));
  return result;
}

/// Centre of the circle through three points (they must not be collinear).
Vec2 circumCentre(Vec2 a, Vec2 b, Vec2 c) {
  // Relative to a, the centre p solves 2 p.(b-a) = |b-a|^2 and 2 p.(c-a) = |c-a|^2.
  const Vec2 u = b - a;
  const Vec2 w = c - a;
  const double det = 2.0 * cross(u, w);
  const double uu = lengthSquared(u);
  const double ww = lengthSquared(w);
  return a + Vec2{(w.y * uu - u.y * ww) / det, (u.x * ww - w.x * uu) / det};
}

/// Centre of the circle through the three corners of a grain that span the largest
/// triangle (the best-conditioned choice; corners can cluster on one side).
Vec2 grainCircumCentre(const ConvexPolygon& grain) {
  const auto& v = grain.vertices;
  const std::size_t n = v.size();
  std::size_t bi = 0, bj = 1, bk = 2;
  double best = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t k = j + 1; k < n; ++k) {
        const double twiceArea = cross(v[j] - v[i], v[k] - v[i]);
        if (twiceArea > best) {
          best = twiceArea;
          bi = i;
          bj = j;
          bk = k;
        }
      }
  return circumCentre(v[bi], v[bj], v[bk]);
}

// --- massProperties ------------------------------------------------------------------

TEST(MassProperties, AxisAlignedRectangle) {
  const Vec2 lo{0.3, -0.2};
  const Vec2 hi = lo + Vec2{0.012, 0.004};
  // The stored corners are rounded: use the width and height they really have (the
  // differences are exact, Sterbenz), not the 0.012 and 0.004 asked for.
  const double w = hi.x - lo.x;
  const double h = hi.y - lo.y;
  const MassProperties m = massProperties(rectangle(lo, hi));
  EXPECT_NEAR(m.area, w * h, 4e-16 * w * h);
  EXPECT_NEAR(m.centroid.x, 0.5 * (lo.x + hi.x), 1e-16);
  EXPECT_NEAR(m.centroid.y, 0.5 * (lo.y + hi.y), 1e-16);
  const double expectedJ = w * h * (w * w + h * h) / 12.0;  // J = A (w^2 + h^2) / 12
  EXPECT_NEAR(m.polarMomentOfArea, expectedJ, 1e-14 * expectedJ);
}

TEST(MassProperties, RectangleAtOriginIsExact) {
  // Dyadic sizes: every operation is exact, so the closed forms hold bit for bit.
  const MassProperties m = massProperties(rectangle({-2.0, -0.5}, {2.0, 0.5}));
  EXPECT_EQ(m.area, 4.0);
  EXPECT_EQ(m.centroid.x, 0.0);
  EXPECT_EQ(m.centroid.y, 0.0);
  EXPECT_DOUBLE_EQ(m.polarMomentOfArea, 4.0 * (16.0 + 1.0) / 12.0);
}

TEST(MassProperties, RegularPolygonClosedForms) {
  // n-gon of circum-radius R: A = n R^2 sin(2 pi/n) / 2,
  // J = n R^4 sin(2 pi/n) (2 + cos(2 pi/n)) / 12 (sum of the fan triangles about the centre).
  for (int n = 3; n <= 13; ++n) {
    const double r = 0.0037;
    const double theta = 2.0 * kPi / n;
    const MassProperties m = massProperties(regularPolygon(n, r, 0.3));
    const double area = 0.5 * n * r * r * std::sin(theta);
    const double j = n * r * r * r * r * std::sin(theta) * (2.0 + std::cos(theta)) / 12.0;
    EXPECT_NEAR(m.area, area, 1e-14 * area) << n;
    EXPECT_NEAR(m.centroid.x, 0.0, 1e-15 * r) << n;
    EXPECT_NEAR(m.centroid.y, 0.0, 1e-15 * r) << n;
    EXPECT_NEAR(m.polarMomentOfArea, j, 1e-13 * j) << n;
  }
}

TEST(MassProperties, TranslationMovesCentroidOnly) {
  const ConvexPolygon grain = randomGrain(GrainShapeSettings{}, 7, 3);
  const MassProperties here = massProperties(grain);
  const Vec2 offset{0.5, 0.7};
  const MassProperties there = massProperties(transformed(grain, 0.0, offset));
  EXPECT_NEAR(there.area, here.area, 1e-12 * here.area);
  EXPECT_NEAR(there.centroid.x, here.centroid.x + offset.x, 1e-15);
  EXPECT_NEAR(there.centroid.y, here.centroid.y + offset.y, 1e-15);
  EXPECT_NEAR(there.polarMomentOfArea, here.polarMomentOfArea, 1e-12 * here.polarMomentOfArea);
}

TEST(MassProperties, RotationKeepsAreaAndMoment) {
  const ConvexPolygon grain = randomGrain(GrainShapeSettings{}, 7, 4);
  const MassProperties here = massProperties(grain);
  const MassProperties turned = massProperties(transformed(grain, 2.1, {0.0, 0.0}));
  EXPECT_NEAR(turned.area, here.area, 1e-13 * here.area);
  EXPECT_NEAR(length(turned.centroid), 0.0, 1e-15 * kMeanRadius);
  EXPECT_NEAR(turned.polarMomentOfArea, here.polarMomentOfArea, 1e-13 * here.polarMomentOfArea);
}

TEST(MassProperties, MatchesBoostGeometryForRandomGrains) {
  const GrainShapeSettings settings;
  for (std::uint64_t tag = 0; tag < 500; ++tag) {
    const double angle = 0.01 * static_cast<double>(tag);
    const Vec2 offset{0.5 + 1e-4 * static_cast<double>(tag % 7), 0.7 - 1e-4 * static_cast<double>(tag % 5)};
    const ConvexPolygon grain = transformed(randomGrain(settings, 11, tag), angle, offset);
    const MassProperties m = massProperties(grain);
    const BoostPolygon boost = toBoost(grain);
    const double boostArea = bg::area(boost);
    BoostPoint boostCentroid;
    bg::centroid(boost, boostCentroid);
    ASSERT_GT(boostArea, 0.0);  // counter-clockwise, as Boost was told
    EXPECT_NEAR(m.area, boostArea, 1e-12 * boostArea) << tag;
    EXPECT_NEAR(m.centroid.x, boostCentroid.x(), 1e-12 * kMeanRadius) << tag;
    EXPECT_NEAR(m.centroid.y, boostCentroid.y(), 1e-12 * kMeanRadius) << tag;
  }
}

// --- small helpers -------------------------------------------------------------------

TEST(ConvexPolygonHelpers, BoundingRadiusOfRegularPolygon) {
  EXPECT_NEAR(boundingRadius(regularPolygon(7, 0.004, 0.2), {0.0, 0.0}), 0.004, 1e-18);
  EXPECT_DOUBLE_EQ(boundingRadius(rectangle({0.0, 0.0}, {3.0, 4.0}), {0.0, 0.0}), 5.0);
}

TEST(ConvexPolygonHelpers, StrictConvexityCheck) {
  EXPECT_TRUE(isStrictlyConvexCounterClockwise(rectangle({0.0, 0.0}, {1.0, 2.0})));
  EXPECT_TRUE(isStrictlyConvexCounterClockwise(regularPolygon(13, 1.0)));
  ConvexPolygon clockwise = rectangle({0.0, 0.0}, {1.0, 2.0});
  std::reverse(clockwise.vertices.begin(), clockwise.vertices.end());
  EXPECT_FALSE(isStrictlyConvexCounterClockwise(clockwise));
  // A collinear corner is rejected.
  EXPECT_FALSE(isStrictlyConvexCounterClockwise(ConvexPolygon{{{0, 0}, {1, 0}, {2, 0}, {2, 1}, {0, 1}}}));
  // A reflex corner is rejected.
  EXPECT_FALSE(isStrictlyConvexCounterClockwise(ConvexPolygon{{{0, 0}, {2, 0}, {1, 0.5}, {2, 1}, {0, 1}}}));
  // A pentagram walks counter-clockwise with only left turns but twice around.
  ConvexPolygon star;
  for (int i = 0; i < 5; ++i)
    star.vertices.push_back({std::cos(4.0 * kPi * i / 5), std::sin(4.0 * kPi * i / 5)});
  EXPECT_FALSE(isStrictlyConvexCounterClockwise(star));
  EXPECT_FALSE(isStrictlyConvexCounterClockwise(ConvexPolygon{{{0, 0}, {1, 0}}}));
}

TEST(ConvexPolygonHelpers, CentredOnCentroidAndTransformed) {
  const ConvexPolygon r = centredOnCentroid(rectangle({1.0, 2.0}, {3.0, 6.0}));
  const MassProperties m = massProperties(r);
  EXPECT_EQ(m.centroid.x, 0.0);
  EXPECT_EQ(m.centroid.y, 0.0);
  EXPECT_EQ(r.vertices[0].x, -1.0);
  EXPECT_EQ(r.vertices[0].y, -2.0);
  // A quarter turn maps (x, y) to (-y, x), then the offset is added.
  const ConvexPolygon t = transformed(r, 0.5 * kPi, {10.0, 20.0});
  ASSERT_EQ(t.vertices.size(), r.vertices.size());
  for (std::size_t i = 0; i < r.vertices.size(); ++i) {
    EXPECT_NEAR(t.vertices[i].x, 10.0 - r.vertices[i].y, 1e-14);
    EXPECT_NEAR(t.vertices[i].y, 20.0 + r.vertices[i].x, 1e-14);
  }
}

// --- randomGrain ---------------------------------------------------------------------

TEST(RandomGrain, CornerCountCoversSixToThirteen) {
  const GrainShapeSettings settings;
  std::set<std::size_t> seen;
  for (std::uint64_t tag = 0; tag < 2000; ++tag) {
    const std::size_t n = randomGrain(settings, 1, tag).vertices.size();
    ASSERT_GE(n, 6u);
    ASSERT_LE(n, 13u);
    seen.insert(n);
  }
  EXPECT_EQ(seen.size(), 8u);
}

/// The random-angles rule: random sorted angles on the circle.
GrainShapeSettings randomAngles() {
  GrainShapeSettings settings;
  settings.rule = GrainShapeRule::RandomAngles;
  return settings;
}

TEST(RandomAnglesGrain, CornersLieOnCircleOfRadiusInSpread) {
  const GrainShapeSettings settings = randomAngles();
  double smallest = 1e300;
  double largest = 0.0;
  for (std::uint64_t tag = 0; tag < 2000; ++tag) {
    const ConvexPolygon grain = randomGrain(settings, 2, tag);
    const Vec2 centre = grainCircumCentre(grain);
    const double radius = length(grain.vertices[0] - centre);
    for (const Vec2& p : grain.vertices) ASSERT_NEAR(length(p - centre), radius, 1e-12 * radius) << tag;
    ASSERT_GE(radius, 0.5 * kMeanRadius * (1.0 - 1e-12)) << tag;
    ASSERT_LE(radius, 1.5 * kMeanRadius * (1.0 + 1e-12)) << tag;
    // Corners are on the circle, so it is also the bounding circle about its centre.
    EXPECT_NEAR(boundingRadius(grain, centre), radius, 1e-12 * radius);
    smallest = std::min(smallest, radius);
    largest = std::max(largest, radius);
  }
  // The draws spread over the whole interval.
  EXPECT_LT(smallest, 0.52 * kMeanRadius);
  EXPECT_GT(largest, 1.48 * kMeanRadius);
}

TEST(RandomGrain, StrictlyConvexCounterClockwise) {
  const GrainShapeSettings settings;
  for (std::uint64_t tag = 0; tag < 2000; ++tag)
    ASSERT_TRUE(isStrictlyConvexCounterClockwise(randomGrain(settings, 3, tag))) << tag;
}

TEST(RandomGrain, CentroidAtOrigin) {
  const GrainShapeSettings settings;
  for (std::uint64_t tag = 0; tag < 2000; ++tag) {
    const ConvexPolygon grain = randomGrain(settings, 4, tag);
    const double r = boundingRadius(grain, {0.0, 0.0});
    const MassProperties m = massProperties(grain);
    ASSERT_LE(std::abs(m.centroid.x), 1e-15 * r) << tag;
    ASSERT_LE(std::abs(m.centroid.y), 1e-15 * r) << tag;
    ASSERT_GT(m.area, 0.0);
  }
}

TEST(RandomGrain, ReproducibleForSameSeedAndTag) {
  const GrainShapeSettings settings;
  for (std::uint64_t tag = 0; tag < 100; ++tag) {
    const ConvexPolygon first = randomGrain(settings, 42, tag);
    // Drawing other grains in between must not change the stream of this one.
    (void)randomGrain(settings, 42, tag + 1000);
    const ConvexPolygon second = randomGrain(settings, 42, tag);
    ASSERT_EQ(first.vertices.size(), second.vertices.size());
    for (std::size_t i = 0; i < first.vertices.size(); ++i) {
      // Bit-identical, not merely close.
      EXPECT_EQ(first.vertices[i].x, second.vertices[i].x);
      EXPECT_EQ(first.vertices[i].y, second.vertices[i].y);
    }
  }
}

bool sameShape(const ConvexPolygon& a, const ConvexPolygon& b) {
  if (a.vertices.size() != b.vertices.size()) return false;
  for (std::size_t i = 0; i < a.vertices.size(); ++i)
    if (!(a.vertices[i] == b.vertices[i])) return false;
  return true;
}

TEST(RandomGrain, DifferentTagsAndSeedsGiveDifferentShapes) {
  const GrainShapeSettings settings;
  for (std::uint64_t tag = 0; tag < 200; ++tag) {
    const ConvexPolygon grain = randomGrain(settings, 42, tag);
    EXPECT_FALSE(sameShape(grain, randomGrain(settings, 42, tag + 1))) << tag;
    EXPECT_FALSE(sameShape(grain, randomGrain(settings, 43, tag))) << tag;
    // Areas differ too: a different shape, not a relabelling of the same corners.
    EXPECT_NE(massProperties(grain).area, massProperties(randomGrain(settings, 42, tag + 1)).area);
  }
}

TEST(RandomAnglesGrain, NoAngularGapOfHalfCircle) {
  // The generating circle is the circum-circle only if no gap between neighbouring
  // corners reaches 180 degrees; equivalently its centre lies strictly inside.
  const GrainShapeSettings settings = randomAngles();
  double largestGap = 0.0;
  for (std::uint64_t tag = 0; tag < 2000; ++tag) {
    const ConvexPolygon grain = randomGrain(settings, 5, tag);
    const Vec2 centre = grainCircumCentre(grain);
    const auto& v = grain.vertices;
    const std::size_t n = v.size();
    for (std::size_t i = 0; i < n; ++i)
      ASSERT_GT(cross(v[(i + 1) % n] - v[i], centre - v[i]), 0.0) << tag << " edge " << i;
    std::vector<double> angles;
    for (const Vec2& p : v) angles.push_back(std::atan2(p.y - centre.y, p.x - centre.x));
    std::sort(angles.begin(), angles.end());
    double gap = angles.front() + 2.0 * kPi - angles.back();
    for (std::size_t i = 1; i < n; ++i) gap = std::max(gap, angles[i] - angles[i - 1]);
    ASSERT_LT(gap, kPi) << tag;
    largestGap = std::max(largestGap, gap);
  }
  // Some draws come close to the limit: the rejection is what keeps them below it.
  EXPECT_GT(largestGap, 0.9 * kPi);
}

TEST(RandomAnglesGrain, HonoursSettings) {
  GrainShapeSettings settings = randomAngles();
  settings.minCorners = 4;
  settings.maxCorners = 4;
  settings.meanRadius = 0.01;
  settings.radiusSpread = 0.0;
  for (std::uint64_t tag = 0; tag < 50; ++tag) {
    const ConvexPolygon grain = randomGrain(settings, 9, tag);
    ASSERT_EQ(grain.vertices.size(), 4u);
    const Vec2 centre = grainCircumCentre(grain);
    for (const Vec2& p : grain.vertices) EXPECT_NEAR(length(p - centre), 0.01, 1e-15);
  }
}

TEST(RandomAnglesGrain, StrictlyConvexCentredAndReproducible) {
  const GrainShapeSettings settings = randomAngles();
  for (std::uint64_t tag = 0; tag < 2000; ++tag) {
    const ConvexPolygon grain = randomGrain(settings, 3, tag);
    ASSERT_TRUE(isStrictlyConvexCounterClockwise(grain)) << tag;
    const MassProperties m = massProperties(grain);
    ASSERT_LE(length(m.centroid), 1e-15 * kMeanRadius) << tag;
    ASSERT_TRUE(sameShape(grain, randomGrain(settings, 3, tag))) << tag;
  }
}

// --- the ellipse rule (the default) ----------------------------------------------------

/// (n/2) sin(2 pi / n) averaged over n = 6..13: the area of a regular n-gon over R^2.
double meanRegularPolygonFactor() {
  double sum = 0.0;
  for (int n = 6; n <= 13; ++n) sum += 0.5 * n * std::sin(2.0 * kPi / n);
  return sum / 8.0;
}

TEST(EllipseGrain, TheDefaultRule) { EXPECT_EQ(GrainShapeSettings{}.rule, GrainShapeRule::Ellipse); }

TEST(EllipseGrain, CircumRadiusIsTheLongHalfAxisAndAspectTheShortOne) {
  // The n-gon at equal parametric angles on an ellipse is the affine image of the regular
  // n-gon: its centroid is the ellipse's centre, its farthest corner the one on the long
  // axis (distance R), and its second-moment tensor is that of the ellipse, so the
  // aspect ratio from the moments is exactly b / a, drawn uniform in [0.8, 1].
  const GrainShapeSettings settings;
  double aspectSum = 0.0, smallestAspect = 1.0, largestAspect = 0.0;
  constexpr int kGrains = 20000;
  for (std::uint64_t tag = 0; tag < kGrains; ++tag) {
    const ConvexPolygon grain = randomGrain(settings, 11, tag);
    const double radius = boundingRadius(grain, {0.0, 0.0});
    ASSERT_GE(radius, 0.5 * kMeanRadius * (1.0 - 1e-12)) << tag;
    ASSERT_LE(radius, 1.5 * kMeanRadius * (1.0 + 1e-12)) << tag;
    const double aspect = secondMomentAspectRatio(grain);
    ASSERT_GE(aspect, 0.8 - 1e-9) << tag;
    ASSERT_LE(aspect, 1.0 + 1e-9) << tag;
    // Area of the affine image of the regular n-gon of circum-radius R: (n/2) R b sin(2 pi/n).
    const double n = static_cast<double>(grain.vertices.size());
    EXPECT_NEAR(massProperties(grain).area, 0.5 * n * radius * radius * aspect * std::sin(2.0 * kPi / n),
                1e-9 * radius * radius)
        << tag;
    aspectSum += aspect;
    smallestAspect = std::min(smallestAspect, aspect);
    largestAspect = std::max(largestAspect, aspect);
  }
  // Uniform in [0.8, 1]: mean 0.9 (standard error 0.0004 over 20000 grains).
  EXPECT_NEAR(aspectSum / kGrains, 0.9, 0.002);
  EXPECT_LT(smallestAspect, 0.801);
  EXPECT_GT(largestAspect, 0.999);
}

TEST(EllipseGrain, MeanAreaIsTheRulesExpectedValue) {
  // E[A] = E[(n/2) sin(2 pi/n)] E[b/a] E[R^2] = 0.9147 pi * 0.9 * (1 + 0.5^2/3) r_mean^2
  //      = 0.892 pi r_mean^2.
  const GrainShapeSettings settings;
  const double expected = meanRegularPolygonFactor() * 0.9 * (1.0 + 0.25 / 3.0) * kMeanRadius * kMeanRadius;
  EXPECT_NEAR(expectedEllipseGrainArea(settings), expected, 1e-15);
  EXPECT_NEAR(expected / (kPi * kMeanRadius * kMeanRadius), 0.892, 0.001);
  constexpr int kGrains = 40000;
  double sum = 0.0;
  for (std::uint64_t tag = 0; tag < kGrains; ++tag)
    sum += massProperties(randomGrain(settings, 12, tag)).area;
  // Relative standard error of the mean: 0.58 / sqrt(40000) = 0.3 %.
  EXPECT_NEAR(sum / kGrains / expected, 1.0, 0.01);
}

TEST(EllipseGrain, NoSliversUnlikeTheRandomAngleRule) {
  // Shortest edge of the ellipse rule: 2 * 0.8 R sin(pi / 13) = 0.38 R at the least. The
  // random-angle rule makes about a quarter of its edges shorter than 0.2 R and a mean
  // area near 0.80 pi r_mean^2.
  auto statistics = [](const GrainShapeSettings& settings, double& shortFraction, double& meanArea) {
    long edges = 0, shortEdges = 0;
    double area = 0.0;
    constexpr int kGrains = 20000;
    for (std::uint64_t tag = 0; tag < kGrains; ++tag) {
      const ConvexPolygon grain = randomGrain(settings, 13, tag);
      const double radius = boundingRadius(grain, massProperties(grain).centroid);
      const std::size_t n = grain.vertices.size();
      for (std::size_t i = 0; i < n; ++i, ++edges)
        if (length(grain.vertices[(i + 1) % n] - grain.vertices[i]) < 0.2 * radius) ++shortEdges;
      area += massProperties(grain).area;
    }
    shortFraction = static_cast<double>(shortEdges) / static_cast<double>(edges);
    meanArea = area / kGrains / (kPi * kMeanRadius * kMeanRadius);
  };
  double ellipseShort = 0.0, ellipseArea = 0.0, randomShort = 0.0, randomArea = 0.0;
  statistics(GrainShapeSettings{}, ellipseShort, ellipseArea);
  statistics(randomAngles(), randomShort, randomArea);
  EXPECT_EQ(ellipseShort, 0.0);
  EXPECT_NEAR(randomShort, 0.25, 0.05);
  EXPECT_NEAR(ellipseArea, 0.89, 0.01);
  EXPECT_NEAR(randomArea, 0.80, 0.02);
}

TEST(EllipseGrain, ShapeRuleNames) {
  GrainShapeRule rule{};
  ASSERT_TRUE(parseGrainShapeRule("random-angles", rule));
  EXPECT_EQ(rule, GrainShapeRule::RandomAngles);
  ASSERT_TRUE(parseGrainShapeRule("ellipse", rule));
  EXPECT_EQ(rule, GrainShapeRule::Ellipse);
  EXPECT_FALSE(parseGrainShapeRule("circle", rule));
  EXPECT_STREQ(grainShapeRuleName(GrainShapeRule::RandomAngles), "random-angles");
}

}  // namespace
}  // namespace polydem
