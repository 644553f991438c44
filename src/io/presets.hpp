// Named starting points of a run: the paper's setup and three scaled-down versions, each a
// table of overrides on PulloutConfig's defaults (which are the paper's setup), written as
// the TOML a configuration file holds and read through the same key table, so a preset
// is checked like a user's file and `polydem presets --show NAME` prints what it sets.
// Rejected: presets as C++ functions that set struct members: they bypassed the key
// table's checks, and what a preset changed could not be shown.
#pragma once

#include "scenario/pullout_config.hpp"

#include <optional>
#include <string>
#include <vector>

namespace polydem {

struct PresetInfo {
  std::string name;
  std::string summary;    ///< one line for `polydem presets`
  std::string overrides;  ///< TOML: the keys it sets on the defaults, with why
};

std::vector<PresetInfo> presets();

/// The configuration of a preset, or nothing for an unknown name.
std::optional<PulloutConfig> presetConfig(const std::string& name);

}  // namespace polydem
