#include "io/scene_sources.hpp"

#include "geometry/overlap.hpp"
#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "scenario/pullout.hpp"
#include "scenario/scene.hpp"
#include "world/byte_stream.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

namespace polydem {
namespace fs = std::filesystem;
namespace {

std::string trim(const std::string& s) {
  const std::size_t begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t\r") - begin + 1);
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(trim(field));
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

bool parseNumber(const std::string& text, double& value) {
  if (text.empty()) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(value);
}

double signedArea(const ConvexPolygon& p) {
  double twice = 0.0;
  for (std::size_t i = 0; i < p.vertices.size(); ++i)
    twice += cross(p.vertices[i], p.vertices[(i + 1) % p.vertices.size()]);
  return 0.5 * twice;
}

/// The newest file in `folder` whose name starts with `prefix` and ends with `suffix`
/// (names carry zero-padded step numbers, so the last in name order is the newest).
std::optional<fs::path> newestFile(const fs::path& folder, const std::string& prefix,
                                   const std::string& suffix) {
  std::vector<fs::path> files;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with(prefix) && name.ends_with(suffix)) files.push_back(entry.path());
  }
  if (files.empty()) return std::nullopt;
  std::sort(files.begin(), files.end());
  return files.back();
}

World worldOfStateBytes(const std::vector<char>& bytes) {
  const std::size_t magicSize = 8;
  if (bytes.size() < magicSize) throw FormatError("too short to be a polydem state");
  const std::string magic(bytes.data(), magicSize);
  if (magic == "POLYDEMW") return World::deserialize(bytes.data(), bytes.size(), 1);
  if (magic == "POLYRUNS") return ScenarioRun::worldOfState(bytes.data(), bytes.size(), 1);
  if (magic == "POLYPULL" || magic == "POLYSCEN")
    throw FormatError(
        "a checkpoint of an older polydem (before pullouts and scenes shared one state): "
        "take the grains from one of its snapshots' state-*.pdw files instead");
  throw FormatError("not a polydem state or checkpoint");
}

}  // namespace

std::vector<CsvGrain> readGrainsCsv(const fs::path& path, const std::string& displayName) {
  std::ifstream in(path);
  if (!in) throw ConfigError(displayName + ": cannot open the grains CSV file");
  std::string line;
  int lineNumber = 0;
  int tagColumn = -1, xColumn = -1, yColumn = -1;
  std::size_t columns = 0;
  while (std::getline(in, line)) {
    ++lineNumber;
    if (trim(line).empty()) continue;
    const std::vector<std::string> header = splitCsv(line);
    columns = header.size();
    for (std::size_t c = 0; c < header.size(); ++c) {
      std::string name = header[c];
      std::transform(name.begin(), name.end(), name.begin(),
                     [](unsigned char ch) { return std::tolower(ch); });
      if (name == "tag") tagColumn = static_cast<int>(c);
      if (name == "x" || name == "x_m") xColumn = static_cast<int>(c);
      if (name == "y" || name == "y_m") yColumn = static_cast<int>(c);
    }
    break;
  }
  if (tagColumn < 0 || xColumn < 0 || yColumn < 0)
    throw ConfigError(displayName + ":" + std::to_string(lineNumber) +
                      ": the header must name the columns tag, x and y (one row per corner)");
  std::vector<CsvGrain> grains;
  std::map<std::string, std::size_t> indexOfTag;
  while (std::getline(in, line)) {
    ++lineNumber;
    if (trim(line).empty()) continue;
    const std::vector<std::string> fields = splitCsv(line);
    const std::string at = displayName + ":" + std::to_string(lineNumber);
    if (fields.size() != columns)
      throw ConfigError(at + ": " + std::to_string(fields.size()) + " fields, the header has " +
                        std::to_string(columns));
    Vec2 corner;
    if (!parseNumber(fields[static_cast<std::size_t>(xColumn)], corner.x) ||
        !parseNumber(fields[static_cast<std::size_t>(yColumn)], corner.y))
      throw ConfigError(at + ": x and y must be finite numbers (m)");
    const std::string& tag = fields[static_cast<std::size_t>(tagColumn)];
    if (tag.empty()) throw ConfigError(at + ": empty tag");
    auto [it, inserted] = indexOfTag.try_emplace(tag, grains.size());
    if (inserted) grains.push_back({{}, tag, lineNumber});
    grains[it->second].worldShape.vertices.push_back(corner);
  }
  if (grains.empty()) throw ConfigError(displayName + ": no grains (no rows after the header)");
  for (CsvGrain& g : grains) {
    const std::string what = displayName + ":" + std::to_string(g.line) + ": grain '" + g.tag + "'";
    if (g.worldShape.vertices.size() < 3 ||
        g.worldShape.vertices.size() > static_cast<std::size_t>(kMaxPolygonCorners))
      throw ConfigError(what + " has " + std::to_string(g.worldShape.vertices.size()) +
                        " corners; a grain needs 3 to 64");
    if (signedArea(g.worldShape) < 0.0)
      std::reverse(g.worldShape.vertices.begin(), g.worldShape.vertices.end());
    if (!isStrictlyConvexCounterClockwise(g.worldShape))
      throw ConfigError(what +
                        " is not a strictly convex polygon (corners in order round the outline, no three "
                        "in a line)");
  }
  return grains;
}

std::vector<StateGrain> readGrainsFromState(const fs::path& path, RunState which,
                                            const std::string& displayName) {
  fs::path file = path;
  std::error_code error;
  if (fs::is_directory(path, error)) {
    const std::optional<fs::path> found = which == RunState::NewestCheckpoint
                                              ? newestFile(path / "checkpoints", "checkpoint-", ".pdc")
                                              : newestFile(path / "snapshots", "state-", ".pdw");
    if (!found)
      throw ConfigError(
          displayName + ": the run directory has no " +
          (which == RunState::NewestCheckpoint ? "checkpoints/checkpoint-*.pdc" : "snapshots/state-*.pdw"));
    file = *found;
  }
  std::vector<char> bytes;
  try {
    bytes = readFile(file);
  } catch (const FileError& e) {
    throw ConfigError(displayName + ": " + e.what());
  }
  std::optional<World> world;
  try {
    world.emplace(worldOfStateBytes(bytes));
  } catch (const FormatError& e) {
    throw ConfigError(displayName + ": " + file.string() + ": cannot take grains from it: " + e.what());
  }
  std::vector<std::uint32_t> tags = world->tags();
  std::sort(tags.begin(), tags.end());
  std::vector<StateGrain> grains;
  for (std::uint32_t tag : tags) {
    const BodyState b = world->body(tag);
    if (b.motion != Motion::Dynamic) continue;
    grains.push_back({world->localShape(tag), b.position, b.angle, b.velocity, b.angularVelocity, tag});
  }
  return grains;
}

}  // namespace polydem
