// Unit tests of src/geometry/overlap: the contact geometry of Matuttis & Chen 2014 (overlap
// area, its centroid, the outline crossing points and the normal they define).
//
// Two references. (1) Boost.Geometry's polygon intersection, an independent
// implementation. Its default "robustness" policy rescales coordinates onto an integer
// grid, which is off by up to ~4e-4 relative on the small overlaps of a DEM contact, so
// it is switched off here (and in test_convex_polygon.cpp, the other translation unit
// of the same executable). Without it, Boost 1.74 works in world coordinates (its
// relative error reaches ~5e-11 on bed-sized coordinates) and returns an empty result
// for about half of the slivers of nearly touching pairs (areas up to ~2e-16 m^2).
// (2) The same clipping in quadruple precision (quadOverlap below), which stands in
// for the exact overlap of the given doubles: it decides existence where Boost drops a
// sliver, and it is the tight reference for area, centroid and the crossing-point normal.
#define BOOST_GEOMETRY_NO_ROBUSTNESS
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>

#include "geometry/convex_polygon.hpp"
#include "geometry/overlap.hpp"
#include "geometry/random.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <vector>

namespace polydem {
namespace {

namespace bg = boost::geometry;
using BoostPoint = bg::model::d2::point_xy<double>;
using BoostPolygon = bg::model::polygon<BoostPoint, /*ClockWise=*/false, /*Closed=*/true>;
using BoostMultiPolygon = bg::model::multi_polygon<BoostPolygon>;

constexpr double kPi = std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kMeanRadius = 0.005;  // GrainShapeSettings default (m)

// --- helpers -------------------------------------------------------------------------

/// A ConvexPolygon as the parallel coordinate arrays PolygonView points into.
struct Outline {
  std::vector<double> xs;
  std::vector<double> ys;
  explicit Outline(const ConvexPolygon& polygon) {
    for (const Vec2& p : polygon.vertices) {
      xs.push_back(p.x);
      ys.push_back(p.y);
    }
  }
  PolygonView view() const { return PolygonView{xs.data(), ys.data(), static_cast<int>(xs.size())}; }
};

BoostPolygon toBoost(const ConvexPolygon& polygon) {
  BoostPolygon result;
  for (const Vec2& p : polygon.vertices) bg::append(result.outer(), BoostPoint(p.x, p.y));
  bg::append(result.outer(), BoostPoint(polygon.vertices.front().x, polygon.vertices.front().y));
  return result;
}

struct ReferenceOverlap {
  double area = 0.0;
  Vec2 centroid;
  double perimeter = 0.0;
};

ReferenceOverlap boostOverlap(const ConvexPolygon& a, const ConvexPolygon& b) {
  BoostMultiPolygon pieces;
  bg::intersection(toBoost(a), toBoost(b), pieces);
  ReferenceOverlap result;
  result.area = bg::area(pieces);
  if (result.area > 0.0) {
    BoostPoint c(0.0, 0.0);
    bg::centroid(pieces, c);
    result.centroid = {c.x(), c.y()};
    result.perimeter = static_cast<double>(bg::perimeter(pieces));
  }
  return result;
}

/// Reference overlap in quadruple precision (113-bit significand): Sutherland-Hodgman
/// on the given doubles with the crossing-point rule of the contact law (a corner of
/// the clipped polygon where the arriving and departing edges lie on different outlines).
/// Its own rounding, ~1e-34 relative, is far below every tolerance here, so within
/// them it is the exact overlap of the inputs. (An exact rational version gave the same
/// worst errors in a trial run but costs milliseconds a pair.)
#if defined(__SIZEOF_FLOAT128__)
__extension__ typedef __float128 Quad;
#else
typedef long double Quad;  // IEEE binary128 on AArch64
static_assert(std::numeric_limits<long double>::digits >= 113,
              "no quadruple precision type for the reference");
#endif

struct QuadOverlap {
  double area = 0.0;
  Vec2 centroid;
  double perimeter = 0.0;
  bool hasChord = false;
  Vec2 chordDirection;  ///< unit, from the two crossing points farthest apart
  double chordLength = 0.0;
};

QuadOverlap quadOverlap(const ConvexPolygon& a, const ConvexPolygon& b) {
  struct P {
    Quad x, y;
    bool onA;  ///< the edge arriving at this corner lies on A's outline
  };
  std::vector<P> polygon;
  for (const Vec2& v : a.vertices) polygon.push_back({v.x, v.y, true});
  std::vector<P> out;
  const std::size_t m = b.vertices.size();
  for (std::size_t k = 0; k < m && polygon.size() >= 3; ++k) {
    const Quad qx = b.vertices[k].x, qy = b.vertices[k].y;
    const Quad ex = Quad(b.vertices[(k + 1) % m].x) - qx;
    const Quad ey = Quad(b.vertices[(k + 1) % m].y) - qy;
    auto side = [&](const P& p) { return ex * (p.y - qy) - ey * (p.x - qx); };
    out.clear();
    P s = polygon.back();
    Quad ds = side(s);
    for (const P& e : polygon) {
      const Quad de = side(e);
      if ((de >= 0) != (ds >= 0)) {
        const Quad t = ds / (ds - de);
        // Entering B arrives along B's clipping line; leaving it, along the subject edge.
        out.push_back({s.x + t * (e.x - s.x), s.y + t * (e.y - s.y), de >= 0 ? false : e.onA});
      }
      if (de >= 0) out.push_back(e);
      s = e;
      ds = de;
    }
    std::swap(polygon, out);
  }
  QuadOverlap result;
  const std::size_t n = polygon.size();
  if (n < 3) return result;
  // Shoelace relative to the first corner: in world coordinates the terms (~0.5 m^2)
  // would cancel down to sliver areas of 1e-24 m^2, beyond even quad precision.
  const Quad x0 = polygon[0].x, y0 = polygon[0].y;
  Quad twiceArea = 0, cx = 0, cy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const P& p = polygon[i];
    const P& q = polygon[(i + 1) % n];
    const Quad px = p.x - x0, py = p.y - y0, qx = q.x - x0, qy = q.y - y0;
    const Quad c = px * qy - qx * py;
    twiceArea += c;
    cx += c * (px + qx);
    cy += c * (py + qy);
    result.perimeter += std::hypot(static_cast<double>(q.x - p.x), static_cast<double>(q.y - p.y));
  }
  if (!(twiceArea > 0)) return result;
  result.area = static_cast<double>(twiceArea / 2);
  result.centroid = {static_cast<double>(x0 + cx / (3 * twiceArea)),
                     static_cast<double>(y0 + cy / (3 * twiceArea))};
  std::vector<const P*> crossings;
  for (std::size_t i = 0; i < n; ++i)
    if (polygon[i].onA != polygon[(i + 1) % n].onA) crossings.push_back(&polygon[i]);
  Quad best = 0, bx = 0, by = 0;
  for (std::size_t i = 0; i < crossings.size(); ++i)
    for (std::size_t j = i + 1; j < crossings.size(); ++j) {
      const Quad dx = crossings[j]->x - crossings[i]->x;
      const Quad dy = crossings[j]->y - crossings[i]->y;
      if (dx * dx + dy * dy > best) {
        best = dx * dx + dy * dy;
        bx = dx;
        by = dy;
      }
    }
  if (best > 0) {
    result.hasChord = true;
    result.chordLength = std::hypot(static_cast<double>(bx), static_cast<double>(by));
    // Normalise in quad before rounding, so the direction is correct to the last bit.
    const double scale = result.chordLength;
    result.chordDirection = {static_cast<double>(bx / scale), static_cast<double>(by / scale)};
  }
  return result;
}

double distanceToSegment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 e = b - a;
  const double t = std::clamp(dot(p - a, e) / lengthSquared(e), 0.0, 1.0);
  return length(p - (a + t * e));
}

