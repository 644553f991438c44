// The tables a scene run writes into its run directory (docs/scenes.md), each with the
// columns of its table in formats/scene_columns (header and rows written from it):
//
//   trajectories.csv  time_s,tag,x_m,y_m,angle_rad,vx_m_s,vy_m_s,omega_rad_s     (grains)
//   contacts.csv      time_s,tag_a,tag_b,overlap_area_m2,point_x_m,point_y_m,normal_x,normal_y,
//                     force_n_N,force_t_N                          (contacts in key order)
//   energy.csv        time_s,kinetic_translational_J,kinetic_rotational_J,elastic_stored_J,
//                     work_gravity_J,work_driven_J,dissipated_damping_J,dissipated_friction_J,
//                     elastic_unreturned_J,balance_J               (J per metre of depth)
//   driven.csv        time_s,tag,x_m,y_m,angle_rad,vx_m_s,vy_m_s,omega_rad_s,force_x_N,force_y_N,
//                     torque_N_m   (the force and torque the other bodies exert on each driven body)
//   bodies.csv        tag,kind,material,mass_kg,moment_of_inertia_kg_m2,area_m2,source
//   summary.json      what ran, for how long, and the final energy balance (and with body
//                     records the force curve's results, as the pullout's summary has them)
//
// Each table has its own interval in steps of scene time, and every table also gets the
// last step. Rows are appended and flushed as they come; a checkpoint records the files'
// lengths (Scene::outputMarks), and a resume cuts each file back to its length then,
// so a scene killed at any moment and resumed ends with the same bytes as one never
// stopped. Numbers are written with 12 significant digits (energies with 15).
#pragma once

#include "analysis/force_curve.hpp"
#include "scenario/scene.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

namespace polydem {

class SceneOutputs {
 public:
  /// New tables in `root`, each with its header.
  static SceneOutputs create(const std::filesystem::path& root);
  /// The tables of a run resumed from a state whose outputMarks() are `marks`: each file
  /// cut back to its mark (FileError if one is shorter: it was damaged).
  static SceneOutputs resume(const std::filesystem::path& root, const std::vector<std::uint64_t>& marks,
                             long sceneStepsAtMarks);

  /// Appends the rows due at the scene's present step, once per step: every table whose
  /// interval divides the step, and all of them at the last step.
  void writeDue(const Scene& scene);
  /// bodies.csv, written whole (once the scene's clock has started: deposits add grains).
  void writeBodies(const Scene& scene) const;
  /// Present lengths of the appended files, for Scene::setOutputMarks.
  std::vector<std::uint64_t> marks() const;

 private:
  explicit SceneOutputs(std::filesystem::path root) : root_(std::move(root)) {}
  void open(bool truncate);
  std::filesystem::path root_;
  std::ofstream trajectories_, contacts_, energy_, driven_;
  long lastStep_ = -1;
};

/// summary.json of a scene run; a scene with body records also gets what the pullout's
/// summary says of them (addRecordResults), with `report` its force curve's phases and fit.
void writeSceneSummary(const std::filesystem::path& root, const Scene& scene, int threads, double wallSeconds,
                       bool finished, const ForceCurveReport* report = nullptr);

}  // namespace polydem
