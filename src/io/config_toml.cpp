#include "io/config_toml.hpp"

#include "geometry/convex_polygon.hpp"
#include "io/bed_cache.hpp"
#include "io/key_table.hpp"
#include "io/presets.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

namespace polydem {
namespace {

using RunKey = Key<PulloutConfig>;

/// `key`, marked as one `polydem resume --set` may change (how the run is integrated,
/// checked, written and analysed: not the state a checkpoint holds).
RunKey resumable(RunKey key) {
  key.resumable = true;
  return key;
}

/// `key`, marked as one whose value shapes the deposited bed when `when(config)`.
RunKey shapesBed(
    RunKey key, std::function<bool(const PulloutConfig&)> when = [](const PulloutConfig&) { return true; }) {
  key.shapesBed = std::move(when);
  return key;
}

RunKey plateDuringUpperKey() {
  RunKey key = makeChoiceKey<PulloutConfig>(
      "deposition.plate_during_upper", [](auto& c) -> auto& { return c.deposition.plateFree; },
      std::vector<std::pair<std::string, bool>>{{"held", false}, {"free", true}},
      "the plate while the grains above it are deposited and relaxed: \"held\" where it was laid (it "
      "carries their weight) or \"free\" (a rigid body of the grains' density, resting on the bed below); "
      "driven from the pull on");
  key.rangeText = "\"held\", \"free\"";
  return key;
}

const KeyTable<PulloutConfig>& table() {
  static const KeyTable<PulloutConfig> keys = [] {
    std::vector<RunKey> k;
    using R = PulloutConfig;
    k.push_back(
        makeKey("run.preset", &R::run, &RunInfo::preset, "", "preset this configuration started from"));
    k.push_back(shapesBed(makeKey("run.seed", &R::run, &RunInfo::seed, "",
                                  "seed of grain shapes and placement", kNonNegative)));
    // The grains' shape keys are a [[deposit]]'s too (io/key_table grainShapeKeys).
    auto shape = [](auto& c) -> auto& { return c.grains; };
    KeyTable<PulloutConfig> grains;
    grains.addAll("grains.", grainShapeKeys(), shape,
                  {"min_corners", "max_corners", "mean_radius", "radius_spread"});
    grains.add(makeKey("grains.density", &R::grains, &GrainConfig::density, "kg/m^2", "rho", kPositive));
    grains.addAll("grains.", grainShapeKeys(), shape, {"shape"});
    for (const RunKey& key : grains.keys()) k.push_back(shapesBed(key));
    // The contact keys are a scene's [[contact]] keys (io/key_table contactLawKeys).
    KeyTable<PulloutConfig> contact;
    contact.addAll(
        "contact.", contactLawKeys(), [](auto& c) -> auto& { return c.contact; });
    // The pull's friction is not the deposit's (deposition.friction); the tangential law acts
    // only with friction, so a frictionless deposit's bed is the same for every k_t and c_t
    // (test_world: FrictionlessContactsIgnoreTheTangentialLaw) and a sweep over them deposits
    // once; the other law's settings count only where it is chosen.
    auto frictional = [](const PulloutConfig& c) { return c.deposition.friction != 0.0; };
    auto otherLaw = [](const PulloutConfig& c) {
      return c.deposition.friction != 0.0 && c.contact.tangentialLaw != TangentialLawKind::CundallStrack;
    };
    for (const RunKey& key : contact.keys()) {
      const std::string name = key.name.substr(std::string("contact.").size());
      if (name == "youngs_modulus" || name == "damping")
        k.push_back(resumable(shapesBed(key)));
      else if (name == "tangential_stiffness_ratio" || name == "tangential_damping")
        k.push_back(resumable(shapesBed(key, frictional)));
      else if (name == "tangential_law" || name == "tangential_viscosity")
        k.push_back(resumable(shapesBed(key, otherLaw)));
      else
        k.push_back(resumable(key));
    }
    k.push_back(
        resumable(shapesBed(makeKey("time.dt", &R::time, &TimeConfig::dt, "s", "time step", kPositive))));
    k.push_back(shapesBed(makeKey("broadphase.skin", &R::broadphase, &BroadPhaseConfig::skin, "m",
                                  "Verlet skin", kNonNegative)));
    k.push_back(shapesBed(makeKey("box.width", &R::box, &BoxConfig::width, "m", "inner width", kPositive)));
    k.push_back(shapesBed(makeKey("box.height", &R::box, &BoxConfig::height, "m", "wall height", kPositive)));
    k.push_back(shapesBed(
        makeKey("box.wall_thickness", &R::box, &BoxConfig::wallThickness, "m", "wall thickness", kPositive)));
    k.push_back(
        shapesBed(makeKey("plate.width", &R::plate, &PlateConfig::width, "m", "plate width", kPositive)));
    k.push_back(shapesBed(
        makeKey("plate.thickness", &R::plate, &PlateConfig::thickness, "m", "plate thickness", kPositive)));
    k.push_back(makeKey("plate.velocity", &R::plate, &PlateConfig::velocity, "m/s", "v_plate, upwards", {}));
    k.push_back(shapesBed(makeKey("deposition.grains_below", &R::deposition, &DepositionConfig::grainsBelow,
                                  "", "grains dropped before the plate is placed", {1, 5e6})));
    k.push_back(shapesBed(makeKey("deposition.grains_above", &R::deposition, &DepositionConfig::grainsAbove,
                                  "", "grains dropped on top of the plate", {0, 5e6})));
    k.push_back(shapesBed(makeKey("deposition.settle_energy_ratio", &R::deposition,
                                  &DepositionConfig::settleEnergyRatio, "m g r_mean",
                                  "settled when kinetic energy per grain is below this", kPositive)));
    // A run held at an unsettled deposition stage goes on from where it stopped: settling
    // longer gives the bed a longer limit would have given from the start.
    k.push_back(resumable(
        shapesBed(makeKey("deposition.max_settle_time", &R::deposition, &DepositionConfig::maxSettleTime, "s",
                          "longest settling of one stage", kPositive))));
    k.push_back(makeKey("deposition.relax_time", &R::deposition, &DepositionConfig::relaxTime, "s",
                        "relaxation after friction is switched on", kNonNegative));
    k.push_back(shapesBed(makeKey("deposition.friction", &R::deposition, &DepositionConfig::friction, "",
                                  "mu while depositing", kNonNegative)));
    k.push_back(shapesBed(plateDuringUpperKey()));
    k.push_back(
        resumable(makeKey("deposition.allow_unsettled", &R::deposition, &DepositionConfig::allowUnsettled, "",
                          "pull a bed that did not settle within max_settle_time")));
    k.push_back(makeKey("pull.duration", &R::pull, &PullConfig::duration, "s", "time of pulling", kPositive));
    k.push_back(makeKey("pull.record_interval", &R::pull, &PullConfig::recordInterval, "s",
                        "time between rows of pullout.csv", kPositive));
    k.push_back(resumable(makeKey("output.checkpoint_interval", &R::output, &OutputConfig::checkpointInterval,
                                  "s", "simulated time between checkpoints", kPositive)));
    k.push_back(resumable(makeKey("output.snapshot_interval", &R::output, &OutputConfig::snapshotInterval,
                                  "s", "simulated time between snapshots", kPositive)));
    k.push_back(resumable(makeKey("output.report", &R::output, &OutputConfig::report, "",
                                  "write report.html (figures, summary, the pullout animated) at the end of "
                                  "the run and of analyze")));
    k.push_back(resumable(vtkFormatKey<PulloutConfig>([](auto& c) -> auto& { return c.output.vtkFormat; })));
    // The analysis keys are a scene's too (io/key_table analysisKeys).
    KeyTable<PulloutConfig> analysis;
    analysis.addAll(
        "analysis.", analysisKeys(), [](auto& c) -> auto& { return c.analysis; });
    for (const RunKey& key : analysis.keys()) k.push_back(resumable(key));
    k.push_back(
        resumable(makeKey("health.max_overlap_fraction", &R::health, &HealthConfig::maxOverlapFraction, "",
                          "overlap / smaller grain area that stops the run as a blow-up", {0.0, 1.0, true})));
    return KeyTable<PulloutConfig>(std::move(k));
  }();
  return keys;
}

const std::vector<RunKey>& keys() { return table().keys(); }

const RunKey* findKey(const std::string& name) {
  for (const RunKey& key : keys())
    if (key.name == name) return &key;
  return nullptr;
}

toml::table parseToml(std::string_view text, const std::string& source) {
  return parseTomlText(text, source);
}

void applyTable(PulloutConfig& config, const toml::table& toml, const std::string& source) {
  table().read(config, toml, "", source, false);
}

}  // namespace

namespace {

/// Keys that run directories written before them lack: a run.toml without one takes its
/// default (every other key must be there: a missing one means the file was cut short).
bool addedAfterRunDirectoriesExisted(const std::string& key) {
  return key == "output.report" || key == "output.vtk_format" || key == "deposition.plate_during_upper" ||
         key == "contact.tangential_law" || key == "contact.tangential_viscosity" ||
         key == "analysis.porosity_width";
}

}  // namespace

PulloutConfig parseConfig(std::string_view text, const std::string& source, const PulloutConfig& base) {
  PulloutConfig config = base;
  applyTable(config, parseToml(text, source), source);
  return config;
}

PulloutConfig loadConfigFile(const std::string& path, const PulloutConfig& base) {
  return parseConfig(readConfigFile(path, "configuration file"), path, base);
}

PulloutConfig parseResolvedConfig(std::string_view text, const std::string& source) {
  const toml::table table = parseToml(text, source);
  std::vector<std::string> missing;
  for (const RunKey& k : keys())
    if (!table.at_path(k.name).node() && !addedAfterRunDirectoriesExisted(k.name)) missing.push_back(k.name);
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 4; ++i)
      list += (i ? ", " : "") + singleQuoted(missing[i]);
    if (missing.size() > 4) list += " and " + std::to_string(missing.size() - 4) + " more";
    throw ConfigError(
        source + ": " + std::to_string(missing.size()) + " of the " + std::to_string(keys().size()) +
        " keys are missing (" + list +
        "); polydem writes every key into a run directory's run.toml, so this one was cut short "
        "or damaged: restore the missing keys");
  }
  PulloutConfig config;
  applyTable(config, table, source);
  try {
    validateConfig(config);
  } catch (const ConfigError& e) {
    throw ConfigError(source + ": " + e.what());
  }
  return config;
}

