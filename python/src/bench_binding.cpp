#include "bench_binding.hpp"

#include "io/bench_bed.hpp"
#include "run/runner.hpp"
#include "world/thread_pool.hpp"

#include <algorithm>
#include <cstdint>

namespace py = pybind11;

namespace polydem::python {
namespace {

class BenchBedRun {
 public:
  BenchBedRun(int grains, int baseGrains, bool plate, std::uint64_t seed, int threads)
      : threads_(threads > 0 ? threads : hardwareThreads()),
        bed_(benchBed(BenchBedSettings{grains, baseGrains, plate, seed}, threads_)) {}

  /// `steps` steps in the runner's chunks; between two the GIL is taken to let Ctrl-C
  /// through (the state stays whole).
  long step(long steps) {
    long left = steps;
    while (left > 0) {
      const long chunk = std::min(left, kRunnerChunkSteps);
      {
        py::gil_scoped_release release;
        bed_.world.advance(chunk);
      }
      left -= chunk;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
    return steps;
  }

  const World& world() const { return bed_.world; }
  int threads() const { return threads_; }

 private:
  int threads_;
  Bed bed_;
};

}  // namespace

void bindBench(py::module_& module) {
  py::class_<BenchBedRun>(module, "BenchBed")
      .def(py::init<int, int, bool, std::uint64_t, int>(), py::arg("grains"), py::arg("base_grains"),
           py::arg("plate"), py::arg("seed"), py::arg("threads"))
      .def("step", &BenchBedRun::step, py::arg("steps"))
      .def_property_readonly("world", &BenchBedRun::world, py::return_value_policy::reference_internal)
      .def_property_readonly("threads", &BenchBedRun::threads);
}

}  // namespace polydem::python
