#include "run_binding.hpp"

#include "errors.hpp"
#include "progress.hpp"

#include "run/launch.hpp"
#include "run/stop_signal.hpp"
#include "run/sweep_launch.hpp"

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <csignal>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace py = pybind11;

namespace polydem::python {
namespace {

/// The interpreter's handlers of the signals the runner takes over (run/stop_signal),
/// given back when the run returns, however it returns.
class InterpreterSignals {
 public:
  InterpreterSignals() {
    for (std::size_t i = 0; i < kSignals.size(); ++i) ::sigaction(kSignals[i], nullptr, &saved_[i]);
  }
  ~InterpreterSignals() {
    for (std::size_t i = 0; i < kSignals.size(); ++i) ::sigaction(kSignals[i], &saved_[i], nullptr);
  }
  InterpreterSignals(const InterpreterSignals&) = delete;
  InterpreterSignals& operator=(const InterpreterSignals&) = delete;

 private:
  static constexpr std::array<int, 3> kSignals{SIGINT, SIGTERM, SIGHUP};
  std::array<struct sigaction, 3> saved_{};
};

py::dict progressDict(const RunProgress& p) {
  py::dict out;
  out["stage"] = p.stage;
  out["work_done"] = p.workDone;
  out["work_total"] = p.workTotal;
  out["fraction"] = p.workTotal > 0 ? p.workDone / p.workTotal : 0.0;
  out["simulated_seconds"] = p.simulatedSeconds;
  out["dh"] = p.dh;
  out["force"] = p.forceN;
  return out;
}

py::dict recordDict(const DrivenBodyRecord& r, std::uint32_t tag, std::size_t index) {
  py::dict out;
  out["index"] = index;
  out["tag"] = tag;
  out["time"] = r.time;
  out["dh"] = r.dh;
  out["force"] = r.forceY;
  out["force_x"] = r.forceX;
  out["contacts"] = r.contacts;
  out["d_force"] = r.dForce;
  out["alpha_deg"] = r.alphaDeg;
  out["alpha_edge_deg"] = r.alphaEdgeDeg;
  out["alpha_plate_deg"] = r.alphaPlateDeg;
  out["alpha_left_deg"] = r.alphaLeftDeg;
  out["alpha_right_deg"] = r.alphaRightDeg;
  out["wall_left_fx"] = r.wallLeftFx;
  out["wall_right_fx"] = r.wallRightFx;
  out["backfill_left_deg"] = r.backfillLeftDeg;
  out["backfill_right_deg"] = r.backfillRightDeg;
  out["surface_mean"] = r.surfaceMean;
  out["heap_height"] = r.heapHeight;
  out["heap_slope_deg"] = r.heapSlopeDeg;
  return out;
}

/// Runs `start` with the display that `progress` asks for and the watchers `onRecord`
/// asks for, and turns its exit status into a return or a Python exception.
void launch(const std::function<int(const RunnerDisplay&, const RunWatchers&)>& start,
            const py::object& progress, const py::object& onRecord = py::none()) {
  app::ConsoleDisplay console;
  RunnerDisplay display = console.display();
  std::vector<std::string> said;
  const bool quiet = progress.is(py::bool_(false));
  const std::function<void(const std::string&)> consoleSay = display.say;
  display.say = [&said, consoleSay, quiet](const std::string& line) {
    said.push_back(line);
    if (!quiet) consoleSay(line);
  };
  // A callback that raises stops the run as Ctrl-C would (with its checkpoint); its
  // exception is raised once the run has stopped.
  std::optional<py::error_already_set> callbackError;
  std::optional<BlowUp> blowUp;
  display.blowUp = [&blowUp](const BlowUp& b) { blowUp = b; };
  RunWatchers watchers;
  if (!onRecord.is_none()) {
    // The world is lent for the call only: the Python object must not outlive it.
    watchers.record = [&onRecord, &callbackError](const World& world, std::uint32_t tag,
                                                  const DrivenBodyRecord& record, std::size_t index) {
      py::gil_scoped_acquire acquire;
      if (callbackError) return;
      try {
        onRecord(py::cast(&world, py::return_value_policy::reference), recordDict(record, tag, index));
      } catch (py::error_already_set& e) {
        callbackError = std::move(e);
        std::raise(SIGINT);
      }
    };
  }
  if (quiet) {
    display.progress = [](const RunProgress&) {};
    display.endProgressLine = [] {};
  } else if (!progress.is_none()) {
    display.progress = [&progress, &callbackError](const RunProgress& p) {
      py::gil_scoped_acquire acquire;
      if (callbackError) return;
      try {
        progress(progressDict(p));
      } catch (py::error_already_set& e) {
        callbackError = std::move(e);
        std::raise(SIGINT);
      }
    };
    display.endProgressLine = [] {};
  }
  int status = 0;
  {
    InterpreterSignals interpreterSignals;
    clearStopRequest();
    py::gil_scoped_release release;
    status = start(display, watchers);
  }
  clearStopRequest();
  if (callbackError) throw std::move(*callbackError);
  if (status == kExitOk) return;
  if (status == 128 + SIGINT) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  std::string message;
  for (const std::string& line : said) message += (message.empty() ? "" : "\n") + line;
  if (blowUp) throwBlowUp(*blowUp, message);
  if (status > 128) throwRunError("stopped by signal " + std::to_string(status - 128) + "\n" + message);
  throwRunError(message.empty() ? "the run failed (exit status " + std::to_string(status) + ")" : message);
}

}  // namespace

void bindRuns(py::module_& module) {
  module.def(
      "run",
      [](const std::string& preset, const std::string& configFile, const std::vector<std::string>& overrides,
         const std::string& out, int threads, bool force, const py::object& progress,
         const py::object& onRecord) {
        const RunRequest request{preset, configFile, overrides, out, threads, force};
        launch(
            [&](const RunnerDisplay& display, const RunWatchers& watchers) {
              return runRequested(request, PulloutFigures{}, display, watchers);
            },
            progress, onRecord);
      },
      py::arg("preset"), py::arg("config_file"), py::arg("overrides"), py::arg("out"), py::arg("threads"),
      py::arg("force"), py::arg("progress"), py::arg("on_record"),
      "`polydem run` into `out` (figures are the command line's: not drawn here).");
  module.def(
      "resume",
      [](const std::string& directory, const std::vector<std::string>& overrides, int threads,
         const py::object& progress, const py::object& onRecord) {
        const ResumeRequest request{directory, threads, overrides};
        launch(
            [&](const RunnerDisplay& display, const RunWatchers& watchers) {
              return resumeRequested(request, PulloutFigures{}, display, watchers);
            },
            progress, onRecord);
      },
      py::arg("directory"), py::arg("overrides"), py::arg("threads"), py::arg("progress"),
      py::arg("on_record"), "`polydem resume DIRECTORY`.");
  module.def(
      "sweep",
      [](const std::string& preset, const std::string& configFile, const std::vector<std::string>& sets,
         const std::optional<std::string>& seeds, const std::string& out, const std::string& part,
         int threads, const py::object& progress) {
        const SweepRequest request{preset, configFile, sets,   seeds.value_or(""), seeds.has_value(),
                                   out,    part,       threads};
        launch(
            [&](const RunnerDisplay& display, const RunWatchers&) {
              SweepHooks hooks;
              hooks.run = [&display](const RunRequest& r) {
                return runRequested(r, PulloutFigures{}, display);
              };
              hooks.resume = [&display](const ResumeRequest& r) {
                return resumeRequested(r, PulloutFigures{}, display);
              };
              return sweepRequested(request, hooks);
            },
            progress);
      },
      py::arg("preset"), py::arg("config_file"), py::arg("sets"), py::arg("seeds"), py::arg("out"),
      py::arg("part"), py::arg("threads"), py::arg("progress"),
      "`polydem sweep` into `out` (without the overlay figures).");
}

}  // namespace polydem::python
