#include "io/scene_toml.hpp"

#include "geometry/overlap.hpp"
#include "io/key_table.hpp"
#include "io/scene_sources.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

namespace polydem {
namespace fs = std::filesystem;
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kDefaultSegmentThickness = 0.01;  // m

// --- The keys: every setting a scene file names, described once ------------------
// [scene] and [output] are read whole by their KeyTable; an element of an array of
// tables by the Reader below, its settings through the element's KeyTable and its
// bodies' shapes, tables over time and material names by hand.

/// `value` to 12 significant digits: 20 steps of 1e-6 s as 2e-05, not 1.9999999999999998e-05.
double roundedTo12Digits(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.12g", value);
  return std::strtod(text, nullptr);
}

/// What a retired step count of [output] says: "key 'output.energy_interval' ..."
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
    k.add(makeKey("scene.name", &S::name, "", "free text"));
    k.add(
        required(makeKey("scene.duration", &S::duration, "s", "scene time, after any deposits", kPositive)));
    k.add(required(makeKey("scene.dt", &S::dt, "s", "time step", kPositive)));
    k.add(makeKey("scene.gravity", &S::gravity, "m/s^2", "any vector"));
    k.add(makeKey("scene.skin", &S::skin, "m", "Verlet skin", kNonNegative));
    k.add(makeKey("scene.max_overlap_fraction", &S::maxOverlapFraction, "",
                  "overlap / smaller area that stops the run as a blow-up", {0.0, 1.0, true}));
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
      k.add(makeKey("output." + std::string(tables[i]) + "_period", &S::output, fields[i], "s", helps[i],
                    kPositive));
      k.retire("output." + std::string(tables[i]) + "_interval", retiredIntervalMessage(tables[i]));
    }
    k.add(vtkFormatKey<SceneConfig>([](auto& c) -> auto& { return c.output.vtkFormat; }));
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

const KeyTable<SceneDeposit>& depositKeys() {
  static const KeyTable<SceneDeposit> keys = [] {
    using D = SceneDeposit;
    KeyTable<SceneDeposit> k;
    k.add(required(makeKey("grains", &D::grains, "", "how many", {1, 5e6})));
    k.add(makeKey("seed", &D::seed, "", "", {0, 9.2e18}));
    k.addAll(
        "", grainShapeKeys(), [](auto& d) -> auto& { return d.shape; });
    k.add(required(makeKey("left", &D::left, "m", "")));
    k.add(required(makeKey("right", &D::right, "m", "")));
    k.add(required(makeKey("bottom", &D::bottom, "m", "")));
    k.add(makeKey("settle_energy", &D::settleEnergy, "J per grain", "", kPositive));
    k.add(makeKey("max_settle_time", &D::maxSettleTime, "s", "", kPositive));
    return k;
  }();
  return keys;
}

/// The keys of each kind of [[stage]] (scenario/protocol.hpp), besides 'kind' and the
/// material names and motions read by hand.
const KeyTable<DepositStage>& depositStageKeys() {
  static const KeyTable<DepositStage> keys = [] {
    using D = DepositStage;
    KeyTable<DepositStage> k;
    k.add(required(makeKey("grains", &D::grains, "", "how many", {1, 5e6})));
    k.add(makeKey("seed", &D::seed, "", "", {0, 9.2e18}));
    k.add(makeKey("first_index", &D::firstIndex, "", "grain i has the shape of stream first_index + i",
                  {0, 9.2e18}));
    k.addAll(
        "", grainShapeKeys(), [](auto& d) -> auto& { return d.shape; });
    k.add(required(makeKey("left", &D::left, "m", "")));
    k.add(required(makeKey("right", &D::right, "m", "")));
    k.add(makeKey("bottom", &D::bottom, "m", "lower edge of the first row, unless on_top_of"));
    k.add(makeKey("on_top_of", &D::onTopOfDriven, "",
                  "a driven body by name, or by index ([[driven]], then those placed): the rows start 'gap' "
                  "above it; -1 = from 'bottom'",
                  {-1, 1e6}));
    k.add(makeKey("gap", &D::gap, "m", "clearance between the loose grains", kPositive));
    k.add(makeChoiceKey<D>(
        "settle_measure", [](auto& d) -> auto& { return d.measure; },
        std::vector<std::pair<std::string, SettleMeasure>>{
            {"energy_per_grain", SettleMeasure::EnergyPerGrain},
            {"energy_ratio", SettleMeasure::EnergyRatio}},
        "\"energy_per_grain\" (J) or \"energy_ratio\" (kinetic energy / (M g r_mean))"));
    k.add(makeKey("settle_threshold", &D::settleThreshold, "", "settled below this value of the measure",
                  kPositive));
    k.add(makeKey("max_settle_time", &D::maxSettleTime, "s", "", kPositive));
    k.add(makeKey("allow_unsettled", &D::allowUnsettled, "",
                  "go on after max_settle_time; false: the run stops there"));
    return k;
  }();
  return keys;
}

const KeyTable<LevelAndPlaceStage>& levelStageKeys() {
  using L = LevelAndPlaceStage;
  static const KeyTable<LevelAndPlaceStage> keys({
      required(makeKey("left", &L::left, "m", "the levelled region")),
      required(makeKey("right", &L::right, "m", "")),
      required(makeKey("column_width", &L::columnWidth, "m", "the surface's columns", kPositive)),
      required(makeKey("width", &L::width, "m", "the rectangle laid on the level", kPositive)),
      required(makeKey("thickness", &L::thickness, "m", "", kPositive)),
      makeKey("free", &L::free, "",
              "the rectangle moves under gravity and contacts (its material's density) until a drive "
              "stage drives it; false: held where it was laid"),
  });
  return keys;
}

const KeyTable<SetFrictionStage>& frictionStageKeys() {
  static const KeyTable<SetFrictionStage> keys(
      {required(makeKey("mu", &SetFrictionStage::friction, "", "of every pair of materials", kNonNegative))});
  return keys;
}

const KeyTable<HoldStage>& holdStageKeys() {
  static const KeyTable<HoldStage> keys(
      {required(makeKey("duration", &HoldStage::duration, "s", "driven bodies at rest", kPositive))});
  return keys;
}

const KeyTable<DriveStage>& driveStageKeys() {
  static const KeyTable<DriveStage> keys({
      required(makeKey("duration", &DriveStage::duration, "s", "stage time of the [[stage.motion]] tables",
                       kPositive)),
      makeKey("rest_at_end", &DriveStage::restAtEnd, "", "stop the driven bodies when the stage ends"),
  });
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

const std::vector<std::string>& stageKinds() {
  static const std::vector<std::string> kinds = {"deposit", "level_and_place", "set_friction", "hold",
                                                 "drive"};
  return kinds;
}

/// The keys of each kind of element that the Reader reads by hand (shapes, tables over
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
      {"stage", {"name", "kind", "material", "motion", "body_name"}},
      {"record", {"kind"}},
  };
  for (const auto& [name, keys] : kinds)
    if (name == kind) return keys;
  static const std::vector<std::string> none;
  return none;
}

