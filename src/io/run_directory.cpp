#include "io/run_directory.hpp"

#include "analysis/cone_angle.hpp"
#include "io/files.hpp"
#include "io/json_text.hpp"
#include "io/pullout_measurements.hpp"
#include "io/vtk_snapshot.hpp"
#include "version/version.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <utility>

namespace polydem {
namespace fs = std::filesystem;
namespace {

const char* const kOwnedEntries[] = {
    "run.toml",     "pullout.csv", "summary.json", "run.log",     "checkpoints", "snapshots",
    "boxes.csv",    "figures",     "fields",       "reanalysis",  "bodies.csv",  "trajectories.csv",
    "contacts.csv", "energy.csv",  "driven.csv",   "report.html", "run.h5"};

/// Files named <prefix>*<suffix> in `folder`, sorted by name: the zero-padded step
/// numbers sort by time. Temporaries (*.tmp) never match.
std::vector<fs::path> filesIn(const fs::path& folder, const char* prefix, const char* suffix) {
  std::vector<fs::path> files;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with(prefix) && name.ends_with(suffix)) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<fs::path> checkpointsIn(const fs::path& folder) { return filesIn(folder, "checkpoint-", ".pdc"); }

/// An exclusive flock on the folder `root`, or FileError when another process holds one.
int lockFolder(const fs::path& root) {
  const int fd = ::open(root.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw FileError(root.string() + ": cannot open the run directory: " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd);
    if (error == EWOULDBLOCK)
      throw FileError(root.string() +
                      ": another polydem process is working in this run directory; wait until it "
                      "ends (or stop it: it writes a checkpoint on SIGINT or SIGTERM)");
    return -1;  // a filesystem without locks: go on unlocked
  }
  return fd;
}

std::string formatTime(double time) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", time);
  return text;
}

std::string stepName(const char* prefix, long step, const char* suffix) {
  char name[64];
  std::snprintf(name, sizeof(name), "%s%012ld%s", prefix, step, suffix);
  return name;
}

}  // namespace

std::string formatAlphaCells(const DrivenBodyRecord& r) {
  std::string text;
  char cell[32];
  bool first = true;
  for (const double angle : {r.alphaDeg, r.alphaEdgeDeg, r.alphaPlateDeg, r.alphaLeftDeg, r.alphaRightDeg}) {
    if (!first) text += ',';
    first = false;
    if (std::isfinite(angle)) {  // empty when the cone is not measurable (no co-moving structure)
      std::snprintf(cell, sizeof(cell), "%.6g", angle);
      text += cell;
    }
  }
  return text;
}

std::string formatPulloutRow(const DrivenBodyRecord& r) {
  char row[256];
  std::snprintf(row, sizeof(row), "%.9g,%.9g,%.9g,%.9g,%lld,%.6g,", r.time, r.dh, r.forceY, r.forceX,
                static_cast<long long>(r.contacts), r.dForce);
  std::string text = row + formatAlphaCells(r);
  for (const double force : {r.wallLeftFx, r.wallRightFx, r.wallLeftDfx, r.wallRightDfx}) {
    text += ',';
    if (std::isfinite(force)) {  // empty without side walls
      std::snprintf(row, sizeof(row), "%.9g", force);
      text += row;
    }
  }
  // Empty where not measurable: no cavity below the plate yet, no heap.
  for (const double surface :
       {r.backfillLeftDeg, r.backfillRightDeg, r.surfaceMean, r.heapHeight, r.heapSlopeDeg}) {
    text += ',';
    if (std::isfinite(surface)) {
      std::snprintf(row, sizeof(row), "%.6g", surface);
      text += row;
    }
  }
  return text;
}

RunDirectory RunDirectory::create(const fs::path& root, bool force) {
  std::error_code error;
  const bool exists = fs::exists(root, error);
  if (exists && !fs::is_empty(root, error) && !force)
    throw FileError(root.string() +
                    ": the run directory exists already; use --force to overwrite it, or another --out");
  fs::create_directories(root, error);
  if (error) throw FileError(root.string() + ": cannot create the run directory: " + error.message());
  RunDirectory dir(root, lockFolder(root));
  if (exists)
    for (const char* entry : kOwnedEntries) fs::remove_all(root / entry, error);
  dir.prepareForWriting();
  dir.log(polydemProvenance());  // the first line of run.log: which polydem wrote this directory
  return dir;
}

