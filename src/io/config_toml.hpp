// TOML <-> PulloutConfig: parsing with clear errors, overrides, and the resolved run.toml.
//
// Every key is declared once in a table (config_toml.cpp, an io/key_table KeyTable,
// the same machinery as the scene file's) with its unit, help text and allowed range;
// parsing, --set overrides, range checks and writing all walk that table, so a new
// setting is one line. The text helpers (formatTomlDouble, didYouMean) are io/toml_text's. Errors are
// ConfigError with a message that names the file, the line and the key, and for an unknown key the nearest
// known one.
#pragma once

#include "io/config_error.hpp"
#include "io/toml_text.hpp"
#include "scenario/pullout_config.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace polydem {

/// Values from the TOML `text` applied on top of `base`. `source` names the text in
/// messages (the file name). Keys that are absent keep base's values.
PulloutConfig parseConfig(std::string_view text, const std::string& source, const PulloutConfig& base);

/// Reads and parses a file; a missing or unreadable file is a ConfigError.
PulloutConfig loadConfigFile(const std::string& path, const PulloutConfig& base);

/// A run.toml as polydem writes it (writeConfig): parsed, with every key required,
/// then validated. A missing key means the file was cut short or damaged, since
/// polydem writes them all; every error is a ConfigError that names `path`.
PulloutConfig loadResolvedConfigFile(const std::string& path);
/// loadResolvedConfigFile of a text; `source` names it in messages.
PulloutConfig parseResolvedConfig(std::string_view text, const std::string& source);

/// The preset named in a file's [run] preset key, or "" when it names none.
std::string presetNamedIn(std::string_view text, const std::string& source);

/// Applies one "key=value" override (value in TOML syntax; a bare word is a string).
void applyOverride(PulloutConfig& config, std::string_view assignment);

/// Range checks of every key, then the checks that involve several keys.
void validateConfig(const PulloutConfig& config);

/// The fully resolved configuration as TOML, every key written, units as comments.
/// parseConfig(writeConfig(c)) == c, exactly (doubles are written with 17 digits).
std::string writeConfig(const PulloutConfig& config);

/// Every key ("table.key") with its value as run.toml writes it (TOML text), in the
/// order of writeConfig.
std::vector<std::pair<std::string, std::string>> configValues(const PulloutConfig& config);

/// The reference of every key as Markdown (docs/configuration.md is this text): per table
/// the keys with unit, allowed values, default (PulloutConfig's own, the paper's setup) and
/// meaning, generated from the key table so that it cannot drift from what is read.
std::string configReference();

/// Every key as "table.key", in the order of writeConfig.
std::vector<std::string> configKeys();

/// Whether `polydem resume --set` may change `key` of a pullout: it does not shape the
/// state a checkpoint holds (the key table marks each key; false for an unknown one).
bool resumableKey(const std::string& key);

/// Key of the pullout's deposited bed in the bed cache (io/bed_cache): the revisions of
/// the engine and of the deposition protocol, and the name and value of every key that
/// shapes the bed in `config` (the key table marks them). Configurations that differ only
/// in what comes after deposition (the pull's friction, the relaxation, the pull, the
/// output) share it, so a sweep over mu deposits once.
std::uint64_t pulloutBedKey(const PulloutConfig& config);

}  // namespace polydem
