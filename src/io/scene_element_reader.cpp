// ElementReader's keys read by hand and their messages, and the shapes and motions of
// the elements of a scene file (io/scene_element_reader.hpp).
#include "io/scene_element_reader.hpp"

#include "io/scene_keys.hpp"

#include <algorithm>
#include <cmath>

namespace polydem {
namespace {

double signedArea(const std::vector<Vec2>& corners) {
  double twice = 0.0;
  for (std::size_t i = 0; i < corners.size(); ++i)
    twice += cross(corners[i], corners[(i + 1) % corners.size()]);
  return 0.5 * twice;
}

/// A convex polygon from corners as given (either way round), or a ConfigError at `node`.
ConvexPolygon convexFrom(std::vector<Vec2> corners, const ElementReader& r, const toml::node& node,
                         const std::string& what) {
  if (signedArea(corners) < 0.0) std::reverse(corners.begin(), corners.end());
  ConvexPolygon polygon{std::move(corners)};
  if (!isStrictlyConvexCounterClockwise(polygon))
    throw r.error(node, what +
                            " is not a strictly convex polygon (corners in order round the outline, no three "
                            "in a line)");
  return polygon;
}

}  // namespace

ElementReader::ElementReader(const toml::table& table, std::string kind, std::size_t index,
                             const std::string& source)
    : table_(table),
      path_(kind + "[" + std::to_string(index) + "]"),
      source_(source),
      known_(elementKeys(kind)) {}

ElementReader::ElementReader(const toml::table& table, const std::string& parent, std::size_t index,
                             const std::string& source, std::vector<std::string> known)
    : table_(table),
      path_(parent + "[" + std::to_string(index) + "]"),
      source_(source),
      known_(std::move(known)) {}

ConfigError ElementReader::keyError(const std::string& key, const std::string& what) const {
  const toml::node* n = table_.get(key);
  return ConfigError((n ? position(*n, source_) : here()) + ": key " + keyName(key) + " " + what);
}

std::optional<std::int64_t> ElementReader::reference(const std::string& key, const Referents& to,
                                                     Range range) {
  const toml::node* n = node(key);
  if (n == nullptr) return std::nullopt;
  if (n->is_string()) return positionOfName(key, *n, to);
  return value<std::int64_t>(key, 0, range);
}

std::int64_t ElementReader::positionOfName(const std::string& key, const toml::node& n,
                                           const Referents& to) const {
  const std::string name = n.as_string()->get();
  std::vector<std::string> named;
  for (std::size_t i = 0; i < to.names.size(); ++i) {
    if (to.names[i] == name && !name.empty()) return static_cast<std::int64_t>(i);
    if (!to.names[i].empty()) named.push_back(to.names[i]);
  }
  std::string choices;
  for (const std::string& each : named) choices += (choices.empty() ? "" : ", ") + tomlBasicString(each);
  throw error(n, "key " + keyName(key) + " = " + tomlBasicString(name) + " is not the name of a " + to.kind +
                     (named.empty() ? ": no " + to.kind + " has a name here (refer to it by its index)"
                                    : "; the names here are " + choices + didYouMean(name, named)));
}

double ElementReader::requiredNumber(const std::string& key, Range range) {
  if (table_.get(key) == nullptr) throw ConfigError(here() + ": " + path_ + " needs the key " + keyName(key));
  return number(key, 0.0, range);
}

std::string ElementReader::string(const std::string& key, const std::string& fallback,
                                  const std::vector<std::string>& allowed) {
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

std::vector<double> ElementReader::numbers(const toml::node& n, const std::string& key, std::size_t count,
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

std::vector<Vec2> ElementReader::points(const std::string& key, std::size_t minCount, std::size_t maxCount) {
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

std::vector<std::vector<double>> ElementReader::rows(const toml::node& n, const std::string& key,
                                                     std::size_t width, const std::string& example) const {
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

void ElementReader::finish() const {
  for (const auto& [rawKey, n] : table_) {
    const std::string key(rawKey.str());
    if (asked_.count(key) != 0) continue;
    std::vector<std::string> names;
    for (const std::string& k : known_) names.push_back(path_ + "." + k);
    throw error(n, "unknown key " + singleQuoted(path_ + "." + key) + didYouMean(path_ + "." + key, names));
  }
}

ConvexPolygon shapeOf(ElementReader& r, bool allowRectangle) {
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

void readMotion(ElementReader& r, PiecewiseTable<Vec2>& velocity, PiecewiseTable<double>& angularVelocity) {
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
    if (const std::optional<double> w = ElementReader::asNumber(*n)) {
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

}  // namespace polydem
