#include "formats/scene_columns.hpp"

#include <limits>

namespace polydem {
namespace {

constexpr CsvStyle kScene{12};   // times, positions, velocities, forces
constexpr CsvStyle kEnergy{15};  // the ledger's terms, whose balance is a small difference

/// A float64 column of a scene table.
template <class Row>
Column<Row> number(const char* name, const char* unit, std::function<double(const Row&)> get,
                   CsvStyle csv = kScene) {
  return {name, unit, ColumnType::Float64,
          [get = std::move(get)](const Row& r) { return ColumnValue(get(r)); }, csv};
}

template <class Row>
Column<Row> tag(const char* name, std::function<std::uint32_t(const Row&)> get) {
  return {name, "", ColumnType::UInt32,
          [get = std::move(get)](const Row& r) { return ColumnValue(static_cast<std::int64_t>(get(r))); }};
}

template <class Row>
Column<Row> text(const char* name, std::function<std::string(const Row&)> get) {
  return {name, "", ColumnType::Text, [get = std::move(get)](const Row& r) { return ColumnValue(get(r)); }};
}

}  // namespace

template <>
const ColumnTable<TrajectoryRow>& columnsOf<TrajectoryRow>() {
  using R = TrajectoryRow;
  static const ColumnTable<R> table{
      number<R>("time_s", "s", [](const R& r) { return r.time; }),
      tag<R>("tag", [](const R& r) { return r.body.tag; }),
      number<R>("x_m", "m", [](const R& r) { return r.body.position.x; }),
      number<R>("y_m", "m", [](const R& r) { return r.body.position.y; }),
      number<R>("angle_rad", "rad", [](const R& r) { return r.body.angle; }),
      number<R>("vx_m_s", "m/s", [](const R& r) { return r.body.velocity.x; }),
      number<R>("vy_m_s", "m/s", [](const R& r) { return r.body.velocity.y; }),
      number<R>("omega_rad_s", "rad/s", [](const R& r) { return r.body.angularVelocity; }),
  };
  return table;
}

template <>
const ColumnTable<SceneContactRow>& columnsOf<SceneContactRow>() {
  using R = SceneContactRow;
  static const ColumnTable<R> table{
      number<R>("time_s", "s", [](const R& r) { return r.time; }),
      tag<R>("tag_a", [](const R& r) { return r.contact.tagA; }),
      tag<R>("tag_b", [](const R& r) { return r.contact.tagB; }),
      number<R>("overlap_area_m2", "m^2", [](const R& r) { return r.contact.area; }),
      number<R>("point_x_m", "m", [](const R& r) { return r.contact.point.x; }),
      number<R>("point_y_m", "m", [](const R& r) { return r.contact.point.y; }),
      number<R>("normal_x", "1", [](const R& r) { return r.contact.normal.x; }),
      number<R>("normal_y", "1", [](const R& r) { return r.contact.normal.y; }),
      number<R>("force_n_N", "N", [](const R& r) { return r.contact.normalForce; }),
      number<R>("force_t_N", "N", [](const R& r) { return r.contact.tangentialForce; }),
  };
  return table;
}

template <>
const ColumnTable<EnergyRow>& columnsOf<EnergyRow>() {
  using R = EnergyRow;
  // J per metre of depth: the model is two-dimensional.
  static const ColumnTable<R> table{
      number<R>("time_s", "s", [](const R& r) { return r.time; }),
      number<R>(
          "kinetic_translational_J", "J", [](const R& r) { return r.energy.kineticTranslational; }, kEnergy),
      number<R>(
          "kinetic_rotational_J", "J", [](const R& r) { return r.energy.kineticRotational; }, kEnergy),
      number<R>(
          "elastic_stored_J", "J", [](const R& r) { return r.energy.elasticStored; }, kEnergy),
      number<R>(
          "work_gravity_J", "J", [](const R& r) { return r.energy.workGravity; }, kEnergy),
      number<R>(
          "work_driven_J", "J", [](const R& r) { return r.energy.workDriven; }, kEnergy),
      number<R>(
          "dissipated_damping_J", "J", [](const R& r) { return r.energy.dissipatedDamping; }, kEnergy),
      number<R>(
          "dissipated_friction_J", "J", [](const R& r) { return r.energy.dissipatedFriction; }, kEnergy),
      number<R>(
          "elastic_unreturned_J", "J", [](const R& r) { return r.energy.elasticUnreturned; }, kEnergy),
      number<R>(
          "balance_J", "J", [](const R& r) { return r.energy.balance(); }, kEnergy),
  };
  return table;
}

template <>
const ColumnTable<DrivenRow>& columnsOf<DrivenRow>() {
  using R = DrivenRow;
  // The force and torque the other bodies exert on the driven body.
  static const ColumnTable<R> table{
      number<R>("time_s", "s", [](const R& r) { return r.time; }),
      tag<R>("tag", [](const R& r) { return r.body.tag; }),
      number<R>("x_m", "m", [](const R& r) { return r.body.position.x; }),
      number<R>("y_m", "m", [](const R& r) { return r.body.position.y; }),
      number<R>("angle_rad", "rad", [](const R& r) { return r.body.angle; }),
      number<R>("vx_m_s", "m/s", [](const R& r) { return r.prescribed.velocity.x; }),
      number<R>("vy_m_s", "m/s", [](const R& r) { return r.prescribed.velocity.y; }),
      number<R>("omega_rad_s", "rad/s", [](const R& r) { return r.prescribed.angular; }),
      number<R>("force_x_N", "N", [](const R& r) { return r.body.force.x; }),
      number<R>("force_y_N", "N", [](const R& r) { return r.body.force.y; }),
      number<R>("torque_N_m", "N m", [](const R& r) { return r.body.torque; }),
  };
  return table;
}

template <>
const ColumnTable<BodyListRow>& columnsOf<BodyListRow>() {
  using R = BodyListRow;
  // Walls and driven bodies have no mass of their own: inf, as their inverse mass is 0.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  static const ColumnTable<R> table{
      tag<R>("tag", [](const R& r) { return r.body.tag; }),
      text<R>("kind",
              [](const R& r) {
                return r.body.motion == Motion::Dynamic ? "grain"
                       : r.body.motion == Motion::Fixed ? "wall"
                                                        : "driven";
              }),
      text<R>("material", [](const R& r) { return r.material; }),
      number<R>("mass_kg", "kg",
                [](const R& r) { return r.body.motion == Motion::Dynamic ? r.body.mass : kInf; }),
      number<R>("moment_of_inertia_kg_m2", "kg m^2",
                [](const R& r) { return r.body.motion == Motion::Dynamic ? r.body.momentOfInertia : kInf; }),
      number<R>("area_m2", "m^2", [](const R& r) { return r.body.area; }),
      text<R>("source", [](const R& r) { return r.source; }),
  };
  return table;
}

}  // namespace polydem
