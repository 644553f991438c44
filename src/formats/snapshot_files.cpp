#include "formats/snapshot_files.hpp"

#include "formats/vtk_snapshot.hpp"
#include "io/files.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

namespace polydem {
namespace fs = std::filesystem;
namespace {

std::string formatTime(double time) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", time);
  return text;
}

}  // namespace

std::string stepName(const char* prefix, long step, const char* suffix) {
  char name[64];
  std::snprintf(name, sizeof(name), "%s%012ld%s", prefix, step, suffix);
  return name;
}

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
  // Sorted by name: the zero-padded step numbers sort by time. Temporaries (*.tmp) never match.
  std::vector<fs::path> files;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(root / "snapshots", error)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with("state-") && name.ends_with(".pdw")) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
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

void writeSnapshotFiles(const fs::path& root, long step, const SnapshotTime& time, const World& world,
                        VtkFormat format, const RotationReference* reference) {
  const fs::path folder = root / "snapshots";
  writeFileAtomically(folder / stepName("state-", step, ".pdw"), world.serialize());
  writeGrainsVtp(world, folder / stepName("grains-", step, ".vtp"), reference, format);
  writeContactsVtp(world, folder / stepName("contacts-", step, ".vtp"), format);
  // The indexes list every snapshot on disk, so a resumed run extends them. The times
  // of each entry are kept in times.csv, since the step alone does not give them once
  // the time step has changed on a resume, and the pull's clock is not known before it
  // starts. The newest entry of a step wins.
  std::map<long, SnapshotTime> entries = readSnapshotTimes(root);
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
