#include "io/hdf5_export.hpp"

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
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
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

/// A CSV file as columns of cells: header names, then the rows that have every cell.
struct CsvTable {
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> columns;
  std::size_t rows = 0;
};

std::vector<std::string> splitCsvLine(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.emplace_back(
        line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

CsvTable parseCsv(const std::string& text) {
  CsvTable table;
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) return table;
  table.names = splitCsvLine(line);
  table.columns.resize(table.names.size());
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = splitCsvLine(line);
    // A row of another width is the unfinished last row of a killed run.
    if (cells.size() != table.names.size()) continue;
    for (std::size_t c = 0; c < cells.size(); ++c) table.columns[c].push_back(cells[c]);
    ++table.rows;
  }
  // A file that does not end in a line end was cut mid-row: its last row may be short
  // of digits even with every comma, so it goes as well.
  if (table.rows > 0 && !text.empty() && text.back() != '\n') {
    for (std::vector<std::string>& column : table.columns) column.pop_back();
    --table.rows;
  }
  return table;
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

enum class ColumnType { ByCells, Int64, UInt32, Text };

/// The CSV columns whose type is fixed by name, so that it is the same in every run
/// rather than following how the cells happen to look: the counts are integers (they
/// index, compare and sum as counts in NumPy and pandas; tag is uint32 as in
/// /snapshots/<step>/grains), and the names are text even where every name in a file
/// is a digit (box-forces rows of boxes 1-3 only; a field step named 6). Any other
/// column goes by its cells, float64 where all are numbers: a float that prints as "0"
/// in every row (a force before the pull) stays float64.
ColumnType columnType(std::string_view column) {
  static constexpr std::pair<std::string_view, ColumnType> kFixed[] = {
      {"plate_contacts", ColumnType::Int64},
      {"grains", ColumnType::Int64},
      {"grains_counted", ColumnType::Int64},
      {"contacts", ColumnType::Int64},
      {"tag", ColumnType::UInt32},
      {"box", ColumnType::Text},
      {"step", ColumnType::Text},
  };
  for (const auto& [name, type] : kFixed)
    if (column == name) return type;
  return ColumnType::ByCells;
}

/// One CSV column as a dataset of `parent` (columnType): integers for a column of counts
/// whose every cell is one, strings for a column of names; otherwise float64 where every
/// cell is a number or empty (a count column that is not all integers, a file edited by
/// hand, lands here too), strings else. Numbers carry units.
void writeColumn(const Writer& writer, hid_t parent, const std::string& name,
                 const std::vector<std::string>& cells) {
  const char* units = csvColumnUnits(name);
  const ColumnType type = columnType(name);
  if (type == ColumnType::Int64)
    if (const auto integers = integersOf<std::int64_t>(cells))
      return writer.int64s(parent, name, *integers, units);
  if (type == ColumnType::UInt32)
    if (const auto integers = integersOf<std::uint32_t>(cells))
      return writer.uint32s(parent, name, *integers, units);
  if (type != ColumnType::Text)
    if (const auto numbers = numbersOf(cells)) return writer.doubles(parent, name, *numbers, units);
  writer.strings(parent, name, cells);
}

/// The table's columns as datasets of `parent`, and their names in the CSV's order as
/// the group's `columns` attribute (the datasets themselves list in name order).
void writeTable(const Writer& writer, hid_t parent, const CsvTable& table) {
  std::vector<std::string> written;
  for (std::size_t c = 0; c < table.names.size(); ++c) {
    const std::string& name = table.names[c];
    if (name.empty()) continue;
    writeColumn(writer, parent, name, table.columns[c]);
    written.push_back(name);
  }
  writer.stringsAttribute(parent, "columns", written);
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

  std::vector<std::uint32_t> tags = world.tags();
  std::sort(tags.begin(), tags.end());
  std::vector<std::uint32_t> motion;
  std::vector<double> x, y, angle, vx, vy, omega, area, mass, cornerX, cornerY;
  std::vector<std::int64_t> offsets{0};
  for (const std::uint32_t tag : tags) {
    const BodyState body = world.body(tag);
    motion.push_back(static_cast<std::uint32_t>(body.motion));
    x.push_back(body.position.x);
    y.push_back(body.position.y);
    angle.push_back(body.angle);
    vx.push_back(body.velocity.x);
    vy.push_back(body.velocity.y);
    omega.push_back(body.angularVelocity);
    area.push_back(body.area);
    mass.push_back(body.mass);
    for (const Vec2& corner : world.worldShape(tag).vertices) {
      cornerX.push_back(corner.x);
      cornerY.push_back(corner.y);
    }
    offsets.push_back(static_cast<std::int64_t>(cornerX.size()));
  }
  {
    Handle grains = writer.group(group.get(), "grains");
    const hid_t g = grains.get();
    writer.uint32s(g, "tag", tags);
    writer.uint32s(g, "motion", motion);
    writer.doubles(g, "x", x, "m");
    writer.doubles(g, "y", y, "m");
    writer.doubles(g, "angle", angle, "rad");
    writer.doubles(g, "vx", vx, "m/s");
    writer.doubles(g, "vy", vy, "m/s");
    writer.doubles(g, "omega", omega, "rad/s");
    writer.doubles(g, "area", area, "m^2");
    writer.doubles(g, "mass", mass, "kg");
    writer.int64s(g, "corner_offsets", offsets);
    writer.doubles(g, "corner_x", cornerX, "m");
    writer.doubles(g, "corner_y", cornerY, "m");
  }

  std::vector<std::uint32_t> tagA, tagB;
  std::vector<double> px, py, nx, ny, normalForce, tangentialForce, overlap;
  for (const ContactRecord& contact : world.contacts()) {
    tagA.push_back(contact.tagA);
    tagB.push_back(contact.tagB);
    px.push_back(contact.point.x);
    py.push_back(contact.point.y);
    nx.push_back(contact.normal.x);
    ny.push_back(contact.normal.y);
    normalForce.push_back(contact.normalForce);
    tangentialForce.push_back(contact.tangentialForce);
    overlap.push_back(contact.area);
  }
  Handle contacts = writer.group(group.get(), "contacts");
  const hid_t c = contacts.get();
  writer.uint32s(c, "tag_a", tagA);
  writer.uint32s(c, "tag_b", tagB);
  writer.doubles(c, "point_x", px, "m");
  writer.doubles(c, "point_y", py, "m");
  writer.doubles(c, "normal_x", nx, "1");
  writer.doubles(c, "normal_y", ny, "1");
  writer.doubles(c, "normal_force", normalForce, "N");
  writer.doubles(c, "tangential_force", tangentialForce, "N");
  writer.doubles(c, "area", overlap, "m^2");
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
    writeTable(writer, table.get(), parseCsv(readText(path)));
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

const char* csvColumnUnits(std::string_view column) {
  // Longest suffixes first: downflow_m_s is a speed, not metres.
  static constexpr std::pair<std::string_view, const char*> kSuffixes[] = {
      {"_m_s", "m/s"}, {"_rad_s", "rad/s"}, {"_deg", "deg"}, {"_rad", "rad"},
      {"_N", "N"},     {"_m", "m"},         {"_s", "s"},
  };
  for (const auto& [suffix, units] : kSuffixes)
    if (column.ends_with(suffix)) return units;
  return "1";
}

Hdf5ExportCounts exportRunHdf5(const RunDirectory& dir, const fs::path& out) {
  const fs::path& root = dir.root();
  std::error_code error;
  if (!fs::is_regular_file(root / "pullout.csv", error))
    throw FileError(root.string() + ": not a pullout run directory (no pullout.csv)");
  if (fs::is_directory(out, error)) throw FileError(out.string() + ": is a folder, not an output file");
  const fs::path folder = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(folder, error)) throw FileError(out.string() + ": its folder does not exist");

  // Everything that can be refused is read before the temporary exists.
  const std::string config = readText(dir.configPath());
  const CsvTable pullout = parseCsv(readText(root / "pullout.csv"));
  const bool hasBoxes = fs::is_regular_file(root / "boxes.csv", error);
  const CsvTable boxes = hasBoxes ? parseCsv(readText(root / "boxes.csv")) : CsvTable{};
  const bool hasSummary = fs::is_regular_file(root / "summary.json", error);
  const std::string summary = hasSummary ? readText(root / "summary.json") : std::string();
  const std::vector<fs::path> states = dir.snapshotStates();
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
      writeTable(writer, group.get(), pullout);
      counts.pulloutRows = pullout.rows;
    }
    if (hasBoxes) {
      Handle group = writer.group(f, "boxes");
      writeTable(writer, group.get(), boxes);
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

}  // namespace polydem
