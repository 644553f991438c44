// ParaView snapshots (formats/vtk_snapshot): the files are read back with VTK itself
// (tests/formats/check_vtp.py through /usr/bin/python3 and python3-vtk9), and what VTK reads
// is compared with the World it was written from: every corner, every cell value, every
// contact line, and the .pvd index of a series.
//
// Both encodings are read back by VTK; the binary one (appended, zlib) exactly, and its
// appended section is also decoded here by the file format's rules (block header, zlib
// blocks) to hold every double bit for bit.
//
// Size: the tests print bytes per body and per contact (ASCII: about 360 for the paper's
// grains, 6 to 13 corners, and about 170; binary about 230 and 110). The bench's
// 12000-grain bed measured 4.6 MB of grains and 3.4 MB of contacts per snapshot in
// ASCII, 2.4 MB and 1.5 MB binary.
#include "formats/vtk_snapshot.hpp"

#include "io/files.hpp"
#include "scenario/packing.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <regex>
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
    DepositSettings fill;
    fill.grains = 60;
    fill.right = width;
    fill.bottom = 0.03;
    fill.velocityJitter = 0.2;
    addGrainsInRows(w, fill, 5000.0);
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

/// The format a test writes; binary values must read back exactly, ASCII ones within 9 digits.
VtkFormat gFormat = VtkFormat::Binary;
::testing::AssertionResult asWritten(const char* readExpr, const char* exactExpr, double read, double exact) {
  if (gFormat == VtkFormat::Ascii) return close(readExpr, exactExpr, read, exact);
  if (std::bit_cast<std::uint64_t>(read) == std::bit_cast<std::uint64_t>(exact))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << readExpr << " = " << read << " is not bit for bit " << exactExpr << " = " << exact;
}
#define EXPECT_AS_WRITTEN(read, exact) EXPECT_PRED_FORMAT2(asWritten, read, exact)

const char* formatName(VtkFormat format) { return format == VtkFormat::Binary ? "binary" : "ascii"; }

/// One DataArray of a binary file, decoded by the VTK XML file format's rules.
struct DecodedArray {
  std::string type;
  int components = 0;
  std::vector<std::uint64_t> header;  ///< nblocks, blocksize, lastblocksize, compressed sizes
  std::string bytes;                  ///< the data, uncompressed
  template <class T>
  std::vector<T> as() const {
    EXPECT_EQ(bytes.size() % sizeof(T), 0u);
    std::vector<T> values(bytes.size() / sizeof(T));
    std::memcpy(values.data(), bytes.data(), values.size() * sizeof(T));
    return values;
  }
};

/// Every array of a binary .vtp by name: the XML up to <AppendedData encoding="raw">, whose
/// data starts after the '_'; each array at its offset from there is a UInt64 header
/// [nblocks][blocksize][lastblocksize][compressed size of each block], then the blocks.
std::map<std::string, DecodedArray> decodeAppended(const std::string& file) {
  std::map<std::string, DecodedArray> arrays;
  const std::size_t section = file.find("<AppendedData encoding=\"raw\">");
  EXPECT_NE(section, std::string::npos);
  if (section == std::string::npos) return arrays;
  const std::size_t data = file.find('_', section) + 1;
  const std::string xml = file.substr(0, section);
  EXPECT_NE(xml.find("header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  const std::regex element(
      "<DataArray type=\"(\\w+)\" Name=\"(\\w+)\" NumberOfComponents=\"(\\d+)\" format=\"appended\" "
      "offset=\"(\\d+)\"/>");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), element); it != std::sregex_iterator(); ++it) {
    DecodedArray array;
    array.type = (*it)[1];
    array.components = std::stoi((*it)[3]);
    std::size_t at = data + std::stoul((*it)[4]);
    auto word = [&] {
      std::uint64_t value = 0;
      std::memcpy(&value, file.data() + at, sizeof(value));
      at += sizeof(value);
      return value;
    };
    const std::uint64_t blocks = word(), blockSize = word(), lastSize = word();
    array.header = {blocks, blockSize, lastSize};
    for (std::uint64_t b = 0; b < blocks; ++b) array.header.push_back(word());
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const std::uint64_t expected = b + 1 == blocks && lastSize != 0 ? lastSize : blockSize;
      std::string block(expected, '\0');
      uLongf length = static_cast<uLongf>(expected);
      const std::uint64_t compressed = array.header[3 + b];
      EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(block.data()), &length,
                           reinterpret_cast<const Bytef*>(file.data() + at), static_cast<uLong>(compressed)),
                Z_OK)
          << (*it)[2] << " block " << b;
      EXPECT_EQ(length, expected) << (*it)[2] << " block " << b;
      array.bytes += block;
      at += compressed;
    }
    arrays[(*it)[2]] = std::move(array);
  }
  return arrays;
}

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

