#include "formats/measurement_columns.hpp"

#include <utility>

namespace polydem {
namespace {

constexpr CsvStyle kExact{9};            // times, positions, forces
constexpr CsvStyle kReading{6};          // derived readings
constexpr CsvStyle kUnlessNaN{6, true};  // a derived reading, empty where not measurable

/// A float64 column, its unit by its name's suffix.
template <class Row>
Column<Row> number(const char* name, std::function<double(const Row&)> get, CsvStyle csv) {
  return {name, csvColumnUnits(name), ColumnType::Float64,
          [get = std::move(get)](const Row& r) { return ColumnValue(get(r)); }, csv};
}

/// Two float64 columns `x` and `y` of one vector; units by the first's suffix.
template <class Row>
Column<Row> vector(const char* name, const char* x, const char* y, std::function<Vec2(const Row&)> get,
                   CsvStyle csv) {
  return {name,
          csvColumnUnits(x),
          ColumnType::Vector,
          [get = std::move(get)](const Row& r) { return ColumnValue(get(r)); },
          csv,
          kEveryFormat,
          {},
          {},
          {x, y}};
}

/// A count (int64; units "1", as the export gives every count).
template <class Row>
Column<Row> count(const char* name, std::function<std::int64_t(const Row&)> get) {
  return {name, csvColumnUnits(name), ColumnType::Int64,
          [get = std::move(get)](const Row& r) { return ColumnValue(get(r)); }};
}

/// A name (text, no units), such as a box's or a step's, even where it is a digit.
template <class Row>
Column<Row> text(const char* name, std::function<std::string(const Row&)> get) {
  return {name, "", ColumnType::Text, [get = std::move(get)](const Row& r) { return ColumnValue(get(r)); }};
}

}  // namespace

template <>
const ColumnTable<SamplingBoxRow>& columnsOf<SamplingBoxRow>() {
  using R = SamplingBoxRow;
  static const ColumnTable<R> table{
      number<R>(
          "time_s", [](const R& r) { return r.time; }, kExact),
      number<R>(
          "dh_m", [](const R& r) { return r.dh; }, kExact),
      text<R>("box", [](const R& r) { return r.box; }),
      count<R>("grains", [](const R& r) { return r.grains; }),
      count<R>("grains_counted", [](const R& r) { return r.grainsCounted; }),
      number<R>(
          "coordination_number", [](const R& r) { return r.coordinationNumber; }, kReading),
      number<R>(
          "porosity", [](const R& r) { return r.porosity; }, kReading),
      count<R>("contacts", [](const R& r) { return r.contacts; }),
      number<R>(
          "phi_deg", [](const R& r) { return r.phiDeg; }, kReading),
      number<R>(
          "elongation", [](const R& r) { return r.elongation; }, kUnlessNaN),
      number<R>(
          "major_axis_N", [](const R& r) { return r.majorAxis; }, kReading),
      number<R>(
          "mu_eff", [](const R& r) { return r.effectiveFriction; }, kUnlessNaN),
      number<R>(
          "downflow_m_s", [](const R& r) { return r.downflow; }, kReading),
  };
  return table;
}

template <>
const ColumnTable<PorosityCellRow>& columnsOf<PorosityCellRow>() {
  using R = PorosityCellRow;
  static const ColumnTable<R> table{
      vector<R>(
          "centre", "x_m", "y_m", [](const R& r) { return r.centre; }, kReading),
      number<R>(
          "porosity", [](const R& r) { return r.porosity; }, kUnlessNaN),
  };
  return table;
}

template <>
const ColumnTable<FieldGrainRow>& columnsOf<FieldGrainRow>() {
  using R = FieldGrainRow;
  static const ColumnTable<R> table{
      // uint32 as in the snapshots; units "1" as the export has always given this column.
      {"tag", csvColumnUnits("tag"), ColumnType::UInt32,
       [](const R& r) { return ColumnValue(static_cast<std::int64_t>(r.tag)); }},
      vector<R>(
          "position", "x_m", "y_m", [](const R& r) { return r.position; }, kExact),
      number<R>(
          "vy_relative", [](const R& r) { return r.vyRelative; }, kReading),
      number<R>("rotation_rad", [](const R& r) { return r.rotation; }, {9, true}),
      count<R>("contacts", [](const R& r) { return r.contacts; }),
  };
  return table;
}

template <>
const ColumnTable<ForceChainRow>& columnsOf<ForceChainRow>() {
  using R = ForceChainRow;
  static const ColumnTable<R> table{
      vector<R>(
          "a", "xa_m", "ya_m", [](const R& r) { return r.a; }, kExact),
      vector<R>(
          "contact", "x_contact_m", "y_contact_m", [](const R& r) { return r.contact; }, kExact),
      vector<R>(
          "b", "xb_m", "yb_m", [](const R& r) { return r.b; }, kExact),
      number<R>(
          "normal_force_N", [](const R& r) { return r.normalForce; }, kReading),
  };
  return table;
}

template <>
const ColumnTable<BoxForceRow>& columnsOf<BoxForceRow>() {
  using R = BoxForceRow;
  static const ColumnTable<R> table{
      text<R>("box", [](const R& r) { return r.box; }),
      vector<R>(
          "force", "fx_N", "fy_N", [](const R& r) { return r.force; }, kExact),
  };
  return table;
}

template <>
const ColumnTable<FieldStepRow>& columnsOf<FieldStepRow>() {
  using R = FieldStepRow;
  static const ColumnTable<R> table{
      text<R>("step", [](const R& r) { return r.step; }),
      number<R>(
          "nominal_dh_m", [](const R& r) { return r.nominalDh; }, kExact),
      number<R>(
          "dh_m", [](const R& r) { return r.dh; }, kExact),
      number<R>(
          "time_s", [](const R& r) { return r.time; }, kExact),
  };
  return table;
}

}  // namespace polydem