/// Every key an element of `kind` may have.
std::vector<std::string> elementKeys(const std::string& kind) {
  std::vector<std::string> names = handReadKeys(kind);
  std::vector<std::string> described = kind == "material"  ? materialKeys().names()
                                       : kind == "contact" ? contactLawKeys().names()
                                       : kind == "deposit" ? depositKeys().names()
                                                           : std::vector<std::string>{};
  if (kind == "stage")
    for (const std::vector<std::string>& each :
         {depositStageKeys().names(), levelStageKeys().names(), frictionStageKeys().names(),
          holdStageKeys().names(), driveStageKeys().names()})
      described.insert(described.end(), each.begin(), each.end());
  if (kind == "record")
    for (const std::vector<std::string>& each : {bodyRecordKeys().names(), bedRecordKeys().names()})
      described.insert(described.end(), each.begin(), each.end());
  names.insert(names.end(), described.begin(), described.end());
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

const std::vector<std::string>& elementKinds() {
  static const std::vector<std::string> kinds = {"material",        "contact", "grain",  "grains_csv",
                                                 "grains_from_run", "wall",    "driven", "deposit",
                                                 "stage",           "record"};
  return kinds;
}

double signedArea(const std::vector<Vec2>& corners) {
  double twice = 0.0;
  for (std::size_t i = 0; i < corners.size(); ++i)
    twice += cross(corners[i], corners[(i + 1) % corners.size()]);
  return 0.5 * twice;
}

/// What a key that refers to an element by name may name: the elements of one kind
/// ("driven body") by position, each with its name ("" for one that has none or that the
/// key may not refer to).
struct Referents {
  std::string kind;
  std::vector<std::string> names;
};

/// Reads the keys of one element of an array of tables ("contact[0]"), checking types
/// and ranges as the key tables do; finish() refuses the keys that were never asked
/// for, naming the nearest known one.
class Reader {
 public:
  Reader(const toml::table& table, std::string kind, std::size_t index, const std::string& source)
      : table_(table),
        path_(kind + "[" + std::to_string(index) + "]"),
        source_(source),
        known_(elementKeys(kind)) {}
  /// An element of an array of tables inside an element ("stage[3].motion[0]"), with its keys.
  Reader(const toml::table& table, const std::string& parent, std::size_t index, const std::string& source,
         std::vector<std::string> known)
      : table_(table),
        path_(parent + "[" + std::to_string(index) + "]"),
        source_(source),
        known_(std::move(known)) {}

  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }
  std::string here() const { return position(table_.source(), source_); }
  std::string keyName(const std::string& key) const { return singleQuoted(path_ + "." + key); }
  ConfigError error(const toml::node& node, const std::string& what) const {
    return ConfigError(position(node, source_) + ": " + what);
  }
  ConfigError keyError(const std::string& key, const std::string& what) const {
    const toml::node* n = table_.get(key);
    return ConfigError((n ? position(*n, source_) : here()) + ": key " + keyName(key) + " " + what);
  }

  const toml::node* node(const std::string& key) {
    asked_.insert(key);
    return table_.get(key);
  }
  bool has(const std::string& key) {
    asked_.insert(key);
    return table_.get(key) != nullptr;
  }

  /// Every key of `keys` that the element gives, read into `element` and checked at
  /// once; a required one that it lacks is an error. A key of `references` (key, what it
  /// refers to) holds a position, or a name that stands for the position of its element.
  template <class Element>
  void read(const KeyTable<Element>& keys, Element& element,
            const std::vector<std::pair<std::string, const Referents*>>& references = {}) {
    for (const Key<Element>& k : keys.keys()) {
      const toml::node* n = node(k.name);
      if (n == nullptr) {
        if (k.required) throw ConfigError(here() + ": " + path_ + " needs the key " + keyName(k.name));
        continue;
      }
      const Referents* to = nullptr;
      for (const auto& [key, referents] : references)
        if (key == k.name) to = referents;
      if (to != nullptr && n->is_string()) {
        const toml::value<std::int64_t> resolved(positionOfName(k.name, *n, *to));
        keys.readKey(element, k, resolved, path_ + "." + k.name, source_, true);
      } else {
        keys.readKey(element, k, *n, path_ + "." + k.name, source_, true);
      }
    }
  }

  /// A key read by hand that refers to one of `to`: the position given, or the position
  /// of the element with the name given; nullopt when the element does not give the key.
  std::optional<std::int64_t> reference(const std::string& key, const Referents& to, Range range) {
    const toml::node* n = node(key);
    if (n == nullptr) return std::nullopt;
    if (n->is_string()) return positionOfName(key, *n, to);
    return value<std::int64_t>(key, 0, range);
  }

  /// The position of the element of `to` that the string at `n` names; an error naming the
  /// names there are when none has it.
  std::int64_t positionOfName(const std::string& key, const toml::node& n, const Referents& to) const {
    const std::string name = n.as_string()->get();
    std::vector<std::string> named;
    for (std::size_t i = 0; i < to.names.size(); ++i) {
      if (to.names[i] == name && !name.empty()) return static_cast<std::int64_t>(i);
      if (!to.names[i].empty()) named.push_back(to.names[i]);
    }
    std::string choices;
    for (const std::string& each : named) choices += (choices.empty() ? "" : ", ") + tomlBasicString(each);
    throw error(n, "key " + keyName(key) + " = " + tomlBasicString(name) + " is not the name of a " +
                       to.kind +
                       (named.empty() ? ": no " + to.kind + " has a name here (refer to it by its index)"
                                      : "; the names here are " + choices + didYouMean(name, named)));
  }

  static std::optional<double> asNumber(const toml::node& n) {
    if (auto v = n.as_floating_point()) return v->get();
    if (auto i = n.as_integer()) return static_cast<double>(i->get());
    return std::nullopt;
  }

  /// A value read as a Key of that type reads it (the same messages), then checked.
  template <class T>
  T value(const std::string& key, T fallback, Range range = {}) {
    const toml::node* n = node(key);
    if (n == nullptr) return fallback;
    const T v = readTomlValue<T>(*n, path_ + "." + key, position(*n, source_));
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>)
      if (!range.contains(static_cast<double>(v)))
        throw error(*n, outOfRangeMessage(path_ + "." + key, static_cast<double>(v), range));
    return v;
  }
  double number(const std::string& key, double fallback, Range range = {}) {
    return value(key, fallback, range);
  }
  double requiredNumber(const std::string& key, Range range = {}) {
    if (table_.get(key) == nullptr)
      throw ConfigError(here() + ": " + path_ + " needs the key " + keyName(key));
    return number(key, 0.0, range);
  }
  std::string string(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed = {}) {
    const toml::node* n = node(key);
    if (n == nullptr) return fallback;
    const std::string v = value<std::string>(key, fallback);
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + tomlBasicString(a);
      throw error(*n, "key " + keyName(key) + " = " + tomlBasicString(v) + " must be one of " + list);
    }
    return v;
  }
  Vec2 vec2(const std::string& key, Vec2 fallback) { return value<Vec2>(key, fallback); }

  /// A list of `count` numbers.
  std::vector<double> numbers(const toml::node& n, const std::string& key, std::size_t count,
                              const std::string& example) const {
    const toml::array* array = n.as_array();
    if (array == nullptr || array->size() != count)
      throw error(
          n, "key " + keyName(key) + " must be a list of " + std::to_string(count) + " numbers, " + example);
    std::vector<double> values;
    for (const toml::node& element : *array) {
      const std::optional<double> v = asNumber(element);
      if (!v || !std::isfinite(*v))
        throw error(element, "key " + keyName(key) + " must be a list of " + std::to_string(count) +
                                 " finite numbers, " + example);
      values.push_back(*v);
    }
    return values;
  }
  /// A list of [x, y] points.
  std::vector<Vec2> points(const std::string& key, std::size_t minCount, std::size_t maxCount) {
    const toml::node* n = node(key);
    const toml::array* array = n ? n->as_array() : nullptr;
    if (array == nullptr)
      throw ConfigError((n ? position(*n, source_) : here()) + ": key " + keyName(key) +
                        " must be a list of points [[x, y], ...]");
    if (array->size() < minCount || array->size() > maxCount)
      throw error(*n,
                  "key " + keyName(key) + " has " + std::to_string(array->size()) + " points; it needs " +
                      (minCount == maxCount ? std::to_string(minCount)
                                            : std::to_string(minCount) + " to " + std::to_string(maxCount)));
    std::vector<Vec2> result;
    for (const toml::node& element : *array) {
      const std::vector<double> v = numbers(element, key, 2, "each point [x, y]");
      result.push_back({v[0], v[1]});
    }
    return result;
  }
  /// A list of rows [t, v1, ...] of `width` numbers, t strictly increasing.
  std::vector<std::vector<double>> rows(const toml::node& n, const std::string& key, std::size_t width,
                                        const std::string& example) const {
    const toml::array* array = n.as_array();
    if (array == nullptr || array->empty())
      throw error(n, "key " + keyName(key) + " must be a table over time, " + example);
    std::vector<std::vector<double>> result;
    for (const toml::node& element : *array) {
      result.push_back(numbers(element, key, width, "each row " + example));
      if (result.size() > 1 && !(result.back()[0] > result[result.size() - 2][0]))
        throw error(element, "key " + keyName(key) + ": the times must increase from row to row");
    }
    return result;
  }

  void finish() const {
    for (const auto& [rawKey, n] : table_) {
      const std::string key(rawKey.str());
      if (asked_.count(key) != 0) continue;
      std::vector<std::string> names;
      for (const std::string& k : known_) names.push_back(path_ + "." + k);
      throw error(n, "unknown key " + singleQuoted(path_ + "." + key) + didYouMean(path_ + "." + key, names));
    }
  }

 private:
  const toml::table& table_;
  std::string path_;
  const std::string& source_;
  std::vector<std::string> known_;
  std::set<std::string> asked_;
};

