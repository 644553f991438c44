// Text of TOML values and of the messages about them, shared by every file polydem
// reads and writes (io/key_table, io/config_toml, io/scene_toml): ranges in words, doubles
// in their shortest exact form, quoted strings, and the nearest known key of a typo.
// Free of toml++, so that apps/ and tests can use it.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace polydem {

/// Allowed values of a number: [min, max], or (min, max] with minExclusive.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool minExclusive = false;
  bool contains(double v) const {
    const bool low = minExclusive ? !(v > min) : !(v >= min);
    return std::isfinite(v) && !low && v <= max;
  }
};
inline constexpr Range kPositive{0.0, std::numeric_limits<double>::infinity(), true};
inline constexpr Range kNonNegative{0.0};

/// The range in words: "> 0.0", ">= 3.0 and <= 64.0", or "finite" when unbounded.
std::string describe(const Range& range);
/// "'text'".
std::string singleQuoted(const std::string& text);
/// The shortest text that reads back as the same double, as a TOML float.
std::string formatTomlDouble(double value);
/// `text` as a TOML basic string, quotes and control characters escaped.
std::string tomlBasicString(const std::string& text);
/// "; did you mean 'NAME'?" for the name of `known` nearest to `unknown` by edit
/// distance (the right key in the wrong table, "mu" for "contact.mu", counts as a near
/// miss), or "" when none is near enough to be a likely typo.
std::string didYouMean(const std::string& unknown, const std::vector<std::string>& known);

/// "key 'NAME' = VALUE is out of range: it must be RANGE".
std::string outOfRangeMessage(const std::string& name, double value, const Range& range);

}  // namespace polydem
