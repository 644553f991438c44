// _figures: `polydem analyze DIR` and `polydem report DIR` for the package's Run.analyze()
// and Run.report(), as the command line's own functions (apps/polydem's
// polydem_commands: the same files). An extension of its own, imported only when one is
// called, so that `import polydem` loads neither Cairo nor PLplot. Rejected: running the
// polydem executable, which an installed package would have to find.
#include "commands.hpp"

#include "io/config_error.hpp"
#include "io/files.hpp"
#include "io/summary_json.hpp"
#include "world/byte_stream.hpp"

#include <polydem/error.hpp>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

namespace py = pybind11;

namespace {

/// Raises polydem's exception `name` (a class of polydem._polydem) with `message`.
[[noreturn]] void raise(const char* name, const char* message) {
  const py::object type = py::module_::import("polydem._polydem").attr(name);
  PyErr_SetString(type.ptr(), message);
  throw py::error_already_set();
}

/// `f()` with polydem's errors as the package's exceptions (those of _polydem, which
/// this extension's C++ types do not reach: each extension has its own).
template <class F>
auto translated(F f) {
  try {
    return f();
  } catch (const polydem::FileError& e) {
    raise("FileError", e.what());
  } catch (const polydem::FormatError& e) {
    raise("FileError", e.what());
  } catch (const polydem::UserError& e) {
    raise("ConfigError", e.what());
  } catch (const polydem::RunFailure& e) {
    raise("RunError", e.what());
  }
}

}  // namespace

PYBIND11_MODULE(_figures, module) {
  module.doc() = "polydem analyze and polydem report (use polydem.Run.analyze and Run.report)";
  module.def(
      "analyze",
      [](const std::string& directory, const std::vector<std::string>& overrides) {
        return translated([&] {
          const polydem::ForceCurveReport report = polydem::app::analyzeRun(directory, overrides);
          return polydem::forceCurveJson(report).dump();
        });
      },
      py::arg("directory"), py::arg("overrides"),
      "`polydem analyze DIRECTORY --set ...`; returns the JSON the command prints.");
  module.def(
      "report",
      [](const std::vector<std::string>& directories, const std::string& out, int frames, bool noVideo) {
        return translated([&] {
          polydem::app::ReportArguments args;
          args.directories = directories;
          args.out = out;
          args.frames = frames;
          args.noVideo = noVideo;
          return polydem::app::reportCommand(args);
        });
      },
      py::arg("directories"), py::arg("out"), py::arg("frames"), py::arg("no_video"),
      "`polydem report DIRECTORIES --out OUT --frames N [--no-video]`; returns its exit status.");
}
