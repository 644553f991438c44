#include "io/pullout_measurements.hpp"

#include "analysis/cone_angle.hpp"
#include "analysis/surface_shape.hpp"
#include "io/files.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

namespace polydem {

std::vector<std::pair<std::string, Box>> PulloutMeasurements::boxes(Vec2 lo, Vec2 hi) const {
  const double side =
      config_.analysis.boxSide > 0.0 ? config_.analysis.boxSide : 0.1 * (config_.plate.width / 0.4);
  const double middle = 0.5 * config_.box.width;
  // Box c spans the plate's top between box 2 and its mirror image, so that c and 2 are
  // adjacent as in the paper (there c is half the plate, 0.2 m, and 2 is 0.1 m) whatever
  // the box side; at the paper's side (plate width / 4) c is the plate's middle half.
  const double cLeft = std::min(lo.x + side, 0.5 * (lo.x + hi.x));
  const double cRight = std::max(hi.x - side, 0.5 * (lo.x + hi.x));
  return {
      {"1", {hi.x, hi.y, hi.x + side, hi.y + side}},    {"2", {hi.x - side, hi.y, hi.x, hi.y + side}},
      {"3", {hi.x, lo.y - side, hi.x + side, lo.y}},    {"c", {cLeft, hi.y, cRight, hi.y + side}},
      {"b", {middle - side, 0.0, middle + side, side}},
  };
}

std::vector<std::pair<std::string, double>> PulloutMeasurements::fieldSteps() const {
  static const char* const kNumerals[] = {"I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX", "X"};
  std::vector<double> dh = config_.analysis.fieldStepsDh;
  if (dh.empty()) {
    const double s = config_.plate.width / 0.4;
    dh = {5e-4 * s, 1e-2 * s, 3e-2 * s, 7.5e-2 * s, 1.5e-1 * s};
  }
  std::vector<std::pair<std::string, double>> steps;
  for (std::size_t i = 0; i < dh.size(); ++i)
    steps.emplace_back(i < std::size(kNumerals) ? kNumerals[i] : std::to_string(i + 1), dh[i]);
  return steps;
}

PorosityField PulloutMeasurements::bedPorosity(const World& world) const {
  const double top = world.highestGrainCentre();
  std::vector<ConvexPolygon> driven;  // the plate: masked, neither grains nor pores
  for (std::uint32_t tag : world.tags())
    if (world.body(tag).motion == Motion::Driven) driven.push_back(world.worldShape(tag));
  // Cells of one mean radius, exact areas, then the window: single cells of a grain's
  // size swing between 0 and 1 with each grain in or out; the paper's field is smooth.
  const double cell = config_.grains.meanRadius;
  const int nx = std::max(1, static_cast<int>(std::ceil(config_.box.width / cell)));
  const int ny = std::max(1, static_cast<int>(std::ceil((top + 2.0 * cell) / cell)));
  const PorosityField fine = porosityField(world, 0.0, 0.0, cell, nx, ny);
  const double width =
      config_.analysis.porosityWidth > 0.0 ? config_.analysis.porosityWidth : 6.0 * config_.grains.meanRadius;
  const int halfCells = std::max(0, static_cast<int>(std::lround(0.5 * (width / cell - 1.0))));
  return coarseGrainedPorosity(fine, halfCells, cellsCoveredBy(fine, driven));
}

void PulloutMeasurements::writeFields(const World& world, std::uint32_t plateTag,
                                      const FieldStep& step) const {
  std::filesystem::create_directories(fieldsDirectory_);
  const std::string prefix = "step-" + step.name + "-";
  char line[320];
  const PorosityField field = bedPorosity(world);
  std::string text = "x_m,y_m,porosity\n";
  for (int iy = 0; iy < field.ny; ++iy) {
    for (int ix = 0; ix < field.nx; ++ix) {
      const Vec2 c = field.cellCentre(ix, iy);
      if (std::isfinite(field.cell(ix, iy)))
        std::snprintf(line, sizeof(line), "%.6g,%.6g,%.6g\n", c.x, c.y, field.cell(ix, iy));
      else  // a masked cell with no open cell in its window
        std::snprintf(line, sizeof(line), "%.6g,%.6g,\n", c.x, c.y);
      text += line;
    }
  }
  writeFileAtomically(fieldsDirectory_ / (prefix + "porosity.csv"), text);

  const std::vector<std::uint32_t> tags = world.tags();
  std::vector<std::size_t> contactsOf(tags.empty() ? 0 : *std::max_element(tags.begin(), tags.end()) + 1, 0);
  const std::vector<ContactRecord> contacts = world.contacts();
  for (const ContactRecord& c : contacts) ++contactsOf[c.tagA], ++contactsOf[c.tagB];
  const double vPlate = config_.plate.velocity;
  text = "tag,x_m,y_m,vy_relative,rotation_rad,contacts\n";
  for (std::uint32_t tag : tags) {
    const BodyState b = world.body(tag);
    if (b.motion != Motion::Dynamic) continue;
    // Empty for a grain the reference does not hold (none during a pull).
    std::string rotation;
    if (const std::optional<double> theta =
            rotationReference_ != nullptr ? rotationReference_->rotation(tag, b.angle) : std::nullopt) {
      char value[40];
      std::snprintf(value, sizeof(value), "%.9g", *theta);
      rotation = value;
    }
    std::snprintf(line, sizeof(line), "%u,%.9g,%.9g,%.6g,%s,%zu\n", tag, b.position.x, b.position.y,
                  vPlate != 0.0 ? b.velocity.y / vPlate : b.velocity.y, rotation.c_str(), contactsOf[tag]);
    text += line;
  }
  writeFileAtomically(fieldsDirectory_ / (prefix + "grains.csv"), text);

  // Force chains: from each centre to the contact point; a wall's or the plate's end
  // is the contact point itself (their centroids are far from the contact).
  text = "xa_m,ya_m,x_contact_m,y_contact_m,xb_m,yb_m,normal_force_N\n";
  for (const ContactRecord& c : contacts) {
    const BodyState a = world.body(c.tagA);
    const BodyState b = world.body(c.tagB);
    const Vec2 pa = a.motion == Motion::Dynamic ? a.position : c.point;
    const Vec2 pb = b.motion == Motion::Dynamic ? b.position : c.point;
    std::snprintf(line, sizeof(line), "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g\n", pa.x, pa.y, c.point.x,
                  c.point.y, pb.x, pb.y, c.normalForce);
    text += line;
  }
  writeFileAtomically(fieldsDirectory_ / (prefix + "chains.csv"), text);
  writeFileAtomically(fieldsDirectory_ / (prefix + "box-forces.csv"), boxForcesCsv(world, plateTag));

  // The index of the steps: this step's row replaces one of the same name (a resumed
  // run measures again the records after its checkpoint).
  const std::filesystem::path index = fieldsDirectory_ / "steps.csv";
  text = std::string(kStepsHeader) + "\n";
  {
    std::ifstream in(index);
    std::string row;
    std::getline(in, row);  // the header
    while (std::getline(in, row))
      if (!row.empty() && !row.starts_with(step.name + ",")) text += row + "\n";
  }
  std::snprintf(line, sizeof(line), "%s,%.9g,%.9g,%.9g\n", step.name.c_str(), step.nominalDh, step.dh,
                step.time);
  text += line;
  writeFileAtomically(index, text);
}

std::pair<Vec2, Vec2> plateRectangle(const World& world, std::uint32_t plateTag) {
  Vec2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Vec2 hi{-lo.x, -lo.y};
  for (const Vec2& v : world.worldShape(plateTag).vertices) {
    lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)};
    hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
  }
  return {lo, hi};
}

