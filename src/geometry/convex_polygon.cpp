#include "geometry/convex_polygon.hpp"

#include "geometry/random.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace polydem {

MassProperties massProperties(const ConvexPolygon& polygon) {
  // Triangle fan from the first corner: coordinates relative to a corner keep the
  // products small, which matters for polygons far from the origin (walls).
  const auto& v = polygon.vertices;
  const std::size_t n = v.size();
  MassProperties result;
  if (n < 3) return result;
  const Vec2 origin = v[0];
  double twiceArea = 0.0;
  Vec2 centroidSum;
  double polarSum = 0.0;  // 12 * J about `origin`
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Vec2 a = v[i] - origin;
    const Vec2 b = v[i + 1] - origin;
    const double c = cross(a, b);
    twiceArea += c;
    centroidSum += c * (a + b);
    polarSum += c * (dot(a, a) + dot(a, b) + dot(b, b));
  }
  result.area = 0.5 * twiceArea;
  const Vec2 localCentroid = (1.0 / (3.0 * twiceArea)) * centroidSum;
  result.centroid = origin + localCentroid;
  // Parallel-axis theorem from the corner to the centroid.
  result.polarMomentOfArea = polarSum / 12.0 - result.area * lengthSquared(localCentroid);
  return result;
}

double boundingRadius(const ConvexPolygon& polygon, Vec2 centre) {
  double r2 = 0.0;
  for (const Vec2& p : polygon.vertices) r2 = std::max(r2, lengthSquared(p - centre));
  return std::sqrt(r2);
}

bool isStrictlyConvexCounterClockwise(const ConvexPolygon& polygon) {
  const auto& v = polygon.vertices;
  const std::size_t n = v.size();
  if (n < 3) return false;
  double turning = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 e0 = v[(i + 1) % n] - v[i];
    const Vec2 e1 = v[(i + 2) % n] - v[(i + 1) % n];
    if (cross(e0, e1) <= 0.0) return false;
    turning += std::atan2(cross(e0, e1), dot(e0, e1));
  }
  // A star-shaped walk turns by 4 pi or more; a simple convex polygon by exactly 2 pi.
  return std::abs(turning - 2.0 * std::numbers::pi) < 1e-6;
}

ConvexPolygon centredOnCentroid(const ConvexPolygon& polygon) {
  const Vec2 c = massProperties(polygon).centroid;
  ConvexPolygon result = polygon;
  for (Vec2& p : result.vertices) p -= c;
  return result;
}

ConvexPolygon transformed(const ConvexPolygon& polygon, double angle, Vec2 offset) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  ConvexPolygon result;
  result.vertices.reserve(polygon.vertices.size());
  for (const Vec2& p : polygon.vertices)
    result.vertices.push_back({offset.x + c * p.x - s * p.y, offset.y + s * p.x + c * p.y});
  return result;
}

ConvexPolygon rectangle(Vec2 lo, Vec2 hi) {
  return ConvexPolygon{{{lo.x, lo.y}, {hi.x, lo.y}, {hi.x, hi.y}, {lo.x, hi.y}}};
}

ConvexPolygon regularPolygon(int corners, double radius, double phase) {
  ConvexPolygon result;
  for (int i = 0; i < corners; ++i) {
    const double a = phase + 2.0 * std::numbers::pi * i / corners;
    result.vertices.push_back({radius * std::cos(a), radius * std::sin(a)});
  }
  return result;
}

