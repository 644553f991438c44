#include "measure/record_computes.hpp"

#include "analysis/cone_angle.hpp"
#include "analysis/surface_shape.hpp"
#include "measure/sampling_boxes.hpp"

#include <algorithm>
#include <cmath>

namespace polydem {

void ConeAngleCompute::compute(const RecordContext& context, const TriggerMark& /*mark*/) {
  const ConeAngleResult cone = computeConeAngle(context.world, context.body, ConeAngleSettings{});
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  DrivenBodyRecord& record = context.record;
  record.alphaDeg = cone.valid ? cone.alphaDeg : kNan;
  record.alphaEdgeDeg = cone.valid ? cone.edgeAlphaDeg : kNan;
  record.alphaPlateDeg = cone.valid ? cone.plateAlphaDeg : kNan;
  record.alphaLeftDeg = cone.alphaLeftDeg;  // each side by itself: NaN only where that side has no line
  record.alphaRightDeg = cone.alphaRightDeg;
}

SideWallForces sideWallForces(const World& world, double boxWidth) {
  // A fixed body entirely left of x = 0 is a left wall, one entirely right of the box
  // width a right wall (the bottom spans the box between them); the tolerance allows
  // for the rounding of corners placed at exactly 0 and the width.
  const double tolerance = 1e-9 * std::max(1.0, boxWidth);
  SideWallForces walls;
  double left = 0.0, right = 0.0;
  bool anyLeft = false, anyRight = false;
  for (const std::uint32_t tag : world.tags()) {
    const BodyState body = world.body(tag);
    if (body.motion != Motion::Fixed) continue;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec2& v : world.worldShape(tag).vertices) lo = std::min(lo, v.x), hi = std::max(hi, v.x);
    if (hi <= tolerance) {
      left -= body.force.x;  // outward (towards -x) positive
      anyLeft = true;
    } else if (lo >= boxWidth - tolerance) {
      right += body.force.x;
      anyRight = true;
    }
  }
  if (anyLeft) walls.left = left;
  if (anyRight) walls.right = right;
  return walls;
}

void SideWallCompute::compute(const RecordContext& context, const TriggerMark& /*mark*/) {
  const SideWallForces walls = sideWallForces(context.world, boxWidth_);
  context.record.wallLeftFx = walls.left;
  context.record.wallRightFx = walls.right;
}

void SurfaceCompute::compute(const RecordContext& context, const TriggerMark& /*mark*/) {
  // Columns one mean grain diameter wide: narrower ones would read the gaps between
  // grains as dips of the surface.
  const double column = 2.0 * settings_.meanRadius;
  DrivenBodyRecord& record = context.record;
  const auto [lo, hi] = plateRectangle(context.world, context.body);
  const BackfillSlopes backfill = backfillSlopes(context.world, lo, hi, record.dh, column);
  record.backfillLeftDeg = backfill.leftDeg;
  record.backfillRightDeg = backfill.rightDeg;
  const SurfaceProfile profile =
      surfaceProfile(context.world, 0.0, settings_.boxWidth, wholeColumnWidth(column));
  if (!std::isfinite(startSurface_)) {
    double sum = 0.0;
    for (double top : profile.columnTop) sum += top;
    startSurface_ = sum / static_cast<double>(profile.columnTop.size());
  }
  const SurfaceHeap heap = surfaceHeap(profile, 0.0, settings_.boxWidth, startSurface_, column);
  record.surfaceMean = heap.meanHeight;
  record.heapHeight = heap.maxHeight - startSurface_;
  record.heapSlopeDeg = heap.slopeDeg;
}

}  // namespace polydem
