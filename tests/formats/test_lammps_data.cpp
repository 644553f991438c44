// The LAMMPS data file of a bed (atom_style body rounded/polygon), read back: counts,
// one body per grain in tag order, 6 to 13 corners, positions within the box, masses,
// inertia and velocities in mm-g-ms, and rounded outlines that stay inside the grains.
// LAMMPS itself is not needed (bench/lammps_compare.sh runs it).
#include "formats/lammps_data.hpp"

#include "scenario/packing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace polydem {
namespace {

constexpr double kWidth = 0.12;
constexpr double kHeight = 0.3;

/// Paper grains in rows in an open box, moving and turning.
World bedInBox(int grains) {
  World world{WorldSettings{}};
  addBox(world, kWidth, kHeight, 0.05);
  DepositSettings fill;
  fill.grains = grains;
  fill.seed = 7;
  fill.right = kWidth;
  fill.velocityJitter = 0.1;
  addGrainsInRows(world, fill, 5000.0);
  world.advance(20);
  return world;
}

struct Body {
  double mass = 0, x = 0, y = 0, z = 0;
  double vx = 0, vy = 0, angularMomentum = 0;
  double inertia[6] = {};
  std::vector<Vec2> corners;  // relative to the centre of mass, mm
  double roundingDiameter = 0;
  int integers = 0, doubles = 0;
};

struct DataFile {
  long atoms = -1, bodies = -1, types = -1;
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;
  std::map<long, Body> byId;
  long atomLines = 0, velocityLines = 0, bodyEntries = 0;
};

/// A reader for what writeLammpsBodyData writes (LAMMPS's layout; not a general parser).
DataFile parse(const std::string& text) {
  DataFile file;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);  // title
  std::string section;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    if (line.rfind("Atoms", 0) == 0 || line == "Velocities" || line == "Bodies") {
      section = line.substr(0, line.find(' '));
      continue;
    }
    if (section.empty()) {
      double a = 0, b = 0;
      std::string k1, k2;
      if (line.find("xlo xhi") != std::string::npos)
        fields >> file.xlo >> file.xhi;
      else if (line.find("ylo yhi") != std::string::npos)
        fields >> file.ylo >> file.yhi;
      else if (line.find("zlo zhi") != std::string::npos)
        fields >> a >> b;
      else if (line.find("atom types") != std::string::npos)
        fields >> file.types;
      else if (line.find("atoms") != std::string::npos)
        fields >> file.atoms;
      else if (line.find("bodies") != std::string::npos)
        fields >> file.bodies;
      else
        ADD_FAILURE() << "unexpected header line: " << line;
    } else if (section == "Atoms") {
      long id = 0, type = 0, flag = 0;
      Body& body = file.byId[(fields >> id, id)];
      fields >> type >> flag >> body.mass >> body.x >> body.y >> body.z;
      EXPECT_TRUE(fields) << line;
      EXPECT_EQ(type, 1);
      EXPECT_EQ(flag, 1);
      ++file.atomLines;
    } else if (section == "Velocities") {
      long id = 0;
      double vz = 0, lx = 0, ly = 0;
      Body& body = file.byId[(fields >> id, id)];
      fields >> body.vx >> body.vy >> vz >> lx >> ly >> body.angularMomentum;
      EXPECT_TRUE(fields) << line;
      EXPECT_EQ(vz, 0.0);
      ++file.velocityLines;
    } else if (section == "Bodies") {
      long id = 0;
      Body& body = file.byId[(fields >> id, id)];
      fields >> body.integers >> body.doubles;
      int corners = 0;
      in >> corners;
      for (double& value : body.inertia) in >> value;
      for (int k = 0; k < corners; ++k) {
        double x = 0, y = 0, z = 0;
        in >> x >> y >> z;
        EXPECT_EQ(z, 0.0);
        body.corners.push_back({x, y});
      }
      in >> body.roundingDiameter;
      EXPECT_TRUE(in) << "body " << id;
      std::getline(in, line);  // rest of the diameter's line
      ++file.bodyEntries;
    }
  }
  return file;
}

