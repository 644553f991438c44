// --set on a scene file (io/scene_overrides.hpp): the key of the TOML that a NAME names,
// and its value put there.
#include "io/scene_overrides.hpp"

#include "io/key_table.hpp"
#include "io/scene_keys.hpp"

#include <algorithm>

namespace polydem {

void applySceneOverride(toml::table& root, std::string_view assignment) {
  Override o = parseOverride(assignment);
  const std::string& name = o.name;
  std::vector<std::string> elementNames;
  for (const std::string& kind : elementKinds()) {
    const toml::array* list = root.get_as<toml::array>(kind);
    for (std::size_t i = 0; list != nullptr && list->is_array_of_tables() && i < list->size(); ++i)
      for (const std::string& key : elementKeys(kind))
        elementNames.push_back(kind + "[" + std::to_string(i) + "]." + key);
  }
  toml::table* target = nullptr;
  std::string leaf;
  if (sceneKeys().find(name) != nullptr) {
    const std::string table = name.substr(0, name.find('.'));
    if (!root.contains(table)) root.insert(table, toml::table{});
    target = root.get_as<toml::table>(table);
    leaf = name.substr(name.find('.') + 1);
  } else if (std::find(elementNames.begin(), elementNames.end(), name) != elementNames.end()) {
    const std::size_t open = name.find('['), close = name.find(']');
    const std::size_t index = std::stoul(name.substr(open + 1, close - open - 1));
    target = root.get_as<toml::array>(name.substr(0, open))->get(index)->as_table();
    leaf = name.substr(close + 2);
  }
  if (target == nullptr) {
    const ConfigError unknown = sceneKeys().unknown("--set", name, "", elementNames);
    if (std::string(unknown.what()).find("did you mean") != std::string::npos) throw unknown;
    throw ConfigError(
        std::string(unknown.what()) +
        "; a scene's keys are those of its [scene] and [output] tables and of the elements it has, "
        "by index: e.g. 'scene.dt', 'output.energy_period', '" +
        (elementNames.empty() ? std::string("contact[0].mu") : elementNames.front()) + "'");
  }
  o.holder.get("value")->visit([&](auto& value) { target->insert_or_assign(leaf, std::move(value)); });
}

}  // namespace polydem
