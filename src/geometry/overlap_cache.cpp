// convexOverlapCached: the overlap kernel's front end for pairs evaluated every step.
//
// Between two steps the bodies of a pair move by a tiny fraction of their size, so what
// decided the last evaluation almost always decides this one:
//  - a touching pair keeps its four crossing edges (they change only when a crossing
//    point passes a corner): overlapFromCrossingEdges proves they still hold and
//    measures the overlap from them, the same bits as the full search
//    (overlap_features.cpp);
//  - a separated pair keeps its separating edge: the other polygon's corner nearest to
//    that edge's line moves along its outline by at most a corner per step, so a walk
//    from last step's corner finds the nearest one with two or three side tests.
// When the cached fact fails the full search runs and leaves the new fact behind.
#include "geometry/overlap.hpp"
#include "geometry/overlap_features.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

namespace polydem {
namespace {

using detail::nextIndex;
using detail::previousIndex;

/// How far corner k of `other` lies inside the line of `owner`'s edge (> 0 inside, in
/// units of the edge's length times distance).
inline double depthInside(const PolygonView& owner, int edge, const PolygonView& other, int k) {
  const int e1 = nextIndex(edge, owner.count);
  const double ex = owner.x[e1] - owner.x[edge];
  const double ey = owner.y[e1] - owner.y[edge];
  return ex * (other.y[k] - owner.y[edge]) - ey * (other.x[k] - owner.x[edge]);
}

/// The corner of `other` deepest inside the line of `owner`'s edge, by a walk from
/// `support` (the depth along a convex outline has a single maximum); returns its depth.
double deepestCorner(const PolygonView& owner, int edge, const PolygonView& other, int& support) {
  int k = support;
  double depth = depthInside(owner, edge, other, k);
  for (int steps = 0; steps < other.count; ++steps) {
    const int forward = nextIndex(k, other.count);
    const int backward = previousIndex(k, other.count);
    const double depthForward = depthInside(owner, edge, other, forward);
    const double depthBackward = depthInside(owner, edge, other, backward);
    if (depthForward > depth && depthForward >= depthBackward) {
      k = forward, depth = depthForward;
    } else if (depthBackward > depth) {
      k = backward, depth = depthBackward;
    } else {
      break;
    }
  }
  support = k;
  return depth;
}

/// Among the edges of `owner` facing `towards`, the one with the widest gap to all of
/// `other`, as a distance; 0 when no edge has every corner of `other` strictly outside.
double widestSeparatingEdge(const PolygonView& owner, const PolygonView& other, Vec2 towards, int& edge,
                            int& support) {
  double widest = 0.0;
  for (int e = 0; e < owner.count; ++e) {
    const int e1 = nextIndex(e, owner.count);
    const double ex = owner.x[e1] - owner.x[e];
    const double ey = owner.y[e1] - owner.y[e];
    if (ey * towards.x - ex * towards.y <= 0.0) continue;  // outward normal (ey, -ex) faces away
    double deepest = -std::numeric_limits<double>::infinity();
    int deepestIndex = 0;
    for (int k = 0; k < other.count; ++k) {
      const double depth = depthInside(owner, e, other, k);
      if (depth > deepest) deepest = depth, deepestIndex = k;
    }
    if (!(deepest < 0.0)) continue;
    const double gap = -deepest / std::sqrt(ex * ex + ey * ey);
    if (gap > widest) widest = gap, edge = e, support = deepestIndex;
  }
  return widest;
}

/// The separating edge with the widest gap (it stays separating the longest), or
/// kUnknown when no edge separates strictly (the outlines touch).
OverlapCache separation(const PolygonView& a, Vec2 centreA, const PolygonView& b, Vec2 centreB) {
  int edgeA = 0, supportA = 0, edgeB = 0, supportB = 0;
  const double gapA = widestSeparatingEdge(a, b, centreB - centreA, edgeA, supportA);
  const double gapB = widestSeparatingEdge(b, a, centreA - centreB, edgeB, supportB);
  OverlapCache cache;
  if (gapA > 0.0 && gapA >= gapB) {
    cache.kind = OverlapCache::kSeparatedByEdgeOfA;
    cache.edge = static_cast<std::uint8_t>(edgeA);
    cache.support = static_cast<std::uint8_t>(supportA);
  } else if (gapB > 0.0) {
    cache.kind = OverlapCache::kSeparatedByEdgeOfB;
    cache.edge = static_cast<std::uint8_t>(edgeB);
    cache.support = static_cast<std::uint8_t>(supportB);
  }
  return cache;
}

}  // namespace

bool convexOverlapCached(const PolygonView& a, Vec2 centreA, const PolygonView& b, Vec2 centreB,
                         OverlapCache& cache, Overlap& out) {
  switch (cache.kind) {
    case OverlapCache::kTouching:
      if (detail::overlapFromCrossingEdges(a, centreA, b, centreB,
                                           {cache.entryA, cache.entryB, cache.exitA, cache.exitB}, out))
        return true;
      break;
    case OverlapCache::kSeparatedByEdgeOfA: {
      int support = cache.support;
      if (deepestCorner(a, cache.edge, b, support) < 0.0) {
        cache.support = static_cast<std::uint8_t>(support);
        return false;
      }
      break;
    }
    case OverlapCache::kSeparatedByEdgeOfB: {
      int support = cache.support;
      if (deepestCorner(b, cache.edge, a, support) < 0.0) {
        cache.support = static_cast<std::uint8_t>(support);
        return false;
      }
      break;
    }
    default:
      break;
  }
  detail::CrossingEdges edges{};
  switch (detail::searchOverlap(a, centreA, b, centreB, out, edges)) {
    case detail::OverlapSearch::kGeneric:
      cache = OverlapCache{};
      cache.kind = OverlapCache::kTouching;
      cache.entryA = static_cast<std::uint8_t>(edges.entryA);
      cache.entryB = static_cast<std::uint8_t>(edges.entryB);
      cache.exitA = static_cast<std::uint8_t>(edges.exitA);
      cache.exitB = static_cast<std::uint8_t>(edges.exitB);
      return true;
    case detail::OverlapSearch::kOther:
      cache = OverlapCache{};
      return true;
    case detail::OverlapSearch::kNone:
      break;
  }
  cache = separation(a, centreA, b, centreB);
  return false;
}

}  // namespace polydem
