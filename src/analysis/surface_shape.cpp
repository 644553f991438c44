#include "analysis/surface_shape.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace polydem {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

/// The angle from the horizontal (degrees) of the line through the column tops i in
/// [first, last] of `profile`, its x the column centres; NaN for fewer than two columns.
double fittedSlope(const SurfaceProfile& profile, double left, double right, std::size_t first,
                   std::size_t last) {
  std::vector<double> x, y;
  for (std::size_t i = first; i <= last && i < profile.columnTop.size(); ++i) {
    x.push_back(profile.columnCentre(i, left, right));
    y.push_back(profile.columnTop[i]);
  }
  return lineSlope(x, y);
}

}  // namespace

double lineSlope(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxx > 0.0 ? sxy / sxx : std::numeric_limits<double>::quiet_NaN();
}

BackfillSlopes backfillSlopes(const World& world, Vec2 plateLo, Vec2 plateHi, double dh, double columnWidth) {
  BackfillSlopes slopes;
  if (!(dh >= columnWidth)) return slopes;
  const double centre = 0.5 * (plateLo.x + plateHi.x);
  // The left side descends towards the centre when its tops fall as x grows: its angle is
  // minus the slope's; the right side's is the slope's own.
  const double column = wholeColumnWidth(columnWidth);
  const SurfaceProfile left = surfaceProfileBelow(world, plateLo.x, centre, column, plateLo.y);
  const SurfaceProfile right = surfaceProfileBelow(world, centre, plateHi.x, column, plateLo.y);
  const double leftSlope = fittedSlope(left, plateLo.x, centre, 0, left.columnTop.size() - 1);
  const double rightSlope = fittedSlope(right, centre, plateHi.x, 0, right.columnTop.size() - 1);
  slopes.leftDeg = std::atan(-leftSlope) * kDegPerRad;
  slopes.rightDeg = std::atan(rightSlope) * kDegPerRad;
  return slopes;
}

SurfaceHeap surfaceHeap(const SurfaceProfile& profile, double left, double right, double startHeight,
                        double threshold) {
  SurfaceHeap heap;
  const std::vector<double>& top = profile.columnTop;
  if (top.empty()) return heap;
  for (double t : top) heap.meanHeight += t;
  heap.meanHeight /= static_cast<double>(top.size());
  const auto summit = static_cast<std::size_t>(std::max_element(top.begin(), top.end()) - top.begin());
  heap.maxHeight = top[summit];
  const double base = startHeight + threshold;
  if (!(heap.maxHeight > base)) return heap;
  std::size_t first = summit, last = summit;
  while (first > 0 && top[first - 1] > base) --first;
  while (last + 1 < top.size() && top[last + 1] > base) ++last;
  // Each flank as an angle from the horizontal, whichever way it falls.
  double sum = 0.0;
  int flanks = 0;
  for (const double slope :
       {fittedSlope(profile, left, right, first, summit), fittedSlope(profile, left, right, summit, last)}) {
    if (!std::isfinite(slope)) continue;
    sum += std::atan(std::abs(slope)) * kDegPerRad;
    ++flanks;
  }
  if (flanks > 0) heap.slopeDeg = sum / flanks;
  return heap;
}

double comovingSurfaceWidth(const std::vector<SurfaceGrain>& grains, double left, double right,
                            double columnWidth, double layerDepth) {
  const double width = right - left;
  const int columns = std::max(1, static_cast<int>(width / wholeColumnWidth(columnWidth)));
  std::vector<double> highest(static_cast<std::size_t>(columns), -std::numeric_limits<double>::infinity());
  auto columnOf = [&](double x) { return static_cast<std::size_t>(surfaceColumn(x, left, width, columns)); };
  for (const SurfaceGrain& g : grains) highest[columnOf(g.x)] = std::max(highest[columnOf(g.x)], g.y);
  std::vector<double> sum(highest.size(), 0.0);
  std::vector<int> count(highest.size(), 0);
  for (const SurfaceGrain& g : grains) {
    const std::size_t c = columnOf(g.x);
    if (g.y < highest[c] - layerDepth || !std::isfinite(g.vyRelative)) continue;
    sum[c] += g.vyRelative;
    ++count[c];
  }
  int moving = 0;
  for (std::size_t c = 0; c < highest.size(); ++c) moving += count[c] > 0 && sum[c] >= 0.5 * count[c] ? 1 : 0;
  return moving * width / columns;
}

}  // namespace polydem