RunDirectory RunDirectory::open(const fs::path& root) {
  if (!fs::is_directory(root)) throw FileError(root.string() + ": no such run directory");
  if (!fs::exists(root / "run.toml")) throw FileError(root.string() + ": not a run directory (no run.toml)");
  return RunDirectory(root, lockFolder(root));
}

RunDirectory::RunDirectory(RunDirectory&& other) noexcept
    : root_(std::move(other.root_)),
      lockFd_(std::exchange(other.lockFd_, -1)),
      pullout_(std::move(other.pullout_)),
      boxes_(std::move(other.boxes_)),
      log_(std::move(other.log_)) {}

RunDirectory::~RunDirectory() {
  if (lockFd_ >= 0) ::close(lockFd_);  // releases the flock
}

std::size_t RunDirectory::prepareForWriting() const {
  std::error_code error;
  fs::create_directories(root_ / "checkpoints", error);
  fs::create_directories(root_ / "snapshots", error);
  if (error)
    throw FileError(root_.string() + ": cannot create checkpoints/ or snapshots/: " + error.message());
  // Under the lock, every temporary here is a leftover of a process that died writing it.
  auto owned = [](const std::string& name) {
    return std::find(std::begin(kOwnedEntries), std::end(kOwnedEntries), name) != std::end(kOwnedEntries);
  };
  auto any = [](const std::string&) { return true; };
  std::size_t removed = removeTemporaryFiles(root_, owned);
  for (const char* folder : {"checkpoints", "snapshots", "fields", "figures", "reanalysis"})
    removed += removeTemporaryFiles(root_ / folder, any);
  return removed;
}

void RunDirectory::writeConfig(const std::string& toml) const {
  // A comment, so that run.toml still loads back (and reproduces the run) unchanged.
  writeFileAtomically(configPath(), "# written by " + polydemProvenance() + "\n" + toml);
}

void RunDirectory::rewritePullout(const std::vector<DrivenBodyRecord>& records) {
  std::string text = std::string(kPulloutHeader) + "\n";
  for (const DrivenBodyRecord& r : records) text += formatPulloutRow(r) + "\n";
  if (pullout_.is_open()) pullout_.close();
  writeFileAtomically(root_ / "pullout.csv", text);
  pullout_.open(root_ / "pullout.csv", std::ios::app | std::ios::binary);
  if (!pullout_) throw FileError((root_ / "pullout.csv").string() + ": cannot open for appending");
}

void RunDirectory::rewriteBoxes(std::size_t keepRows) {
  const fs::path path = root_ / "boxes.csv";
  std::string text = std::string(PulloutMeasurements::kBoxesHeader) + "\n";
  {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);  // the header
    for (std::size_t kept = 0; kept < keepRows && std::getline(in, line); ++kept) text += line + "\n";
  }
  if (boxes_.is_open()) boxes_.close();
  writeFileAtomically(path, text);
  boxes_.open(path, std::ios::app | std::ios::binary);
  if (!boxes_) throw FileError(path.string() + ": cannot open for appending");
}

void RunDirectory::appendBoxes(const std::vector<std::string>& rows) {
  for (const std::string& row : rows) boxes_ << row << '\n';
  boxes_.flush();
  if (!boxes_) throw FileError((root_ / "boxes.csv").string() + ": cannot write (disk full?)");
}

void RunDirectory::appendPullout(const std::vector<DrivenBodyRecord>& records, std::size_t from) {
  for (std::size_t i = from; i < records.size(); ++i) pullout_ << formatPulloutRow(records[i]) << '\n';
  pullout_.flush();
  if (!pullout_) throw FileError((root_ / "pullout.csv").string() + ": cannot write (disk full?)");
}

