// Overlap of two convex polygons: area, centroid, the outline crossing points and the
// contact normal they define. This is the innermost kernel of the engine.
//
// Method. Let d = c_B - c_A be the line between the centres. Project both outlines on
// d: if A's largest projection is below B's smallest, d separates them and the pair is
// rejected after n_A + n_B dot products (most non-touching candidates of a dense
// packing end here). Otherwise the overlap lies in the slab between those two values,
// so only the chain of A's corners at or beyond B's smallest projection (plus one corner
// on each side) and the chain of B's corners at or before A's largest projection can
// take part. The A-chain is clipped (Sutherland-Hodgman) by the edges of the B-chain:
// a few corners against a few lines instead of n_A x n_B.
//
// Every vertex of the clipped polygon remembers whether the edge arriving at it lies
// on A's outline or on a clipping line of B. Where the label changes, A's and B's
// outlines cross: those are the two crossing points whose line is the contact tangent
// (SPEC.md section 1). The labels are combinatorial, so a corner lying exactly on an
// edge or two coincident edges do not make the crossing points jump.
//
// Degenerate cases: a vertex on a clipping line counts as inside, so coincident edges
// survive once and zero-area touching gives area 0 (no contact). When the outlines do
// not cross (one polygon inside the other, identical polygons) the normal falls back to
// the centre line, and to +x when the centres coincide. With more than two crossings
// (deep overlaps of a star-of-David kind) the two farthest apart are used.
//
// Rejected designs: clipping all of A by all of B (kept below as the reference twin:
// about 5x slower on DEM-like pairs); O'Rourke's edge-chasing intersection (faster in
// theory but fragile exactly in the degenerate cases DEM produces all the time).
#pragma once

#include <polydem/vec2.hpp>

namespace polydem {

/// Largest corner count a polygon may have (grains have at most 13; walls 4).
inline constexpr int kMaxPolygonCorners = 64;

/// Corners of a polygon in world coordinates, counter-clockwise, as parallel arrays.
struct PolygonView {
  const double* x = nullptr;
  const double* y = nullptr;
  int count = 0;
};

struct Overlap {
  double area = 0.0;      ///< m^2
  Vec2 centroid;          ///< m, world frame
  Vec2 normal;            ///< unit, from A towards B
  Vec2 crossing[2];       ///< outline crossing points (m); valid when hasCrossings
  bool hasCrossings = false;
};

/// Overlap of A and B (centres of mass c_A, c_B). Returns false, leaving `out`
/// untouched, when the polygons do not overlap with positive area.
bool convexOverlap(PolygonView a, Vec2 centreA, PolygonView b, Vec2 centreB, Overlap& out);

/// The same result from plain Sutherland-Hodgman clipping of all of A by all of B,
/// with no early rejection. Reference twin for tests and benchmarks.
bool convexOverlapFullClip(PolygonView a, Vec2 centreA, PolygonView b, Vec2 centreB, Overlap& out);

}  // namespace polydem
