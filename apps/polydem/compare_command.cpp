// `polydem compare DIR...`: the force curves and cone angles of several runs in one
// figure each (the paper's comparison over mu), labelled by the settings that differ.
#include "commands.hpp"

#include "io/config_toml.hpp"
#include "io/figures.hpp"
#include "io/files.hpp"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

namespace polydem::app {
namespace {

struct RunCurves {
  std::string label;
  std::vector<double> dh, force, alpha;
};

/// dh_m, force_y_N and alpha_deg columns of a pullout.csv, found by header name.
void readPullout(const std::filesystem::path& path, RunCurves& run) {
  const std::vector<char> bytes = readFile(path);
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  std::string line;
  if (!std::getline(in, line)) throw FileError(path.string() + ": empty");
  std::vector<std::string> header;
  {
    std::stringstream fields(line);
    std::string name;
    while (std::getline(fields, name, ',')) header.push_back(name);
  }
  auto column = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw FileError(path.string() + ": no column " + name);
  };
  const std::size_t dh = column("dh_m"), force = column("force_y_N"), alpha = column("alpha_deg");
  long number = 1;
  while (std::getline(in, line)) {
    ++number;
    std::vector<std::string> fields;
    std::stringstream row(line);
    std::string field;
    while (std::getline(row, field, ',')) fields.push_back(field);
    if (line.ends_with(',')) fields.emplace_back();
    if (fields.size() != header.size())
      throw FileError(path.string() + ":" + std::to_string(number) + ": expected " + std::to_string(header.size()) +
                      " fields");
    try {
      run.dh.push_back(std::stod(fields[dh]));
      run.force.push_back(std::stod(fields[force]));
      run.alpha.push_back(fields[alpha].empty() ? std::numeric_limits<double>::quiet_NaN() : std::stod(fields[alpha]));
    } catch (const std::exception&) {
      throw FileError(path.string() + ":" + std::to_string(number) + ": not a number");
    }
  }
}

/// key = value lines of a resolved configuration (comments dropped).
std::map<std::string, std::string> settingsOf(const RunConfig& config) {
  std::map<std::string, std::string> values;
  std::istringstream text(writeConfig(config));
  std::string line, table;
  while (std::getline(text, line)) {
    if (line.starts_with("[")) table = line.substr(1, line.find(']') - 1);
    const std::size_t equals = line.find(" = ");
    if (equals == std::string::npos || line.starts_with("#")) continue;
    std::string value = line.substr(equals + 3);
    value = value.substr(0, value.find("  #"));
    value.erase(value.find_last_not_of(' ') + 1);
    // Numbers are written with 17 digits to reproduce exactly; a legend wants 6.
    char* end = nullptr;
    const double number = std::strtod(value.c_str(), &end);
    if (end != value.c_str() && *end == '\0') {
      char shortForm[32];
      std::snprintf(shortForm, sizeof(shortForm), "%.6g", number);
      value = shortForm;
    }
    values[table + "." + line.substr(0, equals)] = value;
  }
  return values;
}

}  // namespace

int compareCommand(const std::vector<std::string>& directories, const std::string& out) {
  if (directories.size() < 2) throw FileError("compare needs at least two run directories");
  std::vector<RunCurves> runs(directories.size());
  std::vector<std::map<std::string, std::string>> settings;
  for (std::size_t i = 0; i < directories.size(); ++i) {
    const std::filesystem::path dir = directories[i];
    settings.push_back(settingsOf(loadConfigFile((dir / "run.toml").string(), RunConfig{})));
    readPullout(dir / "pullout.csv", runs[i]);
  }
  // The legend: the settings that differ between the runs (or the folder names).
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::string label;
    for (const auto& [key, value] : settings[i]) {
      bool differs = false;
      for (const auto& other : settings) differs = differs || other.at(key) != value;
      if (differs && key != "run.preset") label += (label.empty() ? "" : ", ") + key + " = " + value;
    }
    runs[i].label = label.empty() ? directories[i] : label;
  }
  std::filesystem::create_directories(out);
  LinePlot force{"Pullout force against plate displacement", "dh (m)", "F_y (N)", {}, {}, 1100, 700};
  LinePlot alpha{"Cone side angle (positive: inward)", "dh (m)", "alpha (deg)", {}, {}, 1100, 700};
  for (const RunCurves& r : runs) {
    force.series.push_back({r.label, r.dh, r.force, LineStyle::Line, std::nullopt});
    alpha.series.push_back({r.label, r.dh, r.alpha, LineStyle::Markers, std::nullopt});
  }
  plotLines(force, std::filesystem::path(out) / "force_displacement.png");
  plotLines(alpha, std::filesystem::path(out) / "alpha.png");
  std::printf("compare: %zu runs -> %s/force_displacement.png, %s/alpha.png\n", runs.size(), out.c_str(),
              out.c_str());
  for (const RunCurves& r : runs) std::printf("  %s\n", r.label.c_str());
  return kExitOk;
}

}  // namespace polydem::app