std::string forceCurveJson(const ForceCurveReport& r, int indent) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  const PhaseAnalysis& p = r.phases;
  std::ostringstream json;
  json << "{\n";
  json << pad << "  \"phases\": {\n";
  json << pad << "    \"peak_found\": " << (p.peakFound ? "true" : "false") << ",\n";
  json << pad << "    \"smoothed_peak_force_N\": " << jsonNumber(p.smoothedPeakForce) << ",\n";
  json << pad << "    \"smoothed_peak_dh_m\": " << jsonNumber(p.smoothedPeakDh) << ",\n";
  json << pad << "    \"dh_1_to_2_m\": " << (p.found12 ? jsonNumber(p.dh12) : "null") << ",\n";
  json << pad << "    \"dh_2_to_3_m\": " << (p.found23 ? jsonNumber(p.dh23) : "null") << ",\n";
  json << pad << "    \"smoothing_window_m\": " << jsonNumber(p.window) << ",\n";
  json << pad << "    \"smoothing_window_max_m\": " << jsonNumber(p.maxWindow) << ",\n";
  json << pad << "    \"smoothing_window_growth\": " << jsonNumber(p.windowGrowth) << ",\n";
  json << pad << "    \"noise_std_N\": " << jsonNumber(p.noiseStd) << ",\n";
  json << pad << "    \"noise_lag1_autocorrelation\": " << jsonNumber(p.noiseLag1Autocorrelation) << ",\n";
  json << pad << "    \"noise_correlation_factor\": " << jsonNumber(p.noiseCorrelationFactor) << ",\n";
  json << pad << "    \"note\": " << jsonString(p.note) << "\n";
  json << pad << "  },\n";
  json << pad << "  \"linear_fit\": {\n";
  json << pad << "    \"dh_lo_m\": " << jsonNumber(r.fitRange.lo) << ",\n";
  json << pad << "    \"dh_hi_m\": " << jsonNumber(r.fitRange.hi) << ",\n";
  json << pad << "    \"points\": " << r.fit.points << ",\n";
  json << pad << "    \"slope_N_per_m\": " << jsonNumber(r.fit.slope) << ",\n";
  json << pad << "    \"slope_error_N_per_m\": " << jsonNumber(r.fit.slopeError) << ",\n";
  json << pad << "    \"intercept_N\": " << jsonNumber(r.fit.intercept) << ",\n";
  json << pad << "    \"intercept_error_N\": " << jsonNumber(r.fit.interceptError) << ",\n";
  json << pad << "    \"fit_error_method\": " << jsonString(fitErrorMethod(r.fit)) << ",\n";
  json << pad << "    \"slope_error_ols_N_per_m\": " << jsonNumber(r.fit.olsSlopeError) << ",\n";
  json << pad << "    \"intercept_error_ols_N\": " << jsonNumber(r.fit.olsInterceptError) << ",\n";
  json << pad << "    \"residual_lag1_autocorrelation\": " << jsonNumber(r.fit.residualLag1Autocorrelation)
       << ",\n";
  json << pad << "    \"effective_samples\": " << jsonNumber(r.fit.effectiveSamples) << "\n";
  json << pad << "  }\n";
  json << pad << "}";
  return json.str();
}

ForceCurveReport analyseRecords(const std::vector<DrivenBodyRecord>& records, double plateWidth,
                                double smoothingWindowFraction) {
  std::vector<double> dh, force;
  for (const DrivenBodyRecord& r : records) {
    dh.push_back(r.dh);
    force.push_back(r.forceY);
  }
  return analyseForceCurve(dh, force, paperLinearFitRange(plateWidth),
                           pulloutPhaseSettings(plateWidth, smoothingWindowFraction));
}

