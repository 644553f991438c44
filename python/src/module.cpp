// _polydem: the C++ half of the Python package polydem (python/polydem holds the
// other half, and docs/python.md the API). Everything here calls the library the
// command line calls; nothing is computed differently.
#include "errors.hpp"
#include "run_binding.hpp"
#include "scene_binding.hpp"
#include "world_arrays.hpp"

#include "io/presets.hpp"
#include "version/version.hpp"

#include <pybind11/stl.h>

namespace py = pybind11;

PYBIND11_MODULE(_polydem, module) {
  module.doc() = "polydem's engine, runs and run directories (use the package polydem)";
  module.attr("__version__") = polydem::polydemVersion();
  module.attr("commit") = polydem::polydemCommit();
  module.attr("provenance") = polydem::polydemProvenance();
  polydem::python::registerErrors(module);
  polydem::python::bindWorld(module);
  polydem::python::bindScenes(module);
  polydem::python::bindRuns(module);
  module.def("presets", [] {
    py::dict out;
    for (const polydem::PresetInfo& p : polydem::presets()) out[py::str(p.name)] = p.summary;
    return out;
  });
}
