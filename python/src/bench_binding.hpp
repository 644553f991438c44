// The bed of `polydem bench` from Python (io/bench_bed: the same bodies as the command
// line's), stepped in chunks with the GIL released, for timing the step from a Python
// loop (bench/python_stepping.py) against `polydem bench`.
#pragma once

#include <pybind11/pybind11.h>

namespace polydem::python {

/// Binds _polydem.BenchBed.
void bindBench(pybind11::module_& module);

}  // namespace polydem::python
