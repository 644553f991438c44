// Convex polygons: mass properties and the random grain shapes of the paper.
//
// A ConvexPolygon is a list of corners in counter-clockwise order. Grains are stored
// in their body frame, with the centroid at the origin, so that the world position of
// a grain is the position of its centre of mass and rotation needs no offset.
// Mass and moment of inertia come from the polygon itself (triangle fan), never from
// a disc of the same radius: the paper's grains are up to 50 % off a circle.
#pragma once

#include <polydem/vec2.hpp>

#include <cstdint>
#include <vector>

namespace polydem {

struct ConvexPolygon {
  std::vector<Vec2> vertices;  ///< counter-clockwise, no repeated closing vertex
};

struct MassProperties {
  double area = 0.0;              ///< m^2
  Vec2 centroid;                  ///< m, in the polygon's own frame
  double polarMomentOfArea = 0.0; ///< m^4, about the centroid; times rho gives I in kg m^2
};

/// Exact area, centroid and second polar moment of area about the centroid.
MassProperties massProperties(const ConvexPolygon& polygon);

/// Largest distance of a corner from `centre` (m).
double boundingRadius(const ConvexPolygon& polygon, Vec2 centre);

/// True when the corners are counter-clockwise and every turn is strictly convex
/// (collinear corners are rejected: they add work and nothing else).
bool isStrictlyConvexCounterClockwise(const ConvexPolygon& polygon);

/// The same polygon moved so that its centroid is the origin.
ConvexPolygon centredOnCentroid(const ConvexPolygon& polygon);

/// The polygon turned by `angle` (rad) about the origin and moved by `offset`.
ConvexPolygon transformed(const ConvexPolygon& polygon, double angle, Vec2 offset);

/// Axis-aligned rectangle [lo.x, hi.x] x [lo.y, hi.y] as a polygon.
ConvexPolygon rectangle(Vec2 lo, Vec2 hi);

/// Regular n-gon with circum-radius `radius` centred on the origin, first corner at `phase`.
ConvexPolygon regularPolygon(int corners, double radius, double phase = 0.0);

struct GrainShapeSettings {
  int minCorners = 6;
  int maxCorners = 13;
  double meanRadius = 0.005;        ///< r_mean (m)
  double radiusSpread = 0.5;        ///< circum-radius uniform in [1 - s, 1 + s] r_mean
};

/// A random grain as SPEC.md section 1 defines it: n corners (uniform in
/// [minCorners, maxCorners]) on a circle of radius R (uniform in the spread) at sorted
/// uniform angles; draws whose corners leave an angular gap of 180 degrees or more are
/// rejected, since the circle would then not be the shape's circum-circle. The result
/// is centred on its centroid. The stream is keyed by (seed, tag): reproducible and
/// independent of generation order.
ConvexPolygon randomGrain(const GrainShapeSettings& settings, std::uint64_t seed, std::uint64_t tag);

}  // namespace polydem
