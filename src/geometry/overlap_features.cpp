// A generic overlap from its four crossing edges (see overlap.hpp): proof that they
// still are the crossing edges, then the overlap polygon P, A's corners inside B, Q,
// B's corners inside A.
//
// The proof. P: A's edge entryA runs from strictly outside the line of B's edge entryB
// to strictly inside it, and B's edge from strictly inside A's edge line to strictly
// outside: the two segments cross at interior points, and A's outline enters B there.
// Q likewise with the roles of inside and outside swapped. The corners of A from P to Q
// strictly inside B and those of B from Q to P strictly inside A then make a closed
// curve lying on both outlines and inside both polygons, so (both being convex) it is
// the outline of the overlap. Every side test is a cross product of differences of
// world coordinates, the same numbers whichever path supplies the edges.
#include "geometry/overlap_features.hpp"

namespace polydem::detail {
namespace {

constexpr int kPolygonCapacity = 2 * kMaxPolygonCorners + 2;

/// Side of q relative to the directed line p0 -> p1: > 0 left (inside a
/// counter-clockwise outline), < 0 right.
inline double side(double p0x, double p0y, double p1x, double p1y, double qx, double qy) {
  return (p1x - p0x) * (qy - p0y) - (p1y - p0y) * (qx - p0x);
}

/// Whether (qx, qy) lies strictly inside the convex counter-clockwise polygon p. No
/// early exit: the loop is short and branch-free.
inline bool strictlyInside(PolygonView p, double qx, double qy) {
  bool inside = true;
  int k0 = p.count - 1;
  for (int k = 0; k < p.count; ++k) {
    inside &= side(p.x[k0], p.y[k0], p.x[k], p.y[k], qx, qy) > 0.0;
    k0 = k;
  }
  return inside;
}

struct Crossing {
  double sideA0, sideA1;  ///< A's edge ends relative to B's edge line
  double sideB0, sideB1;  ///< B's edge ends relative to A's edge line
};

inline Crossing crossingSides(PolygonView a, int i, PolygonView b, int j) {
  const int i1 = nextIndex(i, a.count);
  const int j1 = nextIndex(j, b.count);
  return {side(b.x[j], b.y[j], b.x[j1], b.y[j1], a.x[i], a.y[i]),
          side(b.x[j], b.y[j], b.x[j1], b.y[j1], a.x[i1], a.y[i1]),
          side(a.x[i], a.y[i], a.x[i1], a.y[i1], b.x[j], b.y[j]),
          side(a.x[i], a.y[i], a.x[i1], a.y[i1], b.x[j1], b.y[j1])};
}

/// The crossing point on A's edge i, relative to `origin`.
inline Vec2 crossingPoint(PolygonView a, int i, const Crossing& c, Vec2 origin) {
  const int i1 = nextIndex(i, a.count);
  const double t = c.sideA0 / (c.sideA0 - c.sideA1);
  return {(a.x[i] - origin.x) + t * (a.x[i1] - a.x[i]), (a.y[i] - origin.y) + t * (a.y[i1] - a.y[i])};
}

}  // namespace

bool overlapFromCrossingEdges(PolygonView a, Vec2 centreA, PolygonView b, Vec2 centreB, CrossingEdges edges,
                              Overlap& out) {
  const Crossing entry = crossingSides(a, edges.entryA, b, edges.entryB);
  if (!(entry.sideA0 < 0.0 && entry.sideA1 > 0.0 && entry.sideB0 > 0.0 && entry.sideB1 < 0.0)) return false;
  const Crossing exit = crossingSides(a, edges.exitA, b, edges.exitB);
  if (!(exit.sideA0 > 0.0 && exit.sideA1 < 0.0 && exit.sideB0 < 0.0 && exit.sideB1 > 0.0)) return false;

  // Coordinates relative to the start of B's entry edge, a corner at the overlap.
  const Vec2 origin{b.x[edges.entryB], b.y[edges.entryB]};
  double x[kPolygonCapacity];
  double y[kPolygonCapacity];
  int n = 0;
  const Vec2 p = crossingPoint(a, edges.entryA, entry, origin);
  x[n] = p.x, y[n++] = p.y;
  bool chainsInside = true;
  for (int i = edges.entryA; i != edges.exitA;) {
    i = nextIndex(i, a.count);
    chainsInside &= strictlyInside(b, a.x[i], a.y[i]);
    x[n] = a.x[i] - origin.x, y[n++] = a.y[i] - origin.y;
  }
  const Vec2 q = crossingPoint(a, edges.exitA, exit, origin);
  x[n] = q.x, y[n++] = q.y;
  for (int j = edges.exitB; j != edges.entryB;) {
    j = nextIndex(j, b.count);
    chainsInside &= strictlyInside(a, b.x[j], b.y[j]);
    x[n] = b.x[j] - origin.x, y[n++] = b.y[j] - origin.y;
  }
  if (!chainsInside) return false;

  double twiceArea = 0.0;
  Vec2 centroid;
  fanAreaAndCentroid(x, y, n, twiceArea, centroid);
  if (!(twiceArea > 0.0)) return false;
  finishOverlap(twiceArea, centroid, p, q, origin, centreA, centreB - centreA, out);
  return true;
}

}  // namespace polydem::detail
