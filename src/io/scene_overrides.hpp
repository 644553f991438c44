// --set on a scene file: each NAME=VALUE is put into the scene's TOML before it is read,
// so that its value meets the checks and messages of a value in the file. The names are
// those of the file: "scene.dt", "output.energy_period", and for an element of an array
// of tables "contact[0].mu", "deposit[1].grains" (elements the file has); another name is
// refused with the nearest known one.
//
// Private to src/io (it sees toml++).
#pragma once

#include <toml++/toml.h>

#include <string_view>

namespace polydem {

/// Puts one --set ("KEY=VALUE") into `root`, the scene file's TOML; a ConfigError for a
/// name that is not a key of the scene.
void applySceneOverride(toml::table& root, std::string_view assignment);

}  // namespace polydem