double distanceToOutline(Vec2 p, const ConvexPolygon& polygon) {
  const auto& v = polygon.vertices;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < v.size(); ++i)
    d = std::min(d, distanceToSegment(p, v[i], v[(i + 1) % v.size()]));
  return d;
}

/// Both kernels on the same pair; `found` tells whether each reported an overlap.
struct BothResults {
  bool fastFound = false;
  bool fullFound = false;
  Overlap fast;
  Overlap full;
};

BothResults overlapBoth(const ConvexPolygon& a, Vec2 centreA, const ConvexPolygon& b, Vec2 centreB) {
  const Outline oa(a);
  const Outline ob(b);
  BothResults r;
  r.fastFound = convexOverlap(oa.view(), centreA, ob.view(), centreB, r.fast);
  r.fullFound = convexOverlapFullClip(oa.view(), centreA, ob.view(), centreB, r.full);
  return r;
}

/// Distance at which B, moved from A's centre along the unit vector `direction`, just
/// touches A (shapes given relative to their centres). The overlap has positive area
/// exactly when s * direction is inside the Minkowski difference A - B, whose edge
/// normals are A's outward edge normals and the negated outward edge normals of B.
double touchingDistance(const ConvexPolygon& a, const ConvexPolygon& b, Vec2 direction) {
  auto support = [](const ConvexPolygon& p, Vec2 n) {
    double h = -std::numeric_limits<double>::infinity();
    for (const Vec2& v : p.vertices) h = std::max(h, dot(v, n));
    return h;
  };
  double best = std::numeric_limits<double>::infinity();
  auto consider = [&](Vec2 n) {
    const double along = dot(direction, n);
    if (along <= 0.0) return;
    best = std::min(best, (support(a, n) + support(b, -n)) / along);
  };
  for (const ConvexPolygon* p : {&a, &b}) {
    const auto& v = p->vertices;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const Vec2 e = v[(i + 1) % v.size()] - v[i];
      const Vec2 outward{e.y, -e.x};
      consider(p == &a ? outward : -outward);
    }
  }
  return best;
}

// --- random DEM-like pairs -----------------------------------------------------------

enum class Placement {
  kNearContact,     ///< centre distance (R_A + R_B) u, u uniform in [0.6, 1]
  kDeep,            ///< centre distance (R_A + R_B) u, u uniform in [0, 0.6]: beyond DEM overlaps
  kNearlyTouching,  ///< touching distance shortened by a relative 1e-10 ... 1e-2
  kJustApart,       ///< touching distance lengthened by a relative 1e-10 ... 1e-2
};

struct Pair {
  ConvexPolygon a;
  ConvexPolygon b;
  Vec2 centreA;
  Vec2 centreB;
};

Pair makePair(std::uint64_t seed, std::uint64_t index, Vec2 site, Placement placement) {
  const GrainShapeSettings settings;  // r_mean = 0.005 m, 6..13 corners
  SplitMix64 rng = SplitMix64::forStream(seed, 1000003 * index + 17);
  const ConvexPolygon shapeA =
      transformed(randomGrain(settings, seed, 2 * index), rng.uniform(0.0, 2.0 * kPi), {});
  const ConvexPolygon shapeB =
      transformed(randomGrain(settings, seed, 2 * index + 1), rng.uniform(0.0, 2.0 * kPi), {});
  const double phi = rng.uniform(0.0, 2.0 * kPi);
  const Vec2 direction{std::cos(phi), std::sin(phi)};
  double distance = 0.0;
  if (placement == Placement::kNearContact || placement == Placement::kDeep) {
    const double radii = boundingRadius(shapeA, {}) + boundingRadius(shapeB, {});
    distance = radii * (placement == Placement::kDeep ? rng.uniform(0.0, 0.6) : rng.uniform(0.6, 1.0));
  } else {
    const double relative = std::pow(10.0, rng.uniform(-10.0, -2.0));
    const double sign = placement == Placement::kNearlyTouching ? -1.0 : 1.0;
    distance = touchingDistance(shapeA, shapeB, direction) * (1.0 + sign * relative);
  }
  Pair pair;
  pair.centreA = site + Vec2{rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01)};
  pair.centreB = pair.centreA + distance * direction;
  pair.a = transformed(shapeA, 0.0, pair.centreA);
  pair.b = transformed(shapeB, 0.0, pair.centreB);
  return pair;
}

