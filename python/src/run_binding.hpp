// polydem run and polydem resume from Python (run/launch.hpp, as the command line runs
// them): the GIL released while the run steps, the command line's progress on stderr
// (or a Python callback, or nothing), and a stop as the command line's: SIGINT (Ctrl-C)
// stops the run at its next chunk with its checkpoint written, then KeyboardInterrupt.
// on_record is a Python function called at every body record (run/launch's
// RunWatchers); one that raises stops the run at that record the same way and its
// exception is raised. A blow-up is raised as BlowUpError with the runner's diagnosis
// (RunnerDisplay::blowUp) as its attributes.
#pragma once

#include <pybind11/pybind11.h>

namespace polydem::python {

/// Binds _polydem.run and _polydem.resume.
void bindRuns(pybind11::module_& module);

}  // namespace polydem::python
