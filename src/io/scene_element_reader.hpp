// Reading one element of a scene file's arrays of tables ("contact[0]", "stage[3]",
// "stage[3].motion[0]"): ElementReader takes its keys through their KeyTable or one by
// one (numbers, strings, lists of points, tables over time, references to another
// element by name or position), with the messages of the key tables (file, line, key;
// for an unknown key the nearest known one), and the shapes and motions that several
// kinds of element share. What each kind of element makes of its keys is
// io/scene_reader.cpp's.
//
// Private to src/io.
#pragma once

#include "io/key_table.hpp"
#include "scenario/piecewise_table.hpp"

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace polydem {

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
class ElementReader {
 public:
  /// Element `index` of the array of tables `kind`, with the keys of that kind (io/scene_keys).
  ElementReader(const toml::table& table, std::string kind, std::size_t index, const std::string& source);
  /// An element of an array of tables inside an element ("stage[3].motion[0]"), with its keys.
  ElementReader(const toml::table& table, const std::string& parent, std::size_t index,
                const std::string& source, std::vector<std::string> known);

  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }
  std::string here() const { return position(table_.source(), source_); }
  std::string keyName(const std::string& key) const { return singleQuoted(path_ + "." + key); }
  ConfigError error(const toml::node& node, const std::string& what) const {
    return ConfigError(position(node, source_) + ": " + what);
  }
  ConfigError keyError(const std::string& key, const std::string& what) const;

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
  std::optional<std::int64_t> reference(const std::string& key, const Referents& to, Range range);

  /// The position of the element of `to` that the string at `n` names; an error naming the
  /// names there are when none has it.
  std::int64_t positionOfName(const std::string& key, const toml::node& n, const Referents& to) const;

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
  double requiredNumber(const std::string& key, Range range = {});
  std::string string(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed = {});
  Vec2 vec2(const std::string& key, Vec2 fallback) { return value<Vec2>(key, fallback); }

  /// A list of `count` numbers.
  std::vector<double> numbers(const toml::node& n, const std::string& key, std::size_t count,
                              const std::string& example) const;
  /// A list of [x, y] points.
  std::vector<Vec2> points(const std::string& key, std::size_t minCount, std::size_t maxCount);
  /// A list of rows [t, v1, ...] of `width` numbers, t strictly increasing.
  std::vector<std::vector<double>> rows(const toml::node& n, const std::string& key, std::size_t width,
                                        const std::string& example) const;

  void finish() const;

 private:
  const toml::table& table_;
  std::string path_;
  const std::string& source_;
  std::vector<std::string> known_;
  std::set<std::string> asked_;
};

/// vertices = [[x, y], ...] or corners/radius/phase (a regular polygon about the origin),
/// or with `allowRectangle` rectangle = [[x0, y0], [x1, y1]].
ConvexPolygon shapeOf(ElementReader& r, bool allowRectangle);

/// A driven body's motion: interpolation, velocity ([vx, vy] or [[t, vx, vy], ...]) and
/// omega (a number or [[t, omega], ...]); at rest where not given.
void readMotion(ElementReader& r, PiecewiseTable<Vec2>& velocity, PiecewiseTable<double>& angularVelocity);

/// The array of tables `name`, or empty; a single [name] table is refused.
const toml::array* arrayOfTables(const toml::table& root, const std::string& name, const std::string& source);

}  // namespace polydem