/// Worst deviations seen, printed at the end of each batch for the record.
struct Worst {
  double boostArea = 0.0;            ///< max |A - A_boost| / A_boost
  double boostAreaOverFloor = 0.0;   ///< max |A - A_boost| / areaFloor(world scale)
  double boostCentroid = 0.0;        ///< max |C - C_boost| / r_mean
  double quadArea = 0.0;             ///< max |A - A_quad| / A_quad
  double quadAreaOverFloor = 0.0;    ///< max |A - A_quad| / areaFloor(local scale)
  double quadCentroid = 0.0;         ///< max |C - C_quad| / r_mean
  double quadNormal = 0.0;           ///< max |n - n_quad|
  double quadNormalOverFloor = 0.0;  ///< max |n - n_quad| / normalFloor
  double boostVsQuadArea = 0.0;      ///< Boost's own error, relative
  double boostVsQuadCentroid = 0.0;  ///< / r_mean
  double fastVsFullArea = 0.0;       ///< relative
  double fastVsFullCentroid = 0.0;   ///< / r_mean
  double fastVsFullNormal = 0.0;
  double crossingOffOutline = 0.0;  ///< m
  double normalLength = 0.0;        ///< | |n| - 1 |
  double largestBoostDrop = 0.0;    ///< largest area Boost reported as empty (m^2)
  int overlapping = 0;
  int comparedWithBoost = 0;
  int boostDrops = 0;
  int negligibleDisagreements = 0;
  void print(const char* name) const {
    std::printf(
        "[%s] overlapping %d, compared with Boost %d, Boost empty on a sliver %d (largest %.3g m^2),"
        " negligible existence disagreements %d\n"
        "  vs Boost: rel area %.3g (%.3g of floor), |dC|/r_mean %.3g\n"
        "  vs quad:  rel area %.3g (%.3g of floor), |dC|/r_mean %.3g, |dn| %.3g (%.3g of floor)\n"
        "  Boost vs quad: rel area %.3g, |dC|/r_mean %.3g\n"
        "  fast vs full: rel area %.3g, |dC|/r_mean %.3g, |dn| %.3g; crossing off outline %.3g m,"
        " | |n|-1 | %.3g\n",
        name, overlapping, comparedWithBoost, boostDrops, largestBoostDrop, negligibleDisagreements,
        boostArea, boostAreaOverFloor, boostCentroid, quadArea, quadAreaOverFloor, quadCentroid, quadNormal,
        quadNormalOverFloor, boostVsQuadArea, boostVsQuadCentroid, fastVsFullArea, fastVsFullCentroid,
        fastVsFullNormal, crossingOffOutline, normalLength);
  }
};

/// Every computed corner of an overlap is exact for inputs perturbed by a few units in
/// the last place of coordinates of magnitude `scale`; moving a boundary of length
/// `perimeter` by that much changes the area by about scale * eps * perimeter. Below
/// this floor no floating-point implementation can be held to a relative bound; it
/// matters only for the slivers of nearly touching pairs (depth down to ~1e-12 m).
double areaFloor(double scale, double perimeter) { return 4.0 * kEps * scale * perimeter; }

/// Likewise, crossing points known to a few ulps of `scale` fix the direction of a chord
/// of length `chord` only to about scale * eps / chord.
double normalFloor(double scale, double chord) { return 4.0 * kEps * scale / chord; }

/// Overlaps below this area (m^2, ~1e-15 of a grain's area) may be reported by one
/// side and not the other: they are below what any contact law resolves.
constexpr double kNegligibleArea = 1e-20;

