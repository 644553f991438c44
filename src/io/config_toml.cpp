#include "io/config_toml.hpp"

#include "geometry/convex_polygon.hpp"
#include "scenario/presets.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <variant>
#include <sys/stat.h>

namespace polydem {
namespace {

/// One configuration key: where it lives in RunConfig, its unit, help and range.
struct Key {
  std::string name;  ///< "table.key"
  const char* unit;
  const char* help;
  std::function<void(RunConfig&, const toml::node&, const std::string& where)> read;
  std::function<std::string(const RunConfig&)> write;
  std::function<void(const RunConfig&)> check;
};

std::string quoted(const std::string& s) { return "'" + s + "'"; }

/// `s` as a TOML basic string: quotes, backslashes and control characters escaped.
std::string tomlString(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      char escape[8];
      std::snprintf(escape, sizeof(escape), "\\u%04x", c);
      out += escape;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string where(const toml::node& node, const std::string& source) {
  const auto& begin = node.source().begin;
  return source + ":" + std::to_string(begin.line) + ":" + std::to_string(begin.column);
}

/// The shortest text that reads back as the same double (std::to_chars without a
/// precision: 0.005, 2.5e-06, 0.30000000000000004, 5e-324), so run.toml and messages
/// show the value that was written, not the 17-digit expansion of its binary form.
std::string formatDouble(double value) {
  char buffer[40];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  std::string text(buffer, error == std::errc() ? end : buffer);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";  // TOML float, not integer
  return text;
}

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool minExclusive = false;
};

std::string describe(const Range& r) {
  std::string s;
  if (std::isfinite(r.min)) s += (r.minExclusive ? "> " : ">= ") + formatDouble(r.min);
  if (std::isfinite(r.max)) s += (s.empty() ? "<= " : " and <= ") + formatDouble(r.max);
  return s;
}

template <class Section, class T>
Key makeKey(std::string name, Section RunConfig::*section, T Section::*field, const char* unit, const char* help,
            Range range = {}) {
  Key key;
  key.name = name;
  key.unit = unit;
  key.help = help;
  key.read = [name, section, field](RunConfig& c, const toml::node& node, const std::string& at) {
    T& target = c.*section.*field;
    if constexpr (std::is_same_v<T, bool>) {
      auto b = node.as_boolean();
      if (!b) throw ConfigError(at + ": key " + quoted(name) + " must be true or false");
      target = b->get();
    } else if constexpr (std::is_same_v<T, double>) {
      if (auto v = node.as_floating_point()) target = v->get();
      else if (auto i = node.as_integer()) target = static_cast<double>(i->get());
      else throw ConfigError(at + ": key " + quoted(name) + " must be a number");
    } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::int64_t>) {
      auto i = node.as_integer();
      if (!i) throw ConfigError(at + ": key " + quoted(name) + " must be an integer");
      if (i->get() < std::numeric_limits<T>::min() || i->get() > std::numeric_limits<T>::max())
        throw ConfigError(at + ": key " + quoted(name) + " is out of the integer range");
      target = static_cast<T>(i->get());
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      const toml::array* array = node.as_array();
      if (!array) throw ConfigError(at + ": key " + quoted(name) + " must be a list of numbers, e.g. [0.1, 0.2]");
      target.clear();
      for (const toml::node& element : *array) {
        if (auto v = element.as_floating_point()) target.push_back(v->get());
        else if (auto i = element.as_integer()) target.push_back(static_cast<double>(i->get()));
        else throw ConfigError(at + ": key " + quoted(name) + " must be a list of numbers");
      }
    } else {
      auto s = node.as_string();
      if (!s) throw ConfigError(at + ": key " + quoted(name) + " must be a string");
      target = s->get();
    }
  };
  key.write = [section, field](const RunConfig& c) -> std::string {
    const T& value = c.*section.*field;
    if constexpr (std::is_same_v<T, bool>) return value ? "true" : "false";
    else if constexpr (std::is_same_v<T, double>) return formatDouble(value);
    else if constexpr (std::is_same_v<T, std::string>) return tomlString(value);
    else if constexpr (std::is_same_v<T, std::vector<double>>) {
      std::string list = "[";
      for (std::size_t i = 0; i < value.size(); ++i) list += (i ? ", " : "") + formatDouble(value[i]);
      return list + "]";
    } else return std::to_string(value);
  };
  key.check = [name, section, field, range](const RunConfig& c) {
    auto checkOne = [&](double v) {
      const bool low = range.minExclusive ? !(v > range.min) : !(v >= range.min);
      if (!std::isfinite(v) || low || !(v <= range.max))
        throw ConfigError("key " + quoted(name) + " = " + formatDouble(v) + " is out of range: it must be " +
                          (describe(range).empty() ? std::string("finite") : describe(range)));
    };
    if constexpr (std::is_same_v<T, std::vector<double>>) {
      for (double v : c.*section.*field) checkOne(v);
    } else if constexpr (!std::is_same_v<T, std::string> && !std::is_same_v<T, bool>) {
      checkOne(static_cast<double>(c.*section.*field));
    } else {
      (void)(c.*section.*field);  // strings have no range (clang: the captures are used)
    }
  };
  return key;
}

constexpr Range kPositive{0.0, std::numeric_limits<double>::infinity(), true};
constexpr Range kNonNegative{0.0};

const std::vector<Key>& keys() {
  static const std::vector<Key> table = [] {
    std::vector<Key> k;
    using R = RunConfig;
    k.push_back(makeKey("run.preset", &R::run, &RunInfo::preset, "", "preset this configuration started from"));
    k.push_back(makeKey("run.seed", &R::run, &RunInfo::seed, "", "seed of grain shapes and placement", kNonNegative));
    k.push_back(makeKey("grains.min_corners", &R::grains, &GrainConfig::minCorners, "", "fewest corners", {3, 64}));
    k.push_back(makeKey("grains.max_corners", &R::grains, &GrainConfig::maxCorners, "", "most corners", {3, 64}));
    k.push_back(makeKey("grains.mean_radius", &R::grains, &GrainConfig::meanRadius, "m", "r_mean", kPositive));
    k.push_back(makeKey("grains.radius_spread", &R::grains, &GrainConfig::radiusSpread, "",
                        "circum-radius uniform in [1-s, 1+s] r_mean", {0.0, 0.9}));
    k.push_back(makeKey("grains.density", &R::grains, &GrainConfig::density, "kg/m^2", "rho", kPositive));
    k.push_back(makeKey("grains.shape", &R::grains, &GrainConfig::shape, "",
                        "corner placement: \"ellipse\" (the authors' rule) or \"random-angles\" (first round's)"));
    k.push_back(makeKey("contact.youngs_modulus", &R::contact, &ContactConfig::youngModulus, "N/m", "Y", kPositive));
    k.push_back(makeKey("contact.damping", &R::contact, &ContactConfig::damping, "", "gamma", kNonNegative));
    k.push_back(makeKey("contact.mu", &R::contact, &ContactConfig::mu, "", "friction coefficient of the pullout",
                        kNonNegative));
    k.push_back(makeKey("contact.tangential_stiffness_ratio", &R::contact, &ContactConfig::tangentialStiffnessRatio,
                        "", "k_t / Y", kNonNegative));
    k.push_back(makeKey("contact.tangential_damping", &R::contact, &ContactConfig::tangentialDamping, "",
                        "c_t in F_T = S - c_t sqrt(k_t m_t) v_t", kNonNegative));
    k.push_back(makeKey("time.dt", &R::time, &TimeConfig::dt, "s", "time step", kPositive));
    k.push_back(makeKey("broadphase.skin", &R::broadphase, &BroadPhaseConfig::skin, "m", "Verlet skin", kNonNegative));
    k.push_back(makeKey("box.width", &R::box, &BoxConfig::width, "m", "inner width", kPositive));
    k.push_back(makeKey("box.height", &R::box, &BoxConfig::height, "m", "wall height", kPositive));
    k.push_back(makeKey("box.wall_thickness", &R::box, &BoxConfig::wallThickness, "m", "wall thickness", kPositive));
    k.push_back(makeKey("plate.width", &R::plate, &PlateConfig::width, "m", "plate width", kPositive));
    k.push_back(makeKey("plate.thickness", &R::plate, &PlateConfig::thickness, "m", "plate thickness", kPositive));
    k.push_back(makeKey("plate.velocity", &R::plate, &PlateConfig::velocity, "m/s", "v_plate, upwards", {}));
    k.push_back(makeKey("deposition.grains_below", &R::deposition, &DepositionConfig::grainsBelow, "",
                        "grains dropped before the plate is placed", {1, 5e6}));
    k.push_back(makeKey("deposition.grains_above", &R::deposition, &DepositionConfig::grainsAbove, "",
                        "grains dropped on top of the plate", {0, 5e6}));
    k.push_back(makeKey("deposition.settle_energy_ratio", &R::deposition, &DepositionConfig::settleEnergyRatio,
                        "m g r_mean", "settled when kinetic energy per grain is below this", kPositive));
    k.push_back(makeKey("deposition.max_settle_time", &R::deposition, &DepositionConfig::maxSettleTime, "s",
                        "longest settling of one stage", kPositive));
    k.push_back(makeKey("deposition.relax_time", &R::deposition, &DepositionConfig::relaxTime, "s",
                        "relaxation after friction is switched on", kNonNegative));
    k.push_back(makeKey("deposition.friction", &R::deposition, &DepositionConfig::friction, "",
                        "mu while depositing", kNonNegative));
    k.push_back(makeKey("deposition.allow_unsettled", &R::deposition, &DepositionConfig::allowUnsettled, "",
                        "pull a bed that did not settle within max_settle_time"));
    k.push_back(makeKey("pull.duration", &R::pull, &PullConfig::duration, "s", "time of pulling", kPositive));
    k.push_back(makeKey("pull.record_interval", &R::pull, &PullConfig::recordInterval, "s",
                        "time between rows of pullout.csv", kPositive));
    k.push_back(makeKey("output.checkpoint_interval", &R::output, &OutputConfig::checkpointInterval, "s",
                        "simulated time between checkpoints", kPositive));
    k.push_back(makeKey("output.snapshot_interval", &R::output, &OutputConfig::snapshotInterval, "s",
                        "simulated time between snapshots", kPositive));
    k.push_back(makeKey("analysis.field_steps_dh", &R::analysis, &AnalysisConfig::fieldStepsDh, "m",
                        "dh of the field steps I, II, ...; [] = the paper's, scaled by plate width / 0.4 m",
                        kPositive));
    k.push_back(makeKey("analysis.smoothing_window_fraction", &R::analysis, &AnalysisConfig::smoothingWindowFraction,
                        "", "one LOESS window of the phase detection as a fraction of the dh range; 0 = the window that grows with dh "
                        "(0.5 dh, from plate width / 80 to plate width / 20)", {0.0, 0.5, false}));
    k.push_back(makeKey("health.max_overlap_fraction", &R::health, &HealthConfig::maxOverlapFraction, "",
                        "overlap / smaller grain area that stops the run as a blow-up", {0.0, 1.0, true}));
    return k;
  }();
  return table;
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string suggestion(const std::string& unknown) {
  std::string best;
  std::size_t bestDistance = std::numeric_limits<std::size_t>::max();
  for (const Key& k : keys()) {
    std::size_t d = editDistance(unknown, k.name);
    // The right key in the wrong table ("mu" for "contact.mu") is a near miss too.
    const std::string leaf = k.name.substr(k.name.find('.') + 1);
    const std::string unknownLeaf = unknown.substr(unknown.rfind('.') == std::string::npos ? 0 : unknown.rfind('.') + 1);
    if (leaf == unknownLeaf) d = std::min<std::size_t>(d, 1);
    if (d < bestDistance) {
      bestDistance = d;
      best = k.name;
    }
  }
  if (bestDistance <= std::max<std::size_t>(3, unknown.size() / 3)) return "; did you mean " + quoted(best) + "?";
  return "";
}

const Key* findKey(const std::string& name) {
  for (const Key& k : keys())
    if (k.name == name) return &k;
  return nullptr;
}

void applyTable(RunConfig& config, const toml::table& table, const std::string& prefix, const std::string& source) {
  for (const auto& [rawKey, node] : table) {
    const std::string name = prefix.empty() ? std::string(rawKey.str()) : prefix + "." + std::string(rawKey.str());
    if (const toml::table* sub = node.as_table()) {
      applyTable(config, *sub, name, source);
      continue;
    }
    const Key* key = findKey(name);
    if (key == nullptr) throw ConfigError(where(node, source) + ": unknown key " + quoted(name) + suggestion(name));
    key->read(config, node, where(node, source));
  }
}

toml::table parseToml(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& begin = e.source().begin;
    throw ConfigError(source + ":" + std::to_string(begin.line) + ":" + std::to_string(begin.column) +
                      ": not valid TOML: " + std::string(e.description()));
  }
}

}  // namespace

