#include "run/record_tables.hpp"

namespace polydem {

void RecordTables::create(RunDirectory& dir) {
  dir.rewritePullout({});
  dir.rewriteBoxes(0);
}

void RecordTables::resume(RunDirectory& dir, const std::vector<PulloutRecord>& records) {
  dir.rewritePullout(records);
  dir.rewriteBoxes(records.size() * PulloutMeasurements::kBoxCount);
}

RecordTables::RecordTables(const RunConfig& settings, const RunDirectory& dir,
                           const std::vector<PulloutRecord>& records)
    : written_(records.size()) {
  measurements_.emplace(settings, dir.root() / "fields", records.empty() ? -1.0 : records.back().dh);
}

RecordObserver RecordTables::observer() {
  return [this](const World& world, std::uint32_t tag, PulloutRecord& record) {
    measurements_->measure(world, tag, record);
  };
}

void RecordTables::write(RunDirectory& dir, const std::vector<PulloutRecord>& records) {
  if (records.size() <= written_) return;
  dir.appendPullout(records, written_);
  dir.appendBoxes(measurements_->takeBoxRows());
  written_ = records.size();
}

}  // namespace polydem