void checkPair(const Pair& pair, Worst& worst) {
  const BothResults r = overlapBoth(pair.a, pair.centreA, pair.b, pair.centreB);
  const QuadOverlap quad = quadOverlap(pair.a, pair.b);
  const ReferenceOverlap boost = boostOverlap(pair.a, pair.b);
  const bool quadFound = quad.area > 0.0;
  const bool boostFound = boost.area > 0.0;

  // Existence: both kernels agree with the reference unless the overlap is negligible.
  if (r.fastFound != quadFound || r.fullFound != quadFound) {
    ++worst.negligibleDisagreements;
    ASSERT_LT(quad.area, kNegligibleArea);
    if (r.fastFound) {
      ASSERT_LT(r.fast.area, kNegligibleArea);
    }
    if (r.fullFound) {
      ASSERT_LT(r.full.area, kNegligibleArea);
    }
    return;
  }
  // Boost never invents an overlap, but with robustness off it returns an empty result
  // for many slivers (Boost 1.74); those are judged against the quad reference only.
  if (boostFound) {
    ASSERT_TRUE(quadFound) << "Boost area " << boost.area;
  }
  if (quadFound && !boostFound) {
    ++worst.boostDrops;
    worst.largestBoostDrop = std::max(worst.largestBoostDrop, quad.area);
    ASSERT_LT(quad.area, 1e-14) << "Boost found no overlap where there is more than a sliver";
  }
  if (!quadFound) return;
  ++worst.overlapping;
  if (boostFound) ++worst.comparedWithBoost;

  const double worldScale = std::max({std::abs(pair.centreA.x), std::abs(pair.centreA.y),
                                      std::abs(pair.centreB.x), std::abs(pair.centreB.y), kMeanRadius});
  // The kernels work relative to c_A: their coordinates are of the size of the pair.
  const double localScale = length(pair.centreB - pair.centreA) + 3.0 * kMeanRadius;
  const double quadFloor = areaFloor(localScale, quad.perimeter);
  const Vec2 centreLine = pair.centreB - pair.centreA;
  if (boostFound) {
    worst.boostVsQuadArea = std::max(worst.boostVsQuadArea, std::abs(boost.area - quad.area) / quad.area);
    worst.boostVsQuadCentroid =
        std::max(worst.boostVsQuadCentroid, length(boost.centroid - quad.centroid) / kMeanRadius);
  }
  for (const Overlap* o : {&r.fast, &r.full}) {
    // Against the quad-precision overlap of the same doubles.
    const double quadError = std::abs(o->area - quad.area);
    worst.quadArea = std::max(worst.quadArea, quadError / quad.area);
    worst.quadAreaOverFloor = std::max(worst.quadAreaOverFloor, quadError / quadFloor);
    EXPECT_LE(quadError, 1e-12 * quad.area + quadFloor) << "area " << o->area << " vs quad " << quad.area;
    const double quadDC = length(o->centroid - quad.centroid);
    worst.quadCentroid = std::max(worst.quadCentroid, quadDC / kMeanRadius);
    EXPECT_LE(quadDC, 1e-12 * kMeanRadius) << "centroid off the quad one by " << quadDC << " m";
    // Against Boost.Geometry, which works in world coordinates.
    if (boostFound) {
      const double floor = areaFloor(worldScale, boost.perimeter);
      const double areaError = std::abs(o->area - boost.area);
      worst.boostArea = std::max(worst.boostArea, areaError / boost.area);
      worst.boostAreaOverFloor = std::max(worst.boostAreaOverFloor, areaError / floor);
      EXPECT_LE(areaError, 1e-10 * boost.area + floor) << "area " << o->area << " vs Boost " << boost.area;
      const double dC = length(o->centroid - boost.centroid);
      worst.boostCentroid = std::max(worst.boostCentroid, dC / kMeanRadius);
      EXPECT_LE(dC, 1e-10 * kMeanRadius) << "centroid off Boost's by " << dC << " m, area " << boost.area;
    }
    const double nl = std::abs(length(o->normal) - 1.0);
    worst.normalLength = std::max(worst.normalLength, nl);
    EXPECT_LE(nl, 4.0 * kEps);
    EXPECT_GT(dot(o->normal, centreLine), 0.0) << "normal must point from A to B";
    EXPECT_EQ(o->hasCrossings, quad.hasChord) << "outlines that overlap partly cross, nested ones do not";
    if (o->hasCrossings) {
      for (const Vec2& x : o->crossing) {
        const double off = std::max(distanceToOutline(x, pair.a), distanceToOutline(x, pair.b));
        worst.crossingOffOutline = std::max(worst.crossingOffOutline, off);
        EXPECT_LT(off, 1e-12) << "crossing point off an outline";
      }
      // The normal is perpendicular to the chord through the crossing points ...
      const Vec2 chord = o->crossing[1] - o->crossing[0];
      EXPECT_LE(std::abs(dot(o->normal, chord)), 1e-12 * length(chord) + 4e-16);
      // ... and that chord is the one of the reference, to the precision it is defined.
      ASSERT_TRUE(quad.hasChord);
      Vec2 expected = perpendicular(quad.chordDirection);
      if (dot(expected, centreLine) < 0.0) expected = -expected;
      const double dn = length(o->normal - expected);
      const double floor = normalFloor(localScale, quad.chordLength);
      worst.quadNormal = std::max(worst.quadNormal, dn);
      worst.quadNormalOverFloor = std::max(worst.quadNormalOverFloor, dn / floor);
      EXPECT_LE(dn, 1e-12 + floor) << "chord " << quad.chordLength << " m";
    }
  }
  EXPECT_EQ(r.fast.hasCrossings, r.full.hasCrossings);
  const double areaDiff = std::abs(r.fast.area - r.full.area);
  worst.fastVsFullArea = std::max(worst.fastVsFullArea, areaDiff / quad.area);
  EXPECT_LE(areaDiff, 1e-12 * quad.area + quadFloor);
  const double dC = length(r.fast.centroid - r.full.centroid);
  worst.fastVsFullCentroid = std::max(worst.fastVsFullCentroid, dC / kMeanRadius);
  EXPECT_LE(dC, 1e-12 * kMeanRadius);
  const double dn = length(r.fast.normal - r.full.normal);
  worst.fastVsFullNormal = std::max(worst.fastVsFullNormal, dn);
  EXPECT_LE(dn, 1e-12 + 2.0 * normalFloor(localScale, quad.chordLength));
}

void checkBatch(const char* name, std::uint64_t seed, Vec2 site, Placement placement, int count) {
  Worst worst;
  for (int i = 0; i < count; ++i) {
    SCOPED_TRACE(testing::Message() << name << " pair " << i);
    checkPair(makePair(seed, static_cast<std::uint64_t>(i), site, placement), worst);
    if (testing::Test::HasFatalFailure()) return;
  }
  worst.print(name);
  EXPECT_GT(worst.overlapping, count / 4);
  EXPECT_GT(worst.comparedWithBoost, count / 4);
}

TEST(ConvexOverlapRandomPairs, NearContactAtOriginMatchesBoost) {
  checkBatch("near contact, origin", 101, {0.0, 0.0}, Placement::kNearContact, 1500);
}

TEST(ConvexOverlapRandomPairs, NearContactInBedMatchesBoost) {
  checkBatch("near contact, bed", 102, {0.5, 0.7}, Placement::kNearContact, 1500);
}

TEST(ConvexOverlapRandomPairs, NearlyTouchingAtOriginMatchesBoost) {
  checkBatch("nearly touching, origin", 103, {0.0, 0.0}, Placement::kNearlyTouching, 600);
}

TEST(ConvexOverlapRandomPairs, NearlyTouchingInBedMatchesBoost) {
  checkBatch("nearly touching, bed", 104, {0.5, 0.7}, Placement::kNearlyTouching, 600);
}

TEST(ConvexOverlapRandomPairs, DeepOverlapsMatchBoost) {
  // Not DEM contacts, but they exercise long corner chains, nested polygons and more
  // than two crossings in the chain selection of the fast kernel.
  checkBatch("deep, bed", 108, {0.5, 0.7}, Placement::kDeep, 500);
}

