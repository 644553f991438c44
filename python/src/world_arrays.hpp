// Read access to a World from Python: its bodies in tag order as numpy arrays, its
// contacts as a structured array. The class _polydem.World is bound here; a Simulation
// hands out its world, a snapshot or checkpoint its own. Every read copies only what it
// returns.
#pragma once

#include "world/world.hpp"

#include <pybind11/pybind11.h>

namespace polydem::python {

/// Binds _polydem.World (read only) and load_world(path), which reads a world state file
/// (snapshots/state-*.pdw).
void bindWorld(pybind11::module_& module);

}  // namespace polydem::python