RunConfig parseConfig(std::string_view text, const std::string& source, const RunConfig& base) {
  RunConfig config = base;
  applyTable(config, parseToml(text, source), "", source);
  return config;
}

RunConfig loadConfigFile(const std::string& path, const RunConfig& base) {
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode))
    throw ConfigError(path + ": is a directory, not a configuration file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open the configuration file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(path + ": cannot read the configuration file");
  return parseConfig(text.str(), path, base);
}

RunConfig parseResolvedConfig(std::string_view text, const std::string& source) {
  const toml::table table = parseToml(text, source);
  std::vector<std::string> missing;
  for (const Key& k : keys())
    if (!table.at_path(k.name).node()) missing.push_back(k.name);
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 4; ++i) list += (i ? ", " : "") + quoted(missing[i]);
    if (missing.size() > 4) list += " and " + std::to_string(missing.size() - 4) + " more";
    throw ConfigError(source + ": " + std::to_string(missing.size()) + " of the " + std::to_string(keys().size()) +
                      " keys are missing (" + list +
                      "); polydem writes every key into a run directory's run.toml, so this one was cut short "
                      "or damaged: restore the missing keys");
  }
  RunConfig config;
  applyTable(config, table, "", source);
  try {
    validateConfig(config);
  } catch (const ConfigError& e) {
    throw ConfigError(source + ": " + e.what());
  }
  return config;
}