std::vector<std::pair<std::string, Box>> PulloutMeasurements::boxes(const World& world,
                                                                    std::uint32_t plateTag) const {
  const auto [lo, hi] = plateRectangle(world, plateTag);
  return boxes(lo, hi);
}

std::string PulloutMeasurements::boxForcesCsv(const World& world, std::uint32_t plateTag) const {
  std::string text = std::string(kBoxForcesHeader) + "\n";
  char line[160];
  for (const auto& [name, box] : boxes(world, plateTag))
    for (const Vec2& f : boxStatistics(box, world, config_.contact.tangential.friction).forceVectors) {
      std::snprintf(line, sizeof(line), "%s,%.9g,%.9g\n", name.c_str(), f.x, f.y);
      text += line;
    }
  return text;
}

void PulloutMeasurements::measure(const World& world, std::uint32_t plateTag, DrivenBodyRecord& record) {
  if (record.dh >= 0.0 && lastDh_ < 0.0) {
    const FieldStep start{kPullStartStep, 0.0, record.dh, record.time};
    std::filesystem::create_directories(fieldsDirectory_);
    writeFileAtomically(fieldsDirectory_ / (std::string("step-") + kPullStartStep + "-box-forces.csv"),
                        boxForcesCsv(world, plateTag));
    if (pullStartHook_) pullStartHook_(world, plateTag, start);
  }
  for (const auto& [name, dh] : fieldSteps())
    if (record.dh >= dh && lastDh_ < dh) {
      const FieldStep step{name, dh, record.dh, record.time};
      writeFields(world, plateTag, step);
      if (fieldStepHook_) fieldStepHook_(world, plateTag, step);
    }
  lastDh_ = record.dh;

  const ConeAngleResult cone = computeConeAngle(world, plateTag, ConeAngleSettings{});
  record.alphaDeg = cone.valid ? cone.alphaDeg : std::numeric_limits<double>::quiet_NaN();
  record.alphaEdgeDeg = cone.valid ? cone.edgeAlphaDeg : std::numeric_limits<double>::quiet_NaN();
  record.alphaPlateDeg = cone.valid ? cone.plateAlphaDeg : std::numeric_limits<double>::quiet_NaN();
  record.alphaLeftDeg = cone.alphaLeftDeg;  // each side by itself: NaN only where that side has no line
  record.alphaRightDeg = cone.alphaRightDeg;

  const SideWallForces walls = sideWallForces(world, config_.box.width);
  record.wallLeftFx = walls.left;
  record.wallRightFx = walls.right;
  measureSurfaces(world, plateTag, record);

  for (const auto& [name, box] : boxes(world, plateTag))
    rows_.push_back(formatBoxRow(record.time, record.dh, name,
                                 boxStatistics(box, world, config_.contact.tangential.friction)));
}