/// A grain pressed into a wall: the wall is a long rectangle whose centroid (its
/// "centre of mass") is far from the contact, so the centre line is long and oblique.
Pair makeWallPair(std::uint64_t seed, std::uint64_t index) {
  SplitMix64 rng = SplitMix64::forStream(seed, index);
  const GrainShapeSettings settings;
  const double length = 0.4;
  const double thickness = 0.02;
  const Vec2 lo{0.3, 0.68};
  const double angle = rng.uniform() < 0.5 ? 0.0 : rng.uniform(0.0, 2.0 * kPi);  // axis-aligned or turned
  const Vec2 wallCentre = lo + Vec2{0.5 * length, 0.5 * thickness};
  const ConvexPolygon wallBody =
      rectangle({-0.5 * length, -0.5 * thickness}, {0.5 * length, 0.5 * thickness});
  const ConvexPolygon grainBody =
      transformed(randomGrain(settings, seed, index), rng.uniform(0.0, 2.0 * kPi), {});
  // Along the wall's top face, pushed in by up to a fifth of its lowest point's depth.
  const double along = rng.uniform(-0.5 * length, 0.5 * length);
  double lowest = std::numeric_limits<double>::infinity();
  for (const Vec2& v : grainBody.vertices) lowest = std::min(lowest, v.y);
  const double depth = rng.uniform(0.0, 0.2) * kMeanRadius;
  const Vec2 grainLocal{along, 0.5 * thickness - lowest - depth};
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  Pair pair;
  pair.centreA = wallCentre;
  pair.centreB = wallCentre + Vec2{c * grainLocal.x - s * grainLocal.y, s * grainLocal.x + c * grainLocal.y};
  pair.a = transformed(wallBody, angle, pair.centreA);
  pair.b = transformed(grainBody, angle, pair.centreB);
  return pair;
}

TEST(ConvexOverlapRandomPairs, GrainOnWallMatchesBoost) {
  Worst worst;
  for (int i = 0; i < 500; ++i) {
    SCOPED_TRACE(testing::Message() << "wall pair " << i);
    checkPair(makeWallPair(109, static_cast<std::uint64_t>(i)), worst);
    if (testing::Test::HasFatalFailure()) return;
  }
  worst.print("grain on wall");
  EXPECT_GT(worst.comparedWithBoost, 400);
}

TEST(ConvexOverlapRandomPairs, JustApartPairsAreRejected) {
  for (int i = 0; i < 600; ++i) {
    const Vec2 site = i % 2 == 0 ? Vec2{0.0, 0.0} : Vec2{0.5, 0.7};
    const Pair pair = makePair(105, static_cast<std::uint64_t>(i), site, Placement::kJustApart);
    const BothResults r = overlapBoth(pair.a, pair.centreA, pair.b, pair.centreB);
    EXPECT_FALSE(r.fastFound) << i << " area " << r.fast.area;
    EXPECT_FALSE(r.fullFound) << i << " area " << r.full.area;
    EXPECT_EQ(quadOverlap(pair.a, pair.b).area, 0.0) << i;
    EXPECT_EQ(boostOverlap(pair.a, pair.b).area, 0.0) << i;
  }
}

void checkSwapBatch(const char* name, Placement placement, std::uint64_t seed, int count) {
  double worstArea = 0.0;
  double worstCentroid = 0.0;
  double worstNormal = 0.0;
  int compared = 0;
  for (int i = 0; i < count; ++i) {
    SCOPED_TRACE(testing::Message() << name << " pair " << i);
    const Vec2 site = i % 2 == 0 ? Vec2{0.0, 0.0} : Vec2{0.5, 0.7};
    const Pair pair = makePair(seed, static_cast<std::uint64_t>(i), site, placement);
    const BothResults ab = overlapBoth(pair.a, pair.centreA, pair.b, pair.centreB);
    const BothResults ba = overlapBoth(pair.b, pair.centreB, pair.a, pair.centreA);
    ASSERT_EQ(ab.fastFound, ba.fastFound);
    ASSERT_EQ(ab.fullFound, ba.fullFound);
    if (!ab.fastFound || !ab.fullFound) continue;
    ++compared;
    const double localScale = length(pair.centreB - pair.centreA) + 3.0 * kMeanRadius;
    for (const auto& [x, y] : {std::pair{&ab.fast, &ba.fast}, std::pair{&ab.full, &ba.full}}) {
      ASSERT_TRUE(x->hasCrossings);
      ASSERT_TRUE(y->hasCrossings);
      const double perimeterBound = 4.0 * 3.0 * kMeanRadius;  // an overlap's outline is shorter
      const double areaFloorHere = areaFloor(localScale, perimeterBound);
      const double chord = length(x->crossing[1] - x->crossing[0]);
      const double dA = std::abs(x->area - y->area);
      const double dC = length(x->centroid - y->centroid);
      const double dn = length(x->normal + y->normal);  // opposite normals
      // Relative to the part of each error that is not the rounding floor.
      worstArea = std::max(worstArea, dA / (x->area + areaFloorHere / 1e-12));
      worstCentroid = std::max(worstCentroid, dC / kMeanRadius);
      worstNormal = std::max(worstNormal, dn / (1.0 + normalFloor(localScale, chord) / 1e-12));
      EXPECT_LE(dA, 1e-12 * x->area + areaFloorHere);
      EXPECT_LE(dC, 1e-12 * kMeanRadius);
      EXPECT_LE(dn, 1e-12 + 2.0 * normalFloor(localScale, chord)) << "chord " << chord;
      // The crossing points are the same two points, in either order.
      const double same = std::min(
          std::max(length(x->crossing[0] - y->crossing[0]), length(x->crossing[1] - y->crossing[1])),
          std::max(length(x->crossing[0] - y->crossing[1]), length(x->crossing[1] - y->crossing[0])));
      EXPECT_LE(same, 1e-15);
    }
  }
  std::printf(
      "[swap, %s] compared %d: max |dA| / (A + floor) %.3g, max |dC|/r_mean %.3g,"
      " max |n_AB + n_BA| (beyond floor) %.3g\n",
      name, compared, worstArea, worstCentroid, worstNormal);
  EXPECT_GT(compared, count / 4);
}

TEST(ConvexOverlapRandomPairs, SwappingArgumentsMirrorsTheResult) {
  checkSwapBatch("near contact", Placement::kNearContact, 106, 1500);
}

TEST(ConvexOverlapRandomPairs, SwappingArgumentsMirrorsSlivers) {
  checkSwapBatch("nearly touching", Placement::kNearlyTouching, 107, 600);
}

// --- degenerate cases, with values worked out by hand ---------------------------------
//
// Sizes are multiples of L = 2^-8 m (a grain's size) so that every corner, and most
// intermediate results, are exact: the expected values are then exact too. Each case
// runs both kernels with the polygons in both orders.

constexpr double L = 0x1p-8;

