// The tables of boxes.csv and fields/ (formats/measurement_columns.hpp): their headers
// and rows are the files' as they have always been written (printf's digits, empty cells
// where a reading is not measurable), and the HDF5 export types and units their columns
// from the tables, whatever the cells look like; a CSV without a table goes by its cells.
#include "formats/csv_table.hpp"
#include "formats/hdf5_export.hpp"
#include "formats/measurement_columns.hpp"
#include "formats/record_columns.hpp"
#include "io/files.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace polydem {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class... Values>
std::string printed(const char* format, Values... values) {
  char text[512];
  std::snprintf(text, sizeof(text), format, values...);
  return text;
}

TEST(MeasurementColumns, HeadersAreTheFilesAsTheyHaveAlwaysBeen) {
  EXPECT_EQ(csvHeader(columnsOf<SamplingBoxRow>()),
            "time_s,dh_m,box,grains,grains_counted,coordination_number,porosity,contacts,"
            "phi_deg,elongation,major_axis_N,mu_eff,downflow_m_s");
  EXPECT_EQ(csvHeader(columnsOf<PorosityCellRow>()), "x_m,y_m,porosity");
  EXPECT_EQ(csvHeader(columnsOf<FieldGrainRow>()), "tag,x_m,y_m,vy_relative,rotation_rad,contacts");
  EXPECT_EQ(csvHeader(columnsOf<ForceChainRow>()),
            "xa_m,ya_m,x_contact_m,y_contact_m,xb_m,yb_m,normal_force_N");
  EXPECT_EQ(csvHeader(columnsOf<BoxForceRow>()), "box,fx_N,fy_N");
  EXPECT_EQ(csvHeader(columnsOf<FieldStepRow>()), "step,nominal_dh_m,dh_m,time_s");
}

// The printf formats the writers used before the tables, cell for cell.
TEST(MeasurementColumns, RowsAreFormattedAsTheFilesHaveAlwaysBeen) {
  SamplingBoxRow box{0.1 + 0.2, 1.0 / 3.0, "c",        17,         12,          3.14159265, 0.123456789,
                     9,         172.65312, 1.23456789, 12.0489123, 0.508785123, 1.0 / 7.0};
  EXPECT_EQ(csvRow(columnsOf<SamplingBoxRow>(), box),
            printed("%.9g,%.9g,%s,%zu,%zu,%.6g,%.6g,%zu,%.6g,%.6g,%.6g,%.6g,%.6g", box.time, box.dh, "c",
                    std::size_t{17}, std::size_t{12}, box.coordinationNumber, box.porosity, std::size_t{9},
                    box.phiDeg, box.elongation, box.majorAxis, box.effectiveFriction, box.downflow));
  // Not measurable: the elongation (undefined, or infinite on one line) and mu_eff are
  // empty cells; any other NaN prints as printf prints it.
  box.elongation = kInf;
  box.effectiveFriction = kNaN;
  box.phiDeg = kNaN;
  EXPECT_EQ(csvRow(columnsOf<SamplingBoxRow>(), box),
            printed("%.9g,%.9g,c,17,12,%.6g,%.6g,9,nan,,%.6g,,%.6g", box.time, box.dh, box.coordinationNumber,
                    box.porosity, box.majorAxis, box.downflow));

  const PorosityCellRow cell{{0.0125, 1.0 / 3.0}, 0.4142135}, masked{{0.0125, 0.5}, kNaN};
  EXPECT_EQ(csvRow(columnsOf<PorosityCellRow>(), cell),
            printed("%.6g,%.6g,%.6g", 0.0125, 1.0 / 3.0, 0.4142135));
  EXPECT_EQ(csvRow(columnsOf<PorosityCellRow>(), masked), "0.0125,0.5,");

  FieldGrainRow grain{4000000000U, {1.0 / 3.0, 2.0 / 7.0}, -1.0 / 9.0, 0.123456789012, 5};
  EXPECT_EQ(csvRow(columnsOf<FieldGrainRow>(), grain),
            printed("%u,%.9g,%.9g,%.6g,%.9g,%zu", grain.tag, grain.position.x, grain.position.y,
                    grain.vyRelative, grain.rotation, std::size_t{5}));
  grain.rotation = kNaN;  // a grain the rotation reference does not hold
  EXPECT_EQ(csvRow(columnsOf<FieldGrainRow>(), grain),
            printed("%u,%.9g,%.9g,%.6g,,5", grain.tag, grain.position.x, grain.position.y, grain.vyRelative));

  const ForceChainRow chain{{0.1, 1.0 / 3.0}, {0.2, 2.0 / 3.0}, {0.3, 1.0 / 7.0}, 1234.56789};
  EXPECT_EQ(csvRow(columnsOf<ForceChainRow>(), chain),
            printed("%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g", 0.1, 1.0 / 3.0, 0.2, 2.0 / 3.0, 0.3, 1.0 / 7.0,
                    1234.56789));

  const BoxForceRow force{"1", {-2.0 / 3.0, 1e-12 / 7.0}};
  EXPECT_EQ(csvRow(columnsOf<BoxForceRow>(), force), printed("1,%.9g,%.9g", -2.0 / 3.0, 1e-12 / 7.0));

  const FieldStepRow step{"III", 0.03, 0.0300125, 1.0 / 3.0};
  EXPECT_EQ(csvRow(columnsOf<FieldStepRow>(), step),
            printed("III,%.9g,%.9g,%.9g", 0.03, 0.0300125, 1.0 / 3.0));
}