void PulloutMeasurements::measureSurfaces(const World& world, std::uint32_t plateTag,
                                          DrivenBodyRecord& record) {
  // Columns one mean grain diameter wide: narrower ones would read the gaps between
  // grains as dips of the surface.
  const double column = 2.0 * config_.grains.meanRadius;
  const auto [lo, hi] = plateRectangle(world, plateTag);
  const BackfillSlopes backfill = backfillSlopes(world, lo, hi, record.dh, column);
  record.backfillLeftDeg = backfill.leftDeg;
  record.backfillRightDeg = backfill.rightDeg;
  const SurfaceProfile profile = surfaceProfile(world, 0.0, config_.box.width, wholeColumnWidth(column));
  if (!std::isfinite(startSurface_)) {
    double sum = 0.0;
    for (double top : profile.columnTop) sum += top;
    startSurface_ = sum / static_cast<double>(profile.columnTop.size());
  }
  const SurfaceHeap heap = surfaceHeap(profile, 0.0, config_.box.width, startSurface_, column);
  record.surfaceMean = heap.meanHeight;
  record.heapHeight = heap.maxHeight - startSurface_;
  record.heapSlopeDeg = heap.slopeDeg;
}

SideWallForces sideWallForces(const World& world, double boxWidth) {
  // A fixed body entirely left of x = 0 is a left wall, one entirely right of the box
  // width a right wall (the bottom spans the box between them); the tolerance allows
  // for the rounding of corners placed at exactly 0 and the width.
  const double tolerance = 1e-9 * std::max(1.0, boxWidth);
  SideWallForces walls;
  double left = 0.0, right = 0.0;
  bool anyLeft = false, anyRight = false;
  for (const std::uint32_t tag : world.tags()) {
    const BodyState body = world.body(tag);
    if (body.motion != Motion::Fixed) continue;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec2& v : world.worldShape(tag).vertices) lo = std::min(lo, v.x), hi = std::max(hi, v.x);
    if (hi <= tolerance) {
      left -= body.force.x;  // outward (towards -x) positive
      anyLeft = true;
    } else if (lo >= boxWidth - tolerance) {
      right += body.force.x;
      anyRight = true;
    }
  }
  if (anyLeft) walls.left = left;
  if (anyRight) walls.right = right;
  return walls;
}

