// The column tables (formats/column_table.hpp): each table's names are the headers and
// arrays its formats write, and a column added to a table appears in CSV, VTK and HDF5.
#include "formats/column_table.hpp"
#include "formats/csv_table.hpp"
#include "formats/hdf5_export.hpp"
#include "formats/record_columns.hpp"
#include "formats/scene_columns.hpp"
#include "formats/vtk_snapshot.hpp"
#include "io/files.hpp"
#include "scenario/packing.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace polydem {
namespace {

namespace fs = std::filesystem;

/// The names of the cell arrays of a .vtp file, in the file's order.
std::vector<std::string> cellArrayNames(const std::string& vtp) {
  const std::size_t begin = vtp.find("<CellData");
  const std::size_t end = vtp.find("</CellData>");
  std::vector<std::string> names;
  const std::string cells = vtp.substr(begin, end - begin);
  const std::regex name("Name=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(cells.begin(), cells.end(), name); it != std::sregex_iterator(); ++it)
    names.push_back((*it)[1]);
  return names;
}

/// The names a table gives a format: VTK's own where it has one.
template <class Record>
std::vector<std::string> namesIn(const ColumnTable<Record>& table, ColumnFormat format) {
  std::vector<std::string> names;
  for (const Column<Record>& column : table) {
    if ((column.formats & format) == 0) continue;
    if (format == kVtkColumn) {
      names.push_back(column.vtkName.empty() ? column.name : column.vtkName);
    } else if (column.type == ColumnType::Vector) {
      names.insert(names.end(), column.components.begin(), column.components.end());
    } else {
      names.push_back(column.name);
    }
  }
  return names;
}

std::vector<std::string> split(const std::string& header) { return CsvTable::parse(header).names(); }

/// The dataset names of an HDF5 group, in name order.
std::set<std::string> datasetsOf(const fs::path& file, const std::string& group) {
  std::set<std::string> names;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  const hid_t g = H5Gopen2(f, group.c_str(), H5P_DEFAULT);
  EXPECT_GE(g, 0) << group;
  H5G_info_t info;
  H5Gget_info(g, &info);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char name[256];
    H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof(name), H5P_DEFAULT);
    names.insert(name);
  }
  H5Gclose(g);
  H5Fclose(f);
  return names;
}

/// A dataset of float64 values and its `units` attribute.
std::vector<double> doublesOf(const fs::path& file, const std::string& path, std::string* units) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  const hid_t space = H5Dget_space(d);
  std::vector<double> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  const hid_t attribute = H5Aopen(d, "units", H5P_DEFAULT);
  const hid_t type = H5Aget_type(attribute);
  char* text = nullptr;
  H5Aread(attribute, type, &text);
  *units = text != nullptr ? text : "";
  H5free_memory(text);
  H5Tclose(type);
  H5Aclose(attribute);
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  return values;
}

/// A box (three walls) and two square grains pressed into its floor and each other.
World twoGrainsTouching() {
  World world(WorldSettings{});
  addBox(world, 0.1, 0.1, 0.01);
  const ConvexPolygon square = rectangle({-0.01, -0.01}, {0.01, 0.01});
  world.addGrain(square, {0.04, 0.0099}, 0.0, 2500.0);
  world.addGrain(square, {0.0599, 0.0099}, 0.0, 2500.0);
  world.step();
  return world;
}

