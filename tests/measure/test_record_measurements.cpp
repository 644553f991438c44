// The measurements as computes on triggers (measure/record_measurements.hpp): each mark
// of a trigger fires once, also across a resume; the friction coefficient is the World's
// (a scene and a pullout are measured alike); a compute added by a caller runs after the
// standard ones on its own trigger; the steps written are listed for the figures.
#include "measure/record_measurements.hpp"

#include "formats/csv_table.hpp"
#include "formats/measurement_columns.hpp"
#include "geometry/convex_polygon.hpp"
#include "measure/sampling_boxes.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace polydem {
namespace {

namespace fs = std::filesystem;

TEST(Trigger, EachMarkFiresOnceAtTheFirstRecordAtOrPastIt) {
  const Trigger steps = Trigger::dhCrossing({{"I", 0.001}, {"II", 0.003}});
  EXPECT_TRUE(steps.fired(-1.0, 0.0).empty());
  ASSERT_EQ(steps.fired(0.0, 0.0012).size(), 1u);
  EXPECT_EQ(steps.fired(0.0, 0.0012)[0].name, "I");
  EXPECT_TRUE(steps.fired(0.0012, 0.0025).empty());
  // A record that jumps past both marks fires both, in order.
  const std::vector<TriggerMark> both = steps.fired(0.0, 0.004);
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].name, "I");
  EXPECT_EQ(both[1].name, "II");
  // A resumed run knows its last record's dh: what it passed does not fire again.
  EXPECT_TRUE(steps.fired(0.004, 0.005).empty());

  const Trigger start = Trigger::pullStart();
  EXPECT_EQ(start.fired(-1.0, 0.0).size(), 1u);
  EXPECT_TRUE(start.fired(-1.0, -0.001).empty());  // the plate settling before the pull
  EXPECT_TRUE(start.fired(0.0, 0.001).empty());
  EXPECT_EQ(Trigger::everyRecord().fired(0.5, 0.6).size(), 1u);
}

/// Four grains sliding along a floor (friction mobilised at their contacts), a plate above.
World smallBed(double friction) {
  WorldSettings settings;
  settings.gravity = {0.0, -9.81};
  settings.timeStep = 2.5e-6;
  settings.contact.tangential.friction = friction;
  World world(settings);
  world.addWall(rectangle({-0.01, -0.02}, {0.41, 0.002}));  // its contacts inside box b
  world.addDrivenBody(rectangle({0.15, 0.1}, {0.25, 0.11}), {0.0, 0.01});
  const ConvexPolygon square = rectangle({-0.01, -0.01}, {0.01, 0.01});
  for (double x : {0.17, 0.195, 0.22}) world.addGrain(square, {x, 0.0121}, 0.0, 2000.0, {0.05, 0.0});
  world.advance(10000);  // landed (after a few bounces) and sliding
  return world;
}

class RecordMeasurementsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() / ("polydem_record_measurements_" + std::to_string(::getpid()));
    fs::remove_all(folder_);
    settings_.boxWidth = 0.4;
    settings_.plateWidth = 0.1;
    settings_.meanRadius = 0.01;
    settings_.analysis.fieldStepsDh = {0.001, 0.003};
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(folder_, ignored);
  }
  static std::uint32_t plateOf(const World& world) {
    for (std::uint32_t tag : world.tags())
      if (world.body(tag).motion == Motion::Driven) return tag;
    ADD_FAILURE() << "no driven body";
    return 0;
  }
  fs::path folder_;
  RecordSettings settings_;
};

TEST_F(RecordMeasurementsTest, FrictionIsTheWorldsContactLaw) {
  const World world = smallBed(0.3);
  const std::uint32_t plate = plateOf(world);
  EXPECT_EQ(grainFriction(world), 0.3);
  RecordMeasurements measurements(settings_, folder_);
  DrivenBodyRecord record;
  measurements.measure(world, plate, record, 0.01);
  const std::vector<std::string> rows = measurements.takeBoxRows();
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kBoxCount));
  // Box b (the bottom, where the grains are) as the statistics give it with mu = 0.3.
  const auto boxes = samplingBoxes(settings_, world, plate);
  EXPECT_EQ(rows[4], formatBoxRow(0.0, 0.0, "b", boxStatistics(boxes[4].second, world, 0.3)));
  EXPECT_NE(rows[4], formatBoxRow(0.0, 0.0, "b", boxStatistics(boxes[4].second, world, 0.6)));
}

/// Counts its calls and what the standard computes had filled by then.
class CountingCompute final : public RecordCompute {
 public:
  std::string_view name() const override { return "counting"; }
  const Trigger& trigger() const override { return trigger_; }
  void compute(const RecordContext& context, const TriggerMark& mark) override {
    marks.push_back(mark.name);
    wallsFilled =
        wallsFilled || !std::isnan(context.record.wallLeftFx) || !std::isnan(context.record.surfaceMean);
  }
  std::vector<std::string> marks;
  bool wallsFilled = false;

 private:
  Trigger trigger_ = Trigger::dhCrossing({{"half", 0.002}});
};