std::string PulloutMeasurements::formatBoxRow(double time, double dh, const std::string& box,
                                              const BoxStatistics& b) {
  char row[400];
  std::snprintf(row, sizeof(row), "%.9g,%.9g,%s,%zu,%zu,%.6g,%.6g,%zu,%.6g,", time, dh, box.c_str(),
                b.grainsInBox, b.grainsCounted, b.coordinationNumber, b.porosity, b.contactsInBox,
                b.fit.orientationDeg);
  std::string text = row;
  if (b.contactsInBox >= 2 && std::isfinite(b.fit.elongation)) {
    std::snprintf(row, sizeof(row), "%.6g", b.fit.elongation);
    text += row;
  }
  std::snprintf(row, sizeof(row), ",%.6g,", b.fit.majorAxisLength);
  text += row;
  if (std::isfinite(b.effectiveFriction)) {
    std::snprintf(row, sizeof(row), "%.6g", b.effectiveFriction);
    text += row;
  }
  std::snprintf(row, sizeof(row), ",%.6g", b.downflow);
  return text + row;
}

std::vector<std::string> PulloutMeasurements::takeBoxRows() {
  std::vector<std::string> rows;
  rows.swap(rows_);
  return rows;
}

std::size_t BoxSeries::minGrains() const {
  return grains.empty() ? 0 : *std::min_element(grains.begin(), grains.end());
}

std::size_t BoxSeries::maxGrains() const {
  return grains.empty() ? 0 : *std::max_element(grains.begin(), grains.end());
}

std::string BoxSeries::label() const {
  std::string text = "box " + box;
  if (fewGrains())
    text += " (" + std::to_string(minGrains()) + "-" + std::to_string(maxGrains()) + " grains)";
  return text;
}

namespace {

std::vector<std::string_view> splitCommas(std::string_view line) {
  std::vector<std::string_view> fields;
  for (std::size_t begin = 0;;) {
    const std::size_t comma = line.find(',', begin);
    fields.push_back(
        line.substr(begin, comma == std::string_view::npos ? std::string_view::npos : comma - begin));
    if (comma == std::string_view::npos) return fields;
    begin = comma + 1;
  }
}

template <typename Number>
bool parseWhole(std::string_view field, Number& value) {
  const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value);
  return error == std::errc() && end == field.data() + field.size();
}

}  // namespace

std::vector<BoxSeries> parseBoxesCsv(std::string_view text) {
  std::vector<BoxSeries> series;
  std::size_t begin = 0;
  auto nextLine = [&](std::string_view& line) {
    if (begin >= text.size()) return false;
    std::size_t end = text.find('\n', begin);
    const bool complete = end != std::string_view::npos;
    if (!complete) end = text.size();
    line = text.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    begin = end + 1;
    return complete || !line.empty();
  };
  std::string_view line;
  if (!nextLine(line)) return series;
  const std::vector<std::string_view> header = splitCommas(line);
  auto column = [&](std::string_view name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t dhColumn = column("dh_m"), boxColumn = column("box"), grainsColumn = column("grains"),
                    zColumn = column("coordination_number");
  if (std::max({dhColumn, boxColumn, grainsColumn, zColumn}) >= header.size()) return series;
  const std::size_t muColumn = column("mu_eff"), downflowColumn = column("downflow_m_s");
  const std::size_t contactsColumn = column("contacts"), phiColumn = column("phi_deg"),
                    elongationColumn = column("elongation"), majorColumn = column("major_axis_N");
  // An optional column: NaN where it is missing or its cell is empty or not a number.
  auto optional = [&](const std::vector<std::string_view>& fields, std::size_t index) {
    double value = std::numeric_limits<double>::quiet_NaN();
    if (index < fields.size() && !parseWhole(fields[index], value))
      value = std::numeric_limits<double>::quiet_NaN();
    return value;
  };
  while (nextLine(line)) {
    const std::vector<std::string_view> fields = splitCommas(line);
    if (fields.size() != header.size()) continue;
    double dh = 0.0, z = 0.0;
    std::size_t grains = 0;
    if (!parseWhole(fields[dhColumn], dh) || !parseWhole(fields[zColumn], z) ||
        !parseWhole(fields[grainsColumn], grains) || fields[boxColumn].empty())
      continue;
    auto it = std::find_if(series.begin(), series.end(),
                           [&](const BoxSeries& s) { return s.box == fields[boxColumn]; });
    if (it == series.end()) {
      series.push_back({});
      it = series.end() - 1;
      it->box = std::string(fields[boxColumn]);
    }
    it->dh.push_back(dh);
    it->coordinationNumber.push_back(z);
    it->grains.push_back(grains);
    it->effectiveFriction.push_back(optional(fields, muColumn));
    it->downflow.push_back(optional(fields, downflowColumn));
    std::size_t contacts = 0;
    if (contactsColumn >= fields.size() || !parseWhole(fields[contactsColumn], contacts)) contacts = 0;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    it->contacts.push_back(contacts);
    it->phiDeg.push_back(contacts >= 2 ? optional(fields, phiColumn) : nan);
    it->elongation.push_back(optional(fields, elongationColumn));
    it->majorAxis.push_back(contacts >= 2 ? optional(fields, majorColumn) : nan);
  }
  return series;
}

std::vector<BoxSeries> readBoxesCsv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream text;
  text << in.rdbuf();
  return parseBoxesCsv(text.str());
}

