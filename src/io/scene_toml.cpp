#include "io/scene_toml.hpp"

#include "geometry/overlap.hpp"
#include "io/config_toml.hpp"
#include "io/scene_sources.hpp"

#include <toml++/toml.h>

#include <sys/stat.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

namespace polydem {
namespace fs = std::filesystem;
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kDefaultSegmentThickness = 0.01;  // m

struct Range {
  double min = -kInfinity;
  double max = kInfinity;
  bool minExclusive = false;
};
constexpr Range kPositive{0.0, kInfinity, true};
constexpr Range kNonNegative{0.0};

std::string describe(const Range& r) {
  std::string s;
  if (std::isfinite(r.min)) s += (r.minExclusive ? "> " : ">= ") + formatTomlDouble(r.min);
  if (std::isfinite(r.max)) s += (s.empty() ? "<= " : " and <= ") + formatTomlDouble(r.max);
  return s.empty() ? "finite" : s;
}

std::string position(const toml::source_region& region, const std::string& source) {
  return source + ":" + std::to_string(region.begin.line) + ":" + std::to_string(region.begin.column);
}

double signedArea(const std::vector<Vec2>& corners) {
  double twice = 0.0;
  for (std::size_t i = 0; i < corners.size(); ++i)
    twice += cross(corners[i], corners[(i + 1) % corners.size()]);
  return 0.5 * twice;
}

/// Reads the keys of one table, checking types and ranges; finish() refuses the keys
/// that were never asked for, naming the nearest known one.
class Reader {
 public:
  Reader(const toml::table& table, std::string path, const std::string& source,
         std::vector<std::string> known)
      : table_(table), path_(std::move(path)), source_(source), known_(std::move(known)) {}

  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }
  std::string here() const { return position(table_.source(), source_); }
  std::string keyName(const std::string& key) const { return "'" + path_ + "." + key + "'"; }
  ConfigError error(const toml::node& node, const std::string& what) const {
    return ConfigError(position(node.source(), source_) + ": " + what);
  }
  ConfigError keyError(const std::string& key, const std::string& what) const {
    const toml::node* n = table_.get(key);
    return ConfigError((n ? position(n->source(), source_) : here()) + ": key " + keyName(key) + " " + what);
  }

  const toml::node* node(const std::string& key) {
    asked_.insert(key);
    return table_.get(key);
  }
  bool has(const std::string& key) {
    asked_.insert(key);
    return table_.get(key) != nullptr;
  }

  static std::optional<double> asNumber(const toml::node& n) {
    if (auto v = n.as_floating_point()) return v->get();
    if (auto i = n.as_integer()) return static_cast<double>(i->get());
    return std::nullopt;
  }

