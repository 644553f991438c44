#include "run/record_tables.hpp"

#include "measure/sampling_boxes.hpp"

#include <limits>

namespace polydem {

void RecordTables::create(RunDirectory& dir) {
  dir.rewritePullout({});
  dir.rewriteBoxes(kBoxesHeader, 0);
}

void RecordTables::resume(RunDirectory& dir, const std::vector<DrivenBodyRecord>& records) {
  dir.rewritePullout(records);
  dir.rewriteBoxes(kBoxesHeader, records.size() * kBoxCount);
}

RecordTables::RecordTables(const RecordSettings& settings, const RunDirectory& dir,
                           const std::vector<DrivenBodyRecord>& records)
    : settings_(settings), written_(records.size()) {
  measurements_.emplace(
      settings, dir.root() / "fields", records.empty() ? -1.0 : records.back().dh,
      records.empty() ? std::numeric_limits<double>::quiet_NaN() : records.front().surfaceMean);
}

RecordObserver RecordTables::observer(const ScenarioRun& run) {
  return [this, &run](const World& world, std::uint32_t tag, DrivenBodyRecord& record) {
    measurements_->measure(world, tag, record, run.recordedBodyVelocity(record.time));
  };
}

void RecordTables::write(RunDirectory& dir, const ScenarioRun& run, const PulloutFigures& figures) {
  const std::vector<DrivenBodyRecord>& records = run.records();
  if (records.size() > written_) {
    dir.appendPullout(records, written_);
    dir.appendBoxes(measurements_->takeBoxRows());
    written_ = records.size();
  }
  const std::vector<FieldStep> steps = measurements_->takeFieldSteps();
  if (steps.empty() || !run.protocol().bodyRecords) return;
  const std::uint32_t body = run.drivenTags()[run.protocol().bodyRecords->driven];
  const double dhNow = run.world().body(body).position.y - run.recordStartHeight();
  for (const FieldStep& step : steps) {
    const StepFigureInput input{
        run.world(),           body, settings_, step, dhNow, run.rotationReference(), dir.root() / "fields",
        dir.root() / "figures"};
    const bool pullStart = step.name == kPullStartStep;
    const auto& draw = pullStart ? figures.pullStart : figures.step;
    if (draw) draw(input);
  }
}

}  // namespace polydem
