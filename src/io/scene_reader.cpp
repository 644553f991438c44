// TOML to SceneConfig (io/scene_toml.hpp): the --set overrides put into the file's TOML
// (io/scene_overrides), then [scene] and [output] and every element read in one order by
// SceneParser, which owns what crosses elements: the materials by name, the names given
// so far (each once per kind), the driven bodies a later element may refer to, a stage
// list's duration, the records' stages and bodies; and validateScene. Each element's keys
// are io/scene_keys', read through io/scene_element_reader.
#include "io/scene_toml.hpp"

#include "geometry/overlap.hpp"
#include "io/key_table.hpp"
#include "io/scene_element_reader.hpp"
#include "io/scene_keys.hpp"
#include "io/scene_overrides.hpp"
#include "io/scene_sources.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <variant>

namespace polydem {
namespace fs = std::filesystem;
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kDefaultSegmentThickness = 0.01;  // m

/// `value` to 12 significant digits: 20 steps of 1e-6 s as 2e-05, not 1.9999999999999998e-05.
double roundedTo12Digits(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.12g", value);
  return std::strtod(text, nullptr);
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
        ElementReader r(t, "material", i, source_);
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

  std::uint32_t materialIndex(ElementReader& r, const std::string& key = "material") {
    const std::string name = r.string(key, "default");
    for (std::size_t i = 0; i < config_.materials.size(); ++i)
      if (config_.materials[i].name == name) return static_cast<std::uint32_t>(i);
    std::vector<std::string> names;
    for (const SceneMaterial& m : config_.materials) names.push_back(m.name);
    throw r.keyError(key, "= \"" + name + "\" is not a [[material]] of this scene" + didYouMean(name, names));
  }

  /// The value of `key`, the element's name, "" when it has none; a name that an element
  /// of the same `kind` was given before is an error naming both.
  std::string elementName(ElementReader& r, const std::string& key, const std::string& kind) {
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
      ElementReader r(t, "contact", i, source_);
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
      ElementReader r(t, "contact", i, source_);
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
      ElementReader r(t, "grain", i, source_);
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
      ElementReader r(t, "grains_csv", i, source_);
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
      ElementReader r(t, "grains_from_run", i, source_);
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
      ElementReader r(t, "wall", i, source_);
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

  static ConvexPolygon shapeOfWall(ElementReader& r) {
    if (r.has("corners") || r.has("radius")) throw r.keyError("corners", "is for grains and driven bodies");
    return shapeOf(r, true);
  }

  void readDriven(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "driven", source_);
    if (list == nullptr) return;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      ElementReader r(t, "driven", i, source_);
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
      ElementReader r(t, "deposit", i, source_);
      DepositSettings d;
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
    std::vector<std::string> kinds;
    forEachStageKind([&](auto kind) { kinds.push_back(decltype(kind)::type::kName); });
    std::string kindList;
    for (const std::string& kind : kinds) kindList += (kindList.empty() ? "" : ", ") + kind;
    std::size_t placed = 0;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      ElementReader r(t, "stage", i, source_);
      if (!r.has("kind")) throw ConfigError(r.here() + ": " + r.path() + " needs 'kind', one of " + kindList);
      ProtocolStage stage = *stageOfKind(r.string("kind", "", kinds));
      config_.names.stages.push_back(elementName(r, "name", "stage"));
      const std::size_t driven = config_.driven.size() + placed;
      const Referents bodies = drivenBodies();
      const KeyTable<ProtocolStage>& keys = stageKeys(stage);
      // Each kind's keys, then what its key table cannot read alone: material names,
      // references to driven bodies, checks across keys, motions.
      std::visit(Overloaded{
                     [&](DepositStage& d) {
                       r.read(keys, stage, {{"on_top_of", &bodies}});
                       const DepositSettings& s = d.settings;
                       if (s.shape.maxCorners < s.shape.minCorners)
                         throw r.keyError("max_corners", "is below 'min_corners'");
                       if (s.shape.meanRadius * (1.0 + s.shape.radiusSpread) * 4.0 > s.right - s.left)
                         throw r.keyError("right", "- 'left' is narrower than two grains");
                       if (d.onTopOfDriven >= static_cast<int>(driven))
                         throw r.keyError("on_top_of",
                                          "names driven body " + std::to_string(d.onTopOfDriven) +
                                              "; before this stage the scene has " + std::to_string(driven));
                       d.settings.material = materialIndex(r);
                     },
                     [&](LevelAndPlaceStage& l) {
                       r.read(keys, stage);
                       if (!(l.right > l.left)) throw r.keyError("right", "must be above 'left'");
                       l.material = materialIndex(r);
                       config_.names.driven.push_back(elementName(r, "body_name", "driven body"));
                       ++placed;
                     },
                     [&](DriveStage& d) {
                       r.read(keys, stage);
                       readMotions(r, d, bodies, driven);
                     },
                     // A kind whose settings are its keys alone (set_friction, hold).
                     [&](auto&) { r.read(keys, stage); },
                 },
                 stage);
      config_.protocol.stages.push_back(std::move(stage));
      r.finish();
    }
    // The clock of a staged scene runs through its hold and drive stages.
    double clocked = 0.0;
    for (const ProtocolStage& stage : config_.protocol.stages) clocked += clockedDuration(stage);
    if (!(std::abs(clocked - config_.duration) <= 1e-9 * clocked))
      throw ConfigError(source_ + ": scene.duration = " + formatTomlDouble(config_.duration) +
                        " s, but the hold and drive stages of [[stage]] last " + formatTomlDouble(clocked) +
                        " s: with a [[stage]] list, scene.duration is their sum");
  }

