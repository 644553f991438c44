#include "formats/hdf5_export.hpp"

#include "formats/csv_table.hpp"
#include "formats/measurement_columns.hpp"
#include "formats/record_columns.hpp"
#include "formats/snapshot_files.hpp"
#include "io/files.hpp"
#include "version/version.hpp"
#include "world/byte_stream.hpp"
#include "world/world.hpp"

#include <hdf5.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace polydem {

namespace fs = std::filesystem;

namespace {

/// Owns one HDF5 identifier (file, group, dataset, dataspace, datatype, attribute) and
/// closes it with the matching H5?close, so that every exit path, exceptions included,
/// releases it and the file is complete when its handle goes.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      closer_ = other.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }

  hid_t get() const { return id_; }
  /// Closes now, reporting the library's status (a file's close flushes it).
  herr_t close() {
    herr_t status = 0;
    if (id_ >= 0 && closer_ != nullptr) status = closer_(id_);
    id_ = H5I_INVALID_HID;
    return status;
  }

 private:
  void reset() { (void)close(); }
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

/// The file being written, for the messages of every failure.
class Writer {
 public:
  explicit Writer(fs::path path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw FileError(path_.string() + ": cannot write the HDF5 file: " + what);
  }
  Handle check(hid_t id, Handle::Closer closer, const std::string& what) const {
    if (id < 0) fail(what);
    return Handle(id, closer);
  }
  void check(herr_t status, const std::string& what) const {
    if (status < 0) fail(what);
  }

  Handle group(hid_t parent, const std::string& name) const {
    return check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                 "group " + name);
  }

  /// A variable-length UTF-8 string type (h5py reads it as str).
  Handle stringType() const {
    Handle type = check(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
    check(H5Tset_size(type.get(), H5T_VARIABLE), "string type");
    check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "string type");
    return type;
  }

