#include "scene_binding.hpp"

#include "errors.hpp"

#include "formats/vtk_snapshot.hpp"
#include "geometry/convex_polygon.hpp"
#include "geometry/overlap.hpp"
#include "io/config_toml.hpp"
#include "io/key_table.hpp"
#include "io/presets.hpp"
#include "io/scene_toml.hpp"
#include "run/runner.hpp"
#include "scenario/pullout.hpp"
#include "scenario/scene.hpp"
#include "world/thread_pool.hpp"

#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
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

  /// A grain added between steps (add_polygon), checked as a scene file's grain is:
  /// ConfigError naming what is wrong.
  std::uint32_t addPolygon(const std::vector<std::pair<double, double>>& corners,
                           std::optional<std::pair<double, double>> position, double angle,
                           std::optional<double> density, std::pair<double, double> velocity, double omega,
                           const py::object& material) {
    const std::uint32_t materialIndex = materialOf(material);
    const ConvexPolygon shape = polygonOf(corners);
    const Vec2 centre = position ? Vec2{position->first, position->second} : massProperties(shape).centroid;
    const Vec2 v{velocity.first, velocity.second};
    for (const auto& [name, value] :
         {std::pair{"position", centre.x}, std::pair{"position", centre.y}, std::pair{"angle", angle},
          std::pair{"velocity", v.x}, std::pair{"velocity", v.y}, std::pair{"omega", omega}})
      if (!std::isfinite(value))
        throw ConfigError(std::string("add_polygon: ") + name + " is not a finite number");
    const double rho = density.value_or(scene_->config().materials[materialIndex].density);
    if (!(rho > 0.0) || !std::isfinite(rho))
      throw ConfigError("add_polygon: density must be a positive areal density (kg/m^2), not " +
                        std::to_string(rho));
    return scene_->addGrain(shape, centre, angle, materialIndex, rho, v, omega);
  }

  const Scene& scene() const { return *scene_; }
  int threads() const { return threads_; }

 private:
  /// The scene's material named or numbered by `material` (None: the first).
  std::uint32_t materialOf(const py::object& material) const {
    const std::vector<SceneMaterial>& materials = scene_->config().materials;
    std::string names;
    for (const SceneMaterial& m : materials) names += (names.empty() ? "'" : ", '") + m.name + "'";
    if (material.is_none()) return 0;
    if (py::isinstance<py::str>(material)) {
      const std::string name = material.cast<std::string>();
      for (std::size_t k = 0; k < materials.size(); ++k)
        if (materials[k].name == name) return static_cast<std::uint32_t>(k);
      throw ConfigError("add_polygon: no material '" + name + "' in the scene; its materials are " + names);
    }
    const long index = material.cast<long>();
    if (index < 0 || static_cast<std::size_t>(index) >= materials.size())
      throw ConfigError("add_polygon: no material " + std::to_string(index) + "; the scene has " +
                        std::to_string(materials.size()) + " (" + names + ")");
    return static_cast<std::uint32_t>(index);
  }

  /// The corners as a convex polygon, either way round, or ConfigError with the reason
  /// (the scene file's words for a grain's vertices).
  static ConvexPolygon polygonOf(const std::vector<std::pair<double, double>>& corners) {
    if (corners.size() < 3 || corners.size() > static_cast<std::size_t>(kMaxPolygonCorners))
      throw ConfigError("add_polygon: the polygon has " + std::to_string(corners.size()) +
                        " corners; a grain needs 3 to " + std::to_string(kMaxPolygonCorners));
    ConvexPolygon shape;
    double twiceArea = 0.0;
    for (std::size_t k = 0; k < corners.size(); ++k) {
      const auto& [x, y] = corners[k];
      if (!std::isfinite(x) || !std::isfinite(y))
        throw ConfigError("add_polygon: corner " + std::to_string(k) + " is not a finite point");
      const auto& [nx, ny] = corners[(k + 1) % corners.size()];
      twiceArea += x * ny - nx * y;
      shape.vertices.push_back({x, y});
    }
    if (twiceArea == 0.0)
      throw ConfigError("add_polygon: the polygon is degenerate: it has no area (its corners lie on a line)");
    if (twiceArea < 0.0) std::reverse(shape.vertices.begin(), shape.vertices.end());
    if (!isStrictlyConvexCounterClockwise(shape))
      throw ConfigError(
          "add_polygon: the polygon is not a strictly convex polygon (corners in order round the outline, no "
          "three in a line)");
    return shape;
  }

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
      .def("add_polygon", &Simulation::addPolygon, py::arg("vertices"), py::arg("position"), py::arg("angle"),
           py::arg("density"), py::arg("velocity"), py::arg("omega"), py::arg("material"))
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
