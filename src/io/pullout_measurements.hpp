// What a pullout run measures at every record besides the plate force: the cone
// angle alpha (into pullout.csv) and the sampling boxes 1, 2, 3, c and b (rows of
// boxes.csv), following SPEC.md section 3 and the paper.
//
// Boxes, with s = plate width / 0.4 m scaling the paper's sizes and the plate's
// current position (boxes 1, 2, 3, c move with it; b stays at the bottom):
//   1  s*0.1 x s*0.1, above the plate, outside its right edge
//   2  s*0.1 x s*0.1, above the plate, inside its right edge
//   3  s*0.1 x s*0.1, below the plate, outside its right edge
//   c  s*0.2 x s*0.1, centred above the plate
//   b  s*0.2 x s*0.1, fixed, centred on the bottom of the box
// alpha_deg is the appendix's definition read literally (ConeAngleResult::alphaDeg);
// empty when there is no co-moving structure on both sides.
#pragma once

#include "analysis/fields.hpp"
#include "scenario/pullout.hpp"

#include <string>
#include <vector>

namespace polydem {

class PulloutMeasurements {
 public:
  explicit PulloutMeasurements(const RunConfig& config) : config_(config) {}

  /// The record observer: fills record.alphaDeg and queues the boxes' rows.
  void measure(const World& world, std::uint32_t plateTag, PulloutRecord& record);
  /// Rows of boxes.csv measured since the last call.
  std::vector<std::string> takeBoxRows();

  /// The five boxes for a plate whose rectangle is [plateLo, plateHi].
  std::vector<std::pair<std::string, Box>> boxes(Vec2 plateLo, Vec2 plateHi) const;

  static constexpr int kBoxCount = 5;
  static constexpr const char* kBoxesHeader =
      "time_s,dh_m,box,grains,grains_counted,coordination_number,porosity,contacts,"
      "force_mean_x_N,force_mean_y_N,phi_deg,elongation,major_axis_N";

 private:
  RunConfig config_;
  std::vector<std::string> rows_;
};

}  // namespace polydem