class VtkSnapshotFormats : public VtkSnapshot, public ::testing::WithParamInterface<VtkFormat> {
 protected:
  void SetUp() override {
    VtkSnapshot::SetUp();
    gFormat = GetParam();
  }
};

TEST_P(VtkSnapshotFormats, GrainsFileReadsBackInVtkAsTheWorld) {
  const World& world = scene();
  writeGrainsVtp(world, path("grains.vtp"), nullptr, GetParam());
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
      EXPECT_AS_WRITTEN(cell.points[k].x, shape.vertices[k].x);
      EXPECT_AS_WRITTEN(cell.points[k].y, shape.vertices[k].y);
    }
    EXPECT_EQ(cell.values.at("tag")[0], tags[i]);
    EXPECT_AS_WRITTEN(cell.values.at("velocity")[0], body.velocity.x);
    EXPECT_AS_WRITTEN(cell.values.at("velocity")[1], body.velocity.y);
    EXPECT_EQ(cell.values.at("velocity")[2], 0.0);
    EXPECT_AS_WRITTEN(cell.values.at("angular_velocity")[0], body.angularVelocity);
    EXPECT_AS_WRITTEN(cell.values.at("rotation")[0], body.angle);
    EXPECT_AS_WRITTEN(cell.values.at("angle")[0], body.angle);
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
  std::cout << "[ size     ] grains.vtp (" << formatName(GetParam()) << "): " << bytes << " bytes for "
            << tags.size() << " bodies, " << corners << " corners: " << bytes / tags.size()
            << " bytes per body\n";
}

TEST_P(VtkSnapshotFormats, ContactsFileReadsBackInVtkAsTheContactNetwork) {
  const World& world = scene();
  writeContactsVtp(world, path("contacts.vtp"), GetParam());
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
      EXPECT_AS_WRITTEN(cell.points[k].x, expected[k].x);
      EXPECT_AS_WRITTEN(cell.points[k].y, expected[k].y);
    }
    EXPECT_AS_WRITTEN(cell.values.at("normal_force")[0], c.normalForce);
    EXPECT_AS_WRITTEN(cell.values.at("tangential_force")[0], c.tangentialForce);
    EXPECT_AS_WRITTEN(cell.values.at("normal")[0], c.normal.x);
    EXPECT_AS_WRITTEN(cell.values.at("normal")[1], c.normal.y);
    EXPECT_EQ(cell.values.at("normal")[2], 0.0);
    EXPECT_AS_WRITTEN(cell.values.at("area")[0], c.area);
    EXPECT_EQ(cell.values.at("tag_a")[0], c.tagA);
    EXPECT_EQ(cell.values.at("tag_b")[0], c.tagB);
  }
  const auto bytes = fs::file_size(path("contacts.vtp"));
  std::cout << "[ size     ] contacts.vtp (" << formatName(GetParam()) << "): " << bytes << " bytes for "
            << contacts.size() << " contacts: " << bytes / contacts.size() << " bytes per contact\n";
}

TEST_P(VtkSnapshotFormats, WorldWithoutContactsGivesValidEmptyContactsFile) {
  World world(WorldSettings{});
  addBox(world, 0.1, 0.1, 0.01);
  world.step();
  writeGrainsVtp(world, path("grains.vtp"), nullptr, GetParam());
  writeContactsVtp(world, path("contacts.vtp"), GetParam());
  EXPECT_EQ(
      runChecker("vtp " + quoted(path("grains.vtp")) + " --polys 3 --lines 0 --points 12" + kGrainArrays), 0);
  EXPECT_EQ(
      runChecker("vtp " + quoted(path("contacts.vtp")) + " --polys 0 --lines 0 --points 0" + kContactArrays),
      0);
}

INSTANTIATE_TEST_SUITE_P(Formats, VtkSnapshotFormats, ::testing::Values(VtkFormat::Binary, VtkFormat::Ascii),
                         [](const auto& instance) { return std::string(formatName(instance.param)); });

