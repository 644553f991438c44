// TOML <-> RunConfig: parsing with clear errors, overrides, and the resolved run.toml.
//
// Every key is declared once in a table (config_toml.cpp) with its unit, help text and
// allowed range; parsing, --set overrides, range checks and writing all walk that
// table, so a new setting is one line. Errors are ConfigError with a message that
// names the file, the line and the key, and for an unknown key the nearest known one.
#pragma once

#include "scenario/pullout_config.hpp"

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace polydem {

/// A user error in a configuration: bad syntax, unknown key, wrong type, bad value.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Values from the TOML `text` applied on top of `base`. `source` names the text in
/// messages (the file name). Keys that are absent keep base's values.
RunConfig parseConfig(std::string_view text, const std::string& source, const RunConfig& base);

/// Reads and parses a file; a missing or unreadable file is a ConfigError.
RunConfig loadConfigFile(const std::string& path, const RunConfig& base);

/// A run.toml as polydem writes it (writeConfig): parsed, with every key required,
/// then validated. A missing key means the file was cut short or damaged, since
/// polydem writes them all; every error is a ConfigError that names `path`.
RunConfig loadResolvedConfigFile(const std::string& path);
/// loadResolvedConfigFile of a text; `source` names it in messages.
RunConfig parseResolvedConfig(std::string_view text, const std::string& source);

/// The preset named in a file's [run] preset key, or "" when it names none.
std::string presetNamedIn(std::string_view text, const std::string& source);

/// Applies one "key=value" override (value in TOML syntax; a bare word is a string).
void applyOverride(RunConfig& config, std::string_view assignment);

/// Range checks of every key, then the checks that involve several keys.
void validateConfig(const RunConfig& config);

/// The fully resolved configuration as TOML, every key written, units as comments.
/// parseConfig(writeConfig(c)) == c, exactly (doubles are written with 17 digits).
std::string writeConfig(const RunConfig& config);

/// Every key ("table.key") with its value as run.toml writes it (TOML text), in the
/// order of writeConfig.
std::vector<std::pair<std::string, std::string>> configValues(const RunConfig& config);

/// Every key as "table.key", in the order of writeConfig.
std::vector<std::string> configKeys();

// Helpers shared with the other TOML files polydem reads and writes (io/scene_toml).

/// `value` as a TOML float that reads back as the same double, in its shortest such form.
std::string formatTomlDouble(double value);
/// `text` as a TOML basic string, quotes and control characters escaped.
std::string tomlBasicString(const std::string& text);
/// "; did you mean 'NAME'?" for the name of `known` nearest to `unknown` by edit
/// distance, or "" when none is near enough to be a likely typo.
std::string didYouMean(const std::string& unknown, const std::vector<std::string>& known);

}  // namespace polydem
