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
//
// Fields at the paper's steps I-V (dh = 5e-4, 1e-2, 3e-2, 7.5e-2, 1.5e-1 m, scaled by
// s): at the first record at or past each, fields/step-<N>-porosity.csv (exact
// porosity on a grid of cells one mean grain diameter wide), fields/step-<N>-grains.csv
// (per grain: position, v_y relative to v_plate, rotation since the start of the pull,
// contacts) and fields/step-<N>-chains.csv (force chains: centre A, contact point,
// centre B, F_N). fields/steps.csv lists the steps written: name, the nominal dh, the
// dh and pull time of the state they were measured on (the first at or past it).
//
// Rotation: the paper's "cumulative rotation theta (integrated, not wrapped)" is the
// turn since the pull started, angle(now) - angle(pull start) per tag, from the
// run's RotationReference (scenario/rotation_reference.hpp); the world's absolute
// angle also holds each grain's placement angle and its spin during deposition.
#pragma once

#include "analysis/fields.hpp"
#include "scenario/pullout.hpp"

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace polydem {

class PulloutMeasurements {
 public:
  /// `fieldsDirectory`: where the step I-V fields go; `lastDh`: dh of the last record
  /// already made (a resumed run), so that a step is written once.
  PulloutMeasurements(const RunConfig& config, std::filesystem::path fieldsDirectory, double lastDh = -1.0)
      : config_(config), fieldsDirectory_(std::move(fieldsDirectory)), lastDh_(lastDh) {}

  /// A step I-V as it was measured: its name, the dh it stands for, and the dh and pull
  /// time of the state it was measured on (the first record or snapshot at or past it).
  struct FieldStep {
    std::string name;
    double nominalDh = 0.0;  ///< m
    double dh = 0.0;         ///< m
    double time = 0.0;       ///< s since the pull started
  };
  /// Called at each step I-V after its CSV files are written, with the world as it is
  /// then (the command line draws the step's pictures here).
  using FieldStepHook = std::function<void(const World&, std::uint32_t plateTag, const FieldStep& step)>;
  void setFieldStepHook(FieldStepHook hook) { fieldStepHook_ = std::move(hook); }
  /// The grains' angles at the start of the pull, which the rotation field is measured
  /// from; must outlive this object (the run's own, which it fills when the pull starts).
  void setRotationReference(const RotationReference* reference) { rotationReference_ = reference; }
  static constexpr const char* kStepsHeader = "step,nominal_dh_m,dh_m,time_s";

  /// The record observer: fills record.alphaDeg and queues the boxes' rows.
  void measure(const World& world, std::uint32_t plateTag, PulloutRecord& record);
  /// Rows of boxes.csv measured since the last call.
  std::vector<std::string> takeBoxRows();

  /// The paper's steps I-V scaled to this configuration's plate: (name, dh in m).
  std::vector<std::pair<std::string, double>> fieldSteps() const;

  /// The five boxes for a plate whose rectangle is [plateLo, plateHi].
  std::vector<std::pair<std::string, Box>> boxes(Vec2 plateLo, Vec2 plateHi) const;
  /// Exact porosity over the box on cells one mean grain diameter wide, up to one cell
  /// above the highest grain centre.
  PorosityField bedPorosity(const World& world) const;

  /// The five boxes around the plate of `world` as it is now.
  std::vector<std::pair<std::string, Box>> boxes(const World& world, std::uint32_t plateTag) const;

  static constexpr int kBoxCount = 5;
  static constexpr const char* kBoxesHeader =
      "time_s,dh_m,box,grains,grains_counted,coordination_number,porosity,contacts,"
      "force_mean_x_N,force_mean_y_N,phi_deg,elongation,major_axis_N";

 private:
  void writeFields(const World& world, std::uint32_t plateTag, const FieldStep& step) const;

  RunConfig config_;
  std::filesystem::path fieldsDirectory_;
  double lastDh_;
  std::vector<std::string> rows_;
  FieldStepHook fieldStepHook_;
  const RotationReference* rotationReference_ = nullptr;
};

}  // namespace polydem