TEST(ColumnTables, PulloutNamesAreTheHeaderWritten) {
  const std::vector<std::string> names = namesIn(columnsOf<DrivenBodyRecord>(), kCsvColumn);
  EXPECT_EQ(split(pulloutHeader()), names);
  // The header as pullout.csv has always had it (analysis/force_csv and the goldens read it).
  EXPECT_EQ(pulloutHeader(),
            "time_s,dh_m,force_y_N,force_x_N,plate_contacts,d_force,alpha_deg,alpha_edge_deg,alpha_plate_deg,"
            "alpha_left_deg,alpha_right_deg,wall_left_fx_N,wall_right_fx_N,wall_left_dfx_N,wall_right_dfx_N,"
            "backfill_left_deg,backfill_right_deg,surface_mean_m,heap_height_m,heap_slope_deg");
  DrivenBodyRecord record;
  EXPECT_EQ(split(formatPulloutRow(record)).size(), names.size());
  for (const std::string& alpha : split(kAlphaColumns))
    EXPECT_NE(std::find(names.begin(), names.end(), alpha), names.end()) << alpha;
  // The units are those of the names' suffixes, as the HDF5 export gave them by name.
  for (const Column<DrivenBodyRecord>& column : columnsOf<DrivenBodyRecord>())
    EXPECT_EQ(column.unit, csvColumnUnits(column.name)) << column.name;
}

TEST(ColumnTables, PulloutRowFormatsEveryColumnAsBefore) {
  DrivenBodyRecord r;
  r.time = 0.125;
  r.dh = 1.0 / 3.0;
  r.forceY = 1234.5678912345;
  r.forceX = -2.5;
  r.contacts = 7;
  r.dForce = 0.123456789;
  r.alphaDeg = 45.1234567;
  r.wallLeftFx = 10.0;
  r.heapSlopeDeg = 12.3456789;
  EXPECT_EQ(formatPulloutRow(r),
            "0.125,0.333333333,1234.56789,-2.5,7,0.123457,45.1235,,,,,10,,,,,,,,12.3457");
  EXPECT_EQ(formatAlphaCells(r), "45.1235,,,,");
}

// The scene's tables (formats/scene_columns): each header is its table's names, those
// docs/scenes.md lists, and each row is formatted as the files have always been
// (printf's %.12g, energies %.15g, tags in full, text quoted only where it must be).
TEST(ColumnTables, SceneHeadersComeFromTheirTables) {
  EXPECT_EQ(csvHeader(columnsOf<TrajectoryRow>()), "time_s,tag,x_m,y_m,angle_rad,vx_m_s,vy_m_s,omega_rad_s");
  EXPECT_EQ(csvHeader(columnsOf<SceneContactRow>()),
            "time_s,tag_a,tag_b,overlap_area_m2,point_x_m,point_y_m,normal_x,normal_y,force_n_N,force_t_N");
  EXPECT_EQ(
      csvHeader(columnsOf<EnergyRow>()),
      "time_s,kinetic_translational_J,kinetic_rotational_J,elastic_stored_J,work_gravity_J,work_driven_J,"
      "dissipated_damping_J,dissipated_friction_J,elastic_unreturned_J,balance_J");
  EXPECT_EQ(csvHeader(columnsOf<DrivenRow>()),
            "time_s,tag,x_m,y_m,angle_rad,vx_m_s,vy_m_s,omega_rad_s,force_x_N,force_y_N,torque_N_m");
  EXPECT_EQ(csvHeader(columnsOf<BodyListRow>()),
            "tag,kind,material,mass_kg,moment_of_inertia_kg_m2,area_m2,source");
}