std::vector<std::pair<std::string, std::vector<Vec2>>> parseBoxForcesCsv(std::string_view text) {
  std::vector<std::pair<std::string, std::vector<Vec2>>> roses;
  std::size_t begin = 0;
  bool header = true;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(begin, end - begin);
    begin = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (header) {
      if (line != PulloutMeasurements::kBoxForcesHeader) return roses;
      header = false;
      continue;
    }
    const std::vector<std::string_view> fields = splitCommas(line);
    Vec2 f;
    if (fields.size() != 3 || fields[0].empty() || !parseWhole(fields[1], f.x) || !parseWhole(fields[2], f.y))
      continue;
    auto it = std::find_if(roses.begin(), roses.end(), [&](const auto& r) { return r.first == fields[0]; });
    if (it == roses.end()) {
      roses.emplace_back(std::string(fields[0]), std::vector<Vec2>{});
      it = roses.end() - 1;
    }
    it->second.push_back(f);
  }
  return roses;
}

double comovingSurfaceWidthAtStep(const std::filesystem::path& grainsCsv, double boxWidth,
                                  double meanRadius) {
  std::ifstream in(grainsCsv, std::ios::binary);
  std::string line;
  if (!in || !std::getline(in, line)) return std::numeric_limits<double>::quiet_NaN();
  // tag,x_m,y_m,vy_relative,rotation_rad,contacts
  std::vector<SurfaceGrain> grains;
  while (std::getline(in, line)) {
    const std::vector<std::string_view> fields = splitCommas(line);
    SurfaceGrain g;
    if (fields.size() < 4 || !parseWhole(fields[1], g.x) || !parseWhole(fields[2], g.y) ||
        !parseWhole(fields[3], g.vyRelative))
      continue;
    grains.push_back(g);
  }
  if (grains.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double diameter = 2.0 * meanRadius;
  return comovingSurfaceWidth(grains, 0.0, boxWidth, diameter, 2.0 * diameter);
}

std::vector<std::pair<std::string, std::vector<Vec2>>> readBoxForcesCsv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream text;
  text << in.rdbuf();
  return parseBoxForcesCsv(text.str());
}

std::vector<std::string> fewGrainWarnings(const std::vector<BoxSeries>& series) {
  std::vector<std::string> lines;
  for (const BoxSeries& s : series)
    if (s.fewGrains())
      lines.push_back("warning: sampling box " + s.box + " held only " + std::to_string(s.minGrains()) +
                      " to " + std::to_string(s.maxGrains()) + " grains (fewer than " +
                      std::to_string(kFewGrainsInBox) +
                      "): its Z, porosity and force ellipse are averages over a handful of grains");
  return lines;
}

}  // namespace polydem
