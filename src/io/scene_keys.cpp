// The key descriptions of a scene file (io/scene_keys.hpp): a KeyTable for [scene],
// [output] and [analysis], one for each kind of element and one for each kind of
// [[stage]], and the keys of each kind of element that are read by hand.
#include "io/scene_keys.hpp"

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace polydem {
namespace {

// ---- [[stage]]: one table per stage kind -----------------------------------------------

/// The [[stage]] keys of one stage kind, as a table over ProtocolStage, and the keys of
/// that kind that the reader reads by hand ('name' and 'kind' aside: every kind has them).
struct StageTable {
  KeyTable<ProtocolStage> keys;
  std::vector<std::string> readByHand;
};

template <class Kind>
StageTable stageTable(const KeyTable<Kind>& keys, std::vector<std::string> readByHand) {
  StageTable table;
  table.keys.addAll(
      "", keys, [](auto& stage) -> auto& { return std::get<Kind>(stage); });
  table.readByHand = std::move(readByHand);
  return table;
}

const StageTable& tableOf(const DepositStage&) {
  static const StageTable table = [] {
    using D = DepositStage;
    using S = DepositSettings;
    KeyTable<DepositStage> k;
    k.add(required(makeKey("grains", &D::settings, &S::grains, "", "how many", {1, 5e6})));
    k.add(makeKey("seed", &D::settings, &S::seed, "", "", {0, 9.2e18}));
    k.add(makeKey("first_index", &D::settings, &S::firstIndex, "",
                  "grain i has the shape of stream first_index + i", {0, 9.2e18}));
    k.addAll(
        "", grainShapeKeys(), [](auto& d) -> auto& { return d.settings.shape; });
    k.add(required(makeKey("left", &D::settings, &S::left, "m", "")));
    k.add(required(makeKey("right", &D::settings, &S::right, "m", "")));
    k.add(makeKey("bottom", &D::settings, &S::bottom, "m", "lower edge of the first row, unless on_top_of"));
    k.add(makeKey("on_top_of", &D::onTopOfDriven, "",
                  "a driven body by name, or by index ([[driven]], then those placed): the rows start 'gap' "
                  "above it; -1 = from 'bottom'",
                  {-1, 1e6}));
    k.add(makeKey("gap", &D::settings, &S::gap, "m", "clearance between the loose grains", kPositive));
    k.add(makeChoiceKey<D>(
        "settle_measure", [](auto& d) -> auto& { return d.settings.measure; },
        std::vector<std::pair<std::string, SettleMeasure>>{
            {"energy_per_grain", SettleMeasure::EnergyPerGrain},
            {"energy_ratio", SettleMeasure::EnergyRatio}},
        "\"energy_per_grain\" (J) or \"energy_ratio\" (kinetic energy / (M g r_mean))"));
    k.add(makeKey("settle_threshold", &D::settings, &S::settleThreshold, "",
                  "settled below this value of the measure", kPositive));
    // A held deposit goes on with a longer settle limit, or when allowed unsettled.
    k.add(resumable(makeKey("max_settle_time", &D::settings, &S::maxSettleTime, "s", "", kPositive)));
    k.add(resumable(makeKey("allow_unsettled", &D::settings, &S::allowUnsettled, "",
                            "go on after max_settle_time; false: the run stops there")));
    return stageTable(k, {"material"});
  }();
  return table;
}

const StageTable& tableOf(const LevelAndPlaceStage&) {
  using L = LevelAndPlaceStage;
  static const StageTable table = stageTable(
      KeyTable<LevelAndPlaceStage>({
          required(makeKey("left", &L::left, "m", "the levelled region")),
          required(makeKey("right", &L::right, "m", "")),
          required(makeKey("column_width", &L::columnWidth, "m", "the surface's columns", kPositive)),
          required(makeKey("width", &L::width, "m", "the rectangle laid on the level", kPositive)),
          required(makeKey("thickness", &L::thickness, "m", "", kPositive)),
          makeKey("free", &L::free, "",
                  "the rectangle moves under gravity and contacts (its material's density) until a drive "
                  "stage drives it; false: held where it was laid"),
      }),
      {"material", "body_name"});
  return table;
}

const StageTable& tableOf(const SetFrictionStage&) {
  static const StageTable table =
      stageTable(KeyTable<SetFrictionStage>({required(makeKey("mu", &SetFrictionStage::friction, "",
                                                              "of every pair of materials", kNonNegative))}),
                 {});
  return table;
}

const StageTable& tableOf(const RelaxStage&) {
  static const StageTable table = stageTable(
      KeyTable<RelaxStage>(
          {required(makeKey("duration", &RelaxStage::duration, "s", "driven bodies at rest", kPositive))}),
      {});
  return table;
}

const StageTable& tableOf(const DriveStage&) {
  static const StageTable table = stageTable(
      KeyTable<DriveStage>({
          required(makeKey("duration", &DriveStage::duration, "s",
                           "stage time of the [[stage.motion]] tables", kPositive)),
          makeKey("rest_at_end", &DriveStage::restAtEnd, "", "stop the driven bodies when the stage ends"),
      }),
      {"motion"});
  return table;
}

// ---- the keys of each kind of element --------------------------------------------------

/// The keys of each kind of element that the reader reads by hand (shapes, tables over
/// time, materials); with the element's KeyTable, every key the element may have.
const std::vector<std::string>& handReadKeys(const std::string& kind) {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> kinds = {
      {"material", {}},
      {"contact", {"materials"}},
      {"grain",
       {"vertices", "corners", "radius", "phase", "frame", "position", "angle", "velocity", "omega",
        "material", "source"}},
      {"grains_csv", {"file", "material", "velocity", "omega"}},
      {"grains_from_run", {"run", "file", "state", "window", "offset", "material", "keep_velocities"}},
      {"wall", {"vertices", "rectangle", "segment", "thickness", "material", "source"}},
      {"driven",
       {"name", "vertices", "corners", "radius", "phase", "rectangle", "position", "angle", "velocity",
        "omega", "interpolation", "material", "source"}},
      {"deposit", {"name", "material"}},
      {"stage", {"name", "kind"}},  // and those of each stage kind (its StageTable)
      {"record", {"kind"}},
  };
  for (const auto& [name, keys] : kinds)
    if (name == kind) return keys;
  static const std::vector<std::string> none;
  return none;
}

}  // namespace

std::string retiredIntervalMessage(const std::string& table) {
  return "counted steps and is no longer read: output intervals are seconds of scene time, as in the "
         "pullout's configuration; write 'output." +
         table + "_period' (s) instead";
}

const KeyTable<SceneConfig>& sceneKeys() {
  static const KeyTable<SceneConfig> keys = [] {
    using S = SceneConfig;
    using O = SceneOutput;
    KeyTable<SceneConfig> k;
    // What may change on resume (resumable): the name, how the run is integrated and checked
    // (dt, the blow-up limit), what it writes and how it is analysed; not what shapes the state.
    k.add(resumable(makeKey("scene.name", &S::name, "", "free text")));
    k.add(
        required(makeKey("scene.duration", &S::duration, "s", "scene time, after any deposits", kPositive)));
    k.add(resumable(required(makeKey("scene.dt", &S::dt, "s", "time step", kPositive))));
    k.add(makeKey("scene.gravity", &S::gravity, "m/s^2", "any vector"));
    k.add(makeKey("scene.skin", &S::skin, "m", "Verlet skin", kNonNegative));
    k.add(resumable(makeKey("scene.max_overlap_fraction", &S::maxOverlapFraction, "",
                            "overlap / smaller area that stops the run as a blow-up", {0.0, 1.0, true})));
    const char* tables[] = {"trajectory", "contact", "energy", "driven", "snapshot", "checkpoint"};
    double O::*fields[] = {&O::trajectoryPeriod, &O::contactPeriod,  &O::energyPeriod,
                           &O::drivenPeriod,     &O::snapshotPeriod, &O::checkpointPeriod};
    const char* helps[] = {"scene time between rows of trajectories.csv",
                           "scene time between rows of contacts.csv",
                           "scene time between rows of energy.csv",
                           "scene time between rows of driven.csv",
                           "scene time between snapshots",
                           "simulated time between checkpoints"};
    for (std::size_t i = 0; i < 6; ++i) {
      k.add(resumable(makeKey("output." + std::string(tables[i]) + "_period", &S::output, fields[i], "s",
                              helps[i], kPositive)));
      k.retire("output." + std::string(tables[i]) + "_interval", retiredIntervalMessage(tables[i]));
    }
    k.add(resumable(vtkFormatKey<SceneConfig>([](auto& c) -> auto& { return c.output.vtkFormat; })));
    k.addAll(
        "analysis.", analysisKeys(), [](auto& c) -> auto& { return c.analysis; });
    return k;
  }();
  return keys;
}

const KeyTable<SceneMaterial>& materialKeys() {
  static const KeyTable<SceneMaterial> keys({
      required(makeKey("name", &SceneMaterial::name, "", "")),
      makeKey("density", &SceneMaterial::density, "kg/m^2", "", kPositive),
  });
  return keys;
}

const KeyTable<DepositSettings>& depositKeys() {
  static const KeyTable<DepositSettings> keys = [] {
    using D = DepositSettings;
    KeyTable<DepositSettings> k;
    k.add(required(makeKey("grains", &D::grains, "", "how many", {1, 5e6})));
    k.add(makeKey("seed", &D::seed, "", "", {0, 9.2e18}));
    k.addAll(
        "", grainShapeKeys(), [](auto& d) -> auto& { return d.shape; });
    k.add(required(makeKey("left", &D::left, "m", "")));
    k.add(required(makeKey("right", &D::right, "m", "")));
    k.add(required(makeKey("bottom", &D::bottom, "m", "")));
    k.add(makeKey("settle_energy", &D::settleThreshold, "J per grain", "", kPositive));
    k.add(makeKey("max_settle_time", &D::maxSettleTime, "s", "", kPositive));
    return k;
  }();
  return keys;
}

const KeyTable<BodyRecordSchedule>& bodyRecordKeys() {
  using B = BodyRecordSchedule;
  static const KeyTable<BodyRecordSchedule> keys({
      required(makeKey("stage", &B::stage, "", "the drive [[stage]], by name or index", {0, 1e6})),
      required(makeKey("body", &B::driven, "", "the driven body, by name or index", {0, 1e6})),
      required(makeKey("interval", &B::interval, "s", "stage time between rows of pullout.csv", kPositive)),
  });
  return keys;
}

const KeyTable<BedReportSchedule>& bedRecordKeys() {
  using B = BedReportSchedule;
  static const KeyTable<BedReportSchedule> keys({
      required(makeKey("left", &B::left, "m", "the bed's region")),
      required(makeKey("right", &B::right, "m", "")),
      required(makeKey("column_width", &B::columnWidth, "m", "the surface's columns", kPositive)),
      required(makeKey("body", &B::driven, "",
                       "the buried driven body (placed by level_and_place), by name or index", {0, 1e6})),
  });
  return keys;
}

const KeyTable<ProtocolStage>& stageKeys(const ProtocolStage& stage) {
  return std::visit([](const auto& kind) -> const KeyTable<ProtocolStage>& { return tableOf(kind).keys; },
                    stage);
}

const std::vector<std::string>& elementKinds() {
  static const std::vector<std::string> kinds = {"material",        "contact", "grain",  "grains_csv",
                                                 "grains_from_run", "wall",    "driven", "deposit",
                                                 "stage",           "record"};
  return kinds;
}

std::vector<std::string> elementKeys(const std::string& kind) {
  std::vector<std::string> names = handReadKeys(kind);
  std::vector<std::string> described = kind == "material"  ? materialKeys().names()
                                       : kind == "contact" ? contactLawKeys().names()
                                       : kind == "deposit" ? depositKeys().names()
                                                           : std::vector<std::string>{};
  if (kind == "stage")
    forEachStageKind([&](auto each) {
      const StageTable& table = tableOf(typename decltype(each)::type{});
      const std::vector<std::string> keys = table.keys.names();
      described.insert(described.end(), keys.begin(), keys.end());
      names.insert(names.end(), table.readByHand.begin(), table.readByHand.end());
    });
  if (kind == "record")
    for (const std::vector<std::string>& each : {bodyRecordKeys().names(), bedRecordKeys().names()})
      described.insert(described.end(), each.begin(), each.end());
  names.insert(names.end(), described.begin(), described.end());
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

namespace {

/// "contact[2].mu" -> {"contact", 2, "mu"}; nullopt for a key without an element index.
struct ElementKey {
  std::string kind;
  std::size_t index = 0;
  std::string name;
};
std::optional<ElementKey> elementKeyOf(const std::string& key) {
  const std::size_t open = key.find('[');
  const std::size_t close = key.find("].", open == std::string::npos ? 0 : open);
  if (open == std::string::npos || close == std::string::npos) return std::nullopt;
  ElementKey element{key.substr(0, open), 0, key.substr(close + 2)};
  const std::string digits = key.substr(open + 1, close - open - 1);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  element.index = std::stoul(digits);
  return element;
}

template <class Config>
bool resumableIn(const KeyTable<Config>& table, const std::string& name) {
  const Key<Config>* key = table.find(name);
  return key != nullptr && key->resumable;
}

}  // namespace

bool sceneKeyResumable(const SceneConfig& config, const std::string& key) {
  const std::optional<ElementKey> element = elementKeyOf(key);
  if (!element) return resumableIn(sceneKeys(), key);
  if (element->kind == "contact") return resumableIn(contactLawKeys(), element->name);
  if (element->kind == "stage" && element->index < config.protocol.stages.size())
    return resumableIn(stageKeys(config.protocol.stages[element->index]), element->name);
  return false;
}

std::string sceneResumableKeys() {
  // Per table of the scene's keys, "table.*" when all of its keys may change, else each.
  std::vector<std::string> parts;
  std::vector<std::pair<std::string, std::vector<const Key<SceneConfig>*>>> tables;
  for (const Key<SceneConfig>& key : sceneKeys().keys()) {
    const std::string table = key.name.substr(0, key.name.find('.'));
    if (tables.empty() || tables.back().first != table) tables.push_back({table, {}});
    tables.back().second.push_back(&key);
  }
  for (const auto& [table, keys] : tables) {
    const bool all = std::all_of(keys.begin(), keys.end(), [](const auto* k) { return k->resumable; });
    if (all) {
      parts.push_back(table + ".*");
      continue;
    }
    for (const Key<SceneConfig>* k : keys)
      if (k->resumable) parts.push_back(k->name);
  }
  const auto& contact = contactLawKeys().keys();
  if (std::all_of(contact.begin(), contact.end(), [](const auto& k) { return k.resumable; }))
    parts.push_back("contact[N].*");
  forEachStageKind([&](auto kind) {
    using Kind = typename decltype(kind)::type;
    std::vector<std::string> names;
    for (const Key<ProtocolStage>& k : tableOf(Kind{}).keys.keys())
      if (k.resumable) names.push_back(k.name);
    if (names.empty()) return;
    std::string text = std::string("a ") + Kind::kName + " stage's ";
    for (std::size_t i = 0; i < names.size(); ++i)
      text += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
    parts.push_back(text);
  });
  std::string text;
  for (std::size_t i = 0; i < parts.size(); ++i)
    text += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
  return text;
}

}  // namespace polydem
