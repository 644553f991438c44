// The measurements of a run's body records, as a list of computes run in order at each
// record, each when its trigger fires (measure/record_compute.hpp): the step fields and
// the pull start's (files under fields/), the cone angle, the side walls and the free
// surfaces (into the record, pullout.csv's columns), the sampling boxes (boxes.csv's
// rows). A caller may add its own compute after these (add()).
//
// What a compute needs at a record (the friction coefficient of the World's contact law,
// the recorded body's prescribed velocity, the rotation reference) is gathered once into
// a RecordContext; the settings are the run's sizes (measure/record_settings.hpp), the same
// for a pullout and a scene.
// Rejected: one class that measured everything and called drawing hooks from inside the
// step loop: a new measurement touched it everywhere, and the figures re-read the world.
#pragma once

#include "measure/field_steps.hpp"
#include "measure/record_compute.hpp"
#include "measure/sampling_boxes.hpp"
#include "scenario/record_settings.hpp"

#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace polydem {

class RecordMeasurements {
 public:
  /// `fieldsFolder`: where the step fields go; `lastDh`: the dh of the last record already
  /// made (a resumed run; negative for none), so that each mark fires once;
  /// `startSurface`: the mean surface of the first record (NaN when still to come).
  RecordMeasurements(const RecordSettings& settings, const std::filesystem::path& fieldsFolder,
                     double lastDh = -1.0, double startSurface = std::numeric_limits<double>::quiet_NaN());

  /// The grains' angles at the pull's start, which rotations are measured from; must
  /// outlive this object.
  void setRotationReference(const RotationReference* reference) { rotation_ = reference; }
  /// Runs `compute` after the standard ones at every record where its trigger fires.
  void add(std::unique_ptr<RecordCompute> compute) { computes_.push_back(std::move(compute)); }
  const std::vector<std::unique_ptr<RecordCompute>>& computes() const { return computes_; }

  /// The record observer: every compute whose trigger fires at `record`; `bodyVelocity`
  /// (m/s) is the recorded body's prescribed vertical velocity then
  /// (ScenarioRun::recordedBodyVelocity), which the velocity fields are relative to.
  void measure(const World& world, std::uint32_t body, DrivenBodyRecord& record, double bodyVelocity);
  /// Rows of boxes.csv measured since the last call.
  std::vector<std::string> takeBoxRows() { return boxes_->takeRows(); }
  /// Field steps written since the last call: the pull start ("0") and steps I-V, in order.
  std::vector<FieldStep> takeFieldSteps();

 private:
  double previousDh_;
  const RotationReference* rotation_ = nullptr;
  std::vector<std::unique_ptr<RecordCompute>> computes_;
  FieldStepCompute* pullStart_ = nullptr;  ///< owned by computes_
  FieldStepCompute* steps_ = nullptr;
  SamplingBoxCompute* boxes_ = nullptr;
};

/// The friction coefficient the measurements divide by (mu_eff): that of the grains'
/// contact law, material 0 with itself (the run's one law, or a scene's default).
double grainFriction(const World& world);

}  // namespace polydem
