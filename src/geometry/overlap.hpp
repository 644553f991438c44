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
// (Matuttis & Chen 2014). The labels are combinatorial, so a corner lying exactly on an
// edge or two coincident edges do not make the crossing points jump.
//
// Degenerate cases: a vertex on a clipping line counts as inside, so coincident edges
// survive once and zero-area touching gives area 0 (no contact). When the outlines do
// not cross (one polygon inside the other, identical polygons) the normal falls back to
// the centre line, and to +x when the centres coincide. With more than two crossings
// (deep overlaps of a star-of-David kind) the two farthest apart are used.
//
// Generic overlaps (src/geometry/overlap_features.cpp). When the outlines cross exactly
// twice, at interior points of the edges, the overlap is fixed by four edge indices: P,
// where A's outline enters B, Q, where it leaves, and the corners between (A's inside B
// from P to Q, B's inside A from Q to P). Such overlaps are always measured from those
// features, whichever path found them, so that a persistent contact can re-use last
// step's features (two strict segment crossings and the chain corners' insideness prove
// they still hold: the closed curve they bound lies in both outlines, so it is the
// outline of the overlap) and still get the very bits the full search would give.
//
// Rejected designs: clipping all of A by all of B (kept below as the reference twin:
// about 5x slower on DEM-like pairs); O'Rourke's edge-chasing intersection (faster in
// theory but fragile exactly in the degenerate cases DEM produces all the time).
#pragma once

#include <polydem/vec2.hpp>

#include <cstdint>

namespace polydem {

/// Largest corner count a polygon may have (grains have at most 13; walls 4).
inline constexpr int kMaxPolygonCorners = 64;

/// Corners of a polygon in world coordinates, counter-clockwise, as parallel arrays.
/// Passed by reference across translation units: by value it is copied through memory,
/// and the copy's 8-byte read of `count` and the padding after it cannot be forwarded
/// from the 4-byte store that just wrote `count` (a store-forwarding stall: a fifth of
/// the pair loop's own samples in `perf`, 7-10 % of a step).
struct PolygonView {
  const double* x = nullptr;
  const double* y = nullptr;
  int count = 0;
};

struct Overlap {
  double area = 0.0;  ///< m^2
  Vec2 centroid;      ///< m, world frame
  Vec2 normal;        ///< unit, from A towards B
  Vec2 crossing[2];   ///< outline crossing points (m); valid when hasCrossings
  bool hasCrossings = false;
};

/// What one evaluation of a pair learned, so that the next (the bodies have barely
/// moved) can start there instead of searching (Box2D caches a separating axis and the
/// contact features for the same reason). Eight bytes without padding: it is part of the
/// checkpointed contact history. Edge i runs from corner i to corner i + 1.
struct OverlapCache {
  enum Kind : std::uint8_t {
    kUnknown = 0,
    /// A generic overlap: A's outline, running counter-clockwise, enters B where A's edge
    /// `entryA` crosses B's edge `entryB` and leaves it where `exitA` crosses `exitB`.
    kTouching = 1,
    kSeparatedByEdgeOfA = 2,  ///< A's edge `edge` has all of B strictly outside
    kSeparatedByEdgeOfB = 3,  ///< B's edge `edge` has all of A strictly outside
  };
  std::uint8_t kind = kUnknown;
  std::uint8_t entryA = 0, entryB = 0, exitA = 0, exitB = 0;
  std::uint8_t edge = 0;     ///< separated: the separating edge
  std::uint8_t support = 0;  ///< separated: the other polygon's corner nearest that edge
  std::uint8_t unused = 0;
};
static_assert(sizeof(OverlapCache) == 8);

/// Overlap of A and B (centres of mass c_A, c_B). Returns false, leaving `out`
/// untouched, when the polygons do not overlap with positive area.
bool convexOverlap(const PolygonView& a, Vec2 centreA, const PolygonView& b, Vec2 centreB, Overlap& out);

/// The same result (bit for bit, except within rounding of a degenerate configuration),
/// starting from what `cache` remembers of the pair and updating it: a persistent contact whose crossing
/// edges are unchanged costs two segment crossings and a small polygon, a separated pair a walk of two or
/// three corners along a cached separating edge. Anything else takes convexOverlap's path.
bool convexOverlapCached(const PolygonView& a, Vec2 centreA, const PolygonView& b, Vec2 centreB,
                         OverlapCache& cache, Overlap& out);

/// The same result from plain Sutherland-Hodgman clipping of all of A by all of B,
/// with no early rejection. Reference twin for tests and benchmarks.
bool convexOverlapFullClip(const PolygonView& a, Vec2 centreA, const PolygonView& b, Vec2 centreB,
                           Overlap& out);

}  // namespace polydem
