#include "formats/lammps_data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace polydem {
namespace {

// SI -> mm, g, ms.
constexpr double kLength = 1e3;  // m -> mm
constexpr double kMass = 1e3;    // kg -> g
constexpr double kTime = 1e3;    // s -> ms
constexpr double kInertia = kMass * kLength * kLength;
constexpr double kVelocity = kLength / kTime;  // m/s -> mm/ms (= 1)
constexpr double kAngularMomentum = kInertia / kTime;

/// Outward unit normal of the edge from a to b of a counter-clockwise polygon.
Vec2 outwardNormal(Vec2 a, Vec2 b) {
  const Vec2 d = b - a;
  return (1.0 / length(d)) * Vec2{d.y, -d.x};
}

/// Second moments of area about the origin: int x^2, int y^2, int xy (m^4), triangle fan.
struct AreaMoments {
  double xx = 0.0, yy = 0.0, xy = 0.0;
};
AreaMoments areaMoments(const ConvexPolygon& p) {
  AreaMoments m;
  const std::size_t n = p.vertices.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = p.vertices[k];
    const Vec2 b = p.vertices[(k + 1) % n];
    const double c = cross(a, b);
    m.xx += (a.x * a.x + a.x * b.x + b.x * b.x) * c / 12.0;
    m.yy += (a.y * a.y + a.y * b.y + b.y * b.y) * c / 12.0;
    m.xy += (a.x * b.y + 2.0 * a.x * a.y + 2.0 * b.x * b.y + b.x * a.y) * c / 24.0;
  }
  return m;
}

/// One printf-formatted line into `out` (at most 255 characters; the format is checked
/// by the compiler).
__attribute__((format(printf, 2, 3))) void line(std::ostream& out, const char* format, ...) {
  char text[256];
  std::va_list values;
  va_start(values, format);
  const int length = std::vsnprintf(text, sizeof(text), format, values);
  va_end(values);
  if (length < 0) return;
  out.write(text, std::min<std::streamsize>(length, static_cast<std::streamsize>(sizeof(text) - 1)));
}

}  // namespace

double smallestEdgeDistance(const ConvexPolygon& polygon) {
  double smallest = std::numeric_limits<double>::infinity();
  const std::size_t n = polygon.vertices.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = polygon.vertices[k];
    smallest = std::min(smallest, dot(a, outwardNormal(a, polygon.vertices[(k + 1) % n])));
  }
  return smallest;
}

ConvexPolygon insetForRounding(const ConvexPolygon& outline, double radius, bool* exact) {
  const std::size_t n = outline.vertices.size();
  // Exact inset: corner k lies where the lines of its two edges, each moved inwards by
  // r, cross: v - r (n_in + n_out) / (1 + n_in . n_out).
  ConvexPolygon inset;
  inset.vertices.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 previous = outline.vertices[(k + n - 1) % n];
    const Vec2 corner = outline.vertices[k];
    const Vec2 next = outline.vertices[(k + 1) % n];
    const Vec2 nIn = outwardNormal(previous, corner);
    const Vec2 nOut = outwardNormal(corner, next);
    inset.vertices.push_back(corner - (radius / (1.0 + dot(nIn, nOut))) * (nIn + nOut));
  }
  // Valid unless an edge vanished, which shows as an edge turned against its original.
  bool valid = isStrictlyConvexCounterClockwise(inset);
  for (std::size_t k = 0; valid && k < n; ++k) {
    const Vec2 before = outline.vertices[(k + 1) % n] - outline.vertices[k];
    const Vec2 after = inset.vertices[(k + 1) % n] - inset.vertices[k];
    valid = dot(before, after) > 0.0;
  }
  if (exact) *exact = valid;
  if (valid) return inset;
  // Scaled by s = 1 - r/d_min: edge k ends at distance d_k s + r <= d_k from the
  // origin, since r <= r d_k / d_min.
  const double scale = 1.0 - radius / smallestEdgeDistance(outline);
  if (!(scale > 0.0)) throw std::invalid_argument("rounding radius larger than the grain");
  ConvexPolygon scaled;
  scaled.vertices.reserve(n);
  for (const Vec2& v : outline.vertices) scaled.vertices.push_back(scale * v);
  return scaled;
}