  double number(const std::string& key, double fallback, Range range = {}) {
    const toml::node* n = node(key);
    if (n == nullptr) return fallback;
    const std::optional<double> v = asNumber(*n);
    if (!v) throw error(*n, "key " + keyName(key) + " must be a number");
    checkRange(*n, key, *v, range);
    return *v;
  }
  double requiredNumber(const std::string& key, Range range = {}) {
    if (table_.get(key) == nullptr)
      throw ConfigError(here() + ": " + path_ + " needs the key " + keyName(key));
    return number(key, 0.0, range);
  }
  std::int64_t integer(const std::string& key, std::int64_t fallback, double min, double max) {
    const toml::node* n = node(key);
    if (n == nullptr) return fallback;
    const auto* i = n->as_integer();
    if (i == nullptr) throw error(*n, "key " + keyName(key) + " must be an integer");
    checkRange(*n, key, static_cast<double>(i->get()), Range{min, max});
    return i->get();
  }
  std::string string(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed = {}) {
    const toml::node* n = node(key);
    if (n == nullptr) return fallback;
    const auto* s = n->as_string();
    if (s == nullptr) throw error(*n, "key " + keyName(key) + " must be a string");
    const std::string value = s->get();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), value) == allowed.end()) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
      throw error(*n, "key " + keyName(key) + " = \"" + value + "\" must be one of " + list);
    }
    return value;
  }
  bool boolean(const std::string& key, bool fallback) {
    const toml::node* n = node(key);
    if (n == nullptr) return fallback;
    const auto* b = n->as_boolean();
    if (b == nullptr) throw error(*n, "key " + keyName(key) + " must be true or false");
    return b->get();
  }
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
  Vec2 vec2(const std::string& key, Vec2 fallback) {
    const toml::node* n = node(key);
    if (n == nullptr) return fallback;
    const std::vector<double> v = numbers(*n, key, 2, "e.g. [0.0, -9.81]");
    return {v[0], v[1]};
  }
  /// A list of [x, y] points.
  std::vector<Vec2> points(const std::string& key, std::size_t minCount, std::size_t maxCount) {
    const toml::node* n = node(key);
    const toml::array* array = n ? n->as_array() : nullptr;
    if (array == nullptr)
      throw ConfigError((n ? position(n->source(), source_) : here()) + ": key " + keyName(key) +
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

  void checkRange(const toml::node& n, const std::string& key, double v, const Range& range) const {
    const bool low = range.minExclusive ? !(v > range.min) : !(v >= range.min);
    if (!std::isfinite(v) || low || !(v <= range.max))
      throw error(n, "key " + keyName(key) + " = " + formatTomlDouble(v) + " is out of range: it must be " +
                         describe(range));
  }

  void finish() const {
    for (const auto& [rawKey, n] : table_) {
      const std::string key(rawKey.str());
      if (asked_.count(key) != 0) continue;
      std::vector<std::string> names;
      for (const std::string& k : known_) names.push_back(path_ + "." + k);
      throw error(n, "unknown key '" + path_ + "." + key + "'" + didYouMean(path_ + "." + key, names));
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
    const auto corners = static_cast<int>(r.integer("corners", 0, 3, kMaxPolygonCorners));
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
      static const std::vector<std::string> known = {"scene", "output",     "material",        "contact",
                                                     "grain", "grains_csv", "grains_from_run", "deposit",
                                                     "wall",  "driven"};
      if (std::find(known.begin(), known.end(), key) == known.end())
        throw ConfigError(position(n.source(), source_) + ": unknown key '" + key + "'" +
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
    readOutput(root.get_as<toml::table>("output"));
    return config_;
  }

 private:
  void readScene(const toml::table& t) {
    Reader r(t, "scene", source_, {"name", "duration", "dt", "gravity", "skin", "max_overlap_fraction"});
    config_.name = r.string("name", "");
    config_.duration = r.requiredNumber("duration", kPositive);
    config_.dt = r.requiredNumber("dt", kPositive);
    config_.gravity = r.vec2("gravity", config_.gravity);
    config_.skin = r.number("skin", config_.skin, kNonNegative);
    config_.maxOverlapFraction =
        r.number("max_overlap_fraction", config_.maxOverlapFraction, {0.0, 1.0, true});
    r.finish();
  }

  void readOutput(const toml::table* t) {
    const long total = config_.totalSteps();
    SceneOutput& o = config_.output;
    // Defaults: about 100 rows per body in each table, 10 snapshots and 10 checkpoints.
    o.trajectoryInterval = o.contactInterval = o.energyInterval = o.drivenInterval =
        std::max(1L, total / 100);
    o.snapshotInterval = o.checkpointInterval = std::max(1L, total / 10);
    if (t == nullptr) return;
    Reader r(*t, "output", source_,
             {"trajectory_interval", "contact_interval", "energy_interval", "driven_interval",
              "snapshot_interval", "checkpoint_interval"});
    constexpr double kMax = 1e15;
    o.trajectoryInterval = static_cast<long>(r.integer("trajectory_interval", o.trajectoryInterval, 1, kMax));
    o.contactInterval = static_cast<long>(r.integer("contact_interval", o.contactInterval, 1, kMax));
    o.energyInterval = static_cast<long>(r.integer("energy_interval", o.energyInterval, 1, kMax));
    o.drivenInterval = static_cast<long>(r.integer("driven_interval", o.drivenInterval, 1, kMax));
    o.snapshotInterval = static_cast<long>(r.integer("snapshot_interval", o.snapshotInterval, 1, kMax));
    o.checkpointInterval = static_cast<long>(r.integer("checkpoint_interval", o.checkpointInterval, 1, kMax));
    r.finish();
  }

  void readMaterials(const toml::table& root) {
    config_.materials.clear();
    if (const toml::array* list = arrayOfTables(root, "material", source_)) {
      for (std::size_t i = 0; i < list->size(); ++i) {
        const toml::table& t = *list->get(i)->as_table();
        Reader r(t, "material[" + std::to_string(i) + "]", source_, {"name", "density"});
        SceneMaterial m;
        if (!r.has("name")) throw ConfigError(r.here() + ": " + r.path() + " needs a 'name'");
        m.name = r.string("name", "");
        if (m.name.empty()) throw r.keyError("name", "must not be empty");
        for (const SceneMaterial& other : config_.materials)
          if (other.name == m.name) throw r.keyError("name", "= \"" + m.name + "\" names a material twice");
        m.density = r.number("density", m.density, kPositive);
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

  static void readContactParams(Reader& r, ContactParams& p) {
    p.normal.youngModulus = r.number("youngs_modulus", p.normal.youngModulus, kPositive);
    p.normal.damping = r.number("damping", p.normal.damping, kNonNegative);
    p.tangential.friction = r.number("mu", p.tangential.friction, kNonNegative);
    p.tangential.stiffnessRatio =
        r.number("tangential_stiffness_ratio", p.tangential.stiffnessRatio, kNonNegative);
    p.tangential.dampingCoefficient =
        r.number("tangential_damping", p.tangential.dampingCoefficient, kNonNegative);
  }

  void readContacts(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "contact", source_);
    if (list == nullptr) return;
    const std::vector<std::string> keys = {
        "materials", "youngs_modulus", "damping", "mu", "tangential_stiffness_ratio", "tangential_damping"};
    // The default first (the entry without 'materials'), wherever it stands: the
    // entries for pairs start from it.
    bool haveDefault = false;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      if (t.contains("materials")) continue;
      Reader r(t, "contact[" + std::to_string(i) + "]", source_, keys);
      if (haveDefault)
        throw ConfigError(r.here() +
                          ": a second [[contact]] without 'materials'; only one default is allowed");
      haveDefault = true;
      readContactParams(r, config_.defaultContact);
      r.finish();
    }
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      if (!t.contains("materials")) continue;
      Reader r(t, "contact[" + std::to_string(i) + "]", source_, keys);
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
      readContactParams(r, pair.params);
      r.finish();
      config_.contactPairs.push_back(pair);
    }
  }

  void readGrains(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "grain", source_);
    if (list == nullptr) return;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      Reader r(t, "grain[" + std::to_string(i) + "]", source_,
               {"vertices", "corners", "radius", "phase", "frame", "position", "angle", "velocity", "omega",
                "material", "source"});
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
      Reader r(t, "grains_csv[" + std::to_string(i) + "]", source_,
               {"file", "material", "velocity", "omega"});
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
      Reader r(t, "grains_from_run[" + std::to_string(i) + "]", source_,
               {"run", "file", "state", "window", "offset", "material", "keep_velocities"});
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
      const bool keepVelocities = r.boolean("keep_velocities", true);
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
      Reader r(t, "wall[" + std::to_string(i) + "]", source_,
               {"vertices", "rectangle", "segment", "thickness", "material", "source"});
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
      Reader r(t, "driven[" + std::to_string(i) + "]", source_,
               {"vertices", "corners", "radius", "phase", "rectangle", "position", "angle", "velocity",
                "omega", "interpolation", "material", "source"});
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
      const bool linear = r.string("interpolation", "linear", {"linear", "constant"}) == "linear";
      d.velocity.linear = d.angularVelocity.linear = linear;
      if (const toml::node* n = r.node("velocity")) {
        const toml::array* array = n->as_array();
        if (array != nullptr && !array->empty() && array->get(0)->is_array()) {
          for (const std::vector<double>& row : r.rows(*n, "velocity", 3, "[[t, vx, vy], ...] (s, m/s)")) {
            d.velocity.times.push_back(row[0]);
            d.velocity.values.push_back({row[1], row[2]});
          }
        } else {
          const std::vector<double> v = r.numbers(*n, "velocity", 2, "[vx, vy] (m/s) or [[t, vx, vy], ...]");
          d.velocity.times = {0.0};
          d.velocity.values = {{v[0], v[1]}};
        }
      } else {
        d.velocity.times = {0.0};
        d.velocity.values = {{0.0, 0.0}};
      }
      if (const toml::node* n = r.node("omega")) {
        if (const std::optional<double> w = Reader::asNumber(*n)) {
          d.angularVelocity.times = {0.0};
          d.angularVelocity.values = {*w};
        } else {
          for (const std::vector<double>& row : r.rows(*n, "omega", 2, "[[t, omega], ...] (s, rad/s)")) {
            d.angularVelocity.times.push_back(row[0]);
            d.angularVelocity.values.push_back(row[1]);
          }
        }
      } else {
        d.angularVelocity.times = {0.0};
        d.angularVelocity.values = {0.0};
      }
      d.material = materialIndex(r);
      r.finish();
      config_.driven.push_back(d);
    }
  }

  void readDeposits(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "deposit", source_);
    if (list == nullptr) return;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      Reader r(t, "deposit[" + std::to_string(i) + "]", source_,
               {"grains", "seed", "shape", "min_corners", "max_corners", "mean_radius", "radius_spread", "left",
                "right", "bottom", "material", "settle_energy", "max_settle_time"});
      SceneDeposit d;
      if (!r.has("grains")) throw ConfigError(r.here() + ": " + r.path() + " needs 'grains' (how many)");
      d.grains = static_cast<int>(r.integer("grains", 0, 1, 5e6));
      d.seed = r.integer("seed", d.seed, 0, 9.2e18);
      parseGrainShapeRule(r.string("shape", grainShapeRuleName(d.shape.rule), {"ellipse", "random-angles"}),
                          d.shape.rule);
      d.shape.minCorners =
          static_cast<int>(r.integer("min_corners", d.shape.minCorners, 3, kMaxPolygonCorners));
      d.shape.maxCorners =
          static_cast<int>(r.integer("max_corners", d.shape.maxCorners, 3, kMaxPolygonCorners));
      if (d.shape.maxCorners < d.shape.minCorners) throw r.keyError("max_corners", "is below 'min_corners'");
      d.shape.meanRadius = r.number("mean_radius", d.shape.meanRadius, kPositive);
      d.shape.radiusSpread = r.number("radius_spread", d.shape.radiusSpread, {0.0, 0.9});
      d.left = r.requiredNumber("left");
      d.right = r.requiredNumber("right");
      d.bottom = r.requiredNumber("bottom");
      if (d.shape.meanRadius * (1.0 + d.shape.radiusSpread) * 4.0 > d.right - d.left)
        throw r.keyError("right", "- 'left' is narrower than two grains");
      d.material = materialIndex(r);
      d.settleEnergy = r.number("settle_energy", d.settleEnergy, kPositive);
      d.maxSettleTime = r.number("max_settle_time", d.maxSettleTime, kPositive);
      r.finish();
      config_.deposits.push_back(d);
    }
  }

  const std::string& source_;
  fs::path base_;
  SceneConfig config_;
};