PulloutConfig loadResolvedConfigFile(const std::string& path) {
  // A run directory's run.toml is a file polydem wrote: a device or a pipe there is damage.
  std::error_code error;
  if (std::filesystem::exists(path, error) && !std::filesystem::is_regular_file(path, error))
    throw ConfigError(path + ": not a regular file");
  return parseResolvedConfig(readConfigFile(path, "configuration file"), path);
}

std::string presetNamedIn(std::string_view text, const std::string& source) {
  const toml::table table = parseToml(text, source);
  if (const toml::node* node = table.at_path("run.preset").node()) {
    if (const auto* s = node->as_string()) return s->get();
    throw ConfigError(position(*node, source) + ": key 'run.preset' must be a string");
  }
  return "";
}

void applyOverride(PulloutConfig& config, std::string_view assignment) {
  table().applyOverride(config, parseOverride(assignment), false);
}

void validateConfig(const PulloutConfig& c) {
  table().check(c);
  // run.preset names the base a file starts from, so it must be one that exists:
  // otherwise the run.toml written for the run could not be given back to `run`.
  if (!presetConfig(c.run.preset))
    throw ConfigError("key 'run.preset' = '" + c.run.preset +
                      "' is not a preset; `polydem presets` lists them");
  if (c.grains.maxCorners < c.grains.minCorners)
    throw ConfigError("key 'grains.max_corners' = " + std::to_string(c.grains.maxCorners) +
                      " is below 'grains.min_corners' = " + std::to_string(c.grains.minCorners));
  if (c.plate.width >= c.box.width)
    throw ConfigError("key 'plate.width' = " + formatTomlDouble(c.plate.width) +
                      " m does not fit in the box: 'box.width' is " + formatTomlDouble(c.box.width) + " m");
  if (c.grains.meanRadius * (1.0 + c.grains.radiusSpread) * 4.0 > c.box.width)
    throw ConfigError("key 'box.width' = " + formatTomlDouble(c.box.width) +
                      " m is narrower than two grains");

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
  const double looseAbove =
      std::max(c.deposition.grainsBelow, c.deposition.grainsAbove) * meanArea / (0.4 * c.box.width);
  const double needed = settledBelow + c.plate.thickness + looseAbove;
  if (needed > c.box.height)
    throw ConfigError("more grains than fit: " + std::to_string(total) + " grains need about " +
                      formatTomlDouble(std::ceil(needed * 100) / 100) +
                      " m of wall height while loose, 'box.height' is " + formatTomlDouble(c.box.height) +
                      " m");

  checkStableTimeStep("time.dt", c.time.dt, lightest, "", c.contact.normal.youngModulus);
}