void RunDirectory::writeSummary(const RunSummary& s, const std::vector<DrivenBodyRecord>& records,
                                const ForceCurveReport* report) const {
  std::ostringstream json;
  json.precision(10);
  json << "{\n";
  json << "  \"preset\": \"" << s.preset << "\",\n";
  json << "  \"polydem_version\": " << jsonString(polydemVersion()) << ",\n";
  json << "  \"polydem_commit\": " << jsonString(polydemCommit()) << ",\n";
  json << "  \"finished\": " << (s.finished ? "true" : "false") << ",\n";
  json << "  \"grains\": " << s.grains << ",\n";
  json << "  \"steps\": " << s.steps << ",\n";
  json << "  \"simulated_seconds\": " << s.simulatedSeconds << ",\n";
  json << "  \"wall_seconds\": " << s.wallSeconds << ",\n";
  json << "  \"threads\": " << s.threads << ",\n";
  json << "  \"particle_steps_per_second\": " << s.particleStepsPerSecond << ",\n";
  json << "  \"records\": " << records.size() << ",\n";
  if (s.bed.measured()) {
    json << "  \"bed_height_m\": " << s.bed.bedHeight << ",\n";
    json << "  \"plate_depth_m\": " << s.bed.plateDepth << ",\n";
    json << "  \"plate_height_fraction\": " << s.bed.plateHeightFraction << ",\n";
    json << "  \"packing_fraction\": " << s.bed.packingFraction << ",\n";
    json << "  \"bed_grains\": " << s.bed.grains << ",\n";
    json << "  \"bed_settled\": " << (s.bed.settled() ? "true" : "false") << ",\n";
    json << "  \"settle_seconds\": [" << s.bed.settleSecondsBelow << ", " << s.bed.settleSecondsAbove
         << "],\n";
    json << "  \"settle_energy_ratio\": [" << s.bed.energyRatioBelow << ", " << s.bed.energyRatioAbove
         << "],\n";
  }
  if (!s.fieldSteps.empty()) {
    // One width per step, null where the step's fields were not written (not reached).
    json << "  \"comoving_surface_width_steps\": [";
    for (std::size_t i = 0; i < s.fieldSteps.size(); ++i)
      json << (i ? ", " : "") << jsonString(s.fieldSteps[i]);
    json << "],\n  \"comoving_surface_width_m\": [";
    for (std::size_t i = 0; i < s.fieldSteps.size(); ++i)
      json << (i ? ", " : "")
           << jsonNumber(comovingSurfaceWidthAtStep(
                  root_ / "fields" / ("step-" + s.fieldSteps[i] + "-grains.csv"), s.boxWidth, s.meanRadius));
    json << "],\n";
  }
  json << recordResultsJson(records, s.plateWidth, report);
  json << "\n}\n";
  writeFileAtomically(root_ / "summary.json", json.str());
}

std::string recordResultsJson(const std::vector<DrivenBodyRecord>& records, double plateWidth,
                              const ForceCurveReport* report) {
  const DrivenBodyRecord* peak = nullptr;
  for (const DrivenBodyRecord& r : records)
    if (peak == nullptr || r.forceY > peak->forceY) peak = &r;
  std::ostringstream json;
  json.precision(10);
  {
    std::vector<double> dh, alpha, alphaEdge, alphaPlate;
    for (const DrivenBodyRecord& r : records) {
      dh.push_back(r.dh);
      alpha.push_back(r.alphaDeg);
      alphaEdge.push_back(r.alphaEdgeDeg);
      alphaPlate.push_back(r.alphaPlateDeg);
    }
    const double from = alphaStableFromDh(plateWidth);
    const StableAngle stable = stableAngle(dh, alpha, from);
    const StableAngle stableEdge = stableAngle(dh, alphaEdge, from);
    const StableAngle stablePlate = stableAngle(dh, alphaPlate, from);
    json << "  \"alpha_stable_from_dh_m\": " << jsonNumber(from) << ",\n";
    json << "  \"alpha_stable_deg\": " << jsonNumber(stable.meanDeg) << ",\n";
    json << "  \"alpha_stable_std_deg\": " << jsonNumber(stable.stdDeg) << ",\n";
    json << "  \"alpha_stable_sem_deg\": " << jsonNumber(stable.semDeg) << ",\n";
    json << "  \"alpha_stable_sem_batches\": " << stable.batches << ",\n";
    json << "  \"alpha_stable_records\": " << stable.count << ",\n";
    json << "  \"alpha_edge_stable_deg\": " << jsonNumber(stableEdge.meanDeg) << ",\n";
    json << "  \"alpha_plate_stable_deg\": " << jsonNumber(stablePlate.meanDeg) << ",\n";
    json << "  \"alpha_plate_stable_sem_deg\": " << jsonNumber(stablePlate.semDeg) << ",\n";
  }
  if (peak != nullptr) {
    json << "  \"peak_force_N\": " << peak->forceY << ",\n";
    json << "  \"peak_dh_m\": " << peak->dh;
  } else {
    json << "  \"peak_force_N\": null,\n";
    json << "  \"peak_dh_m\": null";
  }
  if (report != nullptr) json << ",\n  \"force_curve\": " << forceCurveJson(*report, 2);
  return json.str();
}

void RunDirectory::log(const std::string& line) {
  if (!log_.is_open()) log_.open(root_ / "run.log", std::ios::app);
  log_ << line << '\n';
  log_.flush();
}