  /// A drive stage's [[stage.motion]] tables; `driven`: the driven bodies at this stage.
  void readMotions(ElementReader& r, DriveStage& d, const Referents& bodies, std::size_t driven) {
    const toml::node* n = r.node("motion");
    if (n == nullptr) return;
    const toml::array* motions = n->as_array();
    if (motions == nullptr || !motions->is_array_of_tables())
      throw r.error(*n, "key " + r.keyName("motion") +
                            " must be an array of tables: write [[stage.motion]] after the [[stage]]");
    for (std::size_t m = 0; m < motions->size(); ++m) {
      ElementReader mr(*motions->get(m)->as_table(), r.path() + ".motion", m, source_,
                       {"body", "velocity", "omega", "interpolation"});
      DrivenMotion motion;
      const std::optional<std::int64_t> body = mr.reference("body", bodies, Range{0, 1e6});
      if (!body)
        throw ConfigError(mr.here() + ": " + mr.path() + " needs 'body' (a driven body's name or index)");
      motion.driven = static_cast<std::uint32_t>(*body);
      if (motion.driven >= driven)
        throw mr.keyError("body", "names driven body " + std::to_string(motion.driven) + "; the scene has " +
                                      std::to_string(driven) + " at this stage");
      readMotion(mr, motion.velocity, motion.angularVelocity);
      mr.finish();
      d.motions.push_back(std::move(motion));
    }
  }

  void readRecords(const toml::table& root) {
    const toml::array* list = arrayOfTables(root, "record", source_);
    if (list == nullptr) return;
    const std::vector<ProtocolStage>& stages = config_.protocol.stages;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *list->get(i)->as_table();
      ElementReader r(t, "record", i, source_);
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

}  // namespace

bool isSceneText(std::string_view text, const std::string& source) {
  const toml::table root = parseTomlText(text, source);
  return root.contains("scene");
}

SceneConfig parseScene(std::string_view text, const std::string& source, const fs::path& baseDirectory,
                       const std::vector<std::string>& overrides) {
  toml::table root = parseTomlText(text, source);
  for (const std::string& assignment : overrides) applySceneOverride(root, assignment);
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
  // A [[deposit]] numbers its grains from 0, a deposit stage from its first_index.
  const auto lightestOf = [&](const DepositSettings& d, const std::string& what) {
    for (int k = 0; k < d.grains; ++k) {
      const double area = massProperties(randomGrain(d.shape, static_cast<std::uint64_t>(d.seed),
                                                     static_cast<std::uint64_t>(d.firstIndex + k)))
                              .area;
      const double mass = c.materials[d.material].density * area;
      if (mass < lightest) lightest = mass, lightestWhat = what;
    }
  };
  for (std::size_t i = 0; i < c.deposits.size(); ++i)
    lightestOf(c.deposits[i], "deposit[" + std::to_string(i) + "]");
  for (std::size_t i = 0; i < c.protocol.stages.size(); ++i)
    if (const auto* d = std::get_if<DepositStage>(&c.protocol.stages[i]))
      lightestOf(d->settings, "stage[" + std::to_string(i) + "]");
  if (!std::isfinite(lightest))
    throw ConfigError(
        "the scene has no grain to simulate: give [[grain]], [[grains_csv]], [[grains_from_run]], "
        "[[deposit]] or a [[stage]] of kind \"deposit\"");
  checkStableTimeStep("scene.dt", c.dt, lightest, lightestWhat, c.stiffestYoungModulus());
}

}  // namespace polydem