using Kernel = bool (*)(const PolygonView&, Vec2, const PolygonView&, Vec2, Overlap&);
struct NamedKernel {
  const char* name;
  Kernel kernel;
};
constexpr NamedKernel kKernels[] = {{"convexOverlap", &convexOverlap},
                                    {"convexOverlapFullClip", &convexOverlapFullClip}};

ConvexPolygon diamond(Vec2 centre, double r) {
  return ConvexPolygon{{{centre.x, centre.y - r},
                        {centre.x + r, centre.y},
                        {centre.x, centre.y + r},
                        {centre.x - r, centre.y}}};
}

/// Sentinel contents: a kernel that finds no overlap must leave `out` as it was.
Overlap sentinel() {
  Overlap o;
  o.area = -1.0;
  o.centroid = {-7.0, -7.0};
  o.normal = {3.0, 4.0};
  return o;
}

bool untouched(const Overlap& o) {
  return o.area == -1.0 && o.centroid == Vec2{-7.0, -7.0} && o.normal == Vec2{3.0, 4.0} && !o.hasCrossings;
}

void expectNoOverlap(const ConvexPolygon& a, Vec2 ca, const ConvexPolygon& b, Vec2 cb) {
  const Outline oa(a);
  const Outline ob(b);
  for (const NamedKernel& k : kKernels) {
    Overlap ab = sentinel();
    Overlap ba = sentinel();
    EXPECT_FALSE(k.kernel(oa.view(), ca, ob.view(), cb, ab)) << k.name << " area " << ab.area;
    EXPECT_FALSE(k.kernel(ob.view(), cb, oa.view(), ca, ba)) << k.name << " (swapped) area " << ba.area;
    EXPECT_TRUE(untouched(ab)) << k.name;
    EXPECT_TRUE(untouched(ba)) << k.name;
  }
  EXPECT_EQ(boostOverlap(a, b).area, 0.0);
}

struct Expected {
  double area;
  Vec2 centroid;
  Vec2 normal;  ///< from A to B
  bool hasCrossings;
  bool normalFlipsWithOrder = true;  ///< false for the +x fallback of coincident centres
};

/// Runs both kernels in both orders; `check` gets each result and whether A and B were
/// swapped, after the common checks against `expected` (to the given tolerances).
template <class Check>
void expectOverlap(const ConvexPolygon& a, Vec2 ca, const ConvexPolygon& b, Vec2 cb, const Expected& expected,
                   double areaTolerance, double pointTolerance, double normalTolerance, Check check) {
  const Outline oa(a);
  const Outline ob(b);
  for (const NamedKernel& k : kKernels) {
    for (const bool swapped : {false, true}) {
      SCOPED_TRACE(testing::Message() << k.name << (swapped ? " (B, A)" : " (A, B)"));
      Overlap o;
      const bool found =
          swapped ? k.kernel(ob.view(), cb, oa.view(), ca, o) : k.kernel(oa.view(), ca, ob.view(), cb, o);
      ASSERT_TRUE(found);
      const Vec2 normal = swapped && expected.normalFlipsWithOrder ? -expected.normal : expected.normal;
      EXPECT_NEAR(o.area, expected.area, areaTolerance);
      EXPECT_NEAR(o.centroid.x, expected.centroid.x, pointTolerance);
      EXPECT_NEAR(o.centroid.y, expected.centroid.y, pointTolerance);
      EXPECT_NEAR(o.normal.x, normal.x, normalTolerance);
      EXPECT_NEAR(o.normal.y, normal.y, normalTolerance);
      EXPECT_EQ(o.hasCrossings, expected.hasCrossings);
      check(o, swapped);
    }
  }
}

/// The two crossing points, as a set, are {p, q}.
void expectCrossings(const Overlap& o, Vec2 p, Vec2 q, double tolerance) {
  ASSERT_TRUE(o.hasCrossings);
  const bool direct = length(o.crossing[0] - p) <= tolerance && length(o.crossing[1] - q) <= tolerance;
  const bool reverse = length(o.crossing[0] - q) <= tolerance && length(o.crossing[1] - p) <= tolerance;
  EXPECT_TRUE(direct || reverse) << "crossings (" << o.crossing[0].x << ", " << o.crossing[0].y << ") and ("
                                 << o.crossing[1].x << ", " << o.crossing[1].y << ")";
}

TEST(ConvexOverlapDegenerate, CornerExactlyOnEdgeIsNoOverlap) {
  // A's top corner (L, 0) lies on B's bottom edge y = 0: the overlap is a point.
  const ConvexPolygon b = rectangle({0.0, 0.0}, {2 * L, 2 * L});
  const ConvexPolygon a = diamond({L, -L}, L);
  expectNoOverlap(a, {L, -L}, b, {L, L});
  // The same in the bed, where the coordinates are still exact (dyadic offset).
  const Vec2 bed{0.5, 0.75};
  expectNoOverlap(transformed(a, 0.0, bed), bed + Vec2{L, -L}, transformed(b, 0.0, bed), bed + Vec2{L, L});
}

TEST(ConvexOverlapDegenerate, CornerJustBeyondEdgeGivesTheTriangle) {
  // Pushed up by h, A's corner cuts the triangle (L-h, 0), (L+h, 0), (L, h) out of B:
  // area h^2, centroid (L, h/3), crossings at the two base corners, normal +y.
  const double h = L / 64;
  const ConvexPolygon b = rectangle({0.0, 0.0}, {2 * L, 2 * L});
  const ConvexPolygon a = diamond({L, -L + h}, L);
  const Expected expected{h * h, {L, h / 3}, {0.0, 1.0}, true};
  expectOverlap(a, {L, -L + h}, b, {L, L}, expected, 1e-15 * h * h, 1e-18, 0.0, [&](const Overlap& o, bool) {
    expectCrossings(o, {L - h, 0.0}, {L + h, 0.0}, 1e-18);
  });
  // Rounded coordinates in the bed: the same values to the rounding of positions ~1 m.
  const Vec2 bed{0.5, 0.7};
  const Expected inBed{h * h, bed + Vec2{L, h / 3}, {0.0, 1.0}, true};
  expectOverlap(transformed(a, 0.0, bed), bed + Vec2{L, -L + h}, transformed(b, 0.0, bed), bed + Vec2{L, L},
                inBed, 1e-10 * h * h, 1e-15, 1e-15, [&](const Overlap& o, bool) {
                  expectCrossings(o, bed + Vec2{L - h, 0.0}, bed + Vec2{L + h, 0.0}, 1e-15);
                });
}