toml::table parseTomlText(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw ConfigError(position(e.source(), source) + ": not valid TOML: " + std::string(e.description()));
  }
}

std::string point(Vec2 p) { return "[" + formatTomlDouble(p.x) + ", " + formatTomlDouble(p.y) + "]"; }

std::string points(const std::vector<Vec2>& corners) {
  std::string s = "[";
  for (std::size_t i = 0; i < corners.size(); ++i) s += (i ? ", " : "") + point(corners[i]);
  return s + "]";
}

void writeContactParams(std::ostringstream& out, const ContactParams& p) {
  out << "youngs_modulus = " << formatTomlDouble(p.normal.youngModulus) << "   # Y (N/m)\n";
  out << "damping = " << formatTomlDouble(p.normal.damping) << "   # gamma\n";
  out << "mu = " << formatTomlDouble(p.tangential.friction) << "\n";
  out << "tangential_stiffness_ratio = " << formatTomlDouble(p.tangential.stiffnessRatio) << "   # k_t / Y\n";
  out << "tangential_damping = " << formatTomlDouble(p.tangential.dampingCoefficient) << "   # c_t\n";
}

}  // namespace

bool isSceneText(std::string_view text, const std::string& source) {
  const toml::table root = parseTomlText(text, source);
  return root.contains("scene");
}