/// A convex polygon from corners as given (either way round), or a ConfigError at `node`.
ConvexPolygon convexFrom(std::vector<Vec2> corners, const Reader& r, const toml::node& node,
                         const std::string& what) {
  if (signedArea(corners) < 0.0) std::reverse(corners.begin(), corners.end());
  ConvexPolygon polygon{std::move(corners)};
  if (!isStrictlyConvexCounterClockwise(polygon))
    throw r.error(node, what +
                            " is not a strictly convex polygon (corners in order round the outline, no three "
                            "in a line)");
  return polygon;
}

/// vertices = [[x, y], ...] or corners/radius/phase (a regular polygon about the origin).
ConvexPolygon shapeOf(Reader& r, bool allowRectangle) {
  const bool vertices = r.has("vertices");
  const bool regular = r.has("corners") || r.has("radius");
  const bool rectangleGiven = allowRectangle && r.has("rectangle");
  if (int(vertices) + int(regular) + int(rectangleGiven) != 1)
    throw ConfigError(r.here() + ": " + r.path() + " needs its shape as exactly one of 'vertices' " +
                      (allowRectangle
                           ? "(corners), 'corners' with 'radius' (a regular polygon) or 'rectangle'"
                           : "(corners) or 'corners' with 'radius' (a regular polygon)"));
  if (vertices) {
    std::vector<Vec2> corners = r.points("vertices", 3, static_cast<std::size_t>(kMaxPolygonCorners));
    return convexFrom(std::move(corners), r, *r.node("vertices"), "key " + r.keyName("vertices"));
  }
  if (regular) {
    const auto corners = r.value<int>("corners", 0, Range{3, kMaxPolygonCorners});
    if (!r.has("corners"))
      throw ConfigError(r.here() + ": " + r.path() + " gives 'radius' without 'corners'");
    const double radius = r.requiredNumber("radius", kPositive);
    const double phase = r.number("phase", 0.0);
    return regularPolygon(corners, radius, phase);
  }
  const std::vector<Vec2> box = r.points("rectangle", 2, 2);
  const Vec2 lo{std::min(box[0].x, box[1].x), std::min(box[0].y, box[1].y)};
  const Vec2 hi{std::max(box[0].x, box[1].x), std::max(box[0].y, box[1].y)};
  if (!(hi.x > lo.x && hi.y > lo.y))
    throw r.error(*r.node("rectangle"),
                  "key " + r.keyName("rectangle") + " must span a positive width and height");
  return rectangle(lo, hi);
}

/// A driven body's motion: interpolation, velocity ([vx, vy] or [[t, vx, vy], ...]) and
/// omega (a number or [[t, omega], ...]); at rest where not given.
void readMotion(Reader& r, PiecewiseTable<Vec2>& velocity, PiecewiseTable<double>& angularVelocity) {
  const bool linear = r.string("interpolation", "linear", {"linear", "constant"}) == "linear";
  velocity.linear = angularVelocity.linear = linear;
  if (const toml::node* n = r.node("velocity")) {
    const toml::array* array = n->as_array();
    if (array != nullptr && !array->empty() && array->get(0)->is_array()) {
      for (const std::vector<double>& row : r.rows(*n, "velocity", 3, "[[t, vx, vy], ...] (s, m/s)")) {
        velocity.times.push_back(row[0]);
        velocity.values.push_back({row[1], row[2]});
      }
    } else {
      const std::vector<double> v = r.numbers(*n, "velocity", 2, "[vx, vy] (m/s) or [[t, vx, vy], ...]");
      velocity.times = {0.0};
      velocity.values = {{v[0], v[1]}};
    }
  } else {
    velocity.times = {0.0};
    velocity.values = {{0.0, 0.0}};
  }
  if (const toml::node* n = r.node("omega")) {
    if (const std::optional<double> w = Reader::asNumber(*n)) {
      angularVelocity.times = {0.0};
      angularVelocity.values = {*w};
    } else {
      for (const std::vector<double>& row : r.rows(*n, "omega", 2, "[[t, omega], ...] (s, rad/s)")) {
        angularVelocity.times.push_back(row[0]);
        angularVelocity.values.push_back(row[1]);
      }
    }
  } else {
    angularVelocity.times = {0.0};
    angularVelocity.values = {0.0};
  }
}

