// TOML <-> SceneConfig: scene files (docs/scenes.md has the format) and the resolved
// run.toml of a scene run.
//
// A scene file is a TOML file with a top-level [scene] table. The loader uses the run
// configuration's machinery (io/key_table: the same key descriptions, ranges, messages,
// suggestions, file loader and --set): every problem is a ConfigError whose
// message names the file, the line and the key (for an unknown key also the nearest
// known one); nothing is run before the whole file has been read and checked. Grains
// given by a CSV file or taken from another run's state are read here, so SceneConfig
// holds every body explicitly, and writeScene() writes them all: `polydem run` of that
// run.toml builds the same scene without the files it came from (the shapes to
// rounding: corners are written in the body frame with 17 digits).
//
// The keys are described once in io/scene_keys; io/scene_reader.cpp reads (with
// io/scene_element_reader and io/scene_overrides), io/scene_writer.cpp writes.
#pragma once

#include "scenario/scene_config.hpp"

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace polydem {

/// True when `text` is a scene file: TOML with a top-level [scene] table. Invalid TOML
/// is a ConfigError.
bool isSceneText(std::string_view text, const std::string& source);

/// Parses a scene; relative paths in it (grains_csv, grains_from_run) start at
/// `baseDirectory`. Each of `overrides` ("KEY=VALUE", as `--set` gives them: KEY a key
/// of [scene] or [output], or of an element the file has, "contact[0].mu") replaces
/// the file's value before it is read, and meets the same checks. Calls validateScene.
SceneConfig parseScene(std::string_view text, const std::string& source,
                       const std::filesystem::path& baseDirectory,
                       const std::vector<std::string>& overrides = {});

/// Reads and parses a scene file; relative paths start at the file's folder. A missing
/// or unreadable file is a ConfigError naming it.
SceneConfig loadSceneFile(const std::string& path, const std::vector<std::string>& overrides = {});

/// The checks that involve several settings: a grain to simulate, a stable time step
/// for the lightest grain and the stiffest pair of materials.
void validateScene(const SceneConfig& config);

/// The scene as a TOML scene file, every setting and every body written out.
/// parseScene(writeScene(c)) gives c back (to rounding of the shapes' centroids).
std::string writeScene(const SceneConfig& config);

}  // namespace polydem
