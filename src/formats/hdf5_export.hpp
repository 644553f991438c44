// One HDF5 file of a pullout run directory (`polydem export DIR --hdf5`), for reading
// a run in Python (h5py), MATLAB or Julia without parsing its CSV and binary files.
// Written through the HDF5 C library; the layout (docs/export.md has it with examples):
//
//   /                        attributes: polydem_version (polydemProvenance() of the
//                            exporting build), layout_version (kHdf5LayoutVersion),
//                            run_toml (the run.toml text), summary_json (summary.json's
//                            text, when there is one), source (the run directory as given)
//   /pullout/<column>        the columns of pullout.csv, 1-D, each with a `units`
//                            attribute (time_s: "s", dh_m: "m", force_y_N: "N",
//                            alpha_deg: "deg", plate_contacts: "1", ...)
//   /boxes/<column>          the columns of boxes.csv likewise; the box name (`box`) is a
//                            variable-length string dataset
//   /fields/step-<N>/<kind>/<column>
//                            fields/step-<N>-<kind>.csv (kind: porosity, grains, chains,
//                            box-forces), a group of column datasets
//   /fields/<name>/<column>  any other table of fields/ (steps.csv as /fields/steps)
//   /snapshots/<step>        one group per snapshots/state-<step>.pdw, the step
//                            zero-padded to kSnapshotGroupDigits as in the file name (name
//                            order is time order), attributes step, time_s (run time) and,
//                            from times.csv, pull_time_s and dh_m (NaN before the pull);
//                            two subgroups:
//     grains/                every body in tag order (grains, walls, the plate): the
//                            columns of columnsOf<SnapshotBody>() that HDF5 writes (tag,
//                            motion (0 dynamic, 1 fixed, 2 driven), x, y, angle, vx, vy,
//                            omega, area, mass; formats/record_columns.cpp); corner_offsets
//                            (n + 1 entries: the corners of body i are
//                            corner_x[corner_offsets[i]:corner_offsets[i+1]]) and corner_x,
//                            corner_y (world coordinates, counter-clockwise)
//     contacts/              every contact with positive overlap (World::contacts(), key
//                            order): the columns of columnsOf<ContactRecord>() (tag_a,
//                            tag_b, point_x, point_y, normal_x, normal_y (unit, A to B),
//                            normal_force, tangential_force, area)
//   /snapshot_index/<column> one row per snapshot group in time order: group (its name),
//                            step, time_s, pull_time_s, dh_m
//
// A CSV column takes its type and units from its file's column table: pullout.csv's
// columnsOf<DrivenBodyRecord>(), boxes.csv's and those of fields/ in
// formats/measurement_columns.hpp (counts int64, tag uint32, names such as box and step
// strings even where every name is a digit, the rest float64). A count whose cells are
// not all integers (a file edited by hand) falls to float64. A file without a table (any
// other CSV of fields/), or a column its table does not know, goes by its cells: float64
// when every non-empty cell is a number (empty cells NaN), a string dataset otherwise,
// units by the name's suffix (csvColumnUnits). Every table
// group (and /snapshot_index) has a `columns` attribute, its column names in the file's
// order. Rows cut short (a run killed mid-row) are skipped (formats/csv_table's
// CsvTable). Only the files are read, never a running run: the caller holds the run
// directory's lock (RunDirectory::open) and passes its root.
//
// The file is written to a temporary `<out>.<pid>.tmp` in the same folder, fsync'ed and
// renamed over `out`, so an existing export is replaced whole or not at all.
#pragma once

#include "formats/column_table.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace polydem {

/// The root's `layout_version`, raised when a reader of the previous layout would
/// misread the file. 2: snapshot groups zero-padded, /snapshot_index, count columns as
/// integers, a `columns` attribute on every table.
inline constexpr std::int64_t kHdf5LayoutVersion = 2;
/// The digits of a snapshot group's name (/snapshots/000000012000), those of the
/// snapshot file names: name order is step order up to 10^12 steps.
inline constexpr int kSnapshotGroupDigits = 12;

struct Hdf5ExportCounts {
  std::size_t pulloutRows = 0;
  std::size_t boxRows = 0;
  std::size_t fieldTables = 0;
  std::size_t snapshots = 0;
};

/// Writes the HDF5 file of the run directory `root` to `out` (layout above). FileError
/// naming the file for anything that cannot be read or written, FormatError's message
/// with the path for a damaged world state; `out` is then left as it was.
Hdf5ExportCounts exportRunHdf5(const std::filesystem::path& root, const std::filesystem::path& out);

/// One group `group` holding `columns` as the snapshot groups hold theirs (the columns
/// HDF5 writes, a Vector as two datasets, `units` where a column has one), as a new
/// file `out`: a record table's HDF5 form without a run.
void exportColumnsHdf5(const std::filesystem::path& out, const std::string& group,
                       const std::vector<ColumnValues>& columns);

}  // namespace polydem
