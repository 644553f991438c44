// The declarative key table behind every TOML file polydem reads: the pullout's
// configuration (io/config_toml) and the scene file (io/scene_toml).
//
// A Key<Config> says once where a setting lives in a plain struct, its unit, its help
// text and its allowed range; reading a TOML node into it, range checks, --set
// overrides, writing it back and the messages of all of these follow from that one
// line, so that both file kinds give the same messages:
//   FILE:LINE:COL: unknown key 'NAME'; did you mean 'KNOWN'?
//   FILE:LINE:COL: key 'NAME' must be a number
//   key 'NAME' = VALUE is out of range: it must be > 0.0
//   --set NAME: key 'NAME' must be a number
// A KeyTable reads a whole TOML table (the pullout's file, a scene's [scene] or
// [output]); an array of tables ([[contact]], [[deposit]], ...) is read element by
// element with the same keys, named "contact[0].mu" in messages (Key::read and
// Key::check take the name to show). Retired keys are kept in the table with the
// message that says what replaced them, so an old file is refused with that message
// rather than with a guess.
//
// Private to src/io: it includes toml++, which polydem's other layers never see.
// Rejected: a key description as a class hierarchy (a value type with std::functions
// made from member pointers or accessors is one line per key, and the compiler checks
// the field's type), and schema validation in TOML itself (no such standard).
#pragma once

#include "io/config_error.hpp"
#include "io/toml_text.hpp"

#include "geometry/convex_polygon.hpp"
#include "geometry/overlap.hpp"
#include "scenario/vtk_format.hpp"

#include "scenario/pullout_config.hpp"

