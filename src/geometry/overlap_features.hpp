// Internal to src/geometry: pieces the overlap kernels share. A generic overlap measured
// from its crossing edges (overlap_features.cpp), and the last stage every path ends
// with (area, centroid, chord and normal into an Overlap).
#pragma once

#include "geometry/overlap.hpp"

#include <cmath>

namespace polydem::detail {

inline int nextIndex(int i, int n) { return i + 1 == n ? 0 : i + 1; }
inline int previousIndex(int i, int n) { return i == 0 ? n - 1 : i - 1; }

/// The edges at which the outlines of a generic overlap cross (see OverlapCache).
struct CrossingEdges {
  int entryA, entryB, exitA, exitB;
};

enum class OverlapSearch {
  kNone,     ///< no overlap of positive area
  kGeneric,  ///< a generic overlap, measured from its crossing `edges`
  kOther,    ///< an overlap that is not generic (corner on an edge, several crossings...)
};

/// convexOverlap's search, saying which kind of overlap it found; `edges` are set for
/// kGeneric only.
OverlapSearch searchOverlap(const PolygonView& a, Vec2 centreA, const PolygonView& b, Vec2 centreB,
                            Overlap& out, CrossingEdges& edges);

/// The overlap of A and B if `edges` are the crossing edges of a generic overlap of
/// them (every test strict); otherwise false, with `out` untouched.
bool overlapFromCrossingEdges(const PolygonView& a, Vec2 centreA, const PolygonView& b, Vec2 centreB,
                              CrossingEdges edges, Overlap& out);

/// Twice the signed area and the centroid of the polygon (x[i], y[i]), by a fan from
/// corner 0 (coordinates relative to some origin near the polygon keep it accurate).
inline void fanAreaAndCentroid(const double* x, const double* y, int count, double& twiceArea,
                               Vec2& centroid) {
  const double x0 = x[0];
  const double y0 = y[0];
  double area2 = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  for (int i = 1; i + 1 < count; ++i) {
    const double ax = x[i] - x0;
    const double ay = y[i] - y0;
    const double bx = x[i + 1] - x0;
    const double by = y[i + 1] - y0;
    const double c = ax * by - ay * bx;
    area2 += c;
    cx += c * (ax + bx);
    cy += c * (ay + by);
  }
  twiceArea = area2;
  centroid = area2 > 0.0 ? Vec2{x0 + cx / (3.0 * area2), y0 + cy / (3.0 * area2)} : Vec2{x0, y0};
}

/// Fills `out` from an overlap of positive area (`twiceArea` > 0) whose centroid and
/// chord ends are relative to `origin`. The normal is the chord turned by 90 degrees,
/// pointing along the centre line c_B - c_A (by the centroid when they are
/// perpendicular); a chord shorter than 1e-6 of the overlap's size is numerical debris,
/// and the centre line (+x when the centres coincide) stands in for it.
inline void finishOverlap(double twiceArea, Vec2 centroid, Vec2 chordA, Vec2 chordB, Vec2 origin,
                          Vec2 centreA, Vec2 centreLine, Overlap& out) {
  const double area = 0.5 * twiceArea;
  const double chordLength2 = lengthSquared(chordB - chordA);
  const bool hasChord = chordLength2 > 1e-12 * area;
  Vec2 normal;
  if (hasChord) {
    normal = (1.0 / std::sqrt(chordLength2)) * perpendicular(chordB - chordA);
    double side = dot(normal, centreLine);
    if (side == 0.0) side = dot(normal, origin + centroid - centreA);
    if (side < 0.0) normal = -normal;
  } else {
    const double d2 = lengthSquared(centreLine);
    normal = d2 > 0.0 ? (1.0 / std::sqrt(d2)) * centreLine : Vec2{1.0, 0.0};
  }
  out.area = area;
  out.centroid = origin + centroid;
  out.normal = normal;
  out.hasCrossings = hasChord;
  out.crossing[0] = origin + chordA;
  out.crossing[1] = origin + chordB;
}

}  // namespace polydem::detail