/// The array of tables `name`, or empty; a single [name] table is refused.
const toml::array* arrayOfTables(const toml::table& root, const std::string& name,
                                 const std::string& source) {
  const toml::node* n = root.get(name);
  if (n == nullptr) return nullptr;
  const toml::array* array = n->as_array();
  if (array == nullptr || !array->is_array_of_tables())
    throw ConfigError(position(n->source(), source) + ": '" + name +
                      "' must be an array of tables: write [[" + name + "]] before each one");
  return array;
}

class SceneParser {
 public:
  SceneParser(const std::string& source, fs::path base) : source_(source), base_(std::move(base)) {}

  SceneConfig parse(const toml::table& root) {
    for (const auto& [rawKey, n] : root) {
      const std::string key(rawKey.str());
      std::vector<std::string> known = elementKinds();
      known.insert(known.begin(), {"scene", "output", "analysis"});
      if (std::find(known.begin(), known.end(), key) == known.end())
        throw ConfigError(position(n, source_) + ": unknown key " + singleQuoted(key) +
                          didYouMean(key, known));
    }
    const toml::table* scene = root.get_as<toml::table>("scene");
    if (scene == nullptr) throw ConfigError(source_ + ": a scene file needs a [scene] table");
    readScene(*scene);
    readMaterials(root);
    readContacts(root);
    readGrains(root);
    readGrainsCsv(root);
    readGrainsFromRuns(root);
    readWalls(root);
    readDriven(root);
    readDeposits(root);
    readStages(root);
    readRecords(root);
    readOutput(root.get_as<toml::table>("output"));
    if (const toml::table* analysis = root.get_as<toml::table>("analysis")) {
      if (!config_.protocol.bodyRecords)
        throw ConfigError(position(analysis->source(), source_) +
                          ": [analysis] measures the body records: it needs a [[record]] of kind \"body\"");
      sceneKeys().read(config_, *analysis, "analysis", source_, true);
    }
    return config_;
  }

 private:
  void readScene(const toml::table& t) { sceneKeys().read(config_, t, "scene", source_, true); }

  void readOutput(const toml::table* t) {
    SceneOutput& o = config_.output;
    // Defaults: about 100 rows per body in each table, 10 snapshots and 10 checkpoints.
    o.trajectoryPeriod = o.contactPeriod = o.energyPeriod = o.drivenPeriod = config_.duration / 100;
    o.snapshotPeriod = o.checkpointPeriod = config_.duration / 10;
    if (t == nullptr) return;
    // Step counts (output.*_interval): refused with the period in seconds they mean.
    for (const auto& [rawKey, n] : *t) {
      const std::string key(rawKey.str());
      const std::size_t cut = key.rfind("_interval");
      const auto* steps = n.as_integer();
      if (cut == std::string::npos || cut + 9 != key.size() || steps == nullptr ||
          !sceneKeys().find("output." + key.substr(0, cut) + "_period"))
        continue;
      const std::string period = key.substr(0, cut) + "_period";
      throw ConfigError(position(n, source_) + ": key 'output." + key + "' " +
                        retiredIntervalMessage(key.substr(0, cut)) + " (" + std::to_string(steps->get()) +
                        " steps of dt = " + formatTomlDouble(config_.dt) + " s: " + period + " = " +
                        formatTomlDouble(roundedTo12Digits(static_cast<double>(steps->get()) * config_.dt)) +
                        ")");
    }
    sceneKeys().read(config_, *t, "output", source_, true);
  }

  void readMaterials(const toml::table& root) {
    config_.materials.clear();
    if (const toml::array* list = arrayOfTables(root, "material", source_)) {
      for (std::size_t i = 0; i < list->size(); ++i) {
        const toml::table& t = *list->get(i)->as_table();
        Reader r(t, "material", i, source_);
        SceneMaterial m;
        if (!r.has("name")) throw ConfigError(r.here() + ": " + r.path() + " needs a 'name'");
        r.read(materialKeys(), m);
        if (m.name.empty()) throw r.keyError("name", "must not be empty");
        for (const SceneMaterial& other : config_.materials)
          if (other.name == m.name) throw r.keyError("name", "= \"" + m.name + "\" names a material twice");
        r.finish();
        config_.materials.push_back(m);
      }
    }
    // Bodies that name no material are of "default" (5000 kg/m^2 unless redefined).
    const bool hasDefault = std::any_of(config_.materials.begin(), config_.materials.end(),
                                        [](const SceneMaterial& m) { return m.name == "default"; });
    if (!hasDefault) config_.materials.push_back({"default", 5000.0});
  }

  std::uint32_t materialIndex(Reader& r, const std::string& key = "material") {
    const std::string name = r.string(key, "default");
    for (std::size_t i = 0; i < config_.materials.size(); ++i)
      if (config_.materials[i].name == name) return static_cast<std::uint32_t>(i);
    std::vector<std::string> names;
    for (const SceneMaterial& m : config_.materials) names.push_back(m.name);
    throw r.keyError(key, "= \"" + name + "\" is not a [[material]] of this scene" + didYouMean(name, names));
  }

  /// The value of `key`, the element's name, "" when it has none; a name that an element
  /// of the same `kind` was given before is an error naming both.
  std::string elementName(Reader& r, const std::string& key, const std::string& kind) {
    if (!r.has(key)) return "";
    const std::string name = r.string(key, "");
    if (name.empty()) throw r.keyError(key, "must not be empty");
    const std::string given = r.keyName(key) + " at " + position(*r.node(key), source_);
    const auto [earlier, isNew] = namedAt_.emplace(kind + "\n" + name, given);
    if (!isNew)
      throw r.keyError(key, "= " + tomlBasicString(name) + " names a second " + kind + ": " +
                                earlier->second + " has that name already; each " + kind +
                                " needs a name of its own");
    return name;
  }

  /// The driven bodies a key may refer to here: those of [[driven]] and those placed so far.
  Referents drivenBodies() const { return {"driven body", config_.names.driven}; }

