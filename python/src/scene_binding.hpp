// Scenes and their simulation from Python: _polydem.SceneSpec (a checked SceneConfig,
// from a scene file, a preset's pullout or TOML text) and _polydem.Simulation (a Scene
// stepped from Python, scenario/scene.hpp, as `polydem run` steps it: the same bits).
#pragma once

#include <pybind11/pybind11.h>

namespace polydem::python {

void bindScenes(pybind11::module_& module);

}  // namespace polydem::python