TEST_F(RecordMeasurementsTest, AnAddedComputeRunsOnItsTriggerAfterTheStandardOnes) {
  const World world = smallBed(0.5);
  const std::uint32_t plate = plateOf(world);
  RecordMeasurements measurements(settings_, folder_);
  auto counting = std::make_unique<CountingCompute>();
  CountingCompute* seen = counting.get();
  measurements.add(std::move(counting));
  for (double dh : {0.0, 0.001, 0.0015, 0.0021, 0.0035}) {
    DrivenBodyRecord record;
    record.dh = dh;
    measurements.measure(world, plate, record, 0.01);
  }
  EXPECT_EQ(seen->marks, std::vector<std::string>{"half"});
  EXPECT_TRUE(seen->wallsFilled);  // the surfaces are measured before it
  // The steps written, for the figures: the pull start, then I and II, once each.
  const std::vector<FieldStep> steps = measurements.takeFieldSteps();
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[0].name, kPullStartStep);
  EXPECT_EQ(steps[1].name, "I");
  EXPECT_EQ(steps[2].name, "II");
  EXPECT_EQ(steps[2].dh, 0.0035);
  EXPECT_TRUE(measurements.takeFieldSteps().empty());
  // The pull start's grains and roses; every step's fields and its row of steps.csv.
  EXPECT_TRUE(fs::exists(folder_ / "step-0-grains.csv"));
  EXPECT_TRUE(fs::exists(folder_ / "step-0-box-forces.csv"));
  for (const char* kind : {"porosity", "grains", "chains", "box-forces"})
    EXPECT_TRUE(fs::exists(folder_ / ("step-II-" + std::string(kind) + ".csv"))) << kind;
  const CsvTable index = CsvTable::read(folder_ / "steps.csv");
  ASSERT_EQ(index.rowCount(), 2u);
  EXPECT_EQ(index.cell(1, "step"), "II");
  EXPECT_EQ(index.number(1, "dh_m"), 0.0035);
}

TEST_F(RecordMeasurementsTest, AResumedRunWritesNoStepItAlreadyPassed) {
  const World world = smallBed(0.5);
  RecordMeasurements resumed(settings_, folder_, /*lastDh=*/0.0012);
  DrivenBodyRecord record;
  record.dh = 0.0013;
  resumed.measure(world, plateOf(world), record, 0.01);
  EXPECT_TRUE(resumed.takeFieldSteps().empty());
  EXPECT_FALSE(fs::exists(folder_ / "step-I-grains.csv"));
  EXPECT_FALSE(fs::exists(folder_ / "step-0-grains.csv"));
}

/// The first line of a file, and its other lines.
std::vector<std::string> linesOf(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// Every line of a file written from `Row`'s table: its header is the table's names,
/// each row has a cell per name.
template <class Row>
void expectWrittenFrom(const fs::path& path) {
  const std::vector<std::string> lines = linesOf(path);
  ASSERT_GE(lines.size(), 2u) << path;
  std::vector<std::string> names;
  for (const ColumnValues& column : columnValues(columnsOf<Row>(), std::vector<Row>{})) {
    const std::vector<std::string> own = tableNames(column);
    names.insert(names.end(), own.begin(), own.end());
  }
  EXPECT_EQ(CsvTable::parse(lines[0]).names(), names) << path;
  EXPECT_EQ(lines[0], csvHeader(columnsOf<Row>())) << path;
  EXPECT_EQ(CsvTable::parse(lines[0] + "\n" + lines[1] + "\n").rowCount(), 1u) << path << ": " << lines[1];
}

TEST_F(RecordMeasurementsTest, EachFileIsWrittenFromItsColumnTable) {
  const World world = smallBed(0.3);
  const std::uint32_t plate = plateOf(world);
  RecordMeasurements measurements(settings_, folder_);
  for (double dh : {0.0, 0.0012}) {
    DrivenBodyRecord record;
    record.dh = dh;
    measurements.measure(world, plate, record, 0.01);
  }
  // boxes.csv: the header the run directory is given, and rows of as many cells.
  EXPECT_EQ(kBoxesHeader, csvHeader(columnsOf<SamplingBoxRow>()));
  const std::vector<std::string> rows = measurements.takeBoxRows();
  ASSERT_EQ(rows.size(), 2u * kBoxCount);
  std::string boxes = kBoxesHeader + "\n";
  for (const std::string& row : rows) boxes += row + "\n";
  EXPECT_EQ(CsvTable::parse(boxes).rowCount(), rows.size());
  EXPECT_EQ(CsvTable::parse(boxes).names().size(), columnsOf<SamplingBoxRow>().size());

  expectWrittenFrom<FieldGrainRow>(folder_ / "step-0-grains.csv");
  expectWrittenFrom<BoxForceRow>(folder_ / "step-0-box-forces.csv");
  expectWrittenFrom<PorosityCellRow>(folder_ / "step-I-porosity.csv");
  expectWrittenFrom<FieldGrainRow>(folder_ / "step-I-grains.csv");
  expectWrittenFrom<ForceChainRow>(folder_ / "step-I-chains.csv");
  expectWrittenFrom<BoxForceRow>(folder_ / "step-I-box-forces.csv");
  expectWrittenFrom<FieldStepRow>(folder_ / "steps.csv");
}

TEST(CsvTable, ColumnsByNameAndRowsOfTheHeadersWidthOnly) {
  const CsvTable table = CsvTable::parse("a,b,c\n1,2,3\n4,,x\n7,8\n");
  EXPECT_EQ(table.rowCount(), 2u);  // the row cut short is left out
  EXPECT_EQ(table.number(0, "c"), 3.0);
  EXPECT_TRUE(std::isnan(table.number(1, "b")));  // empty
  EXPECT_TRUE(std::isnan(table.number(1, "c")));  // not a number
  EXPECT_TRUE(std::isnan(table.number(0, "d")));  // no such column
  EXPECT_EQ(table.cell(1, "c"), "x");
  EXPECT_FALSE(table.has("d"));
  EXPECT_TRUE(CsvTable::read("/nonexistent/polydem.csv").names().empty());
}

}  // namespace
}  // namespace polydem