TEST(ConvexOverlapDegenerate, EqualSquaresOverlappingInXHaveVerticalChord) {
  // Equal squares side by side, overlapping by 0.5 L in x: top and bottom edges are
  // coincident. The overlap is [1.5 L, 2 L] x [0, 2 L]; the crossing points are two
  // corners of it on one vertical line, so the normal is exactly horizontal.
  const ConvexPolygon a = rectangle({0.0, 0.0}, {2 * L, 2 * L});
  const ConvexPolygon b = rectangle({1.5 * L, 0.0}, {3.5 * L, 2 * L});
  const Expected expected{L * L, {1.75 * L, L}, {1.0, 0.0}, true};
  expectOverlap(a, {L, L}, b, {2.5 * L, L}, expected, 0.0, 0.0, 1e-15, [&](const Overlap& o, bool) {
    EXPECT_EQ(o.normal.y, 0.0);
    EXPECT_EQ(o.crossing[0].x, o.crossing[1].x);
    EXPECT_TRUE(o.crossing[0].x == 1.5 * L || o.crossing[0].x == 2 * L) << o.crossing[0].x;
    EXPECT_EQ(std::min(o.crossing[0].y, o.crossing[1].y), 0.0);
    EXPECT_EQ(std::max(o.crossing[0].y, o.crossing[1].y), 2 * L);
  });
}

TEST(ConvexOverlapDegenerate, SmallSquareFlushWithTopOfBigOne) {
  // Parallel overlapping edges: a square of side L overlaps the right side of a square
  // of side 2 L with their top edges coincident. Overlap [1.5 L, 2 L] x [L, 2 L], exact.
  // A's right edge crosses B's bottom edge at (2 L, L). Along the shared top segment the
  // outlines do not cross at one point: the kernels keep the coincident edge with the
  // label of the polygon passed first (it is clipped, and "on the line" counts as
  // inside), so the second crossing point is (2 L, 2 L) -- normal exactly +x -- when
  // the small square comes first, but (1.5 L, 2 L) -- normal tilted by atan(1/2) --
  // when the big one does. Both are corners of the overlap on both outlines; which one
  // is used depends on the argument order (see the report; equal squares, above, and
  // every non-coincident case do not depend on it).
  const ConvexPolygon big = rectangle({0.0, 0.0}, {2 * L, 2 * L});
  const ConvexPolygon small = rectangle({1.5 * L, L}, {2.5 * L, 2 * L});
  const Vec2 cBig{L, L};
  const Vec2 cSmall{2 * L, 1.5 * L};
  const double any = std::numeric_limits<double>::infinity();
  const Expected expected{0.5 * L * L, {1.75 * L, 1.5 * L}, {1.0, 0.0}, true};
  expectOverlap(big, cBig, small, cSmall, expected, 0.0, 0.0, any, [&](const Overlap& o, bool swapped) {
    const Vec2 towardsSecond = swapped ? cBig - cSmall : cSmall - cBig;
    EXPECT_GT(dot(o.normal, towardsSecond), 0.0);
    EXPECT_NEAR(length(o.normal), 1.0, 4 * kEps);
    const Vec2 chord = o.crossing[1] - o.crossing[0];
    EXPECT_EQ(dot(o.normal, chord), 0.0);
    if (swapped) {
      // Small square first: its top edge is kept, the chord is A's right edge.
      EXPECT_EQ(o.normal.x, -1.0);
      EXPECT_EQ(o.normal.y, 0.0);
      expectCrossings(o, {2 * L, L}, {2 * L, 2 * L}, 0.0);
    } else {
      expectCrossings(o, {2 * L, L}, {1.5 * L, 2 * L}, 0.0);
    }
  });
}

TEST(ConvexOverlapDegenerate, PolygonInsideTheOther) {
  // B lies strictly inside A: the overlap is B, the outlines never cross, and the
  // normal falls back to the centre line from (2L, 2L) to (2.5L, 1.5L).
  const ConvexPolygon a = rectangle({0.0, 0.0}, {4 * L, 4 * L});
  const ConvexPolygon b = rectangle({2 * L, L}, {3 * L, 2 * L});
  const Expected expected{L * L, {2.5 * L, 1.5 * L}, {std::sqrt(0.5), -std::sqrt(0.5)}, false};
  expectOverlap(a, {2 * L, 2 * L}, b, {2.5 * L, 1.5 * L}, expected, 0.0, 1e-18, 1e-15,
                [](const Overlap&, bool) {});
}

TEST(ConvexOverlapDegenerate, RandomGrainInsideWallBlock) {
  const ConvexPolygon grain = transformed(randomGrain(GrainShapeSettings{}, 8, 1), 0.4, {0.5, 0.7});
  const MassProperties m = massProperties(grain);
  const ConvexPolygon wall = rectangle({0.45, 0.68}, {0.56, 0.73});
  const Vec2 wallCentre{0.505, 0.705};
  const Vec2 line = Vec2{0.5, 0.7} - wallCentre;
  const Expected expected{m.area, m.centroid, (1.0 / length(line)) * line, false};
  expectOverlap(wall, wallCentre, grain, {0.5, 0.7}, expected, 1e-13 * m.area, 1e-15, 1e-15,
                [](const Overlap&, bool) {});
}

TEST(ConvexOverlapDegenerate, IdenticalPolygons) {
  // Every corner of each lies on the other's outline; the overlap is the polygon itself.
  // The centres coincide, so the normal is the documented fallback +x.
  for (std::uint64_t tag = 0; tag < 20; ++tag) {
    SCOPED_TRACE(tag);
    const ConvexPolygon grain = transformed(randomGrain(GrainShapeSettings{}, 9, tag), 1.3, {0.5, 0.7});
    const MassProperties m = massProperties(grain);
    const Expected expected{m.area, m.centroid, {1.0, 0.0}, false, /*normalFlipsWithOrder=*/false};
    expectOverlap(grain, {0.5, 0.7}, grain, {0.5, 0.7}, expected, 1e-14 * m.area, 1e-16, 0.0,
                  [](const Overlap& o, bool) {
                    EXPECT_TRUE(std::isfinite(o.normal.x) && std::isfinite(o.normal.y));
                    EXPECT_EQ(length(o.normal), 1.0);
                  });
  }
}