  void readContacts(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "contact", source_);
    if (list == nullptr) return;
    // The default first (the entry without 'materials'), wherever it stands: the
    // entries for pairs start from it.
    bool haveDefault = false;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      if (t.contains("materials")) continue;
      Reader r(t, "contact", i, source_);
      if (haveDefault)
        throw ConfigError(r.here() +
                          ": a second [[contact]] without 'materials'; only one default is allowed");
      haveDefault = true;
      r.read(contactLawKeys(), config_.defaultContact);
      r.finish();
    }
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      if (!t.contains("materials")) continue;
      Reader r(t, "contact", i, source_);
      const toml::node& n = *r.node("materials");
      const toml::array* names = n.as_array();
      if (names == nullptr || names->size() != 2 || !names->get(0)->is_string() ||
          !names->get(1)->is_string())
        throw r.error(
            n, "key " + r.keyName("materials") + " must name two materials, e.g. [\"sand\", \"steel\"]");
      SceneContactPair pair;
      pair.params = config_.defaultContact;
      std::uint32_t indices[2] = {0, 0};
      for (int k = 0; k < 2; ++k) {
        const std::string name = names->get(static_cast<std::size_t>(k))->as_string()->get();
        bool found = false;
        for (std::size_t m = 0; m < config_.materials.size(); ++m)
          if (config_.materials[m].name == name) indices[k] = static_cast<std::uint32_t>(m), found = true;
        if (!found)
          throw r.error(n, "key " + r.keyName("materials") + ": \"" + name + "\" is not a [[material]]");
      }
      pair.materialA = std::min(indices[0], indices[1]);
      pair.materialB = std::max(indices[0], indices[1]);
      for (const SceneContactPair& other : config_.contactPairs)
        if (other.materialA == pair.materialA && other.materialB == pair.materialB)
          throw r.error(
              n, "key " + r.keyName("materials") + ": this pair of materials has a [[contact]] already");
      r.read(contactLawKeys(), pair.params);
      r.finish();
      config_.contactPairs.push_back(pair);
    }
  }

  void readGrains(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "grain", source_);
    if (list == nullptr) return;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      Reader r(t, "grain", i, source_);
      SceneGrain g;
      g.source = r.string("source", "grain[" + std::to_string(i) + "]");
      const std::string frame = r.string("frame", "body", {"body", "world"});
      g.shape = shapeOf(r, false);
      if (frame == "world") {
        if (r.has("corners")) throw r.keyError("frame", "= \"world\" needs 'vertices' in world coordinates");
        if (r.has("position") || r.has("angle"))
          throw r.keyError(r.has("position") ? "position" : "angle",
                           "does not apply with frame = \"world\": the corners place the grain");
        g.position = massProperties(g.shape).centroid;
      } else {
        if (!r.has("position"))
          throw ConfigError(r.here() + ": " + r.path() +
                            " needs a 'position' (its centre of mass, m), or frame = "
                            "\"world\" with corners in world coordinates");
        g.position = r.vec2("position", {});
        g.angle = r.number("angle", 0.0);
      }
      g.velocity = r.vec2("velocity", {});
      g.angularVelocity = r.number("omega", 0.0);
      g.material = materialIndex(r);
      r.finish();
      config_.grains.push_back(g);
    }
  }

  fs::path resolve(const std::string& file) const {
    const fs::path p(file);
    return p.is_absolute() ? p : base_ / p;
  }

  void readGrainsCsv(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "grains_csv", source_);
    if (list == nullptr) return;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      Reader r(t, "grains_csv", i, source_);
      if (!r.has("file")) throw ConfigError(r.here() + ": " + r.path() + " needs a 'file' (CSV: tag, x, y)");
      const std::string file = r.string("file", "");
      const Vec2 velocity = r.vec2("velocity", {});
      const double omega = r.number("omega", 0.0);
      const std::uint32_t material = materialIndex(r);
      r.finish();
      for (const CsvGrain& c : polydem::readGrainsCsv(resolve(file), file)) {
        SceneGrain g;
        g.shape = c.worldShape;
        g.position = massProperties(g.shape).centroid;
        g.velocity = velocity;
        g.angularVelocity = omega;
        g.material = material;
        g.source = file + ":" + std::to_string(c.line) + " tag " + c.tag;
        config_.grains.push_back(g);
      }
    }
  }

  void readGrainsFromRuns(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "grains_from_run", source_);
    if (list == nullptr) return;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      Reader r(t, "grains_from_run", i, source_);
      if (r.has("run") == r.has("file"))
        throw ConfigError(r.here() + ": " + r.path() +
                          " needs either 'run' (a run directory) or 'file' (a state "
                          "or checkpoint file)");
      const std::string where = r.has("run") ? r.string("run", "") : r.string("file", "");
      const RunState which = r.string("state", "checkpoint", {"checkpoint", "snapshot"}) == "snapshot"
                                 ? RunState::NewestSnapshot
                                 : RunState::NewestCheckpoint;
      if (r.has("file") && r.has("state"))
        throw r.keyError("state", "applies to 'run' only: 'file' names the state itself");
      std::optional<std::pair<Vec2, Vec2>> window;
      if (r.has("window")) {
        const std::vector<Vec2> w = r.points("window", 2, 2);
        window.emplace(Vec2{std::min(w[0].x, w[1].x), std::min(w[0].y, w[1].y)},
                       Vec2{std::max(w[0].x, w[1].x), std::max(w[0].y, w[1].y)});
      }
      const Vec2 offset = r.vec2("offset", {});
      const std::uint32_t material = materialIndex(r);
      const bool keepVelocities = r.value<bool>("keep_velocities", true);
      r.finish();
      const fs::path path = resolve(where);
      if (r.has("run") && !fs::is_directory(path))
        throw r.keyError("run", "= \"" + where + "\" is not a directory");
      std::size_t taken = 0;
      for (const StateGrain& s : readGrainsFromState(path, which, where)) {
        if (window && !(s.position.x >= window->first.x && s.position.x <= window->second.x &&
                        s.position.y >= window->first.y && s.position.y <= window->second.y))
          continue;
        SceneGrain g;
        g.shape = s.localShape;
        g.position = s.position + offset;
        g.angle = s.angle;
        g.velocity = keepVelocities ? s.velocity : Vec2{};
        g.angularVelocity = keepVelocities ? s.angularVelocity : 0.0;
        g.material = material;
        g.source = where + " tag " + std::to_string(s.tag);
        config_.grains.push_back(g);
        ++taken;
      }
      if (taken == 0)
        throw ConfigError(r.here() + ": " + r.path() + " takes no grain (is the window right?)");
    }
  }

  void readWalls(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "wall", source_);
    if (list == nullptr) return;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      Reader r(t, "wall", i, source_);
      SceneWall w;
      w.source = r.string("source", "wall[" + std::to_string(i) + "]");
      if (r.has("segment")) {
        if (r.has("vertices") || r.has("rectangle"))
          throw ConfigError(r.here() + ": " + r.path() +
                            " needs exactly one of 'vertices', 'rectangle', 'segment'");
        // A segment is a rectangle `thickness` thick on its right-hand side, walking from
        // the first point to the second: the free side, where the grains are, is the left.
        const std::vector<Vec2> ends = r.points("segment", 2, 2);
        const double thickness = r.number("thickness", kDefaultSegmentThickness, kPositive);
        const Vec2 along = ends[1] - ends[0];
        const double len = length(along);
        if (!(len > 0.0)) throw r.keyError("segment", "needs two different points");
        const Vec2 inward = -(thickness / len) * perpendicular(along);
        w.shape.vertices = {ends[0] + inward, ends[1] + inward, ends[1], ends[0]};
      } else {
        if (r.has("thickness")) throw r.keyError("thickness", "applies to a 'segment' only");
        w.shape = shapeOfWall(r);
      }
      w.material = materialIndex(r);
      r.finish();
      config_.walls.push_back(w);
    }
  }

  static ConvexPolygon shapeOfWall(Reader& r) {
    if (r.has("corners") || r.has("radius")) throw r.keyError("corners", "is for grains and driven bodies");
    return shapeOf(r, true);
  }

  void readDriven(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "driven", source_);
    if (list == nullptr) return;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      Reader r(t, "driven", i, source_);
      SceneDriven d;
      d.source = r.string("source", "driven[" + std::to_string(i) + "]");
      const bool regular = r.has("corners") || r.has("radius");
      d.shape = shapeOf(r, true);
      if (regular) {
        if (!r.has("position"))
          throw ConfigError(r.here() + ": " + r.path() + " needs a 'position' for its regular polygon (m)");
        d.shape = transformed(d.shape, r.number("angle", 0.0), r.vec2("position", {}));
      } else if (r.has("position") || r.has("angle")) {
        throw r.keyError(
            r.has("position") ? "position" : "angle",
            "applies to a regular polygon only ('corners'); 'vertices' and 'rectangle' are in world "
            "coordinates");
      }
      readMotion(r, d.velocity, d.angularVelocity);
      d.material = materialIndex(r);
      config_.names.driven.push_back(elementName(r, "name", "driven body"));
      r.finish();
      config_.driven.push_back(d);
    }
  }

  void readDeposits(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "deposit", source_);
    if (list == nullptr) return;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      Reader r(t, "deposit", i, source_);
      SceneDeposit d;
      if (!r.has("grains")) throw ConfigError(r.here() + ": " + r.path() + " needs 'grains' (how many)");
      r.read(depositKeys(), d);
      if (d.shape.maxCorners < d.shape.minCorners) throw r.keyError("max_corners", "is below 'min_corners'");
      if (d.shape.meanRadius * (1.0 + d.shape.radiusSpread) * 4.0 > d.right - d.left)
        throw r.keyError("right", "- 'left' is narrower than two grains");
      d.material = materialIndex(r);
      config_.names.deposits.push_back(elementName(r, "name", "deposit"));
      r.finish();
      config_.deposits.push_back(d);
    }
  }

  void readStages(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "stage", source_);
    if (list == nullptr) return;
    if (!config_.deposits.empty())
      throw ConfigError(position(*list->get(0)->as_table(), source_) +
                        ": a scene gives its deposits as [[deposit]] or as [[stage]] kind = \"deposit\", not "
                        "both: with a [[stage]] list, every stage is in it");
    std::size_t placed = 0;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      Reader r(t, "stage", i, source_);
      if (!r.has("kind"))
        throw ConfigError(r.here() + ": " + r.path() +
                          " needs 'kind', one of deposit, level_and_place, "
                          "set_friction, hold, drive");
      const std::string kind = r.string("kind", "", stageKinds());
      config_.names.stages.push_back(elementName(r, "name", "stage"));
      const std::size_t driven = config_.driven.size() + placed;
      const Referents bodies = drivenBodies();
      if (kind == "deposit") {
        DepositStage d;
        r.read(depositStageKeys(), d, {{"on_top_of", &bodies}});
        if (d.shape.maxCorners < d.shape.minCorners)
          throw r.keyError("max_corners", "is below 'min_corners'");
        if (d.shape.meanRadius * (1.0 + d.shape.radiusSpread) * 4.0 > d.right - d.left)
          throw r.keyError("right", "- 'left' is narrower than two grains");
        if (d.onTopOfDriven >= static_cast<int>(driven))
          throw r.keyError("on_top_of", "names driven body " + std::to_string(d.onTopOfDriven) +
                                            "; before this "
                                            "stage the scene has " +
                                            std::to_string(driven));
        d.material = materialIndex(r);
        config_.protocol.stages.emplace_back(d);
      } else if (kind == "level_and_place") {
        LevelAndPlaceStage l;
        r.read(levelStageKeys(), l);
        if (!(l.right > l.left)) throw r.keyError("right", "must be above 'left'");
        l.material = materialIndex(r);
        config_.protocol.stages.emplace_back(l);
        config_.names.driven.push_back(elementName(r, "body_name", "driven body"));
        ++placed;
      } else if (kind == "set_friction") {
        SetFrictionStage f;
        r.read(frictionStageKeys(), f);
        config_.protocol.stages.emplace_back(f);
      } else if (kind == "hold") {
        HoldStage h;
        r.read(holdStageKeys(), h);
        config_.protocol.stages.emplace_back(h);
      } else {
        DriveStage d;
        r.read(driveStageKeys(), d);
        if (const toml::node* n = r.node("motion")) {
          const toml::array* motions = n->as_array();
          if (motions == nullptr || !motions->is_array_of_tables())
            throw r.error(*n, "key " + r.keyName("motion") +
                                  " must be an array of tables: write "
                                  "[[stage.motion]] after the [[stage]]");
          for (std::size_t m = 0; m < motions->size(); ++m) {
            Reader mr(*motions->get(m)->as_table(), r.path() + ".motion", m, source_,
                      {"body", "velocity", "omega", "interpolation"});
            DrivenMotion motion;
            const std::optional<std::int64_t> body = mr.reference("body", bodies, Range{0, 1e6});
            if (!body)
              throw ConfigError(mr.here() + ": " + mr.path() +
                                " needs 'body' (a driven body's name or index)");
            motion.driven = static_cast<std::uint32_t>(*body);
            if (motion.driven >= driven)
              throw mr.keyError("body", "names driven body " + std::to_string(motion.driven) +
                                            "; the scene "
                                            "has " +
                                            std::to_string(driven) + " at this stage");
            readMotion(mr, motion.velocity, motion.angularVelocity);
            mr.finish();
            d.motions.push_back(std::move(motion));
          }
        }
        config_.protocol.stages.emplace_back(std::move(d));
      }
      r.finish();
    }
    // The clock of a staged scene runs through its hold and drive stages.
    double clocked = 0.0;
    for (const ProtocolStage& stage : config_.protocol.stages) {
      if (const auto* h = std::get_if<HoldStage>(&stage)) clocked += h->duration;
      if (const auto* d = std::get_if<DriveStage>(&stage)) clocked += d->duration;
    }
    if (!(std::abs(clocked - config_.duration) <= 1e-9 * clocked))
      throw ConfigError(source_ + ": scene.duration = " + formatTomlDouble(config_.duration) +
                        " s, but the hold and drive stages of [[stage]] last " + formatTomlDouble(clocked) +
                        " s: with a [[stage]] list, scene.duration is their sum");
  }

  void readRecords(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "record", source_);
    if (list == nullptr) return;
    const std::vector<ProtocolStage>& stages = config_.protocol.stages;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      Reader r(t, "record", i, source_);
      const std::string kind = r.string("kind", "", {"body", "bed"});
      if (kind.empty()) throw ConfigError(r.here() + ": " + r.path() + " needs 'kind', \"body\" or \"bed\"");
      std::size_t driven = config_.driven.size();
      for (const ProtocolStage& stage : stages) driven += std::holds_alternative<LevelAndPlaceStage>(stage);
      const Referents bodies = drivenBodies();
      if (kind == "body") {
        if (config_.protocol.bodyRecords)
          throw r.keyError("kind", "= \"body\" is given twice: one body is recorded");
        BodyRecordSchedule b;
        const Referents drives = driveStages();
        r.read(bodyRecordKeys(), b, {{"stage", &drives}, {"body", &bodies}});
        if (b.stage >= stages.size() || !std::holds_alternative<DriveStage>(stages[b.stage]))
          throw r.keyError("stage", "must be the index of a [[stage]] of kind \"drive\"");
        if (b.driven >= driven) throw r.keyError("body", "is not the index of a driven body of the scene");
        config_.protocol.bodyRecords = b;
      } else {
        if (config_.protocol.bedReport) throw r.keyError("kind", "= \"bed\" is given twice");
        BedReportSchedule b;
        const Referents placed = placedBodies();
        r.read(bedRecordKeys(), b, {{"body", &placed}});
        if (!(b.right > b.left)) throw r.keyError("right", "must be above 'left'");
        if (b.driven < config_.driven.size() || b.driven >= driven)
          throw r.keyError("body", "must be the index of a body placed by a level_and_place [[stage]]");
        config_.protocol.bedReport = b;
      }
      r.finish();
    }
  }

  /// The stages a body record may name: those of kind drive.
  Referents driveStages() const {
    Referents drives{"drive stage", config_.names.stages};
    for (std::size_t k = 0; k < drives.names.size(); ++k)
      if (!std::holds_alternative<DriveStage>(config_.protocol.stages[k])) drives.names[k].clear();
    return drives;
  }

  /// The bodies a bed record may name: those placed by level_and_place.
  Referents placedBodies() const {
    Referents placed{"body placed by a level_and_place stage", config_.names.driven};
    for (std::size_t k = 0; k < config_.driven.size(); ++k) placed.names[k].clear();
    return placed;
  }

  const std::string& source_;
  fs::path base_;
  SceneConfig config_;
  std::map<std::string, std::string> namedAt_;  ///< kind and name -> where the name was given
};