/// A dataset's type class (H5T_FLOAT, H5T_INTEGER, H5T_STRING), its size in bytes, its
/// sign, and its `units` attribute ("" without one).
struct DatasetType {
  H5T_class_t kind = H5T_NO_CLASS;
  std::size_t size = 0;
  bool isSigned = false;
  std::string units;
};

DatasetType typeOf(const fs::path& file, const std::string& path) {
  DatasetType type;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  if (d < 0) {
    H5Fclose(f);
    return type;
  }
  const hid_t t = H5Dget_type(d);
  type.kind = H5Tget_class(t);
  type.size = H5Tget_size(t);
  type.isSigned = type.kind == H5T_INTEGER && H5Tget_sign(t) == H5T_SGN_2;
  H5Tclose(t);
  if (H5Aexists(d, "units") > 0) {
    const hid_t attribute = H5Aopen(d, "units", H5P_DEFAULT);
    const hid_t text = H5Aget_type(attribute);
    char* value = nullptr;
    H5Aread(attribute, text, &value);
    type.units = value != nullptr ? value : "";
    H5free_memory(value);
    H5Tclose(text);
    H5Aclose(attribute);
  }
  H5Dclose(d);
  H5Fclose(f);
  return type;
}

/// The dataset type a table's column must have in the export.
template <class Row>
void expectTypesOfTable(const fs::path& file, const std::string& group) {
  for (const Column<Row>& column : columnsOf<Row>()) {
    std::vector<std::string> names{column.name};
    if (column.type == ColumnType::Vector) names = {column.components[0], column.components[1]};
    for (const std::string& name : names) {
      const DatasetType type = typeOf(file, group + "/" + name);
      switch (column.type) {
        case ColumnType::Int64:
          EXPECT_EQ(type.kind, H5T_INTEGER) << group << "/" << name;
          EXPECT_EQ(type.size, 8u) << group << "/" << name;
          EXPECT_TRUE(type.isSigned) << group << "/" << name;
          break;
        case ColumnType::UInt32:
          EXPECT_EQ(type.kind, H5T_INTEGER) << group << "/" << name;
          EXPECT_EQ(type.size, 4u) << group << "/" << name;
          EXPECT_FALSE(type.isSigned) << group << "/" << name;
          break;
        case ColumnType::Text:
          EXPECT_EQ(type.kind, H5T_STRING) << group << "/" << name;
          break;
        default:
          EXPECT_EQ(type.kind, H5T_FLOAT) << group << "/" << name;
          EXPECT_EQ(type.size, 8u) << group << "/" << name;
      }
      // Units as the export has always given them: by the name's suffix, none for text.
      EXPECT_EQ(type.units, column.type == ColumnType::Text ? "" : column.unit) << group << "/" << name;
      if (column.type != ColumnType::Text) {
        EXPECT_EQ(column.unit, csvColumnUnits(name)) << name;
      }
    }
  }
}

class MeasurementColumnsExport : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("polydem-measurement-columns-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "fields");
    writeFileAtomically(root_ / "run.toml", std::string("[run]\n"));
    writeFileAtomically(root_ / "pullout.csv", pulloutHeader() + "\n" + formatPulloutRow({}) + "\n");
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(root_, ignored);
  }
  /// `rows` under `Row`'s header, as the run writes the file.
  template <class Row>
  void write(const fs::path& path, const std::vector<Row>& rows) {
    std::string text = csvHeader(columnsOf<Row>()) + "\n";
    for (const Row& row : rows) text += csvRow(columnsOf<Row>(), row) + "\n";
    writeFileAtomically(root_ / path, text);
  }
  fs::path root_;
};

