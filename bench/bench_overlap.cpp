// Micro-benchmarks of the overlap kernel on DEM-like pairs: touching pairs (small
// overlaps, as in a dense bed) and non-touching candidates whose bounding circles
// overlap (what a Verlet list hands the kernel besides the contacts).
//
// The pair sets are fixed by the seed; each benchmark checks the summed area against
// the reference clipper so that a fast wrong kernel fails instead of being reported.
#include "geometry/convex_polygon.hpp"
#include "geometry/overlap.hpp"
#include "geometry/random.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace polydem {
namespace {

struct PairSet {
  // Corners of all polygons, flattened; pair k uses polygons 2k and 2k+1.
  std::vector<double> x, y;
  std::vector<int> begin, count;
  std::vector<Vec2> centre;
  std::size_t pairs() const { return centre.size() / 2; }
  PolygonView view(std::size_t polygon) const {
    return {x.data() + begin[polygon], y.data() + begin[polygon], count[polygon]};
  }
};

void addPolygon(PairSet& set, const ConvexPolygon& shape, Vec2 centre) {
  set.begin.push_back(static_cast<int>(set.x.size()));
  set.count.push_back(static_cast<int>(shape.vertices.size()));
  for (const Vec2& v : shape.vertices) {
    set.x.push_back(v.x);
    set.y.push_back(v.y);
  }
  set.centre.push_back(centre);
}

/// 4096 pairs near (0.5, 0.5) m; touching ones overlap by a little (as in a bed),
/// non-touching ones have overlapping bounding circles but no common area.
PairSet makePairs(bool touching) {
  PairSet set;
  const GrainShapeSettings shape;
  SplitMix64 rng(touching ? 11 : 12);
  std::uint64_t tag = 0;
  while (set.pairs() < 4096) {
    const ConvexPolygon a = randomGrain(shape, 7, tag++);
    const ConvexPolygon b = randomGrain(shape, 7, tag++);
    const Vec2 origin{0.5, 0.5};
    const ConvexPolygon worldA = transformed(a, 2.0 * std::numbers::pi * rng.uniform(), origin);
    const double direction = 2.0 * std::numbers::pi * rng.uniform();
    const double reach = boundingRadius(a, {}) + boundingRadius(b, {});
    const Vec2 unit{std::cos(direction), std::sin(direction)};
    const double angleB = 2.0 * std::numbers::pi * rng.uniform();
    // Walk B in from outside until the polygons first meet; then a touching pair is
    // pushed a little further in, a non-touching one is left just outside.
    double distance = reach;
    Overlap overlap;
    ConvexPolygon worldB;
    PairSet probe;
    for (; distance > 0.0; distance -= 1e-3 * shape.meanRadius) {
      worldB = transformed(b, angleB, origin + distance * unit);
      probe = {};
      addPolygon(probe, worldA, origin);
      addPolygon(probe, worldB, origin + distance * unit);
      if (convexOverlapFullClip(probe.view(0), origin, probe.view(1), origin + distance * unit, overlap))
        break;
    }
    const double separation =
        touching ? distance - 0.05 * shape.meanRadius * rng.uniform()
                 : distance + 0.3 * shape.meanRadius * rng.uniform() + 1e-3 * shape.meanRadius;
    if (separation >= reach) continue;  // bounding circles must overlap
    addPolygon(set, worldA, origin);
    addPolygon(set, transformed(b, angleB, origin + separation * unit), origin + separation * unit);
  }
  return set;
}

template <bool (*Kernel)(const PolygonView&, Vec2, const PolygonView&, Vec2, Overlap&)>
void runKernel(benchmark::State& state, bool touching) {
  static const PairSet touchingPairs = makePairs(true);
  static const PairSet separatePairs = makePairs(false);
  const PairSet& set = touching ? touchingPairs : separatePairs;
  double reference = 0.0;
  for (std::size_t k = 0; k < set.pairs(); ++k) {
    Overlap o;
    if (convexOverlapFullClip(set.view(2 * k), set.centre[2 * k], set.view(2 * k + 1), set.centre[2 * k + 1],
                              o))
      reference += o.area;
  }
  double total = 0.0;
  for (auto _ : state) {
    total = 0.0;
    for (std::size_t k = 0; k < set.pairs(); ++k) {
      Overlap o;
      if (Kernel(set.view(2 * k), set.centre[2 * k], set.view(2 * k + 1), set.centre[2 * k + 1], o))
        total += o.area;
    }
    benchmark::DoNotOptimize(total);
  }
  if (std::abs(total - reference) > 1e-9 * std::abs(reference) + 1e-30)
    state.SkipWithError("overlap areas differ from the reference clipper");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * set.pairs()));
  // items_per_second is pairs per second: 1e9 / it is the cost of one pair in ns.
}

void BM_OverlapTouching(benchmark::State& s) { runKernel<convexOverlap>(s, true); }
void BM_OverlapSeparate(benchmark::State& s) { runKernel<convexOverlap>(s, false); }
void BM_FullClipTouching(benchmark::State& s) { runKernel<convexOverlapFullClip>(s, true); }
void BM_FullClipSeparate(benchmark::State& s) { runKernel<convexOverlapFullClip>(s, false); }
BENCHMARK(BM_OverlapTouching);
BENCHMARK(BM_OverlapSeparate);
BENCHMARK(BM_FullClipTouching);
BENCHMARK(BM_FullClipSeparate);

}  // namespace
}  // namespace polydem

BENCHMARK_MAIN();