TEST(ColumnTables, SceneRowsAreFormattedAsTheFilesHaveAlwaysBeen) {
  const auto printed = [](const char* format, auto... values) {
    char text[512];
    std::snprintf(text, sizeof(text), format, values...);
    return std::string(text);
  };
  BodyState b;
  b.tag = 4000000000U;
  b.position = {1.0 / 3.0, -2.0 / 7.0};
  b.angle = 1e-17;
  b.velocity = {0.1, -1e300};
  b.angularVelocity = 123456789.123456789;
  b.force = {2.0 / 3.0, 5.0};
  b.torque = -1.0 / 9.0;
  b.mass = 0.017;
  b.momentOfInertia = 3.3e-9;
  b.area = 1.0 / 11.0;
  const double t = 0.1 + 0.2;
  EXPECT_EQ(csvRow(columnsOf<TrajectoryRow>(), TrajectoryRow{t, b}),
            printed("%.12g,%u,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g", t, b.tag, b.position.x, b.position.y,
                    b.angle, b.velocity.x, b.velocity.y, b.angularVelocity));
  const DrivenVelocity v{{0.25, 1.0 / 6.0}, -0.5};
  EXPECT_EQ(
      csvRow(columnsOf<DrivenRow>(), DrivenRow{t, b, v}),
      printed("%.12g,%u,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g", t, b.tag, b.position.x,
              b.position.y, b.angle, v.velocity.x, v.velocity.y, v.angular, b.force.x, b.force.y, b.torque));
  ContactRecord c;
  c.tagA = 3;
  c.tagB = 12;
  c.area = 1.0 / 7.0 * 1e-6;
  c.point = {0.5, 1.0 / 13.0};
  c.normal = {0.6, 0.8};
  c.normalForce = 10.0 / 3.0;
  c.tangentialForce = -1.0 / 17.0;
  EXPECT_EQ(csvRow(columnsOf<SceneContactRow>(), SceneContactRow{t, c}),
            printed("%.12g,%u,%u,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g", t, c.tagA, c.tagB, c.area,
                    c.point.x, c.point.y, c.normal.x, c.normal.y, c.normalForce, c.tangentialForce));
  EnergyBalance e;
  e.kineticTranslational = 1.0 / 3.0;
  e.kineticRotational = 2.0 / 3.0;
  e.elasticStored = 1e-9 / 7.0;
  e.workGravity = 4.0 / 9.0;
  e.workDriven = -1.0 / 11.0;
  e.dissipatedDamping = 0.125;
  e.dissipatedFriction = 1.0 / 13.0;
  e.elasticUnreturned = 1e-12 / 3.0;
  e.initial = 0.5;
  EXPECT_EQ(csvRow(columnsOf<EnergyRow>(), EnergyRow{t, e}),
            printed("%.12g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g", t, e.kineticTranslational,
                    e.kineticRotational, e.elasticStored, e.workGravity, e.workDriven, e.dissipatedDamping,
                    e.dissipatedFriction, e.elasticUnreturned, e.balance()));
  EXPECT_EQ(
      csvRow(columnsOf<BodyListRow>(), BodyListRow{b, "sand", "grains.csv:17"}),
      printed("%u,grain,sand,%.12g,%.12g,%.12g,grains.csv:17", b.tag, b.mass, b.momentOfInertia, b.area));
  BodyState wall = b;
  wall.motion = Motion::Fixed;
  EXPECT_EQ(csvRow(columnsOf<BodyListRow>(), BodyListRow{wall, "steel, cold", "say \"left\""}),
            printed("%u,wall,\"steel, cold\",inf,inf,%.12g,\"say \"\"left\"\"\"", b.tag, b.area));
  wall.motion = Motion::Driven;
  EXPECT_EQ(csvRow(columnsOf<BodyListRow>(), BodyListRow{wall, "m", "s"}),
            printed("%u,driven,m,inf,inf,%.12g,s", b.tag, b.area));
}

TEST(ColumnTables, SnapshotNamesAreTheVtkArraysWritten) {
  const World world = twoGrainsTouching();
  ASSERT_FALSE(world.contacts().empty());
  for (const VtkFormat format : {VtkFormat::Ascii, VtkFormat::Binary}) {
    EXPECT_EQ(cellArrayNames(grainsVtp(world, nullptr, format)),
              namesIn(columnsOf<SnapshotBody>(), kVtkColumn));
    EXPECT_EQ(cellArrayNames(contactsVtp(world, format)), namesIn(columnsOf<ContactRecord>(), kVtkColumn));
  }
  EXPECT_EQ(namesIn(columnsOf<SnapshotBody>(), kVtkColumn),
            (std::vector<std::string>{"velocity", "angular_velocity", "angle", "rotation", "contact_count",
                                      "tag", "motion"}));
  EXPECT_EQ(
      namesIn(columnsOf<ContactRecord>(), kVtkColumn),
      (std::vector<std::string>{"normal_force", "tangential_force", "normal", "area", "tag_a", "tag_b"}));
}

