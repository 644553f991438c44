#include "geometry/overlap.hpp"

#include "geometry/overlap_features.hpp"

#include <cassert>
#include <cmath>
#include <limits>

namespace polydem {
namespace {

using detail::nextIndex;
using detail::previousIndex;

// Working polygon: corners relative to an origin near the overlap (keeps the products of
// the area formula small) and the label of the edge arriving at each corner: the
// edge's index in its polygon, plus kEdgeOfB for B's edges. A closing chord of a chain
// (not an edge of the outline) gets kNotAnEdge.
constexpr int kWorkCapacity = 2 * kMaxPolygonCorners + 2;
constexpr unsigned char kEdgeOfB = 0x80;
constexpr unsigned char kNotAnEdge = 0x7f;
static_assert(kMaxPolygonCorners < kNotAnEdge);

inline bool isEdgeOfB(unsigned char label) { return (label & kEdgeOfB) != 0; }
inline int edgeIndex(unsigned char label) { return label & 0x7f; }

struct WorkPolygon {
  double x[kWorkCapacity];
  double y[kWorkCapacity];
  unsigned char label[kWorkCapacity];
  int count = 0;
};

struct ClipPolygon {
  double x[kMaxPolygonCorners];
  double y[kMaxPolygonCorners];
  unsigned char label[kMaxPolygonCorners];  ///< label of the clipping edge from corner k to k + 1
  int count = 0;
};

/// Clips `subject` by the half-planes left of each directed edge of the convex
/// `clipper`, ping-ponging between `subject` and `scratch`. Returns the buffer that
/// holds the result, or nullptr as soon as fewer than three corners remain.
const WorkPolygon* clipByConvex(WorkPolygon& subject, WorkPolygon& scratch, const ClipPolygon& clipper) {
  WorkPolygon* in = &subject;
  WorkPolygon* out = &scratch;
  for (int k = 0; k < clipper.count; ++k) {
    const int k1 = nextIndex(k, clipper.count);
    const double qx = clipper.x[k];
    const double qy = clipper.y[k];
    const double ex = clipper.x[k1] - qx;
    const double ey = clipper.y[k1] - qy;
    int n = 0;
    int s = in->count - 1;
    double ds = ex * (in->y[s] - qy) - ey * (in->x[s] - qx);
    for (int e = 0; e < in->count; ++e) {
      const double de = ex * (in->y[e] - qy) - ey * (in->x[e] - qx);
      if (de >= 0.0) {
        if (ds < 0.0) {
          const double t = ds / (ds - de);
          out->x[n] = in->x[s] + t * (in->x[e] - in->x[s]);
          out->y[n] = in->y[s] + t * (in->y[e] - in->y[s]);
          out->label[n++] = clipper.label[k];  // arrived along the clipping line
        }
        out->x[n] = in->x[e];
        out->y[n] = in->y[e];
        out->label[n++] = in->label[e];
      } else if (ds >= 0.0) {
        const double t = ds / (ds - de);
        out->x[n] = in->x[s] + t * (in->x[e] - in->x[s]);
        out->y[n] = in->y[s] + t * (in->y[e] - in->y[s]);
        out->label[n++] = in->label[e];  // arrived along the subject's edge s->e
      }
      s = e;
      ds = de;
    }
    out->count = n;
    if (n < 3) return nullptr;
    WorkPolygon* swap = in;
    in = out;
    out = swap;
  }
  return in;
}

/// Area, centroid, crossings and normal of the clipped polygon, whose corners are
/// relative to `origin`.
bool measure(const WorkPolygon& p, Vec2 origin, Vec2 centreA, Vec2 centreLine, Overlap& out) {
  double twiceArea = 0.0;
  Vec2 centroid;
  detail::fanAreaAndCentroid(p.x, p.y, p.count, twiceArea, centroid);
  if (!(twiceArea > 0.0)) return false;

  // Crossing points: corners where the arriving and departing edges belong to
  // different outlines; with more than two, the two farthest apart.
  int crossings[kWorkCapacity];  // indices into p; deliberately not initialised
  int crossingCount = 0;
  for (int i = 0; i < p.count; ++i) {
    if (isEdgeOfB(p.label[i]) != isEdgeOfB(p.label[nextIndex(i, p.count)])) crossings[crossingCount++] = i;
  }
  Vec2 chordA;
  Vec2 chordB;
  double chordLength2 = 0.0;
  for (int i = 0; i < crossingCount; ++i) {
    const Vec2 ci{p.x[crossings[i]], p.y[crossings[i]]};
    for (int j = i + 1; j < crossingCount; ++j) {
      const Vec2 cj{p.x[crossings[j]], p.y[crossings[j]]};
      const double l2 = lengthSquared(cj - ci);
      if (l2 > chordLength2) {
        chordLength2 = l2;
        chordA = ci;
        chordB = cj;
      }
    }
  }
  detail::finishOverlap(twiceArea, centroid, chordA, chordB, origin, centreA, centreLine, out);
  return true;
}

/// The crossing edges of the clipped polygon when its outline changes from A to B
/// exactly once each way and every edge at a change is an edge of an outline.
bool findCrossingEdges(const WorkPolygon& p, detail::CrossingEdges& edges) {
  int entries = 0;
  int exits = 0;
  for (int i = 0; i < p.count; ++i) {
    const unsigned char arriving = p.label[i];
    const unsigned char departing = p.label[nextIndex(i, p.count)];
    if (isEdgeOfB(arriving) == isEdgeOfB(departing)) continue;
    if (edgeIndex(arriving) == kNotAnEdge || edgeIndex(departing) == kNotAnEdge) return false;
    if (isEdgeOfB(arriving)) {  // along B, then along A: A's outline enters B
      edges.entryB = edgeIndex(arriving);
      edges.entryA = edgeIndex(departing);
      ++entries;
    } else {
      edges.exitA = edgeIndex(arriving);
      edges.exitB = edgeIndex(departing);
      ++exits;
    }
  }
  return entries == 1 && exits == 1;
}

/// The corners of a convex polygon of n corners that can take part in the overlap: the
/// contiguous run around `extreme` for which inSlab holds, widened by one corner on
/// each side (or all corners when that covers the polygon).
struct Chain {
  int first;
  int count;
};

template <class InSlab>
Chain chainAround(int extreme, int n, InSlab inSlab) {
  int first = extreme;
  int inside = 1;
  while (inside < n && inSlab(previousIndex(first, n))) {
    first = previousIndex(first, n);
    ++inside;
  }
  int last = extreme;
  while (inside < n && inSlab(nextIndex(last, n))) {
    last = nextIndex(last, n);
    ++inside;
  }
  if (inside + 2 <= n) return {previousIndex(first, n), inside + 2};
  return {0, n};
}

}  // namespace

namespace detail {

OverlapSearch searchOverlap(const PolygonView& a, Vec2 centreA, const PolygonView& b, Vec2 centreB,
                            Overlap& out, CrossingEdges& edges) {
  assert(a.count >= 3 && a.count <= kMaxPolygonCorners);
  assert(b.count >= 3 && b.count <= kMaxPolygonCorners);
  const Vec2 d = centreB - centreA;
  double projectionA[kMaxPolygonCorners];
  double projectionB[kMaxPolygonCorners];
  int argMaxA = 0;
  double maxA = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < a.count; ++i) {
    const double p = (a.x[i] - centreA.x) * d.x + (a.y[i] - centreA.y) * d.y;
    projectionA[i] = p;
    if (p > maxA) {
      maxA = p;
      argMaxA = i;
    }
  }
  int argMinB = 0;
  double minB = std::numeric_limits<double>::infinity();
  for (int j = 0; j < b.count; ++j) {
    const double p = (b.x[j] - centreA.x) * d.x + (b.y[j] - centreA.y) * d.y;
    projectionB[j] = p;
    if (p < minB) {
      minB = p;
      argMinB = j;
    }
  }
  if (maxA < minB) return OverlapSearch::kNone;  // the centre line separates them