TEST(ConvexOverlapDegenerate, SquaresSharingAnEdgeDoNotOverlap) {
  expectNoOverlap(rectangle({0.0, 0.0}, {2 * L, 2 * L}), {L, L}, rectangle({2 * L, 0.0}, {4 * L, 2 * L}),
                  {3 * L, L});
  // Also with B shorter and shifted along the shared line, and with rounded coordinates
  // (the shared edge is the same double in both polygons).
  expectNoOverlap(rectangle({0.0, 0.0}, {2 * L, 2 * L}), {L, L}, rectangle({2 * L, 0.5 * L}, {3 * L, 3 * L}),
                  {2.5 * L, 1.75 * L});
  expectNoOverlap(rectangle({0.5, 0.7}, {0.51, 0.71}), {0.505, 0.705}, rectangle({0.51, 0.7}, {0.52, 0.71}),
                  {0.515, 0.705});
}

TEST(ConvexOverlapDegenerate, SquaresTouchingAtACornerDoNotOverlap) {
  expectNoOverlap(rectangle({0.0, 0.0}, {2 * L, 2 * L}), {L, L}, rectangle({2 * L, 2 * L}, {4 * L, 4 * L}),
                  {3 * L, 3 * L});
  expectNoOverlap(rectangle({0.5, 0.7}, {0.51, 0.71}), {0.505, 0.705}, rectangle({0.51, 0.71}, {0.52, 0.72}),
                  {0.515, 0.715});
  // A corner of a diamond on a corner of a square.
  expectNoOverlap(rectangle({0.0, 0.0}, {2 * L, 2 * L}), {L, L}, diamond({3 * L, 2 * L}, L), {3 * L, 2 * L});
}

TEST(ConvexOverlapDegenerate, SmallSquareFaceToFaceCentred) {
  // A small square pushed 1 mm into the right face of a big one, on its centre line, at
  // bed coordinates (rounded). By symmetry the contact point lies on the centre line and
  // the normal is exactly +x: the crossing points share their x, computed on A's edge.
  const Vec2 c{0.5, 0.7};
  const ConvexPolygon a = rectangle(c - Vec2{0.005, 0.005}, c + Vec2{0.005, 0.005});
  const Vec2 cb = c + Vec2{0.006, 0.0};
  const ConvexPolygon b = rectangle(cb - Vec2{0.002, 0.002}, cb + Vec2{0.002, 0.002});
  const Expected expected{0.001 * 0.004, {0.5045, 0.7}, {1.0, 0.0}, true};
  expectOverlap(a, c, b, cb, expected, 1e-12 * 4e-6, 1e-15, 1e-15, [&](const Overlap& o, bool) {
    EXPECT_EQ(o.normal.y, 0.0);
    EXPECT_EQ(o.crossing[0].x, o.crossing[1].x);
    EXPECT_NEAR(0.5 * (o.crossing[0].y + o.crossing[1].y), c.y, 1e-15);
  });
  // The same from above: normal exactly +y, contact point on x = c.x.
  const Vec2 cu = c + Vec2{0.0, 0.006};
  const ConvexPolygon u = rectangle(cu - Vec2{0.002, 0.002}, cu + Vec2{0.002, 0.002});
  const Expected above{0.001 * 0.004, {0.5, 0.7045}, {0.0, 1.0}, true};
  expectOverlap(a, c, u, cu, above, 1e-12 * 4e-6, 1e-15, 1e-15, [&](const Overlap& o, bool) {
    EXPECT_EQ(o.normal.x, 0.0);
    EXPECT_EQ(o.crossing[0].y, o.crossing[1].y);
  });
}

TEST(ConvexOverlapDegenerate, HexagramUsesFarthestCrossings) {
  // Two equilateral triangles of circum-radius R, one turned by 60 degrees, centres
  // offset slightly in x: the outlines cross six times. Centred, the overlap is the
  // regular hexagon of circum-radius R / sqrt(3), area (sqrt(3) / 2) R^2, and the
  // longest chords join opposite corners, 2 R / sqrt(3); the offset changes these by
  // O(offset). The chord used must be the longest one, as the quad reference finds it.
  const double r = 0.004;
  const double offset = 1e-7;
  const ConvexPolygon a = regularPolygon(3, r, 0.5 * kPi);
  const ConvexPolygon b = transformed(regularPolygon(3, r, -0.5 * kPi), 0.0, {offset, 0.0});
  const QuadOverlap quad = quadOverlap(a, b);
  EXPECT_NEAR(quad.area, 0.5 * std::sqrt(3.0) * r * r, 4 * offset * r);
  ASSERT_TRUE(quad.hasChord);
  EXPECT_NEAR(quad.chordLength, 2.0 * r / std::sqrt(3.0), 2 * offset);
  for (const NamedKernel& k : kKernels) {
    SCOPED_TRACE(k.name);
    const Outline oa(a);
    const Outline ob(b);
    Overlap o;
    ASSERT_TRUE(k.kernel(oa.view(), {0.0, 0.0}, ob.view(), {offset, 0.0}, o));
    EXPECT_NEAR(o.area, quad.area, 1e-14 * quad.area);
    EXPECT_NEAR(length(o.centroid - quad.centroid), 0.0, 1e-15 * r);
    ASSERT_TRUE(o.hasCrossings);
    EXPECT_NEAR(length(o.crossing[1] - o.crossing[0]), quad.chordLength, 1e-15 * r);
    Vec2 expected = perpendicular(quad.chordDirection);
    if (expected.x < 0.0) expected = -expected;
    EXPECT_NEAR(o.normal.x, expected.x, 1e-14);
    EXPECT_NEAR(o.normal.y, expected.y, 1e-14);
    EXPECT_GT(o.normal.x, 0.0);  // from A towards B, which is offset in +x
  }
}

}  // namespace
}  // namespace polydem