std::vector<std::uint32_t> grainTags(const World& world) {
  std::vector<std::uint32_t> tags;
  for (std::uint32_t tag : world.tags())
    if (world.body(tag).motion == Motion::Dynamic) tags.push_back(tag);
  std::sort(tags.begin(), tags.end());
  return tags;
}

/// Smallest distance of `point` inside the edge lines of a counter-clockwise polygon
/// (negative: outside).
double depthInside(const std::vector<Vec2>& polygon, Vec2 point) {
  double depth = 1e300;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Vec2 a = polygon[k];
    const Vec2 edge = polygon[(k + 1) % polygon.size()] - a;
    depth = std::min(depth, cross(edge, point - a) / length(edge));
  }
  return depth;
}

TEST(LammpsData, OneBodyPerGrainWithItsCornersMassAndMotionInMillimetreGramMillisecond) {
  const World world = bedInBox(40);
  const LammpsBox box{0.0, kWidth, 0.0, kHeight};
  std::ostringstream out;
  const LammpsDataSummary summary = writeLammpsBodyData(out, world, box);
  const DataFile file = parse(out.str());
  const std::vector<std::uint32_t> tags = grainTags(world);
  ASSERT_EQ(tags.size(), 40U);

  EXPECT_EQ(summary.bodies, tags.size());
  EXPECT_EQ(file.atoms, 40);
  EXPECT_EQ(file.bodies, 40);
  EXPECT_EQ(file.types, 1);
  EXPECT_EQ(file.atomLines, 40);
  EXPECT_EQ(file.velocityLines, 40);
  EXPECT_EQ(file.bodyEntries, 40);
  ASSERT_EQ(file.byId.size(), 40U);
  EXPECT_EQ(file.byId.begin()->first, 1);
  EXPECT_EQ(file.byId.rbegin()->first, 40);
  EXPECT_DOUBLE_EQ(file.xhi, kWidth * 1e3);
  EXPECT_DOUBLE_EQ(file.yhi, kHeight * 1e3);

  std::size_t exactInsets = 0;
  for (const auto& [id, body] : file.byId) {
    const BodyState grain = world.body(tags[static_cast<std::size_t>(id - 1)]);
    SCOPED_TRACE("atom " + std::to_string(id));
    // Positions round-trip exactly (17 digits) and lie in the box.
    EXPECT_EQ(body.x, grain.position.x * 1e3);
    EXPECT_EQ(body.y, grain.position.y * 1e3);
    EXPECT_EQ(body.z, 0.0);
    EXPECT_GE(body.x, file.xlo);
    EXPECT_LE(body.x, file.xhi);
    EXPECT_GE(body.y, file.ylo);
    EXPECT_LE(body.y, file.yhi);
    EXPECT_DOUBLE_EQ(body.mass, grain.mass * 1e3);
    EXPECT_DOUBLE_EQ(body.vx, grain.velocity.x);
    EXPECT_DOUBLE_EQ(body.vy, grain.velocity.y);
    EXPECT_NEAR(body.angularMomentum, grain.momentOfInertia * grain.angularVelocity * 1e6,
                1e-12 * std::abs(grain.momentOfInertia * 1e6));

    const auto corners = static_cast<int>(body.corners.size());
    EXPECT_GE(corners, 6);
    EXPECT_LE(corners, 13);
    EXPECT_EQ(body.integers, 1);
    EXPECT_EQ(body.doubles, 6 + 3 * corners + 1);
    // Inertia in g mm^2: a plate, so izz = ixx + iyy, and izz is the grain's.
    EXPECT_EQ(body.inertia[2], body.inertia[0] + body.inertia[1]);
    EXPECT_NEAR(body.inertia[2], grain.momentOfInertia * 1e9, 1e-9 * grain.momentOfInertia * 1e9);
    EXPECT_GT(body.inertia[0], 0.0);
    EXPECT_GT(body.inertia[1], 0.0);
    EXPECT_EQ(body.inertia[4], 0.0);
    EXPECT_EQ(body.inertia[5], 0.0);

    // The rounded outline (corners + a disc of half the diameter) lies inside the
    // grain as polydem has it now, not far inside its edges.
    ConvexPolygon outlineMetres = world.worldShape(grain.tag);
    for (Vec2& v : outlineMetres.vertices) v -= grain.position;
    std::vector<Vec2> outline;
    for (const Vec2& v : outlineMetres.vertices) outline.push_back(1e3 * v);
    ASSERT_EQ(outline.size(), body.corners.size());
    const double extra = 1e3 * LammpsDataSettings{}.extraInset;
    const double rounding = 0.5 * body.roundingDiameter;
    EXPECT_GT(rounding, 0.0);
    double deepest = 0.0;
    double shallowest = 1e300;
    for (const Vec2& c : body.corners) {
      const double depth = depthInside(outline, c);
      shallowest = std::min(shallowest, depth);
      deepest = std::max(deepest, depth);
    }
    EXPECT_GE(shallowest, rounding + extra - 1e-9);
    EXPECT_LT(deepest, 0.5 * depthInside(outline, {0.0, 0.0}));  // still the grain's shape, not a dot
    bool exact = false;
    insetForRounding(outlineMetres, 1e-3 * (rounding + extra), &exact);
    if (exact) {
      ++exactInsets;
      EXPECT_NEAR(shallowest, rounding + extra, 1e-9);  // touches the edges next to a corner
    }
  }
  EXPECT_EQ(summary.scaledInsets, tags.size() - exactInsets);
  EXPECT_GT(exactInsets, 20U);  // most paper grains have no edge short enough to vanish
}

