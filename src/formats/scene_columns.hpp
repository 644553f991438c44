// The column tables of a scene run's tables (io/scene_output, docs/scenes.md), one per
// row type, on the column tables of formats/column_table.hpp:
//
//   TrajectoryRow   a grain at a time: trajectories.csv
//   SceneContactRow a contact at a time: contacts.csv
//   EnergyRow       the energy ledger at a time: energy.csv
//   DrivenRow       a driven body, its prescribed motion and the force on it: driven.csv
//   BodyListRow     a body of the scene, its material and where it came from: bodies.csv
//
// The header of each file is csvHeader() of its table and each row csvRow(), so a new
// column is one line here. Numbers have 12 significant digits, energies 15, as the
// files always have. contacts.csv does not reuse columnsOf<ContactRecord>() (a
// snapshot's contacts): it has its own names and order (tag_a first, overlap_area_m2,
// force_n_N), which its readers know, and a time column.
#pragma once

#include "formats/column_table.hpp"
#include "scenario/scenario_run.hpp"
#include "world/world.hpp"

#include <string>

namespace polydem {

struct TrajectoryRow {
  double time = 0.0;  ///< s of scene time
  BodyState body;
};

struct SceneContactRow {
  double time = 0.0;
  ContactRecord contact;
};

struct EnergyRow {
  double time = 0.0;
  EnergyBalance energy;
};

struct DrivenRow {
  double time = 0.0;
  BodyState body;
  DrivenVelocity prescribed;  ///< the prescribed velocity at `time`
};

struct BodyListRow {
  BodyState body;
  std::string material;  ///< its material's name
  std::string source;    ///< where it came from (Scene::sourceOf)
};

template <>
const ColumnTable<TrajectoryRow>& columnsOf<TrajectoryRow>();
template <>
const ColumnTable<SceneContactRow>& columnsOf<SceneContactRow>();
template <>
const ColumnTable<EnergyRow>& columnsOf<EnergyRow>();
template <>
const ColumnTable<DrivenRow>& columnsOf<DrivenRow>();
template <>
const ColumnTable<BodyListRow>& columnsOf<BodyListRow>();

}  // namespace polydem
