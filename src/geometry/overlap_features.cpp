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
// the outline of the overlap. A corner is inside the other polygon when it is inside
// the triangle of that polygon's centre and one of its edges. Every side test is a cross product of
// differences of world coordinates, the same numbers whichever path supplies the edges.
#include "geometry/overlap_features.hpp"

namespace polydem::detail {
namespace {

constexpr int kPolygonCapacity = 2 * kMaxPolygonCorners + 2;

/// Side of q relative to the directed line p0 -> p1: > 0 left (inside a
/// counter-clockwise outline), < 0 right.
inline double side(double p0x, double p0y, double p1x, double p1y, double qx, double qy) {
  return (p1x - p0x) * (qy - p0y) - (p1y - p0y) * (qx - p0x);
}

/// Whether (qx, qy) lies strictly inside the convex counter-clockwise polygon p with
/// `centre` strictly inside it. The rays from the centre through the corners cut p into
/// triangles; a walk from the triangle of edge `start` (the edge of a crossing, next to
/// the point) finds the one whose angle holds the point, usually at once, and the
/// point is inside p if it is inside that triangle's edge: three or four side tests
/// instead of one per edge.
inline bool strictlyInside(const PolygonView& p, Vec2 centre, int start, double qx, double qy) {
  const double dx = qx - centre.x;
  const double dy = qy - centre.y;
  // > 0 when the point lies counter-clockwise of the ray through corner k.
  const auto ofRay = [&](int k) { return (p.x[k] - centre.x) * dy - (p.y[k] - centre.y) * dx; };
  int k = start;
  int k1 = nextIndex(k, p.count);
  int steps = 0;
  if (ofRay(k) >= 0.0) {
    while (ofRay(k1) >= 0.0) {
      if (++steps == p.count) return false;  // no sector: the point is at the centre
      k = k1, k1 = nextIndex(k1, p.count);
    }
  } else {
    do {
      if (++steps == p.count) return false;
      k1 = k, k = previousIndex(k, p.count);
    } while (ofRay(k) < 0.0);
  }
  return side(p.x[k], p.y[k], p.x[k1], p.y[k1], qx, qy) > 0.0;
}

struct Crossing {
  double sideA0, sideA1;  ///< A's edge ends relative to B's edge line
  double sideB0, sideB1;  ///< B's edge ends relative to A's edge line
};

inline Crossing crossingSides(const PolygonView& a, int i, const PolygonView& b, int j) {
  const int i1 = nextIndex(i, a.count);
  const int j1 = nextIndex(j, b.count);
  return {side(b.x[j], b.y[j], b.x[j1], b.y[j1], a.x[i], a.y[i]),
          side(b.x[j], b.y[j], b.x[j1], b.y[j1], a.x[i1], a.y[i1]),
          side(a.x[i], a.y[i], a.x[i1], a.y[i1], b.x[j], b.y[j]),
          side(a.x[i], a.y[i], a.x[i1], a.y[i1], b.x[j1], b.y[j1])};
}

/// The crossing point on A's edge i, relative to `origin`.
inline Vec2 crossingPoint(const PolygonView& a, int i, const Crossing& c, Vec2 origin) {
  const int i1 = nextIndex(i, a.count);
  const double t = c.sideA0 / (c.sideA0 - c.sideA1);
  return {(a.x[i] - origin.x) + t * (a.x[i1] - a.x[i]), (a.y[i] - origin.y) + t * (a.y[i1] - a.y[i])};
}

}  // namespace

bool overlapFromCrossingEdges(const PolygonView& a, Vec2 centreA, const PolygonView& b, Vec2 centreB,
                              CrossingEdges edges, Overlap& out) {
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
    chainsInside &= strictlyInside(b, centreB, edges.entryB, a.x[i], a.y[i]);
    x[n] = a.x[i] - origin.x, y[n++] = a.y[i] - origin.y;
  }
  const Vec2 q = crossingPoint(a, edges.exitA, exit, origin);
  x[n] = q.x, y[n++] = q.y;
  for (int j = edges.exitB; j != edges.entryB;) {
    j = nextIndex(j, b.count);
    chainsInside &= strictlyInside(a, centreA, edges.exitA, b.x[j], b.y[j]);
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