#include <polydem/vec2.hpp>

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace polydem {

/// "FILE:LINE:COL" of a node; for a value given with --set just "--set NAME".
/// `source` names the text when the node does not know its own.
std::string position(const toml::source_region& region, const std::string& source);
inline std::string position(const toml::node& node, const std::string& source) {
  return position(node.source(), source);
}

/// The TOML text parsed; invalid TOML is a ConfigError at its line and column.
toml::table parseTomlText(std::string_view text, const std::string& source);

/// The whole of a configuration file; a missing, unreadable or non-regular file (a
/// directory, a device) is a ConfigError naming it. `kind` names the file in messages
/// ("configuration file", "scene file").
std::string readConfigFile(const std::string& path, const std::string& kind);

/// One "--set NAME=VALUE": the name and the value as a TOML node (VALUE in TOML syntax;
/// a bare word is a string), whose source is "--set NAME".
struct Override {
  std::string name;
  toml::table holder;  ///< holds the value under the key "value"
  const toml::node& value() const { return *holder.get("value"); }
};
Override parseOverride(std::string_view assignment);

/// The stable-step check of both validations: a ConfigError "key 'KEY' = DT s is above
/// the stable bound ..." when `dt` exceeds stableTimeStep(lightestMass, youngModulus).
/// `lightestGrain` says which grain that is ("" when it needs no name).
void checkStableTimeStep(const std::string& key, double dt, double lightestMass,
                         const std::string& lightestGrain, double youngModulus);

/// A value of a TOML node as a T, or a ConfigError "AT: key 'NAME' must be ...".
/// T: bool, double, int, long, std::int64_t, std::string, std::vector<double>, Vec2.
template <class T>
T readTomlValue(const toml::node& node, const std::string& name, const std::string& at) {
  auto fail = [&](const std::string& what) {
    return ConfigError(at + ": key " + singleQuoted(name) + " must be " + what);
  };
  auto number = [](const toml::node& n) -> std::optional<double> {
    if (auto v = n.as_floating_point()) return v->get();
    if (auto i = n.as_integer()) return static_cast<double>(i->get());
    return std::nullopt;
  };
  if constexpr (std::is_same_v<T, bool>) {
    auto b = node.as_boolean();
    if (!b) throw fail("true or false");
    return b->get();
  } else if constexpr (std::is_same_v<T, double>) {
    const std::optional<double> v = number(node);
    if (!v) throw fail("a number");
    return *v;
  } else if constexpr (std::is_integral_v<T>) {
    auto i = node.as_integer();
    if (!i) throw fail("an integer");
    if (i->get() < std::numeric_limits<T>::min() || i->get() > std::numeric_limits<T>::max())
      throw ConfigError(at + ": key " + singleQuoted(name) + " is out of the integer range");
    return static_cast<T>(i->get());
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    const toml::array* array = node.as_array();
    if (!array) throw fail("a list of numbers, e.g. [0.1, 0.2]");
    std::vector<double> values;
    for (const toml::node& element : *array) {
      const std::optional<double> v = number(element);
      if (!v) throw fail("a list of numbers");
      values.push_back(*v);
    }
    return values;
  } else if constexpr (std::is_same_v<T, Vec2>) {
    const toml::array* array = node.as_array();
    if (!array || array->size() != 2) throw fail("a list of 2 numbers, e.g. [0.0, -9.81]");
    double xy[2] = {0.0, 0.0};
    for (std::size_t k = 0; k < 2; ++k) {
      const std::optional<double> v = number(*array->get(k));
      if (!v || !std::isfinite(*v))
        throw ConfigError(position(*array->get(k), at) + ": key " + singleQuoted(name) +
                          " must be a list of 2 finite numbers, e.g. [0.0, -9.81]");
      xy[k] = *v;
    }
    return Vec2{xy[0], xy[1]};
  } else {
    static_assert(std::is_same_v<T, std::string>, "a key of an unsupported type");
    auto s = node.as_string();
    if (!s) throw fail("a string");
    return s->get();
  }
}

/// A value as TOML text (doubles in their shortest exact form).
template <class T>
std::string writeTomlValue(const T& value) {
  if constexpr (std::is_same_v<T, bool>)
    return value ? "true" : "false";
  else if constexpr (std::is_same_v<T, double>)
    return formatTomlDouble(value);
  else if constexpr (std::is_same_v<T, std::string>)
    return tomlBasicString(value);
  else if constexpr (std::is_same_v<T, Vec2>)
    return "[" + formatTomlDouble(value.x) + ", " + formatTomlDouble(value.y) + "]";
  else if constexpr (std::is_same_v<T, std::vector<double>>) {
    std::string list = "[";
    for (std::size_t i = 0; i < value.size(); ++i) list += (i ? ", " : "") + formatTomlDouble(value[i]);
    return list + "]";
  } else
    return std::to_string(value);
}

/// One setting of a Config: its name ("table.key", or "key" in an element of an array
/// of tables), unit, help and how to read, check and write it.
template <class Config>
struct Key {
  std::string name;
  std::string unit;
  std::string help;
  bool required = false;  ///< a file must give it (a scene's duration and dt)
  std::string rangeText;  ///< the allowed values in words, for the key reference; empty: any
  /// Reads `node` into the config; `shown` is the name for messages, `at` the position.
  std::function<void(Config&, const toml::node& node, const std::string& shown, const std::string& at)> read;
  std::function<std::string(const Config&)> write;
  /// Range check of the value: a ConfigError "key 'SHOWN' = ... is out of range".
  std::function<void(const Config&, const std::string& shown)> check;
  /// `polydem resume --set` may change it: it does not shape the state a checkpoint holds.
  bool resumable = false;
  /// Newer than some run directories: a run.toml written before it lacks it and takes its
  /// default (every other key of a run.toml must be there: one missing means damage).
  bool addedLater = false;
  /// Whether its value, in this configuration, shapes the deposited bed (and so is part
  /// of the bed cache's key); empty: never.
  std::function<bool(const Config&)> shapesBed;
};

/// `key`, marked as one that a file must give.
template <class Config>
Key<Config> required(Key<Config> key) {
  key.required = true;
  return key;
}

/// `key`, marked as one that run directories written before it lack (Key::addedLater).
template <class Config>
Key<Config> addedLater(Key<Config> key) {
  key.addedLater = true;
  return key;
}

/// `key`, marked as one `polydem resume --set` may change (how the run is integrated,
/// checked, written and analysed: not the state a checkpoint holds).
template <class Config>
Key<Config> resumable(Key<Config> key) {
  key.resumable = true;
  return key;
}

/// A key of the field `access(config)` (a callable returning a reference to it, for a
/// const and a non-const Config alike); a number is checked against `range`.
template <class Config, class Access>
Key<Config> makeKeyOf(std::string name, Access access, std::string unit, std::string help, Range range = {}) {
  using T = std::remove_cvref_t<decltype(access(std::declval<Config&>()))>;
  Key<Config> key;
  key.name = std::move(name);
  key.unit = std::move(unit);
  key.help = std::move(help);
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) key.rangeText = describe(range);
  if constexpr (std::is_same_v<T, std::vector<double>>) key.rangeText = "each " + describe(range);
  key.read = [access](Config& c, const toml::node& node, const std::string& shown, const std::string& at) {
    access(c) = readTomlValue<T>(node, shown, at);
  };
  key.write = [access](const Config& c) { return writeTomlValue<T>(access(c)); };
  key.check = [access, range](const Config& c, const std::string& shown) {
    (void)range;  // only numbers have a range; clang warns of the capture for the others
    const T& value = access(c);
    if constexpr (std::is_same_v<T, std::vector<double>>) {
      for (double v : value)
        if (!range.contains(v)) throw ConfigError(outOfRangeMessage(shown, v, range));
    } else if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      const auto v = static_cast<double>(value);
      if (!range.contains(v)) throw ConfigError(outOfRangeMessage(shown, v, range));
    }
  };
  return key;
}