TEST(ColumnTables, SnapshotNamesAreTheHdf5DatasetsWritten) {
  const World world = twoGrainsTouching();
  const fs::path file = fs::temp_directory_path() / ("polydem-columns-" + std::to_string(::getpid()) + ".h5");
  exportColumnsHdf5(file, "grains", columnValues(columnsOf<SnapshotBody>(), snapshotBodies(world)));
  const std::vector<std::string> grains = namesIn(columnsOf<SnapshotBody>(), kHdf5Column);
  EXPECT_EQ(datasetsOf(file, "grains"), std::set<std::string>(grains.begin(), grains.end()));
  // The datasets of /snapshots/<step>/grains as the export has written them, corners aside.
  EXPECT_EQ(datasetsOf(file, "grains"),
            (std::set<std::string>{"tag", "motion", "x", "y", "angle", "vx", "vy", "omega", "area", "mass"}));
  exportColumnsHdf5(file, "contacts", columnValues(columnsOf<ContactRecord>(), world.contacts()));
  EXPECT_EQ(datasetsOf(file, "contacts"),
            (std::set<std::string>{"tag_a", "tag_b", "point_x", "point_y", "normal_x", "normal_y",
                                   "normal_force", "tangential_force", "area"}));
  fs::remove(file);
}

/// The type class of a dataset (H5T_FLOAT, H5T_INTEGER, H5T_STRING).
H5T_class_t typeClassOf(const fs::path& file, const std::string& path) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
  const hid_t type = H5Dget_type(d);
  const H5T_class_t kind = H5Tget_class(type);
  H5Tclose(type);
  H5Dclose(d);
  H5Fclose(f);
  return kind;
}

