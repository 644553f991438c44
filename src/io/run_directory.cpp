#include "io/run_directory.hpp"

#include "analysis/cone_angle.hpp"
#include "formats/record_columns.hpp"
#include "formats/snapshot_files.hpp"
#include "io/files.hpp"
#include "io/summary_json.hpp"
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

}  // namespace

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
  std::string text = pulloutHeader() + "\n";
  for (const DrivenBodyRecord& r : records) text += formatPulloutRow(r) + "\n";
  if (pullout_.is_open()) pullout_.close();
  writeFileAtomically(root_ / "pullout.csv", text);
  pullout_.open(root_ / "pullout.csv", std::ios::app | std::ios::binary);
  if (!pullout_) throw FileError((root_ / "pullout.csv").string() + ": cannot open for appending");
}

void RunDirectory::rewriteBoxes(std::string_view header, std::size_t keepRows) {
  const fs::path path = root_ / "boxes.csv";
  std::string text = std::string(header) + "\n";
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
  Json summary = summaryHeader("pullout", s.finished);
  summary["preset"] = s.preset;
  summary["grains"] = s.grains;
  summary["steps"] = s.steps;
  summary["simulated_seconds"] = jsonNumber(s.simulatedSeconds);
  summary["wall_seconds"] = jsonNumber(s.wallSeconds);
  summary["threads"] = s.threads;
  summary["threads_per_rank"] = s.threads;
  summary["particle_steps_per_second"] = jsonNumber(s.particleStepsPerSecond);
  addBedReport(summary, s.bed);
  if (!s.fieldSteps.empty()) {
    // One width per step, null where the step's fields were not written (not reached).
    Json widths = Json::array();
    for (const double width : s.comovingSurfaceWidths) widths.push_back(jsonNumber(width));
    summary["comoving_surface_width_steps"] = s.fieldSteps;
    summary["comoving_surface_width_m"] = std::move(widths);
  }
  addRecordResults(summary, records, s.plateWidth, report);
  writeSummaryFile(root_, summary);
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

void RunDirectory::writeSnapshot(long step, const SnapshotTime& time, const World& world, VtkFormat format,
                                 const RotationReference* reference) const {
  writeSnapshotFiles(root_, step, time, world, format, reference);
}

}  // namespace polydem
