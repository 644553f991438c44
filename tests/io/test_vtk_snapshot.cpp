// ParaView snapshots (io/vtk_snapshot): the files are read back with VTK itself
// (tests/io/check_vtp.py through /usr/bin/python3 and python3-vtk9), and what VTK reads
// is compared with the World it was written from: every corner, every cell value, every
// contact line, and the .pvd index of a series.
//
// Size: the tests print bytes per body and per contact (about 360 for the paper's
// grains, 6 to 13 corners, and about 170): a 12000-grain bed is about 4.4 MB of grains
// per snapshot, plus about 4 MB of contacts at two contacts per grain.
#include "io/vtk_snapshot.hpp"

#include "io/files.hpp"
#include "scenario/packing.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace polydem {
namespace {

namespace fs = std::filesystem;

const char* const kPython = "/usr/bin/python3";  // the system one: python3-vtk9 lives there

/// A box with 60 paper-like grains dropped onto the bottom and onto a driven plate
/// rising in the middle, after 0.2 s: contacts between grains, with walls and with the
/// plate. Contact law 100 times softer than the paper's so that 10000 steps suffice.
const World& scene() {
  static const World world = [] {
    WorldSettings settings;
    settings.timeStep = 2e-5;
    settings.contact.normal.youngModulus = 1e7;
    settings.verletSkin = 1e-3;
    World w(settings);
    const double width = 0.1;
    addBox(w, width, 0.3, 0.02);
    w.addDrivenBody(rectangle({0.035, 0.01}, {0.065, 0.016}), {0.0, 0.01});
    RowFillSettings fill;
    fill.grains = 60;
    fill.bottom = 0.03;
    fill.velocityJitter = 0.2;
    addGrainsInRows(w, width, fill);
    w.advance(10000);
    return w;
  }();
  return world;
}

int exitStatus(int systemResult) { return WIFEXITED(systemResult) ? WEXITSTATUS(systemResult) : -1; }

std::string quoted(const std::string& text) { return "'" + text + "'"; }

/// Runs check_vtp.py with `arguments`; its exit status.
int runChecker(const std::string& arguments) {
  const std::string command = std::string(kPython) + " " + quoted(POLYDEM_CHECK_VTP) + " " + arguments;
  return exitStatus(std::system(command.c_str()));
}

/// What check_vtp.py --dump wrote: per cell its points and its named values.
struct DumpedCell {
  std::vector<Vec2> points;
  std::map<std::string, std::vector<double>> values;
};

std::vector<DumpedCell> readDump(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::istringstream header(line);
  std::string word;
  header >> word;
  EXPECT_EQ(word, "cells") << path;
  std::vector<std::pair<std::string, int>> columns;
  while (header >> word) {
    const auto colon = word.find(':');
    columns.emplace_back(word.substr(0, colon), std::stoi(word.substr(colon + 1)));
  }
  std::vector<DumpedCell> cells;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    DumpedCell cell;
    int points = 0;
    row >> points;
    for (int i = 0; i < points; ++i) {
      double x = 0, y = 0, z = 0;
      row >> x >> y >> z;
      EXPECT_EQ(z, 0.0);
      cell.points.push_back({x, y});
    }
    for (const auto& [name, components] : columns) {
      std::vector<double>& values = cell.values[name];
      for (int c = 0; c < components; ++c) {
        double v = 0;
        row >> v;
        values.push_back(v);
      }
    }
    EXPECT_TRUE(row) << "short dump line: " << line;
    cells.push_back(std::move(cell));
  }
  return cells;
}

