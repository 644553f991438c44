#include "run/record_tables.hpp"

#include <limits>

namespace polydem {

void RecordTables::create(RunDirectory& dir) {
  dir.rewritePullout({});
  dir.rewriteBoxes(0);
}

void RecordTables::resume(RunDirectory& dir, const std::vector<DrivenBodyRecord>& records) {
  dir.rewritePullout(records);
  dir.rewriteBoxes(records.size() * PulloutMeasurements::kBoxCount);
}

RecordTables::RecordTables(const PulloutConfig& settings, const RunDirectory& dir,
                           const std::vector<DrivenBodyRecord>& records)
    : settings_(settings), written_(records.size()) {
  measurements_.emplace(
      settings, dir.root() / "fields", records.empty() ? -1.0 : records.back().dh,
      records.empty() ? std::numeric_limits<double>::quiet_NaN() : records.front().surfaceMean);
}

void RecordTables::drawFiguresOfSteps(const PulloutFigures& figures, const RotationReference& reference,
                                      const std::filesystem::path& folder) {
  if (figures.step)
    measurements_->setFieldStepHook(
        [this, step = figures.step, &reference, folder](const World& world, std::uint32_t plate,
                                                        const PulloutMeasurements::FieldStep& at) {
          step(world, plate, settings_, at, reference, folder);
        });
  if (figures.pullStart)
    measurements_->setPullStartHook(
        [this, pullStart = figures.pullStart, folder](const World& world, std::uint32_t plate,
                                                      const PulloutMeasurements::FieldStep& at) {
          pullStart(world, plate, settings_, at, folder);
        });
}

RecordObserver RecordTables::observer() {
  return [this](const World& world, std::uint32_t tag, DrivenBodyRecord& record) {
    measurements_->measure(world, tag, record);
  };
}

void RecordTables::write(RunDirectory& dir, const std::vector<DrivenBodyRecord>& records) {
  if (records.size() <= written_) return;
  dir.appendPullout(records, written_);
  dir.appendBoxes(measurements_->takeBoxRows());
  written_ = records.size();
}

}  // namespace polydem
