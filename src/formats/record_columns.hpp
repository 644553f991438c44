// The column tables of polydem's record types (formats/column_table.hpp), one each:
//
//   DrivenBodyRecord  a row of pullout.csv: its columns, their CSV digits, units by the
//                     names' suffixes (csvColumnUnits), and the HDF5 export's types of
//                     /pullout (plate_contacts int64, every other column float64)
//   SnapshotBody      a body of a snapshot (the World's state, its contacts counted, its
//                     rotation): VTK grains-<step>.vtp cell data and HDF5
//                     /snapshots/<step>/grains
//   ContactRecord     a contact of a snapshot (World::contacts()): VTK contacts-<step>.vtp
//                     cell data and HDF5 /snapshots/<step>/contacts
//
// The geometry of a snapshot (a body's corners, a contact's polyline) is not a column:
// VTK has it as points and cells, HDF5 as corner_offsets, corner_x, corner_y.
// pullout.csv's functions (header, row, the cone-angle cells) are here too, since the
// table is all they are.
#pragma once

#include "formats/column_table.hpp"
#include "formats/csv_table.hpp"
#include "scenario/rotation_reference.hpp"
#include "scenario/scenario_run.hpp"
#include "world/world.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace polydem {

/// A body of a snapshot, as its formats write it.
struct SnapshotBody {
  BodyState state;
  std::int32_t contacts = 0;  ///< contacts with positive overlap (World::contacts())
  /// rad: the turn since the reference (the pull's start; 0 for bodies it does not
  /// hold); without a reference, the angle
  double rotation = 0.0;
};

/// Every body of `world` in tag order, with `rotation` measured from `reference`.
std::vector<SnapshotBody> snapshotBodies(const World& world, const RotationReference* reference = nullptr);

/// Motion as the snapshot files write it: 0 dynamic, 1 fixed, 2 driven.
std::int64_t motionCode(Motion motion);

template <>
const ColumnTable<DrivenBodyRecord>& columnsOf<DrivenBodyRecord>();
template <>
const ColumnTable<SnapshotBody>& columnsOf<SnapshotBody>();
template <>
const ColumnTable<ContactRecord>& columnsOf<ContactRecord>();

/// pullout.csv's header (no newline): columnsOf<DrivenBodyRecord>()'s names.
std::string pulloutHeader();
/// One CSV row of pullout.csv (no newline), under pulloutHeader().
std::string formatPulloutRow(const DrivenBodyRecord& record);
/// The cone-angle cells of a record, in kAlphaColumns' order, each empty where that
/// reading is not measurable (no comma before the first or after the last).
std::string formatAlphaCells(const DrivenBodyRecord& record);
inline constexpr const char* kAlphaColumns =
    "alpha_deg,alpha_edge_deg,alpha_plate_deg,alpha_left_deg,alpha_right_deg";

}  // namespace polydem