/// A key of a member: makeKey("density", &Material::density, ...).
template <class Config, class T>
Key<Config> makeKey(std::string name, T Config::*field, std::string unit, std::string help,
                    Range range = {}) {
  return makeKeyOf<Config>(
      std::move(name), [field](auto& c) -> auto& { return c.*field; }, std::move(unit), std::move(help),
      range);
}

/// A key of a member of a member: makeKey("contact.mu", &PulloutConfig::contact, &ContactConfig::mu, ...).
template <class Config, class Section, class T>
Key<Config> makeKey(std::string name, Section Config::*section, T Section::*field, std::string unit,
                    std::string help, Range range = {}) {
  return makeKeyOf<Config>(
      std::move(name), [ section, field ](auto& c) -> auto& { return c.*section.*field; }, std::move(unit),
      std::move(help), range);
}

/// A key whose value is one of a few words, each standing for a value of the field
/// (an enumeration, or a string): "key 'NAME' = \"x\" must be one of \"a\", \"b\"".
template <class Config, class Access, class T>
Key<Config> makeChoiceKey(std::string name, Access access, std::vector<std::pair<std::string, T>> choices,
                          std::string help) {
  Key<Config> key;
  key.name = std::move(name);
  key.help = std::move(help);
  key.read = [access, choices](Config& c, const toml::node& node, const std::string& shown,
                               const std::string& at) {
    const std::string word = readTomlValue<std::string>(node, shown, at);
    std::string list;
    for (const auto& [w, value] : choices) {
      if (w == word) {
        access(c) = value;
        return;
      }
      list += (list.empty() ? "" : ", ") + tomlBasicString(w);
    }
    throw ConfigError(at + ": key " + singleQuoted(shown) + " = " + tomlBasicString(word) +
                      " must be one of " + list);
  };
  key.write = [access, choices](const Config& c) {
    for (const auto& [w, value] : choices)
      if (value == access(c)) return tomlBasicString(w);
    return tomlBasicString("?");
  };
  key.check = [](const Config&, const std::string&) {};
  return key;
}

/// The keys of one Config, with the retired names that are refused with a message.
template <class Config>
class KeyTable {
 public:
  KeyTable() = default;
  explicit KeyTable(std::vector<Key<Config>> keys) : keys_(std::move(keys)) {}