void RunDirectory::writeCheckpoint(long step, const std::vector<char>& bytes) const {
  const fs::path folder = root_ / "checkpoints";
  writeFileAtomically(folder / stepName("checkpoint-", step, ".pdc"), bytes);
  // Keep the newest two: if the newest is ever damaged, the one before is still there.
  std::vector<fs::path> files = checkpointsIn(folder);
  std::error_code error;
  while (files.size() > 2) {
    fs::remove(files.front(), error);
    files.erase(files.begin());
  }
}

std::vector<fs::path> RunDirectory::checkpoints() const { return checkpointsIn(root_ / "checkpoints"); }

std::map<long, SnapshotTime> readSnapshotTimes(const fs::path& root) {
  std::map<long, SnapshotTime> times;
  std::ifstream in(root / "snapshots" / "times.csv");
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream row(line);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    if (fields.size() < 2) continue;
    try {
      SnapshotTime t;
      const long step = std::stol(fields[0]);
      t.time = std::stod(fields[1]);
      if (fields.size() >= 4 && !fields[2].empty() && !fields[3].empty())
        t.pullTime = std::stod(fields[2]), t.dh = std::stod(fields[3]);
      times[step] = t;  // a later row of the same step replaces an earlier one
    } catch (const std::exception&) {
      continue;  // the header, or a line cut by a crash
    }
  }
  return times;
}

std::vector<fs::path> snapshotStatesIn(const fs::path& root) {
  return filesIn(root / "snapshots", "state-", ".pdw");
}

long snapshotStateStep(const fs::path& state) {
  const std::string name = state.filename().string();  // state-000000012000.pdw
  if (name.starts_with("state-") && name.ends_with(".pdw")) {
    const char* begin = name.data() + std::strlen("state-");
    const char* end = name.data() + name.size() - std::strlen(".pdw");
    long step = 0;
    const auto [ptr, error] = std::from_chars(begin, end, step);
    if (begin < end && error == std::errc() && ptr == end) return step;
  }
  throw FileError(state.string() + ": not a snapshot state name (state-<step>.pdw)");
}

void RunDirectory::writeSnapshot(long step, const SnapshotTime& time, const World& world, VtkFormat format,
                                 const RotationReference* reference) const {
  const fs::path folder = root_ / "snapshots";
  writeFileAtomically(folder / stepName("state-", step, ".pdw"), world.serialize());
  writeGrainsVtp(world, folder / stepName("grains-", step, ".vtp"), reference, format);
  writeContactsVtp(world, folder / stepName("contacts-", step, ".vtp"), format);
  // The indexes list every snapshot on disk, so a resumed run extends them. The times
  // of each entry are kept in times.csv, since the step alone does not give them once
  // the time step has changed on a resume, and the pull's clock is not known before it
  // starts. The newest entry of a step wins.
  std::map<long, SnapshotTime> entries = readSnapshotTimes(root_);
  entries[step] = time;
  auto optional = [](double value) { return std::isfinite(value) ? formatTime(value) : std::string(); };
  std::string text = std::string(kSnapshotTimesHeader) + "\n";
  for (const auto& [entryStep, e] : entries)
    text.append(std::to_string(entryStep))
        .append(1, ',')
        .append(formatTime(e.time))
        .append(1, ',')
        .append(optional(e.pullTime))
        .append(1, ',')
        .append(optional(e.dh))
        .append(1, '\n');
  writeFileAtomically(folder / "times.csv", text);
  // The pull's start on the run's clock, from the newest entry that has both.
  double pullStart = 0.0;
  for (const auto& [entryStep, e] : entries)
    if (std::isfinite(e.pullTime)) pullStart = e.time - e.pullTime;
  std::vector<std::pair<double, std::string>> grains, contacts;
  for (const auto& [entryStep, e] : entries) {
    if (!fs::exists(folder / stepName("grains-", entryStep, ".vtp"))) continue;
    const double t = std::isfinite(e.pullTime) ? e.pullTime : e.time - pullStart;
    grains.emplace_back(t, stepName("grains-", entryStep, ".vtp"));
    contacts.emplace_back(t, stepName("contacts-", entryStep, ".vtp"));
  }
  writePvd(folder / "grains.pvd", grains);
  writePvd(folder / "contacts.pvd", contacts);
}

}  // namespace polydem