  // Corners are taken relative to B's corner nearest to A, which lies at the overlap:
  // small coordinates keep the area formula accurate even when a centre is far away
  // (a wall's centroid sits up to half a box away from its contacts).
  const Vec2 origin{b.x[argMinB], b.y[argMinB]};

  // A-chain: contiguous corners with projection >= minB around A's extreme corner,
  // widened by one corner on each side; the chord closing it lies outside B.
  WorkPolygon subject;
  const Chain chainA = chainAround(argMaxA, a.count, [&](int i) { return projectionA[i] >= minB; });
  for (int k = 0, i = chainA.first; k < chainA.count; ++k, i = nextIndex(i, a.count)) {
    subject.x[k] = a.x[i] - origin.x;
    subject.y[k] = a.y[i] - origin.y;
    subject.label[k] = static_cast<unsigned char>(previousIndex(i, a.count));
  }
  subject.count = chainA.count;
  if (chainA.count < a.count) subject.label[0] = kNotAnEdge;
  // B-chain: the same with corners at or before maxA around B's extreme corner.
  ClipPolygon clipper;
  const Chain chainB = chainAround(argMinB, b.count, [&](int j) { return projectionB[j] <= maxA; });
  for (int k = 0, j = chainB.first; k < chainB.count; ++k, j = nextIndex(j, b.count)) {
    clipper.x[k] = b.x[j] - origin.x;
    clipper.y[k] = b.y[j] - origin.y;
    clipper.label[k] = static_cast<unsigned char>(kEdgeOfB | j);
  }
  clipper.count = chainB.count;
  if (chainB.count < b.count) clipper.label[chainB.count - 1] = kEdgeOfB | kNotAnEdge;
  WorkPolygon scratch;
  const WorkPolygon* clipped = clipByConvex(subject, scratch, clipper);
  if (clipped == nullptr) return OverlapSearch::kNone;
  if (findCrossingEdges(*clipped, edges) && overlapFromCrossingEdges(a, centreA, b, centreB, edges, out))
    return OverlapSearch::kGeneric;
  return measure(*clipped, origin, centreA, d, out) ? OverlapSearch::kOther : OverlapSearch::kNone;
}

}  // namespace detail

bool convexOverlap(const PolygonView& a, Vec2 centreA, const PolygonView& b, Vec2 centreB, Overlap& out) {
  detail::CrossingEdges edges;
  return detail::searchOverlap(a, centreA, b, centreB, out, edges) != detail::OverlapSearch::kNone;
}

bool convexOverlapFullClip(const PolygonView& a, Vec2 centreA, const PolygonView& b, Vec2 centreB,
                           Overlap& out) {
  WorkPolygon subject;
  for (int i = 0; i < a.count; ++i) {
    subject.x[i] = a.x[i] - centreA.x;
    subject.y[i] = a.y[i] - centreA.y;
    subject.label[i] = static_cast<unsigned char>(previousIndex(i, a.count));
  }
  subject.count = a.count;
  ClipPolygon clipper;
  for (int j = 0; j < b.count; ++j) {
    clipper.x[j] = b.x[j] - centreA.x;
    clipper.y[j] = b.y[j] - centreA.y;
    clipper.label[j] = static_cast<unsigned char>(kEdgeOfB | j);
  }
  clipper.count = b.count;
  WorkPolygon scratch;
  const WorkPolygon* clipped = clipByConvex(subject, scratch, clipper);
  return clipped != nullptr && measure(*clipped, centreA, centreA, centreB - centreA, out);
}

}  // namespace polydem
