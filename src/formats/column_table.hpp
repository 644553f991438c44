// One column table per record type: what a record's columns are called, their unit and
// type, and how to read each from a record. The output formats (CSV, VTK cell data,
// HDF5 datasets) iterate the same table, so a new quantity is one line in one table
// and appears in every format that writes that record type.
//
//   columnsOf<DrivenBodyRecord>()  pullout.csv (formats/record_columns.hpp)
//   columnsOf<SnapshotBody>()      a snapshot's bodies: VTK grains, HDF5 /snapshots/*/grains
//   columnsOf<ContactRecord>()     a snapshot's contacts: VTK contacts, HDF5 .../contacts
//   formats/scene_columns.hpp      a scene's tables (trajectories.csv, contacts.csv, ...)
//   formats/measurement_columns.hpp  boxes.csv and fields/: their CSV, HDF5 /boxes, /fields
//
// A column is written by every format unless `formats` leaves one out. The existing
// files name a few quantities differently per format (VTK's angular_velocity is HDF5's
// omega) and leave some out of one (VTK has the corners as points, so no x, y); those
// columns say so with vtkName, vtkType and formats, so that every file keeps its bytes.
// A Vector column (two float64 components) is one 3-component array in VTK (z = 0,
// ParaView's vectors) and two columns, `components`, in CSV and HDF5.
//
// Writers do not see the records: columnValues() reads a table over the records once
// into typed arrays (ColumnValues), and the format writers take those. So the writers
// stay out of headers and templates, and a test's own table goes through the same code.
// Rejected: one struct per record with reflection by macros (every format would still
// need its own naming exceptions), and virtual column classes (a table is data).
#pragma once

#include <polydem/vec2.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace polydem {

enum class ColumnType {
  Float64,
  Vector,  ///< two float64 components (x, y)
  Int64,
  Int32,  ///< VTK only (contact_count, motion)
  UInt32,
  Text,
};

/// The formats that write a column (a bit mask).
enum ColumnFormat : unsigned {
  kCsvColumn = 1u << 0,
  kVtkColumn = 1u << 1,
  kHdf5Column = 1u << 2,
  kEveryFormat = kCsvColumn | kVtkColumn | kHdf5Column,
};

/// How CSV writes a number: %.<digits>g; an empty cell for a value that is not finite
/// where `emptyUnlessFinite` (a reading that is not measurable), "nan" else.
struct CsvStyle {
  int digits = 9;
  bool emptyUnlessFinite = false;
};

/// One cell: float64 columns hold a double, integer columns an int64, Vector a Vec2.
using ColumnValue = std::variant<double, std::int64_t, Vec2, std::string>;

template <class Record>
struct Column {
  std::string name;  ///< CSV header and HDF5 dataset; VTK array unless vtkName
  std::string unit;  ///< HDF5's `units` attribute; empty: none (identifiers and codes)
  ColumnType type = ColumnType::Float64;
  std::function<ColumnValue(const Record&)> get;
  CsvStyle csv = {};
  unsigned formats = kEveryFormat;
  std::string vtkName = {};                    ///< VTK's name where it differs; empty: name
  std::optional<ColumnType> vtkType = {};      ///< VTK's type where it differs
  std::array<std::string, 2> components = {};  ///< Vector: the CSV and HDF5 names of x and y
};

template <class Record>
using ColumnTable = std::vector<Column<Record>>;

/// The table of a record type; specialised per record type (formats/record_columns.hpp).
template <class Record>
const ColumnTable<Record>& columnsOf();

/// One column read over a table's records, for the format writers.
struct ColumnValues {
  std::string name, unit;
  ColumnType type = ColumnType::Float64;
  CsvStyle csv;
  unsigned formats = kEveryFormat;
  std::string vtkName;
  ColumnType vtkType = ColumnType::Float64;
  std::array<std::string, 2> components;
  std::vector<double> numbers;         ///< Float64
  std::vector<Vec2> vectors;           ///< Vector
  std::vector<std::int64_t> integers;  ///< Int64, Int32, UInt32
  std::vector<std::string> texts;      ///< Text

  bool in(ColumnFormat format) const { return (formats & format) != 0; }
};

/// Every column of `table` read over `records`, in the table's order.
template <class Record>
std::vector<ColumnValues> columnValues(const ColumnTable<Record>& table, const std::vector<Record>& records) {
  std::vector<ColumnValues> columns;
  columns.reserve(table.size());
  for (const Column<Record>& column : table) {
    ColumnValues values{column.name,
                        column.unit,
                        column.type,
                        column.csv,
                        column.formats,
                        column.vtkName.empty() ? column.name : column.vtkName,
                        column.vtkType.value_or(column.type),
                        column.components,
                        {},
                        {},
                        {},
                        {}};
    for (const Record& record : records) {
      const ColumnValue value = column.get(record);
      switch (column.type) {
        case ColumnType::Float64:
          values.numbers.push_back(std::get<double>(value));
          break;
        case ColumnType::Vector:
          values.vectors.push_back(std::get<Vec2>(value));
          break;
        case ColumnType::Text:
          values.texts.push_back(std::get<std::string>(value));
          break;
        default:
          values.integers.push_back(std::get<std::int64_t>(value));
      }
    }
    columns.push_back(std::move(values));
  }
  return columns;
}

/// The names a column has in CSV and HDF5: its own, or its two components'.
std::vector<std::string> tableNames(const ColumnValues& column);
/// Where a CSV header's column `name` comes from in a table: its type (Float64 for a
/// Vector's component) and unit; nothing when the table has no such column.
struct ColumnSpec {
  ColumnType type = ColumnType::Float64;
  std::string unit;
};
template <class Record>
std::optional<ColumnSpec> findColumn(const ColumnTable<Record>& table, std::string_view name) {
  for (const Column<Record>& column : table) {
    if (column.type == ColumnType::Vector) {
      if (name == column.components[0] || name == column.components[1])
        return ColumnSpec{ColumnType::Float64, column.unit};
    } else if (name == column.name) {
      return ColumnSpec{column.type, column.unit};
    }
  }
  return std::nullopt;
}

/// The `units` of a CSV column by its name's suffix (time_s: "s", downflow_m_s: "m/s",
/// force_y_N: "N"); "1" for counts and ratios. The tables of CSV records take their
/// units from it, and the HDF5 export gives it to the columns of tables without one.
const char* csvColumnUnits(std::string_view column);

}  // namespace polydem