RunConfig loadResolvedConfigFile(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0 && !S_ISREG(info.st_mode)) throw ConfigError(path + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open the configuration file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(path + ": cannot read the configuration file");
  return parseResolvedConfig(text.str(), path);
}

std::string presetNamedIn(std::string_view text, const std::string& source) {
  const toml::table table = parseToml(text, source);
  if (const toml::node* node = table.at_path("run.preset").node()) {
    if (const auto* s = node->as_string()) return s->get();
    throw ConfigError(where(*node, source) + ": key 'run.preset' must be a string");
  }
  return "";
}

void applyOverride(RunConfig& config, std::string_view assignment) {
  const std::size_t equals = assignment.find('=');
  if (equals == std::string_view::npos)
    throw ConfigError("--set " + std::string(assignment) + ": expected key=value");
  std::string name(assignment.substr(0, equals));
  std::string value(assignment.substr(equals + 1));
  auto trim = [](std::string& s) {
    s.erase(0, s.find_first_not_of(" \t"));
    s.erase(s.find_last_not_of(" \t") + 1);
  };
  trim(name);
  trim(value);
  if (findKey(name) == nullptr) throw ConfigError("--set: unknown key " + quoted(name) + suggestion(name));
  const std::string source = "--set " + name;
  toml::table table;
  try {
    table = toml::parse(name + " = " + value, source);
  } catch (const toml::parse_error&) {
    table = parseToml(name + " = \"" + value + "\"", source);  // a bare word is a string
  }
  applyTable(config, table, "", source);
}