namespace {

/// The random-angles rule: sorted uniform angles on the circle. Draws whose corners leave
/// an angular gap of 180 degrees or more are rejected, since the circle would then not be
/// the shape's circum-circle.
ConvexPolygon cornersAtRandomAngles(SplitMix64& rng, int corners, double radius) {
  constexpr double twoPi = 2.0 * std::numbers::pi;
  std::vector<double> angles(static_cast<std::size_t>(corners));
  for (;;) {
    for (double& a : angles) a = twoPi * rng.uniform();
    std::sort(angles.begin(), angles.end());
    double largestGap = angles.front() + twoPi - angles.back();
    bool duplicate = false;
    for (std::size_t i = 1; i < angles.size(); ++i) {
      largestGap = std::max(largestGap, angles[i] - angles[i - 1]);
      // Corners closer than 1e-6 rad would make a needle edge: draw again.
      duplicate = duplicate || angles[i] - angles[i - 1] < 1e-6;
    }
    if (largestGap < std::numbers::pi && !duplicate) break;
  }
  ConvexPolygon polygon;
  polygon.vertices.reserve(angles.size());
  for (double a : angles) polygon.vertices.push_back({radius * std::cos(a), radius * std::sin(a)});
  return polygon;
}

// Short half-axis of the ellipse rule: (kShortAxisMin + kShortAxisSpan u) R.
constexpr double kShortAxisMin = 0.8;
constexpr double kShortAxisSpan = 0.2;

/// The authors' rule: equal parametric angles on an ellipse (long half-axis R along x,
/// the first corner on it, so R is the circum-radius), then a random turn.
ConvexPolygon cornersOnEllipse(SplitMix64& rng, int corners, double radius) {
  const double shortAxis = (kShortAxisMin + kShortAxisSpan * rng.uniform()) * radius;
  const double turn = 2.0 * std::numbers::pi * rng.uniform();
  const double c = std::cos(turn);
  const double s = std::sin(turn);
  ConvexPolygon polygon;
  polygon.vertices.reserve(static_cast<std::size_t>(corners));
  for (int k = 0; k < corners; ++k) {
    const double t = 2.0 * std::numbers::pi * k / corners;
    const double x = radius * std::cos(t);
    const double y = shortAxis * std::sin(t);
    polygon.vertices.push_back({c * x - s * y, s * x + c * y});
  }
  return polygon;
}

}  // namespace

ConvexPolygon randomGrain(const GrainShapeSettings& settings, std::uint64_t seed, std::uint64_t tag) {
  SplitMix64 rng = SplitMix64::forStream(seed, tag);
  const int corners = rng.uniformInt(settings.minCorners, settings.maxCorners);
  const double radius =
      settings.meanRadius * rng.uniform(1.0 - settings.radiusSpread, 1.0 + settings.radiusSpread);
  const ConvexPolygon polygon = settings.rule == GrainShapeRule::RandomAngles
                                    ? cornersAtRandomAngles(rng, corners, radius)
                                    : cornersOnEllipse(rng, corners, radius);
  return centredOnCentroid(polygon);
}

double expectedEllipseGrainArea(const GrainShapeSettings& settings) {
  // E[R^2] for R uniform in [1 - s, 1 + s] r_mean; E[b/a] = 0.9; corner count uniform.
  const double s = settings.radiusSpread;
  const double meanSquareRadius = settings.meanRadius * settings.meanRadius * (1.0 + s * s / 3.0);
  double polygonFactor = 0.0;
  for (int n = settings.minCorners; n <= settings.maxCorners; ++n)
    polygonFactor += 0.5 * n * std::sin(2.0 * std::numbers::pi / n);
  polygonFactor /= settings.maxCorners - settings.minCorners + 1;
  return polygonFactor * (kShortAxisMin + 0.5 * kShortAxisSpan) * meanSquareRadius;
}

double secondMomentAspectRatio(const ConvexPolygon& polygon) {
  // Second moments of area about the centroid by the triangle fan from the centroid.
  const Vec2 centre = massProperties(polygon).centroid;
  double xx = 0.0, yy = 0.0, xy = 0.0;
  const std::size_t n = polygon.vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = polygon.vertices[i] - centre;
    const Vec2 q = polygon.vertices[(i + 1) % n] - centre;
    const double cross = p.x * q.y - q.x * p.y;
    xx += cross * (p.x * p.x + p.x * q.x + q.x * q.x);
    yy += cross * (p.y * p.y + p.y * q.y + q.y * q.y);
    xy += cross * (2.0 * p.x * p.y + p.x * q.y + q.x * p.y + 2.0 * q.x * q.y);
  }
  // The common factors (1/12, 1/24) cancel in the ratio once xy is scaled to match.
  xy *= 0.5;
  const double mean = 0.5 * (xx + yy);
  const double deviation = std::sqrt(0.25 * (xx - yy) * (xx - yy) + xy * xy);
  return std::sqrt((mean - deviation) / (mean + deviation));
}

const char* grainShapeRuleName(GrainShapeRule rule) {
  return rule == GrainShapeRule::RandomAngles ? "random-angles" : "ellipse";
}

bool parseGrainShapeRule(const std::string& name, GrainShapeRule& rule) {
  if (name == "ellipse")
    rule = GrainShapeRule::Ellipse;
  else if (name == "random-angles")
    rule = GrainShapeRule::RandomAngles;
  else
    return false;
  return true;
}

}  // namespace polydem