/// A driven body's motion as readMotion reads it.
std::string motionText(const PiecewiseTable<Vec2>& velocity, const PiecewiseTable<double>& angularVelocity) {
  std::ostringstream out;
  out << "interpolation = \"" << (velocity.linear ? "linear" : "constant") << "\"\n";
  out << "velocity = [";
  for (std::size_t k = 0; k < velocity.times.size(); ++k)
    out << (k ? ", " : "") << "[" << formatTomlDouble(velocity.times[k]) << ", "
        << formatTomlDouble(velocity.values[k].x) << ", " << formatTomlDouble(velocity.values[k].y) << "]";
  out << "]   # [t (s), vx, vy (m/s)]\n";
  out << "omega = [";
  for (std::size_t k = 0; k < angularVelocity.times.size(); ++k)
    out << (k ? ", " : "") << "[" << formatTomlDouble(angularVelocity.times[k]) << ", "
        << formatTomlDouble(angularVelocity.values[k]) << "]";
  out << "]   # [t (s), omega (rad/s)]\n";
  return out.str();
}

/// A reference to element `index` of `names` as a scene file writes it: by its name when
/// it has one, else by its index (a negative index, "none", as it is).
std::string referenceText(const std::vector<std::string>& names, std::int64_t index) {
  const std::string name = index >= 0 ? SceneNames::of(names, static_cast<std::size_t>(index)) : "";
  return name.empty() ? std::to_string(index) : tomlBasicString(name);
}