TEST(LammpsData, InsetOfAHexagonMovesEveryEdgeInByTheRadius) {
  const ConvexPolygon hexagon = regularPolygon(6, 1.0);
  bool exact = false;
  const ConvexPolygon inset = insetForRounding(hexagon, 0.1, &exact);
  EXPECT_TRUE(exact);
  ASSERT_EQ(inset.vertices.size(), 6U);
  EXPECT_NEAR(smallestEdgeDistance(hexagon) - smallestEdgeDistance(inset), 0.1, 1e-12);
  for (std::size_t k = 0; k < 6; ++k)
    EXPECT_NEAR(length(inset.vertices[k]), 1.0 - 0.1 / std::cos(std::numbers::pi / 6), 1e-12);
}

TEST(LammpsData, InsetThatWouldLoseAShortEdgeScalesInsteadAndStaysInside) {
  // A hexagon with one corner split in two, 1 degree apart: an inset of 0.1 swallows
  // the edge of 0.017 between them.
  ConvexPolygon outline;
  for (double degrees : {0.0, 60.0, 120.0, 180.0, 240.0, 300.0, 301.0}) {
    const double a = degrees * std::numbers::pi / 180.0;
    outline.vertices.push_back({std::cos(a), std::sin(a)});
  }
  outline = centredOnCentroid(outline);
  bool exact = true;
  const ConvexPolygon inset = insetForRounding(outline, 0.1, &exact);
  EXPECT_FALSE(exact);
  ASSERT_EQ(inset.vertices.size(), outline.vertices.size());
  EXPECT_TRUE(isStrictlyConvexCounterClockwise(inset));
  for (const Vec2& c : inset.vertices) EXPECT_GE(depthInside(outline.vertices, c), 0.1 - 1e-12);
}

TEST(LammpsData, RefusesADrivenBodyAndGrainsOutsideTheBox) {
  World world = bedInBox(10);
  std::ostringstream out;
  EXPECT_THROW(writeLammpsBodyData(out, world, {0.0, kWidth / 2, 0.0, kHeight}), std::invalid_argument);
  EXPECT_THROW(writeLammpsBodyData(out, world, {0.0, 0.0, 0.0, kHeight}), std::invalid_argument);
  world.addDrivenBody(rectangle({0.0, 0.2}, {0.05, 0.21}), {0.0, 0.01});
  EXPECT_THROW(writeLammpsBodyData(out, world, {0.0, kWidth, 0.0, kHeight}), std::invalid_argument);
}

}  // namespace
}  // namespace polydem