void validateConfig(const RunConfig& c) {
  for (const Key& k : keys()) k.check(c);
  // run.preset names the base a file starts from, so it must be one that exists:
  // otherwise the run.toml written for the run could not be given back to `run`.
  if (!presetConfig(c.run.preset))
    throw ConfigError("key 'run.preset' = '" + c.run.preset + "' is not a preset; `polydem presets` lists them");
  if (c.grains.maxCorners < c.grains.minCorners)
    throw ConfigError("key 'grains.max_corners' = " + std::to_string(c.grains.maxCorners) +
                      " is below 'grains.min_corners' = " + std::to_string(c.grains.minCorners));
  if (c.plate.width >= c.box.width)
    throw ConfigError("key 'plate.width' = " + formatDouble(c.plate.width) +
                      " m does not fit in the box: 'box.width' is " + formatDouble(c.box.width) + " m");
  if (c.grains.meanRadius * (1.0 + c.grains.radiusSpread) * 4.0 > c.box.width)
    throw ConfigError("key 'box.width' = " + formatDouble(c.box.width) + " m is narrower than two grains");

  GrainShapeRule rule{};
  if (!parseGrainShapeRule(c.grains.shape, rule))
    throw ConfigError("key 'grains.shape' = " + tomlString(c.grains.shape) +
                      " is not a shape rule: it must be \"ellipse\" or \"random-angles\"");

  // Room for the loose grains: rows are about 0.4 dense, the settled bed about 0.8.
  const GrainShapeSettings shape = grainShapeOf(c.grains);
  const int total = c.deposition.grainsBelow + c.deposition.grainsAbove;
  double lightest = std::numeric_limits<double>::infinity();
  double areaSum = 0.0;
  for (int i = 0; i < total; ++i) {
    const double area = massProperties(randomGrain(shape, static_cast<std::uint64_t>(c.run.seed),
                                                   static_cast<std::uint64_t>(i)))
                            .area;
    areaSum += area;
    lightest = std::min(lightest, c.grains.density * area);
  }
  const double meanArea = areaSum / total;
  const double settledBelow = c.deposition.grainsBelow * meanArea / (0.8 * c.box.width);
  const double looseAbove = std::max(c.deposition.grainsBelow, c.deposition.grainsAbove) * meanArea /
                            (0.4 * c.box.width);
  const double needed = settledBelow + c.plate.thickness + looseAbove;
  if (needed > c.box.height)
    throw ConfigError("more grains than fit: " + std::to_string(total) + " grains need about " +
                      formatDouble(std::ceil(needed * 100) / 100) + " m of wall height while loose, 'box.height' is " +
                      formatDouble(c.box.height) + " m");

  // Stable time step: an elastic contact of stiffness ~Y on the lightest grain has
  // omega = sqrt(Y/m); velocity Verlet needs dt < 2/omega. The bound keeps a factor 2.
  const double bound = std::sqrt(lightest / c.contact.youngModulus);
  if (c.time.dt > bound)
    throw ConfigError("key 'time.dt' = " + formatDouble(c.time.dt) + " s is above the stable bound " +
                      formatDouble(bound) + " s = sqrt(m_min / Y) for the lightest grain (m_min = " +
                      formatDouble(lightest) + " kg, Y = " + formatDouble(c.contact.youngModulus) + " N/m)");
}