/// Values go through 9 significant digits: relative error at most 5e-9.
::testing::AssertionResult close(const char* readExpr, const char* exactExpr, double read, double exact) {
  if (std::abs(read - exact) <= 1e-8 * std::abs(exact)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << readExpr << " = " << read << " but " << exactExpr << " = " << exact;
}
#define EXPECT_CLOSE(read, exact) EXPECT_PRED_FORMAT2(close, read, exact)

std::vector<std::uint32_t> sortedTags(const World& world) {
  std::vector<std::uint32_t> tags = world.tags();
  std::sort(tags.begin(), tags.end());
  return tags;
}

class VtkSnapshot : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string probe = std::string(kPython) + " -c 'import vtk' 2>/dev/null";
    vtkAvailable_ = exitStatus(std::system(probe.c_str())) == 0;
  }
  void SetUp() override {
    ASSERT_TRUE(vtkAvailable_) << kPython
                               << " cannot import vtk: install python3-vtk9 (scripts/setup.sh does)";
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ =
        fs::temp_directory_path() / ("polydem-test-vtk-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  std::string path(const std::string& name) const { return (folder_ / name).string(); }

  static inline bool vtkAvailable_ = false;
  fs::path folder_;
};

const char* const kGrainArrays =
    " --cell-array velocity:3 --cell-array angular_velocity:1 --cell-array angle:1 --cell-array rotation:1"
    " --cell-array contact_count:1 --cell-array tag:1 --cell-array motion:1";
const char* const kContactArrays =
    " --cell-array normal_force:1 --cell-array tangential_force:1 --cell-array normal:3"
    " --cell-array area:1 --cell-array tag_a:1 --cell-array tag_b:1";

TEST_F(VtkSnapshot, SceneHasContactsOfEveryKind) {
  const World& world = scene();
  int grainGrain = 0, withWall = 0, withPlate = 0;
  for (const ContactRecord& c : world.contacts()) {
    const Motion a = world.body(c.tagA).motion, b = world.body(c.tagB).motion;
    grainGrain += a == Motion::Dynamic && b == Motion::Dynamic;
    withWall += a == Motion::Fixed || b == Motion::Fixed;
    withPlate += a == Motion::Driven || b == Motion::Driven;
  }
  EXPECT_GT(grainGrain, 10);
  EXPECT_GT(withWall, 0);
  EXPECT_GT(withPlate, 0);
}

// With a reference (the pullout's angles at the start of the pull), rotation is the
// turn since then, 0 for bodies the reference does not hold; angle stays absolute.
TEST_F(VtkSnapshot, RotationIsMeasuredFromTheReference) {
  const World& world = scene();
  RotationReference reference = RotationReference::of(world);
  for (std::size_t i = 0; i < reference.tags.size(); ++i)
    reference.angles[i] -= 0.25 * static_cast<double>(reference.tags[i]);
  writeGrainsVtp(world, path("grains.vtp"), &reference);
  const std::vector<std::uint32_t> tags = sortedTags(world);
  std::size_t corners = 0;
  for (std::uint32_t tag : tags) corners += world.worldShape(tag).vertices.size();
  const std::string arguments = "vtp " + quoted(path("grains.vtp")) + " --polys " +
                                std::to_string(tags.size()) + " --lines 0 --points " +
                                std::to_string(corners) + kGrainArrays + " --dump " +
                                quoted(path("grains.dump"));
  ASSERT_EQ(runChecker(arguments), 0) << arguments;
  const std::vector<DumpedCell> cells = readDump(path("grains.dump"));
  ASSERT_EQ(cells.size(), tags.size());
  for (std::size_t i = 0; i < tags.size(); ++i) {
    SCOPED_TRACE("tag " + std::to_string(tags[i]));
    const BodyState body = world.body(tags[i]);
    const double expected = body.motion == Motion::Dynamic ? 0.25 * static_cast<double>(tags[i]) : 0.0;
    EXPECT_NEAR(cells[i].values.at("rotation")[0], expected, 1e-6);
    EXPECT_CLOSE(cells[i].values.at("angle")[0], body.angle);
  }
}

TEST_F(VtkSnapshot, GrainsFileReadsBackInVtkAsTheWorld) {
  const World& world = scene();
  writeGrainsVtp(world, path("grains.vtp"));
  const std::vector<std::uint32_t> tags = sortedTags(world);
  std::size_t corners = 0;
  for (std::uint32_t tag : tags) corners += world.worldShape(tag).vertices.size();
  const std::string arguments = "vtp " + quoted(path("grains.vtp")) + " --polys " +
                                std::to_string(tags.size()) + " --lines 0 --points " +
                                std::to_string(corners) + kGrainArrays + " --dump " +
                                quoted(path("grains.dump"));
  ASSERT_EQ(runChecker(arguments), 0) << arguments;

  std::map<std::uint32_t, int> contactCount;
  for (const ContactRecord& c : world.contacts()) {
    ++contactCount[c.tagA];
    ++contactCount[c.tagB];
  }
  const std::vector<DumpedCell> cells = readDump(path("grains.dump"));
  ASSERT_EQ(cells.size(), tags.size());
  bool rotationBeyondPi = false;
  std::map<int, int> motions;
  for (std::size_t i = 0; i < tags.size(); ++i) {
    SCOPED_TRACE("tag " + std::to_string(tags[i]));
    const BodyState body = world.body(tags[i]);
    const ConvexPolygon shape = world.worldShape(tags[i]);
    const DumpedCell& cell = cells[i];
    ASSERT_EQ(cell.points.size(), shape.vertices.size());
    for (std::size_t k = 0; k < shape.vertices.size(); ++k) {
      EXPECT_CLOSE(cell.points[k].x, shape.vertices[k].x);
      EXPECT_CLOSE(cell.points[k].y, shape.vertices[k].y);
    }
    EXPECT_EQ(cell.values.at("tag")[0], tags[i]);
    EXPECT_CLOSE(cell.values.at("velocity")[0], body.velocity.x);
    EXPECT_CLOSE(cell.values.at("velocity")[1], body.velocity.y);
    EXPECT_EQ(cell.values.at("velocity")[2], 0.0);
    EXPECT_CLOSE(cell.values.at("angular_velocity")[0], body.angularVelocity);
    EXPECT_CLOSE(cell.values.at("rotation")[0], body.angle);
    EXPECT_CLOSE(cell.values.at("angle")[0], body.angle);
    EXPECT_EQ(cell.values.at("contact_count")[0], contactCount[tags[i]]);
    const int motion = static_cast<int>(cell.values.at("motion")[0]);
    EXPECT_EQ(motion, body.motion == Motion::Dynamic ? 0 : body.motion == Motion::Fixed ? 1 : 2);
    ++motions[motion];
    rotationBeyondPi = rotationBeyondPi || std::abs(cell.values.at("rotation")[0]) > std::numbers::pi;
  }
  EXPECT_EQ(motions[0], 60);
  EXPECT_EQ(motions[1], 3);  // left, bottom, right wall
  EXPECT_EQ(motions[2], 1);  // the plate
  EXPECT_TRUE(rotationBeyondPi) << "the cumulative angle is written unwrapped";

  const auto bytes = fs::file_size(path("grains.vtp"));
  std::cout << "[ size     ] grains.vtp: " << bytes << " bytes for " << tags.size() << " bodies, " << corners
            << " corners: " << bytes / tags.size() << " bytes per body\n";
}

TEST_F(VtkSnapshot, ContactsFileReadsBackInVtkAsTheContactNetwork) {
  const World& world = scene();
  writeContactsVtp(world, path("contacts.vtp"));
  const std::vector<ContactRecord> contacts = world.contacts();
  ASSERT_FALSE(contacts.empty());
  const std::string arguments = "vtp " + quoted(path("contacts.vtp")) + " --polys 0 --lines " +
                                std::to_string(contacts.size()) + kContactArrays + " --dump " +
                                quoted(path("contacts.dump"));
  ASSERT_EQ(runChecker(arguments), 0) << arguments;

  const std::vector<DumpedCell> cells = readDump(path("contacts.dump"));
  ASSERT_EQ(cells.size(), contacts.size());
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const ContactRecord& c = contacts[i];
    SCOPED_TRACE("contact " + std::to_string(c.tagA) + "-" + std::to_string(c.tagB));
    // centre of A -> contact point -> centre of B; a wall's or the plate's end is the contact point
    std::vector<Vec2> expected;
    const BodyState a = world.body(c.tagA), b = world.body(c.tagB);
    if (a.motion == Motion::Dynamic) expected.push_back(a.position);
    expected.push_back(c.point);
    if (b.motion == Motion::Dynamic) expected.push_back(b.position);
    const DumpedCell& cell = cells[i];
    ASSERT_EQ(cell.points.size(), expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) {
      EXPECT_CLOSE(cell.points[k].x, expected[k].x);
      EXPECT_CLOSE(cell.points[k].y, expected[k].y);
    }
    EXPECT_CLOSE(cell.values.at("normal_force")[0], c.normalForce);
    EXPECT_CLOSE(cell.values.at("tangential_force")[0], c.tangentialForce);
    EXPECT_CLOSE(cell.values.at("normal")[0], c.normal.x);
    EXPECT_CLOSE(cell.values.at("normal")[1], c.normal.y);
    EXPECT_EQ(cell.values.at("normal")[2], 0.0);
    EXPECT_CLOSE(cell.values.at("area")[0], c.area);
    EXPECT_EQ(cell.values.at("tag_a")[0], c.tagA);
    EXPECT_EQ(cell.values.at("tag_b")[0], c.tagB);
  }
  const auto bytes = fs::file_size(path("contacts.vtp"));
  std::cout << "[ size     ] contacts.vtp: " << bytes << " bytes for " << contacts.size()
            << " contacts: " << bytes / contacts.size() << " bytes per contact\n";
}