  template <class T>
  void dataset(hid_t parent, const std::string& name, hid_t memoryType, hid_t fileType,
               const std::vector<T>& values, const char* units) const {
    const hsize_t size = values.size();
    Handle space = check(H5Screate_simple(1, &size, nullptr), H5Sclose, "dataspace of " + name);
    Handle set =
        check(H5Dcreate2(parent, name.c_str(), fileType, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
              H5Dclose, "dataset " + name);
    if (!values.empty())
      check(H5Dwrite(set.get(), memoryType, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "dataset " + name);
    if (units != nullptr) stringAttribute(set.get(), "units", units);
  }
  void doubles(hid_t parent, const std::string& name, const std::vector<double>& values,
               const char* units) const {
    dataset(parent, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, values, units);
  }
  void uint32s(hid_t parent, const std::string& name, const std::vector<std::uint32_t>& values,
               const char* units = nullptr) const {
    dataset(parent, name, H5T_NATIVE_UINT32, H5T_STD_U32LE, values, units);
  }
  void int64s(hid_t parent, const std::string& name, const std::vector<std::int64_t>& values,
              const char* units = nullptr) const {
    dataset(parent, name, H5T_NATIVE_INT64, H5T_STD_I64LE, values, units);
  }
  void strings(hid_t parent, const std::string& name, const std::vector<std::string>& values) const {
    std::vector<const char*> pointers;
    pointers.reserve(values.size());
    for (const std::string& value : values) pointers.push_back(value.c_str());
    const Handle type = stringType();
    dataset(parent, name, type.get(), type.get(), pointers, nullptr);
  }

  void stringAttribute(hid_t object, const char* name, const std::string& value) const {
    const Handle type = stringType();
    Handle space = check(H5Screate(H5S_SCALAR), H5Sclose, std::string("attribute ") + name);
    Handle attribute = check(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                             H5Aclose, std::string("attribute ") + name);
    const char* text = value.c_str();
    check(H5Awrite(attribute.get(), type.get(), &text), std::string("attribute ") + name);
  }
  /// A 1-D attribute of variable-length strings (h5py reads it as an array of str).
  void stringsAttribute(hid_t object, const char* name, const std::vector<std::string>& values) const {
    std::vector<const char*> pointers;
    pointers.reserve(values.size());
    for (const std::string& value : values) pointers.push_back(value.c_str());
    const Handle type = stringType();
    const hsize_t size = values.size();
    Handle space = check(H5Screate_simple(1, &size, nullptr), H5Sclose, std::string("attribute ") + name);
    Handle attribute = check(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                             H5Aclose, std::string("attribute ") + name);
    if (!values.empty())
      check(H5Awrite(attribute.get(), type.get(), pointers.data()), std::string("attribute ") + name);
  }
  template <class T>
  void scalarAttribute(hid_t object, const char* name, hid_t memoryType, hid_t fileType, T value) const {
    Handle space = check(H5Screate(H5S_SCALAR), H5Sclose, std::string("attribute ") + name);
    Handle attribute = check(H5Acreate2(object, name, fileType, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                             H5Aclose, std::string("attribute ") + name);
    check(H5Awrite(attribute.get(), memoryType, &value), std::string("attribute ") + name);
  }
  void doubleAttribute(hid_t object, const char* name, double value) const {
    scalarAttribute(object, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, value);
  }
  void int64Attribute(hid_t object, const char* name, std::int64_t value) const {
    scalarAttribute(object, name, H5T_NATIVE_INT64, H5T_STD_I64LE, value);
  }

 private:
  fs::path path_;
};

std::string readText(const fs::path& path) {
  const std::vector<char> bytes = readFile(path);
  return std::string(bytes.begin(), bytes.end());
}

/// The cells as numbers, NaN for an empty cell; nothing if one is text.
std::optional<std::vector<double>> numbersOf(const std::vector<std::string>& cells) {
  std::vector<double> numbers;
  numbers.reserve(cells.size());
  for (const std::string& cell : cells) {
    double value = std::numeric_limits<double>::quiet_NaN();
    const char* end = cell.data() + cell.size();
    if (!cell.empty()) {
      const auto [ptr, error] = std::from_chars(cell.data(), end, value);
      if (error != std::errc() || ptr != end) return std::nullopt;
    }
    numbers.push_back(value);
  }
  return numbers;
}

/// The cells as integers of type T; nothing if one is empty, fractional or out of range.
template <class T>
std::optional<std::vector<T>> integersOf(const std::vector<std::string>& cells) {
  std::vector<T> integers;
  integers.reserve(cells.size());
  for (const std::string& cell : cells) {
    T value{};
    const char* end = cell.data() + cell.size();
    const auto [ptr, error] = std::from_chars(cell.data(), end, value);
    if (cell.empty() || error != std::errc() || ptr != end) return std::nullopt;
    integers.push_back(value);
  }
  return integers;
}

/// How a CSV column is written: by its table's column where the file has one, by its
/// cells where not.
struct CsvColumnType {
  enum Kind { ByCells, Int64, UInt32, Text } kind = ByCells;
  std::string units;
};

/// The column table of a CSV file, as the type and unit of a header's column; empty (no
/// function) for a file without one, whose columns go by their cells.
using ColumnLookup = std::function<std::optional<ColumnSpec>(std::string_view)>;

template <class Record>
ColumnLookup columnsIn() {
  return [](std::string_view name) { return findColumn(columnsOf<Record>(), name); };
}

/// The table of a file of fields/ by its group path (fieldGroupPath): the kinds of
/// fields/step-<N>-<kind>.csv and fields/steps.csv; none for any other file.
ColumnLookup fieldColumns(const std::vector<std::string>& path) {
  if (path.size() == 1) return path[0] == "steps" ? columnsIn<FieldStepRow>() : ColumnLookup();
  const std::string& kind = path[1];
  if (kind == "porosity") return columnsIn<PorosityCellRow>();
  if (kind == "grains") return columnsIn<FieldGrainRow>();
  if (kind == "chains") return columnsIn<ForceChainRow>();
  if (kind == "box-forces") return columnsIn<BoxForceRow>();
  return {};
}

/// A column's type and units from its table; a float64 of the table is written as one by
/// its cells (a number or empty in every cell). The table's types hold whatever the cells
/// look like: counts are integers (they index, compare and sum as counts in NumPy and
/// pandas), and names are text even where every name in a file is a digit (box-forces
/// rows of boxes 1-3 only; a field step named 6).
CsvColumnType fromTable(const ColumnSpec& spec) {
  switch (spec.type) {
    case ColumnType::Int64:
    case ColumnType::Int32:
      return {CsvColumnType::Int64, spec.unit};
    case ColumnType::UInt32:
      return {CsvColumnType::UInt32, spec.unit};
    case ColumnType::Text:
      return {CsvColumnType::Text, spec.unit};
    default:
      return {CsvColumnType::ByCells, spec.unit};
  }
}

/// One CSV column as a dataset of `parent`: integers for a column of counts whose every
/// cell is one, strings for a column of names; otherwise float64 where every cell is a
/// number or empty (a count column that is not all integers, a file edited by hand,
/// lands here too; a float that prints as "0" in every row, a force before the pull,
/// stays float64), strings else. Numbers carry units.
void writeColumn(const Writer& writer, hid_t parent, const std::string& name,
                 const std::vector<std::string>& cells, const CsvColumnType& type) {
  const char* units = type.units.empty() ? nullptr : type.units.c_str();
  if (type.kind == CsvColumnType::Int64)
    if (const auto integers = integersOf<std::int64_t>(cells))
      return writer.int64s(parent, name, *integers, units);
  if (type.kind == CsvColumnType::UInt32)
    if (const auto integers = integersOf<std::uint32_t>(cells))
      return writer.uint32s(parent, name, *integers, units);
  if (type.kind != CsvColumnType::Text)
    if (const auto numbers = numbersOf(cells)) return writer.doubles(parent, name, *numbers, units);
  writer.strings(parent, name, cells);
}

/// A CSV file read for the export: its table, and how many of its rows are whole. A
/// file that does not end in a line end was cut mid-row: its last row may be short of
/// digits even with every comma, so it goes as well.
struct CsvFile {
  CsvTable table;
  std::size_t rows = 0;
};

CsvFile readCsv(const std::string& text) {
  CsvFile file{CsvTable::parse(text), 0};
  file.rows = file.table.rowCount();
  if (file.rows > 0 && !text.empty() && text.back() != '\n') --file.rows;
  return file;
}

/// The table's columns as datasets of `parent`, and their names in the CSV's order as
/// the group's `columns` attribute (the datasets themselves list in name order). The
/// columns of the file's table (when it has one) take its types and units; the others
/// (a file without a table, a column the table does not know) go by their cells and take
/// the units of their names' suffixes.
void writeTable(const Writer& writer, hid_t parent, const CsvFile& file, const ColumnLookup& columns) {
  std::vector<std::string> written;
  const std::vector<std::string>& names = file.table.names();
  for (std::size_t c = 0; c < names.size(); ++c) {
    const std::string& name = names[c];
    if (name.empty()) continue;
    std::vector<std::string> cells;
    cells.reserve(file.rows);
    for (std::size_t r = 0; r < file.rows; ++r) cells.push_back(file.table.cellAt(r, c));
    const std::optional<ColumnSpec> spec = columns ? columns(name) : std::nullopt;
    writeColumn(writer, parent, name, cells,
                spec ? fromTable(*spec) : CsvColumnType{CsvColumnType::ByCells, csvColumnUnits(name)});
    written.push_back(name);
  }
  writer.stringsAttribute(parent, "columns", written);
}

/// The columns of a record table that HDF5 writes, as datasets of `parent` in the
/// table's order (a Vector column as its two components); `units` where a column has one.
void writeColumns(const Writer& writer, hid_t parent, const std::vector<ColumnValues>& columns) {
  for (const ColumnValues& column : columns) {
    if (!column.in(kHdf5Column)) continue;
    const char* units = column.unit.empty() ? nullptr : column.unit.c_str();
    switch (column.type) {
      case ColumnType::Float64:
        writer.doubles(parent, column.name, column.numbers, units);
        break;
      case ColumnType::Vector: {
        std::vector<double> x, y;
        x.reserve(column.vectors.size());
        y.reserve(column.vectors.size());
        for (const Vec2& v : column.vectors) x.push_back(v.x), y.push_back(v.y);
        writer.doubles(parent, column.components[0], x, units);
        writer.doubles(parent, column.components[1], y, units);
        break;
      }
      case ColumnType::Int64:
      case ColumnType::Int32:
        writer.int64s(parent, column.name, column.integers, units);
        break;
      case ColumnType::UInt32: {
        std::vector<std::uint32_t> values(column.integers.size());
        for (std::size_t i = 0; i < values.size(); ++i)
          values[i] = static_cast<std::uint32_t>(column.integers[i]);
        writer.uint32s(parent, column.name, values, units);
        break;
      }
      case ColumnType::Text:
        writer.strings(parent, column.name, column.texts);
        break;
    }
  }
}

/// The name of a snapshot's group: its step zero-padded to the width of the snapshot
/// file names, so that name order (h5py's, HDF5's) is step order and so time order.
std::string snapshotGroupName(long step) {
  char name[32];
  std::snprintf(name, sizeof(name), "%0*ld", kSnapshotGroupDigits, step);
  return name;
}

/// A snapshot's row of /snapshot_index.
struct SnapshotRow {
  std::string group;
  std::int64_t step = 0;
  SnapshotTime time;
};

SnapshotRow writeSnapshot(const Writer& writer, hid_t parent, const fs::path& path,
                          const std::map<long, SnapshotTime>& times) {
  const std::vector<char> bytes = readFile(path);
  World world = [&] {
    try {
      return World::deserialize(bytes.data(), bytes.size(), 1);
    } catch (const FormatError& e) {
      throw FormatError(path.string() + ": cannot export this snapshot: " + e.what());
    }
  }();
  const long step = snapshotStateStep(path);
  const std::string name = snapshotGroupName(step);
  Handle group = writer.group(parent, name);
  writer.int64Attribute(group.get(), "step", world.stepCount());
  writer.doubleAttribute(group.get(), "time_s", world.time());
  const auto found = times.find(step);
  SnapshotTime time = found != times.end() ? found->second : SnapshotTime{};  // NaN pull times
  time.time = world.time();
  writer.doubleAttribute(group.get(), "pull_time_s", time.pullTime);
  writer.doubleAttribute(group.get(), "dh_m", time.dh);

  {
    // The bodies in tag order: the snapshot's columns, then their corners.
    const std::vector<SnapshotBody> bodies = snapshotBodies(world);
    std::vector<double> cornerX, cornerY;
    std::vector<std::int64_t> offsets{0};
    for (const SnapshotBody& body : bodies) {
      for (const Vec2& corner : world.worldShape(body.state.tag).vertices) {
        cornerX.push_back(corner.x);
        cornerY.push_back(corner.y);
      }
      offsets.push_back(static_cast<std::int64_t>(cornerX.size()));
    }
    Handle grains = writer.group(group.get(), "grains");
    const hid_t g = grains.get();
    writeColumns(writer, g, columnValues(columnsOf<SnapshotBody>(), bodies));
    writer.int64s(g, "corner_offsets", offsets);
    writer.doubles(g, "corner_x", cornerX, "m");
    writer.doubles(g, "corner_y", cornerY, "m");
  }
  Handle contacts = writer.group(group.get(), "contacts");
  writeColumns(writer, contacts.get(), columnValues(columnsOf<ContactRecord>(), world.contacts()));
  return {name, world.stepCount(), time};
}

/// /snapshot_index: one row per snapshot group in name order (time order), a table like
/// /pullout, so that a reader has every snapshot's step and times without opening its group.
void writeSnapshotIndex(const Writer& writer, hid_t root, std::vector<SnapshotRow> rows) {
  std::sort(rows.begin(), rows.end(),
            [](const SnapshotRow& a, const SnapshotRow& b) { return a.group < b.group; });
  std::vector<std::string> groups;
  std::vector<std::int64_t> steps;
  std::vector<double> time, pullTime, dh;
  for (const SnapshotRow& row : rows) {
    groups.push_back(row.group);
    steps.push_back(row.step);
    time.push_back(row.time.time);
    pullTime.push_back(row.time.pullTime);
    dh.push_back(row.time.dh);
  }
  Handle index = writer.group(root, "snapshot_index");
  const hid_t i = index.get();
  writer.strings(i, "group", groups);
  writer.int64s(i, "step", steps);
  writer.doubles(i, "time_s", time, "s");
  writer.doubles(i, "pull_time_s", pullTime, "s");
  writer.doubles(i, "dh_m", dh, "m");
  writer.stringsAttribute(i, "columns", {"group", "step", "time_s", "pull_time_s", "dh_m"});
}

/// The group path of a table of fields/: step-<N>-<kind>.csv -> {step-<N>, kind},
/// anything else <name>.csv -> {name}.
std::vector<std::string> fieldGroupPath(const std::string& stem) {
  if (stem.starts_with("step-")) {
    const std::size_t dash = stem.find('-', std::strlen("step-"));
    if (dash != std::string::npos && dash + 1 < stem.size())
      return {stem.substr(0, dash), stem.substr(dash + 1)};
  }
  return {stem};
}

std::size_t writeFields(const Writer& writer, hid_t root, const fs::path& folder) {
  std::error_code error;
  if (!fs::is_directory(folder, error)) return 0;
  std::vector<fs::path> tables;
  for (const auto& entry : fs::directory_iterator(folder, error))
    if (entry.is_regular_file(error) && entry.path().extension() == ".csv") tables.push_back(entry.path());
  std::sort(tables.begin(), tables.end());
  Handle fields = writer.group(root, "fields");
  std::map<std::string, Handle> steps;
  for (const fs::path& path : tables) {
    const std::vector<std::string> names = fieldGroupPath(path.stem().string());
    hid_t parent = fields.get();
    if (names.size() == 2) {
      auto it = steps.find(names[0]);
      if (it == steps.end()) it = steps.emplace(names[0], writer.group(fields.get(), names[0])).first;
      parent = it->second.get();
    }
    Handle table = writer.group(parent, names.back());
    writer.stringAttribute(table.get(), "source", "fields/" + path.filename().string());
    writeTable(writer, table.get(), readCsv(readText(path)), fieldColumns(names));
  }
  return tables.size();
}

/// fsync of a file or folder; a failure of the data's fsync is a failed write.
bool syncPath(const fs::path& path, bool folder) {
  const int fd = ::open(path.c_str(), (folder ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) return false;
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  return synced;
}

}  // namespace

Hdf5ExportCounts exportRunHdf5(const fs::path& root, const fs::path& out) {
  std::error_code error;
  if (!fs::is_regular_file(root / "pullout.csv", error))
    throw FileError(root.string() + ": not a pullout run directory (no pullout.csv)");
  if (fs::is_directory(out, error)) throw FileError(out.string() + ": is a folder, not an output file");
  const fs::path folder = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(folder, error)) throw FileError(out.string() + ": its folder does not exist");

  // Everything that can be refused is read before the temporary exists.
  const std::string config = readText(root / "run.toml");
  const CsvFile pullout = readCsv(readText(root / "pullout.csv"));
  const bool hasBoxes = fs::is_regular_file(root / "boxes.csv", error);
  const CsvFile boxes = hasBoxes ? readCsv(readText(root / "boxes.csv")) : CsvFile{};
  const bool hasSummary = fs::is_regular_file(root / "summary.json", error);
  const std::string summary = hasSummary ? readText(root / "summary.json") : std::string();
  const std::vector<fs::path> states = snapshotStatesIn(root);
  const std::map<long, SnapshotTime> times = readSnapshotTimes(root);

  // Failures are exceptions with the file's name, not the library's printed error stack.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const fs::path temporary = folder / (out.filename().string() + "." + std::to_string(::getpid()) + ".tmp");
  const Writer writer(out);
  Hdf5ExportCounts counts;
  try {
    Handle file = writer.check(H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                               H5Fclose, "cannot create " + temporary.string());
    const hid_t f = file.get();
    writer.stringAttribute(f, "polydem_version", polydemProvenance());
    writer.int64Attribute(f, "layout_version", kHdf5LayoutVersion);
    writer.stringAttribute(f, "run_toml", config);
    if (hasSummary) writer.stringAttribute(f, "summary_json", summary);
    writer.stringAttribute(f, "source", root.string());
    {
      Handle group = writer.group(f, "pullout");
      writeTable(writer, group.get(), pullout, columnsIn<DrivenBodyRecord>());
      counts.pulloutRows = pullout.rows;
    }
    if (hasBoxes) {
      Handle group = writer.group(f, "boxes");
      writeTable(writer, group.get(), boxes, columnsIn<SamplingBoxRow>());
      counts.boxRows = boxes.rows;
    }
    counts.fieldTables = writeFields(writer, f, root / "fields");
    {
      Handle snapshots = writer.group(f, "snapshots");
      std::vector<SnapshotRow> rows;
      for (const fs::path& state : states)
        rows.push_back(writeSnapshot(writer, snapshots.get(), state, times));
      writeSnapshotIndex(writer, f, std::move(rows));
      counts.snapshots = states.size();
    }
    writer.check(file.close(), "closing " + temporary.string());
    if (!syncPath(temporary, false)) writer.fail("cannot flush " + temporary.string() + " to disk");
    fs::rename(temporary, out, error);
    if (error) writer.fail("cannot rename " + temporary.string() + ": " + error.message());
    (void)syncPath(folder, true);
  } catch (...) {
    fs::remove(temporary, error);
    throw;
  }
  return counts;
}

void exportColumnsHdf5(const fs::path& out, const std::string& group,
                       const std::vector<ColumnValues>& columns) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const Writer writer(out);
  Handle file = writer.check(H5Fcreate(out.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                             "cannot create it");
  Handle table = writer.group(file.get(), group);
  writeColumns(writer, table.get(), columns);
  writer.check(table.close(), "closing group " + group);
  writer.check(file.close(), "closing it");
}

}  // namespace polydem
