#include "scene_binding.hpp"

#include "errors.hpp"

#include "io/config_toml.hpp"
#include "io/key_table.hpp"
#include "io/presets.hpp"
#include "io/scene_toml.hpp"
#include "io/vtk_snapshot.hpp"
#include "run/runner.hpp"
#include "scenario/pullout.hpp"
#include "scenario/scene.hpp"
#include "world/thread_pool.hpp"

#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace py = pybind11;

namespace polydem::python {
namespace {

/// A scene's settings, checked (io/scene_toml validates every one it builds).
struct SceneSpec {
  SceneConfig config;
};

SceneSpec presetScene(const std::string& name, const std::vector<std::string>& overrides) {
  std::optional<PulloutConfig> config = presetConfig(name);
  if (!config) throw ConfigError("unknown preset '" + name + "'; `polydem presets` lists them");
  for (const std::string& assignment : overrides) applyOverride(*config, assignment);
  validateConfig(*config);
  return {pulloutAsScene(*config)};
}

class Simulation {
 public:
  Simulation(const SceneSpec& spec, int threads)
      : threads_(threads > 0 ? threads : hardwareThreads()),
        scene_(std::make_unique<Scene>(spec.config, threads_)) {}
  Simulation(const SceneSpec& spec, const py::bytes& state, int threads)
      : threads_(threads > 0 ? threads : hardwareThreads()) {
    const std::string bytes = state;
    scene_ = std::make_unique<Scene>(Scene::deserialize(spec.config, bytes.data(), bytes.size(), threads_));
  }

  /// Steps up to `steps` (fewer when the scene ends), in the runner's chunks: between
  /// two the GIL is taken to let Ctrl-C through and the state is checked for a blow-up.
  long step(long steps) {
    const long before = scene_->world().stepCount();
    long left = steps;
    while (left > 0 && !scene_->done()) {
      const long start = scene_->world().stepCount();
      {
        py::gil_scoped_release release;
        scene_->advance(std::min(left, kRunnerChunkSteps));
      }
      left -= scene_->world().stepCount() - start;
      if (const BlowUp blowUp = scene_->findBlowUp())
        throwBlowUp(blowUp, "numerical blow-up at step " + std::to_string(blowUp.step) + ": " + blowUp.what +
                                "; most likely at fault: " + blowUp.setting + " = " + blowUp.settingValue +
                                " (" + blowUp.reason + "); try " + blowUp.setting + " = " +
                                blowUp.suggestedValue);
      if (const std::string held = scene_->heldReason(); !held.empty()) throwRunError(held);
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
    return scene_->world().stepCount() - before;
  }

  /// Steers driven body `tag` (nullopt: back to its table); ConfigError for a body that is
  /// not driven.
  void steer(std::uint32_t tag, std::optional<DrivenVelocity> velocity) {
    const std::vector<std::uint32_t>& driven = scene_->drivenTags();
    const auto it = std::find(driven.begin(), driven.end(), tag);
    if (it == driven.end())
      throw ConfigError("set_velocity: body " + std::to_string(tag) + " (" + scene_->sourceOf(tag) +
                        ") is not a driven body; the driven bodies' tags are in driven_tags");
    scene_->steerDriven(static_cast<std::size_t>(it - driven.begin()), velocity);
  }

  const Scene& scene() const { return *scene_; }
  int threads() const { return threads_; }

 private:
  int threads_;
  std::unique_ptr<Scene> scene_;
};

const char* stageName(SceneStage stage) {
  switch (stage) {
    case SceneStage::Deposit:
      return "deposit";
    case SceneStage::Run:
      return "run";
    case SceneStage::Done:
      return "done";
  }
  return "done";
}

}  // namespace

void bindScenes(py::module_& module) {
  py::class_<SceneSpec>(module, "SceneSpec", "A scene's settings, checked as `polydem run` checks them.")
      .def_static(
          "from_file",
          [](const std::string& path, const std::vector<std::string>& overrides) {
            return SceneSpec{loadSceneFile(path, overrides)};
          },
          py::arg("path"), py::arg("overrides"))
      .def_static("from_preset", &presetScene, py::arg("name"), py::arg("overrides"))
      .def_static(
          "from_toml",
          [](const std::string& text, const std::string& source, const std::string& baseDirectory,
             const std::vector<std::string>& overrides) {
            return SceneSpec{parseScene(text, source, baseDirectory, overrides)};
          },
          py::arg("text"), py::arg("source"), py::arg("base_directory"), py::arg("overrides"))
      .def("to_toml", [](const SceneSpec& s) { return writeScene(s.config); })
      .def_property_readonly("dt", [](const SceneSpec& s) { return s.config.dt; })
      .def_property_readonly("duration", [](const SceneSpec& s) { return s.config.duration; });

  py::class_<Simulation>(module, "Simulation")
      .def(py::init<const SceneSpec&, int>(), py::arg("scene"), py::arg("threads"))
      .def(py::init<const SceneSpec&, const py::bytes&, int>(), py::arg("scene"), py::arg("state"),
           py::arg("threads"))
      .def("step", &Simulation::step, py::arg("steps"))
      .def_property_readonly(
          "world", [](const Simulation& s) -> const World& { return s.scene().world(); },
          py::return_value_policy::reference_internal)
      .def_property_readonly("done", [](const Simulation& s) { return s.scene().done(); })
      .def_property_readonly("stage", [](const Simulation& s) { return stageName(s.scene().stage()); })
      .def_property_readonly("scene_time", [](const Simulation& s) { return s.scene().sceneTime(); })
      .def_property_readonly("total_steps", [](const Simulation& s) { return s.scene().clockStepsTotal(); })
      .def_property_readonly("threads", &Simulation::threads)
      .def_property_readonly("driven_tags", [](const Simulation& s) { return s.scene().drivenTags(); })
      .def(
          "set_velocity",
          [](Simulation& s, std::uint32_t tag, std::pair<double, double> velocity, double omega) {
            s.steer(tag, DrivenVelocity{{velocity.first, velocity.second}, omega});
          },
          py::arg("tag"), py::arg("velocity"), py::arg("omega"))
      .def(
          "follow_table", [](Simulation& s, std::uint32_t tag) { s.steer(tag, std::nullopt); },
          py::arg("tag"))
      .def("source_of", [](const Simulation& s, std::uint32_t tag) { return s.scene().sourceOf(tag); })
      .def("state",
           [](const Simulation& s) {
             const std::vector<char> bytes = s.scene().serialize();
             return py::bytes(bytes.data(), bytes.size());
           })
      .def(
          "write_vtk",
          [](const Simulation& s, const std::string& path, bool contacts) {
            if (contacts)
              writeContactsVtp(s.scene().world(), path);
            else
              writeGrainsVtp(s.scene().world(), path);
          },
          py::arg("path"), py::arg("contacts"));
}

}  // namespace polydem::python
