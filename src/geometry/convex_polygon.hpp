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
#include <string>
#include <vector>

namespace polydem {

struct ConvexPolygon {
  std::vector<Vec2> vertices;  ///< counter-clockwise, no repeated closing vertex
};

struct MassProperties {
  double area = 0.0;               ///< m^2
  Vec2 centroid;                   ///< m, in the polygon's own frame
  double polarMomentOfArea = 0.0;  ///< m^4, about the centroid; times rho gives I in kg m^2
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

/// How a grain's corners are placed (the paper leaves it open; the authors' programs fix it).
enum class GrainShapeRule : std::uint8_t {
  /// The authors' own programs: n corners at equal parametric angles 2 pi k / n on an
  /// ellipse with long half-axis R and short half-axis (0.8 + 0.2 u) R, u uniform in
  /// [0, 1], turned by a random angle. Mean area about 0.89 pi r_mean^2.
  Ellipse = 0,
  /// The random-angles rule, kept for comparison: n corners at sorted uniform random
  /// angles on the circle of radius R. Makes slivers (mean area about 0.80 pi r_mean^2).
  RandomAngles = 1,
};

struct GrainShapeSettings {
  int minCorners = 6;
  int maxCorners = 13;
  double meanRadius = 0.005;  ///< r_mean (m)
  double radiusSpread = 0.5;  ///< circum-radius uniform in [1 - s, 1 + s] r_mean
  GrainShapeRule rule = GrainShapeRule::Ellipse;
};

/// Expected mean area of grains drawn by `settings` (m^2), from the rule's closed form:
/// an n-gon at equal parametric angles on an ellipse is the affine image of the regular
/// n-gon, area (n/2) a b sin(2 pi / n). Only for GrainShapeRule::Ellipse (the random-angle
/// rule has no simple closed form); used by tests and to size beds.
double expectedEllipseGrainArea(const GrainShapeSettings& settings);

/// A random grain of the paper's kind (section "Methodology"): n corners (uniform in
/// [minCorners, maxCorners]), circum-radius R (uniform in the spread), corners placed by
/// `settings.rule`. The result is centred on its centroid; its largest corner distance
/// from the centroid is R for the ellipse rule. The stream is keyed by (seed, tag):
/// reproducible and independent of generation order.
ConvexPolygon randomGrain(const GrainShapeSettings& settings, std::uint64_t seed, std::uint64_t tag);

/// Aspect ratio of a polygon from its second moments of area about the centroid:
/// sqrt(smaller / larger principal moment), 1 for a regular polygon, b/a for a polygon
/// inscribed in an ellipse at equal parametric angles.
double secondMomentAspectRatio(const ConvexPolygon& polygon);

/// Name of a shape rule in configuration files ("ellipse", "random-angles"), and back;
/// parseGrainShapeRule returns false for an unknown name.
const char* grainShapeRuleName(GrainShapeRule rule);
bool parseGrainShapeRule(const std::string& name, GrainShapeRule& rule);

}  // namespace polydem