std::string writeConfig(const PulloutConfig& config) {
  std::ostringstream out;
  out << "# polydem run configuration, fully resolved: `polydem run FILE` reproduces the run.\n";
  std::string section;
  for (const RunKey& k : keys()) {
    const std::string table = k.name.substr(0, k.name.find('.'));
    if (table != section) {
      out << "\n[" << table << "]\n";
      section = table;
    }
    out << KeyTable<PulloutConfig>::commented(k.name.substr(k.name.find('.') + 1) + " = " + k.write(config),
                                              k)
        << "\n";
  }
  return out.str();
}

std::vector<std::pair<std::string, std::string>> configValues(const PulloutConfig& config) {
  std::vector<std::pair<std::string, std::string>> values;
  for (const RunKey& k : keys()) values.emplace_back(k.name, k.write(config));
  return values;
}

std::vector<std::string> configKeys() { return table().names(); }

std::string configReference() {
  const PulloutConfig defaults;
  std::string out =
      "# Configuration keys of a pullout job\n\n"
      "Generated by `polydem config --reference` from the key table that reads the files, so it lists "
      "exactly "
      "what polydem accepts (the test `config_reference` fails when this file and the program differ; "
      "regenerate it with `polydem config --reference > docs/configuration.md`). A job file or "
      "`--set KEY=VALUE` sets any of them; `polydem config --preset NAME` prints one preset with every key "
      "resolved, as run.toml writes it. Defaults are the struct's own (the paper's setup); a preset changes "
      "some of them (`polydem presets`). An allowed value of \"-\" means the key has no range of its own; "
      "the "
      "checks across keys (min_corners <= max_corners, a stable time step, a plate inside the box) still "
      "apply.\n";
  std::string section;
  for (const RunKey& k : keys()) {
    const std::string tableName = k.name.substr(0, k.name.find('.'));
    if (tableName != section) {
      out +=
          "\n## [" + tableName + "]\n\n| key | unit | allowed | default | meaning |\n|---|---|---|---|---|\n";
      section = tableName;
    }
    std::string help = k.help;
    for (std::size_t at = help.find('|'); at != std::string::npos; at = help.find('|', at + 2))
      help.replace(at, 1, "\\|");
    out += "| `" + k.name + "` | " + (k.unit.empty() ? "-" : k.unit) + " | " +
           (k.rangeText.empty() ? "-" : k.rangeText) + " | `" + k.write(defaults) + "` | " + help + " |\n";
  }
  return out;
}

bool resumableKey(const std::string& key) {
  const RunKey* found = findKey(key);
  return found != nullptr && found->resumable;
}

std::uint64_t pulloutBedKey(const PulloutConfig& config) {
  Fnv1a h = bedKeySeed();
  for (const RunKey& key : keys()) {
    if (!key.shapesBed || !key.shapesBed(config)) continue;
    // Name and value as run.toml writes them (doubles in their shortest exact form), each
    // ended by a zero byte so that no two lists of keys run into the same bytes.
    const std::string entry = key.name + "=" + key.write(config);
    h.add(entry.data(), entry.size() + 1);
  }
  return h.value();
}

}  // namespace polydem
