// Named starting points of a run: the paper's setup and two scaled-down versions.
#pragma once

#include "scenario/pullout_config.hpp"

#include <optional>
#include <string>
#include <vector>

namespace polydem {

struct PresetInfo {
  std::string name;
  std::string summary;  ///< one line for `polydem presets`
};

std::vector<PresetInfo> presets();

/// The configuration of a preset, or nothing for an unknown name.
std::optional<PulloutConfig> presetConfig(const std::string& name);

}  // namespace polydem