TEST_F(VtkSnapshot, PvdIndexListsTheSeriesAndVtkReadsEveryFile) {
  World world = scene();
  std::vector<std::pair<double, std::string>> grains, contacts;
  std::string entries;
  for (int snapshot = 0; snapshot < 3; ++snapshot) {
    if (snapshot > 0) world.advance(50);
    char name[64];
    std::snprintf(name, sizeof(name), "grains_%06ld.vtp", world.stepCount());
    writeGrainsVtp(world, path(name));
    grains.emplace_back(world.time(), name);
    std::snprintf(name, sizeof(name), "contacts_%06ld.vtp", world.stepCount());
    writeContactsVtp(world, path(name));
    contacts.emplace_back(world.time(), name);
  }
  writePvd(path("grains.pvd"), grains);
  writePvd(path("contacts.pvd"), contacts);
  for (const auto& [series, name] :
       {std::pair{&grains, "grains.pvd"}, std::pair{&contacts, "contacts.pvd"}}) {
    std::string arguments = "pvd " + quoted(path(name));
    for (const auto& [time, file] : *series) {
      char entry[128];
      std::snprintf(entry, sizeof(entry), " --entry %.17g:%s", time, file.c_str());
      arguments += entry;
    }
    EXPECT_EQ(runChecker(arguments), 0) << arguments;
  }
  // and the checker notices a missing entry
  EXPECT_NE(runChecker("pvd " + quoted(path("grains.pvd")) + " --entry 0:grains_000000.vtp"), 0);
}