  const std::vector<Key<Config>>& keys() const { return keys_; }
  void add(Key<Config> key) { keys_.push_back(std::move(key)); }
  /// Every key of `inner` as keys of this table, under `prefix` ("contact." + "mu"),
  /// reached through `access(config)`.
  /// Only those named in `only`, in that order, when it is not empty.
  template <class Inner, class Access>
  void addAll(const std::string& prefix, const KeyTable<Inner>& inner, Access access,
              const std::vector<std::string>& only = {}) {
    std::vector<const Key<Inner>*> chosen;
    for (const Key<Inner>& k : inner.keys()) chosen.push_back(&k);
    if (!only.empty()) {
      chosen.clear();
      for (const std::string& name : only) chosen.push_back(inner.find(name));
    }
    for (const Key<Inner>* each : chosen) {
      const Key<Inner>& k = *each;
      Key<Config> key;
      key.name = prefix + k.name;
      key.unit = k.unit;
      key.help = k.help;
      key.required = k.required;
      key.rangeText = k.rangeText;
      key.read = [access, read = k.read](Config& c, const toml::node& n, const std::string& shown,
                                         const std::string& at) { read(access(c), n, shown, at); };
      key.write = [access, write = k.write](const Config& c) { return write(access(c)); };
      key.check = [access, check = k.check](const Config& c, const std::string& shown) {
        check(access(c), shown);
      };
      key.resumable = k.resumable;
      key.addedLater = k.addedLater;
      if (k.shapesBed)
        key.shapesBed = [access, shapes = k.shapesBed](const Config& c) { return shapes(access(c)); };
      keys_.push_back(std::move(key));
    }
  }
  /// An old name that is refused: "key 'OLD' MESSAGE" (say what to write instead).
  void retire(std::string oldName, std::string message) {
    retired_.emplace_back(std::move(oldName), std::move(message));
  }

  const Key<Config>* find(const std::string& name) const {
    for (const Key<Config>& k : keys_)
      if (k.name == name) return &k;
    return nullptr;
  }
  /// The names, each after `prefix` (for the elements of an array of tables).
  std::vector<std::string> names(const std::string& prefix = "") const {
    std::vector<std::string> all;
    for (const Key<Config>& k : keys_) all.push_back(prefix + k.name);
    return all;
  }

  /// The ConfigError for a name that is not a key here: a retired one with its message,
  /// otherwise "unknown key" with the nearest known one. `shownPrefix` goes before the
  /// names in the message ("contact[0]."), `extra` lists other names that are valid there.
  ConfigError unknown(const std::string& at, const std::string& name, const std::string& shownPrefix = "",
                      const std::vector<std::string>& extra = {}) const {
    for (const auto& [old, message] : retired_)
      if (old == name) return ConfigError(at + ": key " + singleQuoted(shownPrefix + name) + " " + message);
    std::vector<std::string> known = names(shownPrefix);
    for (const std::string& e : extra) known.push_back(shownPrefix + e);
    return ConfigError(at + ": unknown key " + singleQuoted(shownPrefix + name) +
                       didYouMean(shownPrefix + name, known));
  }

  /// Reads one key: the value at `node`, checked against its range at once when
  /// `checkNow` (a ConfigError at the node's position).
  void readKey(Config& c, const Key<Config>& key, const toml::node& node, const std::string& shown,
               const std::string& source, bool checkNow) const {
    const std::string at = position(node, source);
    key.read(c, node, shown, at);
    if (!checkNow) return;
    try {
      key.check(c, shown);
    } catch (const ConfigError& e) {
      throw ConfigError(at + ": " + e.what());
    }
  }

  /// Every key of `table` (nested tables as "a.b"; `prefix` is the table's own name,
  /// "" for a whole file), unknown and retired keys refused, required ones asked for.
  void read(Config& c, const toml::table& table, const std::string& prefix, const std::string& source,
            bool checkNow) const {
    for (const auto& [rawKey, node] : table) {
      const std::string name = (prefix.empty() ? "" : prefix + ".") + std::string(rawKey.str());
      if (const toml::table* sub = node.as_table()) {
        read(c, *sub, name, source, checkNow);
        continue;
      }
      const Key<Config>* key = find(name);
      if (key == nullptr) throw unknown(position(node, source), name);
      readKey(c, *key, node, name, source, checkNow);
    }
    for (const Key<Config>& k : keys_)
      if (k.required && k.name.rfind(prefix + ".", 0) == 0 && !table.get(k.name.substr(prefix.size() + 1)))
        throw ConfigError(position(table, source) + ": " + prefix + " needs the key " + singleQuoted(k.name));
  }

