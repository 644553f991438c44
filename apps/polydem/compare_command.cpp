// `polydem compare DIR...`: the force curves (with their fits), cone angles, d_force and
// Z of boxes 1 and c of several runs in one figure each (the paper's comparison over
// mu), labelled by the --label keys or else by the settings that differ.
#include "commands.hpp"
#include "overlay_figures.hpp"

#include "figures/figures.hpp"
#include "io/config_toml.hpp"
#include "io/files.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>

namespace polydem::app {
namespace {

/// Each key's value as a legend shows it: numbers with 6 digits (run.toml writes as
/// many as it takes to reproduce them exactly).
std::map<std::string, std::string> settingsOf(const PulloutConfig& config) {
  std::map<std::string, std::string> values;
  for (auto [key, value] : configValues(config)) {
    char* end = nullptr;
    const double number = std::strtod(value.c_str(), &end);
    if (end != value.c_str() && *end == '\0') {
      char shortForm[32];
      std::snprintf(shortForm, sizeof(shortForm), "%.6g", number);
      value = shortForm;
    }
    values[key] = value;
  }
  return values;
}

}  // namespace

int compareCommand(const std::vector<std::string>& directories, const std::string& out,
                   const std::vector<std::string>& labelKeys) {
  if (directories.size() < 2) throw FileError("compare needs at least two run directories");
  const std::vector<std::string> known = configKeys();
  for (const std::string& key : labelKeys)
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw ConfigError("compare --label " + key + ": unknown key '" + key + "'" + didYouMean(key, known));
  std::vector<std::map<std::string, std::string>> settings;
  for (const std::string& directory : directories)
    settings.push_back(settingsOf(
        loadConfigFile((std::filesystem::path(directory) / "run.toml").string(), PulloutConfig{})));
  // The legend: the --label keys' values, else the settings that differ between the
  // runs, else the folder names.
  std::vector<OverlayRun> runs;
  const std::string valueKey = labelKeys.empty() ? "contact.mu" : labelKeys.front();
  for (std::size_t i = 0; i < directories.size(); ++i) {
    std::string label;
    for (const std::string& key : labelKeys)
      label += (label.empty() ? "" : ", ") + key + " = " + settings[i].at(key);
    for (const auto& [key, value] : settings[i]) {
      if (!labelKeys.empty()) break;
      bool differs = false;
      for (const auto& other : settings) differs = differs || other.at(key) != value;
      if (differs && key != "run.preset") label += (label.empty() ? "" : ", ") + key + " = " + value;
    }
    // The figures against the setting: the first --label key's value, else mu.
    const std::string& value = settings[i].at(valueKey);
    char* end = nullptr;
    const double number = std::strtod(value.c_str(), &end);
    runs.push_back(
        {directories[i], label.empty() ? directories[i] : label,
         end != value.c_str() && *end == '\0' ? number : std::numeric_limits<double>::quiet_NaN()});
  }
  const std::vector<std::string> figures = drawOverlayFigures(runs, out, valueKey);
  std::printf("compare: %zu runs ->", runs.size());
  for (const std::string& figure : figures) std::printf(" %s/%s", out.c_str(), figure.c_str());
  std::printf("\n");
  for (const OverlayRun& r : runs) std::printf("  %s\n", r.label.c_str());
  return kExitOk;
}

}  // namespace polydem::app