/// "KEY = \"NAME\"\n" when `name` is given, else nothing.
std::string nameLine(const std::string& key, const std::string& name) {
  return name.empty() ? std::string() : key + " = " + tomlBasicString(name) + "\n";
}

/// The [[stage]] list and the [[record]] tables of a staged scene, referring to stages and
/// bodies by name where they have one.
std::string protocolText(const SceneConfig& c) {
  std::ostringstream out;
  const auto material = [&](std::uint32_t m) {
    return "material = " + tomlBasicString(c.materials[m].name) + "\n";
  };
  const std::vector<std::string>& bodies = c.names.driven;
  std::size_t placed = c.driven.size();
  for (std::size_t k = 0; k < c.protocol.stages.size(); ++k) {
    const ProtocolStage& stage = c.protocol.stages[k];
    out << "\n[[stage]]\n" << nameLine("name", SceneNames::of(c.names.stages, k));
    out << "kind = " << tomlBasicString(stageKindName(stage)) << "\n";
    if (const auto* d = std::get_if<DepositStage>(&stage))
      out << depositStageKeys().write(*d, "", {{"on_top_of", referenceText(bodies, d->onTopOfDriven)}})
          << material(d->material);
    if (const auto* l = std::get_if<LevelAndPlaceStage>(&stage))
      out << levelStageKeys().write(*l) << material(l->material)
          << nameLine("body_name", SceneNames::of(bodies, placed++));  // the name of the body it places
    if (const auto* f = std::get_if<SetFrictionStage>(&stage)) out << frictionStageKeys().write(*f);
    if (const auto* h = std::get_if<HoldStage>(&stage)) out << holdStageKeys().write(*h);
    if (const auto* d = std::get_if<DriveStage>(&stage)) {
      out << driveStageKeys().write(*d);
      for (const DrivenMotion& m : d->motions)
        out << "\n[[stage.motion]]\nbody = " << referenceText(bodies, m.driven) << "\n"
            << motionText(m.velocity, m.angularVelocity);
    }
  }
  if (const auto& b = c.protocol.bodyRecords)
    out << "\n[[record]]   # pullout.csv and boxes.csv: the force on one driven body in one drive stage\n"
        << "kind = \"body\"\n"
        << bodyRecordKeys().write(*b, "",
                                  {{"stage", referenceText(c.names.stages, b->stage)},
                                   {"body", referenceText(bodies, b->driven)}});
  if (const auto& b = c.protocol.bedReport)
    out << "\n[[record]]   # the bed report at the end of the deposits\n"
        << "kind = \"bed\"\n"
        << bedRecordKeys().write(*b, "", {{"body", referenceText(bodies, b->driven)}});
  return out.str();
}

std::string point(Vec2 p) { return "[" + formatTomlDouble(p.x) + ", " + formatTomlDouble(p.y) + "]"; }

std::string points(const std::vector<Vec2>& corners) {
  std::string s = "[";
  for (std::size_t i = 0; i < corners.size(); ++i) s += (i ? ", " : "") + point(corners[i]);
  return s + "]";
}