LammpsDataSummary writeLammpsBodyData(std::ostream& out, const World& world, const LammpsBox& box,
                                      const LammpsDataSettings& settings) {
  if (!(box.xhi > box.xlo && box.yhi > box.ylo)) throw std::invalid_argument("LAMMPS box is empty");
  std::vector<std::uint32_t> grains;
  for (std::uint32_t tag : world.tags()) {
    const BodyState b = world.body(tag);
    if (b.motion == Motion::Driven)
      throw std::invalid_argument("body " + std::to_string(tag) +
                                  " is driven: the LAMMPS bed has no driven bodies");
    if (b.motion != Motion::Dynamic) continue;
    if (b.position.x < box.xlo || b.position.x > box.xhi || b.position.y < box.ylo || b.position.y > box.yhi)
      throw std::invalid_argument("grain " + std::to_string(tag) + " lies outside the LAMMPS box");
    grains.push_back(tag);
  }
  std::sort(grains.begin(), grains.end());
  const std::size_t count = grains.size();

  line(out, "polydem bed: %zu grains; units mm g ms (LAMMPS units lj as scaled SI)\n\n", count);
  line(out, "%zu atoms\n%zu bodies\n1 atom types\n\n", count, count);
  line(out, "%.17g %.17g xlo xhi\n", box.xlo * kLength, box.xhi * kLength);
  line(out, "%.17g %.17g ylo yhi\n", box.ylo * kLength, box.yhi * kLength);
  line(out, "-5 5 zlo zhi\n\nAtoms # body\n\n");
  // atom-ID atom-type bodyflag mass x y z
  for (std::size_t id = 0; id < count; ++id) {
    const BodyState b = world.body(grains[id]);
    line(out, "%zu 1 1 %.17g %.17g %.17g 0\n", id + 1, b.mass * kMass, b.position.x * kLength,
         b.position.y * kLength);
  }
  // atom-ID vx vy vz lx ly lz (angular momentum, not velocity)
  line(out, "\nVelocities\n\n");
  for (std::size_t id = 0; id < count; ++id) {
    const BodyState b = world.body(grains[id]);
    line(out, "%zu %.17g %.17g 0 0 0 %.17g\n", id + 1, b.velocity.x * kVelocity, b.velocity.y * kVelocity,
         b.momentOfInertia * b.angularVelocity * kAngularMomentum);
  }
  // atom-ID Ninteger Ndouble; the corner count; inertia ixx iyy izz ixy ixz iyz in the
  // box frame; corners relative to the centre of mass; the rounding diameter.
  line(out, "\nBodies\n\n");
  LammpsDataSummary summary;
  summary.bodies = count;
  for (std::size_t id = 0; id < count; ++id) {
    const BodyState b = world.body(grains[id]);
    ConvexPolygon outline = world.worldShape(grains[id]);
    for (Vec2& v : outline.vertices) v -= b.position;
    const double radius = settings.roundingFraction * smallestEdgeDistance(outline);
    bool exact = true;
    const ConvexPolygon corners = insetForRounding(outline, radius + settings.extraInset, &exact);
    if (!exact) ++summary.scaledInsets;
    const AreaMoments m = areaMoments(outline);
    const double density = b.mass / b.area;
    const double ixx = density * m.yy * kInertia;
    const double iyy = density * m.xx * kInertia;
    const double ixy = -density * m.xy * kInertia;
    const std::size_t n = corners.vertices.size();
    line(out, "%zu 1 %zu\n%zu\n", id + 1, 6 + 3 * n + 1, n);
    line(out, "%.17g %.17g %.17g %.17g 0 0\n", ixx, iyy, ixx + iyy, ixy);
    for (const Vec2& v : corners.vertices) line(out, "%.17g %.17g 0\n", v.x * kLength, v.y * kLength);
    line(out, "%.17g\n", 2.0 * radius * kLength);
  }
  return summary;
}

}  // namespace polydem