TEST(ColumnTables, PulloutColumnsAreTheHdf5DatasetsWithTheTablesTypesAndUnits) {
  const fs::path root = fs::temp_directory_path() / ("polydem-columns-run-" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  writeFileAtomically(root / "run.toml", std::string("[run]\n"));
  DrivenBodyRecord record;
  record.contacts = 3;
  record.alphaDeg = 40.0;
  writeFileAtomically(root / "pullout.csv", pulloutHeader() + "\n" + formatPulloutRow(record) + "\n");
  const fs::path file = root / "run.h5";
  EXPECT_EQ(exportRunHdf5(root, file).pulloutRows, 1u);
  const std::vector<std::string> names = namesIn(columnsOf<DrivenBodyRecord>(), kHdf5Column);
  EXPECT_EQ(datasetsOf(file, "pullout"), std::set<std::string>(names.begin(), names.end()));
  for (const Column<DrivenBodyRecord>& column : columnsOf<DrivenBodyRecord>())
    EXPECT_EQ(typeClassOf(file, "pullout/" + column.name),
              column.type == ColumnType::Int64 ? H5T_INTEGER : H5T_FLOAT)
        << column.name;
  std::string units;
  EXPECT_EQ(doublesOf(file, "pullout/alpha_deg", &units), std::vector<double>{40.0});
  EXPECT_EQ(units, "deg");
  fs::remove_all(root);
}

/// A record of a test's own, with a table that gains a column.
struct Probe {
  std::uint32_t id = 0;
  double height = 0.0;
  Vec2 drift;
  double temperature = 0.0;
};

ColumnTable<Probe> probeColumns(bool withTemperature) {
  ColumnTable<Probe> table{
      {"id", "", ColumnType::UInt32, [](const Probe& p) { return p.id; }},
      {"height_m", "m", ColumnType::Float64, [](const Probe& p) { return p.height; }},
      {"drift",
       "m/s",
       ColumnType::Vector,
       [](const Probe& p) { return p.drift; },
       {},
       kEveryFormat,
       {},
       {},
       {"drift_x_m_s", "drift_y_m_s"}},
  };
  // The one line a new column takes:
  if (withTemperature)
    table.push_back(
        {"temperature_K", "K", ColumnType::Float64, [](const Probe& p) { return p.temperature; }});
  return table;
}

TEST(ColumnTables, AColumnAddedToATableAppearsInCsvVtkAndHdf5) {
  const std::vector<Probe> probes{{1, 0.5, {0.1, 0.2}, 293.25}, {2, 0.75, {-0.1, 0.0}, 300.5}};
  const ColumnTable<Probe> before = probeColumns(false);
  const ColumnTable<Probe> after = probeColumns(true);

  // CSV: the header and each row gain the cell.
  EXPECT_EQ(csvHeader(before), "id,height_m,drift_x_m_s,drift_y_m_s");
  EXPECT_EQ(csvHeader(after), "id,height_m,drift_x_m_s,drift_y_m_s,temperature_K");
  EXPECT_EQ(csvRow(after, probes[0]), "1,0.5,0.1,0.2,293.25");
  const CsvTable read = CsvTable::parse(csvHeader(after) + "\n" + csvRow(after, probes[0]) + "\n" +
                                        csvRow(after, probes[1]) + "\n");
  EXPECT_EQ(read.numbers("temperature_K"), (std::vector<double>{293.25, 300.5}));
  EXPECT_EQ(findColumn(after, "temperature_K")->unit, "K");
  EXPECT_FALSE(findColumn(before, "temperature_K"));

  // VTK: one cell array more, read back by VTK itself with its values.
  VtkPolyData data;
  data.points = {{0, 0}, {1, 0}, {1, 1}, {2, 0}, {3, 0}, {3, 1}};
  data.offsets = {3, 6};
  data.scalars = "height_m";
  data.vectors = "drift";
  data.cells = columnValues(before, probes);
  EXPECT_EQ(cellArrayNames(polyDataVtp(data)), (std::vector<std::string>{"id", "height_m", "drift"}));
  data.cells = columnValues(after, probes);
  for (const VtkFormat format : {VtkFormat::Ascii, VtkFormat::Binary}) {
    const std::string vtp = polyDataVtp(data, format);
    EXPECT_EQ(cellArrayNames(vtp), (std::vector<std::string>{"id", "height_m", "drift", "temperature_K"}));
    const fs::path file =
        fs::temp_directory_path() / ("polydem-probe-" + std::to_string(::getpid()) + ".vtp");
    const fs::path dump = file.string() + ".txt";
    writeFileAtomically(file, vtp);
    const std::string command = std::string("/usr/bin/python3 ") + POLYDEM_CHECK_VTP + " vtp " +
                                file.string() +
                                " --polys 2 --cell-array id:1 --cell-array height_m:1 --cell-array drift:3"
                                " --cell-array temperature_K:1 --dump " +
                                dump.string();
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    std::ifstream in(dump);
    std::string header, first, second;
    std::getline(in, header);
    std::getline(in, first);
    std::getline(in, second);
    EXPECT_NE(header.find("temperature_K"), std::string::npos) << header;
    // The cell's last value is its temperature.
    EXPECT_EQ(first.substr(first.rfind(' ') + 1), "293.25") << first;
    EXPECT_EQ(second.substr(second.rfind(' ') + 1), "300.5") << second;
    fs::remove(file);
    fs::remove(dump);
  }

  // HDF5: one dataset more, with its unit.
  const fs::path file = fs::temp_directory_path() / ("polydem-probe-" + std::to_string(::getpid()) + ".h5");
  exportColumnsHdf5(file, "probes", columnValues(before, probes));
  EXPECT_EQ(datasetsOf(file, "probes"),
            (std::set<std::string>{"id", "height_m", "drift_x_m_s", "drift_y_m_s"}));
  exportColumnsHdf5(file, "probes", columnValues(after, probes));
  EXPECT_EQ(datasetsOf(file, "probes"),
            (std::set<std::string>{"id", "height_m", "drift_x_m_s", "drift_y_m_s", "temperature_K"}));
  std::string units;
  EXPECT_EQ(doublesOf(file, "probes/temperature_K", &units), (std::vector<double>{293.25, 300.5}));
  EXPECT_EQ(units, "K");
  fs::remove(file);
}

}  // namespace
}  // namespace polydem