SceneConfig parseScene(std::string_view text, const std::string& source, const fs::path& baseDirectory) {
  const toml::table root = parseTomlText(text, source);
  SceneParser parser(source, baseDirectory);
  SceneConfig config = parser.parse(root);
  validateScene(config);
  return config;
}

SceneConfig loadSceneFile(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode))
    throw ConfigError(path + ": is a directory, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open the scene file");
  std::ostringstream text;
  text << in.rdbuf();
  return parseScene(text.str(), path, fs::path(path).parent_path());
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
  if (!std::isfinite(lightest))
    throw ConfigError(
        "the scene has no grain to simulate: give [[grain]], [[grains_csv]], [[grains_from_run]] or "
        "[[deposit]]");
  double stiffest = 0.0;
  for (const ContactParams& p : c.contactTable()) stiffest = std::max(stiffest, p.normal.youngModulus);
  // As for the run configuration: velocity Verlet needs dt < 2 / omega, omega = sqrt(Y / m)
  // for a contact of stiffness ~Y; the bound keeps a factor 2.
  const double bound = std::sqrt(lightest / stiffest);
  if (c.dt > bound)
    throw ConfigError("key 'scene.dt' = " + formatTomlDouble(c.dt) + " s is above the stable bound " +
                      formatTomlDouble(bound) + " s = sqrt(m_min / Y) for the lightest grain (" +
                      lightestWhat + ", m = " + formatTomlDouble(lightest) +
                      " kg) and the stiffest contact (Y = " + formatTomlDouble(stiffest) + " N/m)");
}

