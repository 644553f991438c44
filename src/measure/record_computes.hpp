// The measurements at every record that fill the record itself (pullout.csv's columns):
// the cone angle (analysis/cone_angle.hpp), the side walls' horizontal forces and the
// free surfaces (analysis/surface_shape.hpp). docs/measurements.md defines each column.
#pragma once

#include "measure/record_compute.hpp"
#include "scenario/record_settings.hpp"

#include <limits>

namespace polydem {

/// alpha_deg and its variants: the appendix's definition read literally, by the
/// outermost corner per height bin, by the plate's corners, and each side alone; NaN
/// where there is no co-moving structure on both sides (each side alone: on that side).
class ConeAngleCompute final : public RecordCompute {
 public:
  std::string_view name() const override { return "cone_angle"; }
  const Trigger& trigger() const override { return trigger_; }
  void compute(const RecordContext& context, const TriggerMark& mark) override;

 private:
  Trigger trigger_ = Trigger::everyRecord();
};

/// The horizontal force of the grains on the box's side walls (N), outward positive:
/// the fixed bodies entirely left of x = 0 and entirely right of x = boxWidth. NaN for
/// a side without such a wall.
struct SideWallForces {
  double left = std::numeric_limits<double>::quiet_NaN();
  double right = std::numeric_limits<double>::quiet_NaN();
};
SideWallForces sideWallForces(const World& world, double boxWidth);

/// wall_left_fx_N, wall_right_fx_N (their change since the first record is the run's).
class SideWallCompute final : public RecordCompute {
 public:
  explicit SideWallCompute(double boxWidth) : boxWidth_(boxWidth) {}
  std::string_view name() const override { return "side_walls"; }
  const Trigger& trigger() const override { return trigger_; }
  void compute(const RecordContext& context, const TriggerMark& mark) override;

 private:
  double boxWidth_;
  Trigger trigger_ = Trigger::everyRecord();
};

/// The backfill below the plate per side, the bed's mean surface and the heap above the
/// mean surface of the first record, in columns one mean grain diameter wide.
class SurfaceCompute final : public RecordCompute {
 public:
  /// `startSurface`: the mean surface of the first record (m) of a resumed run; NaN
  /// when the first record is still to come (it then sets it).
  SurfaceCompute(const RecordSettings& settings, double startSurface)
      : settings_(settings), startSurface_(startSurface) {}
  std::string_view name() const override { return "surfaces"; }
  const Trigger& trigger() const override { return trigger_; }
  void compute(const RecordContext& context, const TriggerMark& mark) override;

 private:
  RecordSettings settings_;
  double startSurface_;
  Trigger trigger_ = Trigger::everyRecord();
};

}  // namespace polydem
