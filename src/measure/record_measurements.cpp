#include "measure/record_measurements.hpp"

#include "measure/record_computes.hpp"

namespace polydem {

RecordMeasurements::RecordMeasurements(const RecordSettings& settings,
                                       const std::filesystem::path& fieldsFolder, double lastDh,
                                       double startSurface)
    : previousDh_(lastDh) {
  auto pullStart = std::make_unique<FieldStepCompute>(settings, fieldsFolder, true);
  auto steps = std::make_unique<FieldStepCompute>(settings, fieldsFolder, false);
  auto boxes = std::make_unique<SamplingBoxCompute>(settings);
  pullStart_ = pullStart.get();
  steps_ = steps.get();
  boxes_ = boxes.get();
  computes_.push_back(std::move(pullStart));
  computes_.push_back(std::move(steps));
  computes_.push_back(std::make_unique<ConeAngleCompute>());
  computes_.push_back(std::make_unique<SideWallCompute>(settings.boxWidth));
  computes_.push_back(std::make_unique<SurfaceCompute>(settings, startSurface));
  computes_.push_back(std::move(boxes));
}

double grainFriction(const World& world) { return world.contactParams(0, 0).tangential.friction; }

void RecordMeasurements::measure(const World& world, std::uint32_t body, DrivenBodyRecord& record,
                                 double bodyVelocity) {
  const RecordContext context{world, body, record, grainFriction(world), bodyVelocity, rotation_};
  for (const std::unique_ptr<RecordCompute>& compute : computes_)
    for (const TriggerMark& mark : compute->trigger().fired(previousDh_, record.dh))
      compute->compute(context, mark);
  previousDh_ = record.dh;
}

std::vector<FieldStep> RecordMeasurements::takeFieldSteps() {
  std::vector<FieldStep> steps = pullStart_->takeWritten();
  for (FieldStep& step : steps_->takeWritten()) steps.push_back(std::move(step));
  return steps;
}

}  // namespace polydem
