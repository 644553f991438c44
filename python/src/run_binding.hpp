// polydem run and polydem resume from Python (run/launch.hpp, as the command line runs
// them): the GIL released while the run steps, the command line's progress on stderr
// (or a Python callback, or nothing), and a stop as the command line's: SIGINT (Ctrl-C)
// stops the run at its next chunk with its checkpoint written, then KeyboardInterrupt.
#pragma once

#include <pybind11/pybind11.h>

namespace polydem::python {

/// Binds _polydem.run and _polydem.resume.
void bindRuns(pybind11::module_& module);

}  // namespace polydem::python