/// Puts one --set into the scene's TOML before it is read, so that its value meets the
/// checks and messages of a value in the file. The names are those of the file:
/// "scene.dt", "output.energy_period", and for an element of an array of tables
/// "contact[0].mu", "deposit[1].grains" (elements the file has).
void applyOverride(toml::table& root, std::string_view assignment) {
  Override o = parseOverride(assignment);
  const std::string& name = o.name;
  std::vector<std::string> elementNames;
  for (const std::string& kind : elementKinds()) {
    const toml::array* list = root.get_as<toml::array>(kind);
    for (std::size_t i = 0; list != nullptr && list->is_array_of_tables() && i < list->size(); ++i)
      for (const std::string& key : elementKeys(kind))
        elementNames.push_back(kind + "[" + std::to_string(i) + "]." + key);
  }
  toml::table* target = nullptr;
  std::string leaf;
  if (sceneKeys().find(name) != nullptr) {
    const std::string table = name.substr(0, name.find('.'));
    if (!root.contains(table)) root.insert(table, toml::table{});
    target = root.get_as<toml::table>(table);
    leaf = name.substr(name.find('.') + 1);
  } else if (std::find(elementNames.begin(), elementNames.end(), name) != elementNames.end()) {
    const std::size_t open = name.find('['), close = name.find(']');
    const std::size_t index = std::stoul(name.substr(open + 1, close - open - 1));
    target = root.get_as<toml::array>(name.substr(0, open))->get(index)->as_table();
    leaf = name.substr(close + 2);
  }
  if (target == nullptr) {
    const ConfigError unknown = sceneKeys().unknown("--set", name, "", elementNames);
    if (std::string(unknown.what()).find("did you mean") != std::string::npos) throw unknown;
    throw ConfigError(
        std::string(unknown.what()) +
        "; a scene's keys are those of its [scene] and [output] tables and of the elements it has, "
        "by index: e.g. 'scene.dt', 'output.energy_period', '" +
        (elementNames.empty() ? std::string("contact[0].mu") : elementNames.front()) + "'");
  }
  o.holder.get("value")->visit([&](auto& value) { target->insert_or_assign(leaf, std::move(value)); });
}

}  // namespace

bool isSceneText(std::string_view text, const std::string& source) {
  const toml::table root = parseTomlText(text, source);
  return root.contains("scene");
}

SceneConfig parseScene(std::string_view text, const std::string& source, const fs::path& baseDirectory,
                       const std::vector<std::string>& overrides) {
  toml::table root = parseTomlText(text, source);
  for (const std::string& assignment : overrides) applyOverride(root, assignment);
  SceneParser parser(source, baseDirectory);
  SceneConfig config = parser.parse(root);
  validateScene(config);
  return config;
}

SceneConfig loadSceneFile(const std::string& path, const std::vector<std::string>& overrides) {
  return parseScene(readConfigFile(path, "scene file"), path, fs::path(path).parent_path(), overrides);
}

void validateScene(const SceneConfig& c) {
  double lightest = kInfinity;
  std::string lightestWhat;
  for (std::size_t i = 0; i < c.grains.size(); ++i) {
    const double mass = c.materials[c.grains[i].material].density * massProperties(c.grains[i].shape).area;
    if (mass < lightest) lightest = mass, lightestWhat = c.grains[i].source;
  }
  for (std::size_t i = 0; i < c.deposits.size(); ++i) {
    const SceneDeposit& d = c.deposits[i];
    for (int k = 0; k < d.grains; ++k) {
      const double area = massProperties(randomGrain(d.shape, static_cast<std::uint64_t>(d.seed),
                                                     static_cast<std::uint64_t>(k)))
                              .area;
      const double mass = c.materials[d.material].density * area;
      if (mass < lightest) lightest = mass, lightestWhat = "deposit[" + std::to_string(i) + "]";
    }
  }
  for (std::size_t i = 0; i < c.protocol.stages.size(); ++i) {
    const auto* d = std::get_if<DepositStage>(&c.protocol.stages[i]);
    for (int k = 0; d != nullptr && k < d->grains; ++k) {
      const double area = massProperties(randomGrain(d->shape, static_cast<std::uint64_t>(d->seed),
                                                     static_cast<std::uint64_t>(d->firstIndex + k)))
                              .area;
      const double mass = c.materials[d->material].density * area;
      if (mass < lightest) lightest = mass, lightestWhat = "stage[" + std::to_string(i) + "]";
    }
  }
  if (!std::isfinite(lightest))
    throw ConfigError(
        "the scene has no grain to simulate: give [[grain]], [[grains_csv]], [[grains_from_run]], "
        "[[deposit]] or a [[stage]] of kind \"deposit\"");
  checkStableTimeStep("scene.dt", c.dt, lightest, lightestWhat, c.stiffestYoungModulus());
}

std::string writeScene(const SceneConfig& c) {
  std::ostringstream out;
  out << "# polydem scene, fully resolved: `polydem run FILE` runs it again. Every body is written out.\n";
  out << "\n[scene]\n" << sceneKeys().write(c, "scene.");
  out << "\n[output]\n" << sceneKeys().write(c, "output.");
  for (const SceneMaterial& m : c.materials) out << "\n[[material]]\n" << materialKeys().write(m);
  out << "\n[[contact]]   # the default of every pair of materials\n"
      << contactLawKeys().write(c.defaultContact);
  for (const SceneContactPair& p : c.contactPairs) {
    out << "\n[[contact]]\n";
    out << "materials = [" << tomlBasicString(c.materials[p.materialA].name) << ", "
        << tomlBasicString(c.materials[p.materialB].name) << "]\n";
    out << contactLawKeys().write(p.params);
  }
  for (const SceneGrain& g : c.grains) {
    out << "\n[[grain]]\n";
    out << "source = " << tomlBasicString(g.source) << "\n";
    out << "vertices = " << points(g.shape.vertices) << "\n";
    out << "position = " << point(g.position) << "\n";
    out << "angle = " << formatTomlDouble(g.angle) << "\n";
    out << "velocity = " << point(g.velocity) << "\n";
    out << "omega = " << formatTomlDouble(g.angularVelocity) << "\n";
    out << "material = " << tomlBasicString(c.materials[g.material].name) << "\n";
  }
  for (const SceneWall& w : c.walls) {
    out << "\n[[wall]]\n";
    out << "source = " << tomlBasicString(w.source) << "\n";
    out << "vertices = " << points(w.shape.vertices) << "\n";
    out << "material = " << tomlBasicString(c.materials[w.material].name) << "\n";
  }
  for (std::size_t k = 0; k < c.driven.size(); ++k) {
    const SceneDriven& d = c.driven[k];
    out << "\n[[driven]]\n" << nameLine("name", SceneNames::of(c.names.driven, k));
    out << "source = " << tomlBasicString(d.source) << "\n";
    out << "vertices = " << points(d.shape.vertices) << "\n";
    out << motionText(d.velocity, d.angularVelocity);
    out << "material = " << tomlBasicString(c.materials[d.material].name) << "\n";
  }
  for (std::size_t k = 0; k < c.deposits.size(); ++k) {
    const SceneDeposit& d = c.deposits[k];
    out << "\n[[deposit]]\n" << nameLine("name", SceneNames::of(c.names.deposits, k));
    out << depositKeys().write(d);
    out << "material = " << tomlBasicString(c.materials[d.material].name) << "\n";
  }
  out << protocolText(c);
  if (c.protocol.bodyRecords)
    out << "\n[analysis]   # how the body records are measured\n" << sceneKeys().write(c, "analysis.");
  return out.str();
}

}  // namespace polydem