  /// Applies one --set: the name must be a key (a retired or unknown one is refused as
  /// in a file, "--set: unknown key 'NAME'; did you mean ...").
  void applyOverride(Config& c, const Override& o, bool checkNow) const {
    const Key<Config>* key = find(o.name);
    if (key == nullptr) throw unknown("--set", o.name);
    readKey(c, *key, o.value(), o.name, "--set " + o.name, checkNow);
  }

  /// Range checks of every key; `shownPrefix` goes before the names in messages.
  void check(const Config& c, const std::string& shownPrefix = "") const {
    for (const Key<Config>& k : keys_) k.check(c, shownPrefix + k.name);
  }

  /// "leaf = value" lines, a comment with the help and unit at column 44, of every key
  /// whose name starts with `prefix` (the leaf is the name after it).
  std::string write(const Config& c, const std::string& prefix = "") const { return write(c, prefix, {}); }
  /// As write(), but each key named in `given` (leaf, TOML text) with that text as its
  /// value: a scene's reference by name where the field holds a position.
  std::string write(const Config& c, const std::string& prefix,
                    const std::vector<std::pair<std::string, std::string>>& given) const {
    std::string out;
    for (const Key<Config>& k : keys_) {
      if (k.name.rfind(prefix, 0) != 0) continue;
      const std::string leaf = k.name.substr(prefix.size());
      std::string value = k.write(c);
      for (const auto& [name, text] : given)
        if (name == leaf) value = text;
      out += commented(leaf + " = " + value, k) + "\n";
    }
    return out;
  }
  /// A written line with the key's help and unit as a comment.
  static std::string commented(std::string line, const Key<Config>& k) {
    if (k.help.empty() && k.unit.empty()) return line;
    line.resize(std::max<std::size_t>(line.size() + 1, 44), ' ');  // at least one space before '#'
    line.append("# ").append(k.help);
    if (!k.unit.empty()) line.append(k.help.empty() ? "(" : " (").append(k.unit).append(")");
    return line;
  }

 private:
  std::vector<Key<Config>> keys_;
  std::vector<std::pair<std::string, std::string>> retired_;
};

/// A table of `keys`, each marked resumable (a table every key of which `polydem resume
/// --set` may change).
template <class Config>
KeyTable<Config> resumableAll(std::vector<Key<Config>> keys) {
  for (Key<Config>& key : keys) key.resumable = true;
  return KeyTable<Config>(std::move(keys));
}

/// output.vtk_format, the encoding of the snapshots' .vtp files, in the pullout's file
/// and in a scene's alike: the field `access(config)`.
template <class Config, class Access>
Key<Config> vtkFormatKey(Access access) {
  Key<Config> key = makeChoiceKey<Config>(
      "output.vtk_format", access,
      std::vector<std::pair<std::string, VtkFormat>>{{"binary", VtkFormat::Binary},
                                                     {"ascii", VtkFormat::Ascii}},
      "snapshot .vtp files: \"binary\" (VTK XML appended data, zlib-compressed: exact doubles, about half "
      "the size) or \"ascii\" (text, 9 significant digits)");
  key.rangeText = "\"binary\", \"ascii\"";
  return key;
}

/// The shape keys of random grains (min_corners, max_corners, mean_radius,
/// radius_spread, shape): the pullout's [grains] and a scene's [[deposit]] alike.
const KeyTable<GrainShapeSettings>& grainShapeKeys();

/// The contact law's parameters (youngs_modulus, damping, mu, tangential_stiffness_ratio,
/// tangential_damping): the pullout's [contact] and a scene's [[contact]] alike.
const KeyTable<ContactParams>& contactLawKeys();

/// The measurement settings of a pullout's records (field_steps_dh,
/// smoothing_window_fraction, box_side): the pullout's [analysis] and a scene's alike.
const KeyTable<AnalysisConfig>& analysisKeys();

}  // namespace polydem