TEST_F(VtkSnapshot, PvdEscapesFileNamesAndKeepsTimesExact) {
  const std::string text = pvdCollection({{0.1 + 0.2, "a&b<c>.vtp"}});
  EXPECT_NE(text.find("file=\"a&amp;b&lt;c&gt;.vtp\""), std::string::npos) << text;
  EXPECT_NE(text.find("timestep=\"0.30000000000000004\""), std::string::npos) << text;
}

TEST_F(VtkSnapshot, WorldWithoutContactsGivesValidEmptyContactsFile) {
  World world(WorldSettings{});
  addBox(world, 0.1, 0.1, 0.01);
  world.step();
  writeGrainsVtp(world, path("grains.vtp"));
  writeContactsVtp(world, path("contacts.vtp"));
  EXPECT_EQ(
      runChecker("vtp " + quoted(path("grains.vtp")) + " --polys 3 --lines 0 --points 12" + kGrainArrays), 0);
  EXPECT_EQ(
      runChecker("vtp " + quoted(path("contacts.vtp")) + " --polys 0 --lines 0 --points 0" + kContactArrays),
      0);
}

TEST_F(VtkSnapshot, StorageOrderDoesNotChangeTheFiles) {
  const World& world = scene();
  const std::vector<char> state = world.serialize();
  World shuffled = World::deserialize(state.data(), state.size(), 1);
  std::vector<std::uint32_t> order = shuffled.tags();
  std::reverse(order.begin(), order.end());
  std::rotate(order.begin(), order.begin() + 7, order.end());
  shuffled.reorderStorage(order);
  EXPECT_EQ(grainsVtp(shuffled), grainsVtp(world));
  EXPECT_EQ(contactsVtp(shuffled), contactsVtp(world));
}

TEST_F(VtkSnapshot, CheckerRejectsWrongCountsAndDamagedFiles) {
  const World& world = scene();
  writeGrainsVtp(world, path("grains.vtp"));
  const std::string bodies = std::to_string(world.bodyCount());
  EXPECT_EQ(runChecker("vtp " + quoted(path("grains.vtp")) + " --polys " + bodies + kGrainArrays), 0);
  EXPECT_NE(runChecker("vtp " + quoted(path("grains.vtp")) + " --polys " + bodies + "1"), 0);
  EXPECT_NE(runChecker("vtp " + quoted(path("grains.vtp")) + " --lines 1"), 0);
  EXPECT_NE(runChecker("vtp " + quoted(path("grains.vtp")) + " --cell-array velocity:2"), 0);
  EXPECT_NE(runChecker("vtp " + quoted(path("grains.vtp")) + " --cell-array velocity:3"),
            0);  // others unnamed
  const std::string text = grainsVtp(world);
  writeFileAtomically(path("truncated.vtp"), text.substr(0, text.size() / 2));
  EXPECT_NE(runChecker("vtp " + quoted(path("truncated.vtp"))), 0);
}

}  // namespace
}  // namespace polydem
