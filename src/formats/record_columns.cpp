#include "formats/record_columns.hpp"

#include <algorithm>

namespace polydem {
namespace {

using Pullout = Column<DrivenBodyRecord>;

/// A pullout.csv column: units by its name's suffix, as the HDF5 export has always given them.
Pullout pulloutColumn(const char* name, std::function<ColumnValue(const DrivenBodyRecord&)> get, CsvStyle csv,
                      ColumnType type = ColumnType::Float64) {
  return {name, csvColumnUnits(name), type, std::move(get), csv};
}

constexpr CsvStyle kForce{9};            // times, displacements and forces: 9 digits
constexpr CsvStyle kReading{6};          // derived readings: 6 digits
constexpr CsvStyle kAngle{6, true};      // empty where not measurable (no co-moving structure)
constexpr CsvStyle kWallForce{9, true};  // empty without side walls
constexpr CsvStyle kSurface{6, true};    // empty with no cavity below the plate yet, no heap

}  // namespace

std::int64_t motionCode(Motion motion) {
  switch (motion) {
    case Motion::Dynamic:
      return 0;
    case Motion::Fixed:
      return 1;
    case Motion::Driven:
      return 2;
  }
  return -1;
}

std::vector<SnapshotBody> snapshotBodies(const World& world, const RotationReference* reference) {
  std::vector<std::uint32_t> tags = world.tags();
  std::sort(tags.begin(), tags.end());
  std::vector<SnapshotBody> bodies(tags.size());
  const auto slotOf = [&](std::uint32_t tag) {
    return static_cast<std::size_t>(std::lower_bound(tags.begin(), tags.end(), tag) - tags.begin());
  };
  for (const ContactRecord& contact : world.contacts()) {
    ++bodies[slotOf(contact.tagA)].contacts;
    ++bodies[slotOf(contact.tagB)].contacts;
  }
  for (std::size_t i = 0; i < tags.size(); ++i) {
    SnapshotBody& body = bodies[i];
    body.state = world.body(tags[i]);
    body.rotation = reference != nullptr ? reference->rotation(tags[i], body.state.angle).value_or(0.0)
                                         : body.state.angle;
  }
  return bodies;
}

template <>
const ColumnTable<DrivenBodyRecord>& columnsOf<DrivenBodyRecord>() {
  using R = DrivenBodyRecord;
  static const ColumnTable<R> table{
      pulloutColumn(
          "time_s", [](const R& r) { return r.time; }, kForce),
      pulloutColumn(
          "dh_m", [](const R& r) { return r.dh; }, kForce),
      pulloutColumn(
          "force_y_N", [](const R& r) { return r.forceY; }, kForce),
      pulloutColumn(
          "force_x_N", [](const R& r) { return r.forceX; }, kForce),
      pulloutColumn(
          "plate_contacts", [](const R& r) { return r.contacts; }, {}, ColumnType::Int64),
      pulloutColumn(
          "d_force", [](const R& r) { return r.dForce; }, kReading),
      pulloutColumn(
          "alpha_deg", [](const R& r) { return r.alphaDeg; }, kAngle),
      pulloutColumn(
          "alpha_edge_deg", [](const R& r) { return r.alphaEdgeDeg; }, kAngle),
      pulloutColumn(
          "alpha_plate_deg", [](const R& r) { return r.alphaPlateDeg; }, kAngle),
      pulloutColumn(
          "alpha_left_deg", [](const R& r) { return r.alphaLeftDeg; }, kAngle),
      pulloutColumn(
          "alpha_right_deg", [](const R& r) { return r.alphaRightDeg; }, kAngle),
      pulloutColumn(
          "wall_left_fx_N", [](const R& r) { return r.wallLeftFx; }, kWallForce),
      pulloutColumn(
          "wall_right_fx_N", [](const R& r) { return r.wallRightFx; }, kWallForce),
      pulloutColumn(
          "wall_left_dfx_N", [](const R& r) { return r.wallLeftDfx; }, kWallForce),
      pulloutColumn(
          "wall_right_dfx_N", [](const R& r) { return r.wallRightDfx; }, kWallForce),
      pulloutColumn(
          "backfill_left_deg", [](const R& r) { return r.backfillLeftDeg; }, kSurface),
      pulloutColumn(
          "backfill_right_deg", [](const R& r) { return r.backfillRightDeg; }, kSurface),
      pulloutColumn(
          "surface_mean_m", [](const R& r) { return r.surfaceMean; }, kSurface),
      pulloutColumn(
          "heap_height_m", [](const R& r) { return r.heapHeight; }, kSurface),
      pulloutColumn(
          "heap_slope_deg", [](const R& r) { return r.heapSlopeDeg; }, kSurface),
  };
  return table;
}

// VTK's order first (its cell data is written in table order); then what only the
// tables have: VTK draws each body from its corners, so it needs no position.
template <>
const ColumnTable<SnapshotBody>& columnsOf<SnapshotBody>() {
  using B = SnapshotBody;
  using enum ColumnType;
  constexpr unsigned kTables = kCsvColumn | kHdf5Column;
  static const ColumnTable<B> table{
      {"velocity",
       "m/s",
       Vector,
       [](const B& b) { return b.state.velocity; },
       {},
       kEveryFormat,
       {},
       {},
       {"vx", "vy"}},
      {"omega",
       "rad/s",
       Float64,
       [](const B& b) { return b.state.angularVelocity; },
       {},
       kEveryFormat,
       "angular_velocity"},
      {"angle", "rad", Float64, [](const B& b) { return b.state.angle; }},
      {"rotation", "rad", Float64, [](const B& b) { return b.rotation; }, {}, kVtkColumn},
      {"contact_count", "1", Int32, [](const B& b) { return b.contacts; }, {}, kVtkColumn},
      {"tag", "", UInt32, [](const B& b) { return b.state.tag; }},
      {"motion",
       "",
       UInt32,
       [](const B& b) { return motionCode(b.state.motion); },
       {},
       kEveryFormat,
       {},
       Int32},
      {"position", "m", Vector, [](const B& b) { return b.state.position; }, {}, kTables, {}, {}, {"x", "y"}},
      {"area", "m^2", Float64, [](const B& b) { return b.state.area; }, {}, kTables},
      {"mass", "kg", Float64, [](const B& b) { return b.state.mass; }, {}, kTables},
  };
  return table;
}

template <>
const ColumnTable<ContactRecord>& columnsOf<ContactRecord>() {
  using C = ContactRecord;
  using enum ColumnType;
  constexpr unsigned kTables = kCsvColumn | kHdf5Column;
  static const ColumnTable<C> table{
      {"normal_force", "N", Float64, [](const C& c) { return c.normalForce; }},
      {"tangential_force", "N", Float64, [](const C& c) { return c.tangentialForce; }},
      {"normal",
       "1",
       Vector,
       [](const C& c) { return c.normal; },
       {},
       kEveryFormat,
       {},
       {},
       {"normal_x", "normal_y"}},
      {"area", "m^2", Float64, [](const C& c) { return c.area; }},
      {"tag_a", "", UInt32, [](const C& c) { return c.tagA; }},
      {"tag_b", "", UInt32, [](const C& c) { return c.tagB; }},
      {"point", "m", Vector, [](const C& c) { return c.point; }, {}, kTables, {}, {}, {"point_x", "point_y"}},
  };
  return table;
}

std::string pulloutHeader() { return csvHeader(columnsOf<DrivenBodyRecord>()); }

std::string formatPulloutRow(const DrivenBodyRecord& record) {
  return csvRow(columnsOf<DrivenBodyRecord>(), record);
}

std::string formatAlphaCells(const DrivenBodyRecord& record) {
  return csvCells(columnsOf<DrivenBodyRecord>(), record, kAlphaColumns);
}

}  // namespace polydem