// The appended section decoded here, by the format's rules rather than by VTK: the block
// header of every array, and every value the World's own bytes. 1500 grains give arrays
// of several 32 KiB blocks and a partial last one.
TEST_F(VtkSnapshot, BinaryFileHoldsTheWorldBitForBit) {
  World world = scene();
  DepositSettings fill;
  fill.grains = 1500;
  fill.right = 2.0;
  fill.bottom = 0.5;
  fill.velocityJitter = 0.3;
  fill.firstIndex = 100;
  addGrainsInRows(world, fill, 5000.0);
  world.step();
  const std::string file = grainsVtp(world, nullptr, VtkFormat::Binary);
  const std::map<std::string, DecodedArray> arrays = decodeAppended(file);
  for (const char* name : {"Points", "velocity", "angular_velocity", "angle", "rotation", "contact_count",
                           "tag", "motion", "connectivity", "offsets"})
    ASSERT_EQ(arrays.count(name), 1u) << name;

  const std::vector<std::uint32_t> tags = sortedTags(world);
  std::vector<double> points, velocity, omega, angle;
  std::vector<std::int64_t> offsets;
  for (std::uint32_t tag : tags) {
    const BodyState body = world.body(tag);
    for (const Vec2& v : world.worldShape(tag).vertices) points.insert(points.end(), {v.x, v.y, 0.0});
    offsets.push_back(static_cast<std::int64_t>(points.size() / 3));
    velocity.insert(velocity.end(), {body.velocity.x, body.velocity.y, 0.0});
    omega.push_back(body.angularVelocity);
    angle.push_back(body.angle);
  }
  auto bitsOf = [](const std::vector<double>& values) {
    std::vector<std::uint64_t> bits;
    for (double v : values) bits.push_back(std::bit_cast<std::uint64_t>(v));
    return bits;
  };
  EXPECT_EQ(bitsOf(arrays.at("Points").as<double>()), bitsOf(points));
  EXPECT_EQ(bitsOf(arrays.at("velocity").as<double>()), bitsOf(velocity));
  EXPECT_EQ(bitsOf(arrays.at("angular_velocity").as<double>()), bitsOf(omega));
  EXPECT_EQ(bitsOf(arrays.at("angle").as<double>()), bitsOf(angle));
  EXPECT_EQ(bitsOf(arrays.at("rotation").as<double>()), bitsOf(angle));  // no reference: the angle
  EXPECT_EQ(arrays.at("tag").as<std::uint32_t>(), tags);
  EXPECT_EQ(arrays.at("offsets").as<std::int64_t>(), offsets);
  const std::vector<std::int64_t> connectivity = arrays.at("connectivity").as<std::int64_t>();
  ASSERT_EQ(connectivity.size(), points.size() / 3);
  for (std::size_t i = 0; i < connectivity.size(); ++i)
    ASSERT_EQ(connectivity[i], static_cast<std::int64_t>(i));
  EXPECT_EQ(arrays.at("Points").type, "Float64");
  EXPECT_EQ(arrays.at("Points").components, 3);
  EXPECT_EQ(arrays.at("tag").type, "UInt32");

  // The block header: [nblocks, blocksize, lastblocksize, compressed sizes...].
  const DecodedArray& corners = arrays.at("Points");
  const std::uint64_t bytes = corners.bytes.size();
  ASSERT_GT(bytes, 3u * 32768u) << "the test wants several blocks";
  EXPECT_EQ(corners.header[1], 32768u);
  EXPECT_EQ(corners.header[0], (bytes + 32767) / 32768);
  EXPECT_EQ(corners.header[2], bytes % 32768);
  EXPECT_EQ(corners.header.size(), 3 + corners.header[0]);
  std::cout << "[ size     ] grains.vtp of " << tags.size() << " bodies: " << file.size() << " bytes binary, "
            << grainsVtp(world, nullptr, VtkFormat::Ascii).size() << " bytes ASCII\n";

  // VTK reads it too, with the same counts.
  writeFileAtomically(path("grains.vtp"), file);
  EXPECT_EQ(runChecker("vtp " + quoted(path("grains.vtp")) + " --polys " + std::to_string(tags.size()) +
                       " --points " + std::to_string(points.size() / 3) + kGrainArrays),
            0);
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

TEST_F(VtkSnapshot, StorageOrderDoesNotChangeTheFiles) {
  const World& world = scene();
  const std::vector<char> state = world.serialize();
  World shuffled = World::deserialize(state.data(), state.size(), 1);
  std::vector<std::uint32_t> order = shuffled.tags();
  std::reverse(order.begin(), order.end());
  std::rotate(order.begin(), order.begin() + 7, order.end());
  shuffled.reorderStorage(order);
  for (VtkFormat format : {VtkFormat::Binary, VtkFormat::Ascii}) {
    EXPECT_EQ(grainsVtp(shuffled, nullptr, format), grainsVtp(world, nullptr, format)) << formatName(format);
    EXPECT_EQ(contactsVtp(shuffled, format), contactsVtp(world, format)) << formatName(format);
  }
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