std::string writeConfig(const RunConfig& config) {
  std::ostringstream out;
  out << "# polydem run configuration, fully resolved: `polydem run FILE` reproduces the run.\n";
  std::string table;
  for (const Key& k : keys()) {
    const std::string section = k.name.substr(0, k.name.find('.'));
    if (section != table) {
      out << "\n[" << section << "]\n";
      table = section;
    }
    std::string line = k.name.substr(k.name.find('.') + 1) + " = " + k.write(config);
    line.resize(std::max<std::size_t>(line.size() + 1, 44), ' ');  // at least one space before '#'
    out << line << "# " << k.help << (k.unit[0] ? std::string(" (") + k.unit + ")" : "") << "\n";
  }
  return out.str();
}

std::vector<std::pair<std::string, std::string>> configValues(const RunConfig& config) {
  std::vector<std::pair<std::string, std::string>> values;
  for (const Key& k : keys()) values.emplace_back(k.name, k.write(config));
  return values;
}

std::vector<std::string> configKeys() {
  std::vector<std::string> names;
  for (const Key& k : keys()) names.push_back(k.name);
  return names;
}

std::string formatTomlDouble(double value) { return formatDouble(value); }

std::string tomlBasicString(const std::string& text) { return tomlString(text); }

std::string didYouMean(const std::string& unknown, const std::vector<std::string>& known) {
  std::string best;
  std::size_t bestDistance = std::numeric_limits<std::size_t>::max();
  for (const std::string& name : known) {
    const std::size_t d = editDistance(unknown, name);
    if (d < bestDistance) bestDistance = d, best = name;
  }
  if (!best.empty() && bestDistance <= std::max<std::size_t>(3, unknown.size() / 3))
    return "; did you mean " + quoted(best) + "?";
  return "";
}

}  // namespace polydem