// Cells that by themselves would read as float64 everywhere: boxes named "1" and "2" only,
// counts and tags that are whole numbers, a step named "6". The tables make the boxes
// and steps strings, the counts int64 and the tags uint32.
TEST_F(MeasurementColumnsExport, TheTypesOfBoxesAndFieldsComeFromTheirTables) {
  write<SamplingBoxRow>("boxes.csv", {{0.0, 0.0, "1", 3, 2, 2.5, 0.25, 4, 0.0, 2.0, 1.0, 0.5, 0.0},
                                      {0.0, 0.0, "2", 0, 0, 0.0, 1.0, 0, 0.0, kNaN, 0.0, kNaN, 0.0}});
  write<PorosityCellRow>("fields/step-I-porosity.csv", {{{0.005, 0.005}, 0.5}, {{0.015, 0.005}, kNaN}});
  write<FieldGrainRow>("fields/step-I-grains.csv",
                       {{7, {0.1, 0.2}, 1.0, 0.0, 2}, {8, {0.3, 0.4}, 0.0, kNaN, 0}});
  write<ForceChainRow>("fields/step-I-chains.csv", {{{0.0, 0.0}, {1.0, 1.0}, {2.0, 2.0}, 3.0}});
  write<BoxForceRow>("fields/step-I-box-forces.csv", {{"1", {3.0, -4.0}}, {"1", {-3.0, 4.0}}});
  write<FieldStepRow>("fields/steps.csv", {{"6", 0.01, 0.01, 1.0}});
  // A table of fields/ that polydem does not write: its columns go by their cells, so
  // its whole numbers are float64 even under a name a table gives a count, and a
  // column of words is strings.
  writeFileAtomically(root_ / "fields/extra.csv", std::string("grains,box,note\n3,1,a\n4,2,b\n"));

  const fs::path file = root_ / "run.h5";
  const Hdf5ExportCounts counts = exportRunHdf5(root_, file);
  EXPECT_EQ(counts.boxRows, 2u);
  EXPECT_EQ(counts.fieldTables, 6u);

  expectTypesOfTable<SamplingBoxRow>(file, "boxes");
  expectTypesOfTable<PorosityCellRow>(file, "fields/step-I/porosity");
  expectTypesOfTable<FieldGrainRow>(file, "fields/step-I/grains");
  expectTypesOfTable<ForceChainRow>(file, "fields/step-I/chains");
  expectTypesOfTable<BoxForceRow>(file, "fields/step-I/box-forces");
  expectTypesOfTable<FieldStepRow>(file, "fields/steps");
  // The cases the tables decide, by name.
  EXPECT_EQ(typeOf(file, "boxes/box").kind, H5T_STRING);
  EXPECT_EQ(typeOf(file, "boxes/grains").kind, H5T_INTEGER);
  EXPECT_EQ(typeOf(file, "boxes/contacts").units, "1");
  EXPECT_EQ(typeOf(file, "fields/step-I/box-forces/box").kind, H5T_STRING);
  EXPECT_EQ(typeOf(file, "fields/step-I/grains/tag").size, 4u);
  EXPECT_EQ(typeOf(file, "fields/steps/step").kind, H5T_STRING);
  EXPECT_EQ(typeOf(file, "fields/extra/grains").kind, H5T_FLOAT);
  EXPECT_EQ(typeOf(file, "fields/extra/box").kind, H5T_FLOAT);
  EXPECT_EQ(typeOf(file, "fields/extra/note").kind, H5T_STRING);
}

// A count column that is not all whole numbers (a file edited by hand) is float64, and
// one with a word in it strings: the table's type holds where the cells allow it.
TEST_F(MeasurementColumnsExport, ACountOfAFileEditedByHandFallsToItsCells) {
  writeFileAtomically(
      root_ / "fields/step-II-grains.csv",
      std::string("tag,x_m,y_m,vy_relative,rotation_rad,contacts\n1,0,0,0,,2.5\n2,0,0,0,,3\n"));
  writeFileAtomically(root_ / "fields/steps.csv",
                      std::string("step,nominal_dh_m,dh_m,time_s\nI,0.1,0.1,x\n"));
  const fs::path file = root_ / "run.h5";
  exportRunHdf5(root_, file);
  EXPECT_EQ(typeOf(file, "fields/step-II/grains/contacts").kind, H5T_FLOAT);
  EXPECT_EQ(typeOf(file, "fields/step-II/grains/contacts").units, "1");
  EXPECT_EQ(typeOf(file, "fields/step-II/grains/tag").kind, H5T_INTEGER);
  EXPECT_EQ(typeOf(file, "fields/step-II/grains/rotation_rad").kind, H5T_FLOAT);
  EXPECT_EQ(typeOf(file, "fields/steps/time_s").kind, H5T_STRING);
}

}  // namespace
}  // namespace polydem