std::string writeScene(const SceneConfig& c) {
  std::ostringstream out;
  out << "# polydem scene, fully resolved: `polydem run FILE` runs it again. Every body is written out.\n";
  out << "\n[scene]\n";
  out << "name = " << tomlBasicString(c.name) << "\n";
  out << "duration = " << formatTomlDouble(c.duration) << "   # s\n";
  out << "dt = " << formatTomlDouble(c.dt) << "   # s\n";
  out << "gravity = " << point(c.gravity) << "   # m/s^2\n";
  out << "skin = " << formatTomlDouble(c.skin) << "   # Verlet skin (m)\n";
  out << "max_overlap_fraction = " << formatTomlDouble(c.maxOverlapFraction) << "\n";
  out << "\n[output]   # intervals in steps\n";
  out << "trajectory_interval = " << c.output.trajectoryInterval << "\n";
  out << "contact_interval = " << c.output.contactInterval << "\n";
  out << "energy_interval = " << c.output.energyInterval << "\n";
  out << "driven_interval = " << c.output.drivenInterval << "\n";
  out << "snapshot_interval = " << c.output.snapshotInterval << "\n";
  out << "checkpoint_interval = " << c.output.checkpointInterval << "\n";
  for (const SceneMaterial& m : c.materials) {
    out << "\n[[material]]\n";
    out << "name = " << tomlBasicString(m.name) << "\n";
    out << "density = " << formatTomlDouble(m.density) << "   # kg/m^2\n";
  }
  out << "\n[[contact]]   # the default of every pair of materials\n";
  writeContactParams(out, c.defaultContact);
  for (const SceneContactPair& p : c.contactPairs) {
    out << "\n[[contact]]\n";
    out << "materials = [" << tomlBasicString(c.materials[p.materialA].name) << ", "
        << tomlBasicString(c.materials[p.materialB].name) << "]\n";
    writeContactParams(out, p.params);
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
  for (const SceneDriven& d : c.driven) {
    out << "\n[[driven]]\n";
    out << "source = " << tomlBasicString(d.source) << "\n";
    out << "vertices = " << points(d.shape.vertices) << "\n";
    out << "interpolation = \"" << (d.velocity.linear ? "linear" : "constant") << "\"\n";
    out << "velocity = [";
    for (std::size_t k = 0; k < d.velocity.times.size(); ++k)
      out << (k ? ", " : "") << "[" << formatTomlDouble(d.velocity.times[k]) << ", "
          << formatTomlDouble(d.velocity.values[k].x) << ", " << formatTomlDouble(d.velocity.values[k].y)
          << "]";
    out << "]   # [t (s), vx, vy (m/s)]\n";
    out << "omega = [";
    for (std::size_t k = 0; k < d.angularVelocity.times.size(); ++k)
      out << (k ? ", " : "") << "[" << formatTomlDouble(d.angularVelocity.times[k]) << ", "
          << formatTomlDouble(d.angularVelocity.values[k]) << "]";
    out << "]   # [t (s), omega (rad/s)]\n";
    out << "material = " << tomlBasicString(c.materials[d.material].name) << "\n";
  }
  for (const SceneDeposit& d : c.deposits) {
    out << "\n[[deposit]]\n";
    out << "grains = " << d.grains << "\n";
    out << "seed = " << d.seed << "\n";
    out << "shape = " << tomlBasicString(grainShapeRuleName(d.shape.rule)) << "   # corner placement\n";
    out << "min_corners = " << d.shape.minCorners << "\n";
    out << "max_corners = " << d.shape.maxCorners << "\n";
    out << "mean_radius = " << formatTomlDouble(d.shape.meanRadius) << "   # m\n";
    out << "radius_spread = " << formatTomlDouble(d.shape.radiusSpread) << "\n";
    out << "left = " << formatTomlDouble(d.left) << "   # m\n";
    out << "right = " << formatTomlDouble(d.right) << "   # m\n";
    out << "bottom = " << formatTomlDouble(d.bottom) << "   # m\n";
    out << "material = " << tomlBasicString(c.materials[d.material].name) << "\n";
    out << "settle_energy = " << formatTomlDouble(d.settleEnergy) << "   # J per grain\n";
    out << "max_settle_time = " << formatTomlDouble(d.maxSettleTime) << "   # s\n";
  }
  return out.str();
}

}  // namespace polydem
