// The column tables of the measurements' own tables (formats/column_table.hpp), one per
// row type: boxes.csv and the files of fields/ (measure/sampling_boxes.hpp and
// measure/field_steps.hpp measure them; docs/outputs.md has the columns):
//
//   SamplingBoxRow   a sampling box at a record: boxes.csv
//   PorosityCellRow  a cell of the porosity field: fields/step-<N>-porosity.csv
//   FieldGrainRow    a grain at a step: fields/step-<N>-grains.csv
//   ForceChainRow    a contact as a force chain's link: fields/step-<N>-chains.csv
//   BoxForceRow      a force vector of a box's rose: fields/step-<N>-box-forces.csv
//   FieldStepRow     a step written: fields/steps.csv
//
// The rows are plain numbers and names: measure converts its analysis results into them
// (formats sees neither analysis nor measure), writes each file's header with csvHeader()
// and its rows with csvRow(), and the HDF5 export takes each column's type and unit from
// these tables. Units follow the names' suffixes (csvColumnUnits), counts are int64, a tag
// uint32, names text, the rest float64, as the export has always written them. The
// digits are the files' own: 9 for times, positions and forces, 6 for derived readings,
// and an empty cell where a reading is not measurable (NaN in the row).
#pragma once

#include "formats/column_table.hpp"

#include <polydem/vec2.hpp>

#include <cstdint>
#include <limits>
#include <string>

namespace polydem {

struct SamplingBoxRow {
  double time = 0.0;                ///< s, the record's
  double dh = 0.0;                  ///< m, the record's
  std::string box;                  ///< "1", "2", "3", "c", "b"
  std::int64_t grains = 0;          ///< grain centres in the box
  std::int64_t grainsCounted = 0;   ///< of those, the ones with >= 2 contacts (Z's)
  double coordinationNumber = 0.0;  ///< Z
  double porosity = 1.0;
  std::int64_t contacts = 0;  ///< contact points in the box
  double phiDeg = 0.0;        ///< the force ellipse's major axis from +x
  /// the ellipse's axis ratio; NaN (an empty cell) where it is undefined
  double elongation = std::numeric_limits<double>::quiet_NaN();
  double majorAxis = 0.0;  ///< N
  /// mu_eff; NaN (an empty cell) without a contact with F_N > 0
  double effectiveFriction = std::numeric_limits<double>::quiet_NaN();
  double downflow = 0.0;  ///< m/s
};

struct PorosityCellRow {
  Vec2 centre;  ///< m
  /// NaN (an empty cell) for a masked cell with no open cell in its window
  double porosity = std::numeric_limits<double>::quiet_NaN();
};

struct FieldGrainRow {
  std::uint32_t tag = 0;
  Vec2 position;            ///< m
  double vyRelative = 0.0;  ///< v_y over the recorded body's velocity (v_y itself where that is 0)
  /// rad since the pull started; NaN (an empty cell) for a grain the reference does not hold
  double rotation = std::numeric_limits<double>::quiet_NaN();
  std::int64_t contacts = 0;
};

struct ForceChainRow {
  Vec2 a;                    ///< m: body A's centre, or the contact point for a wall or the plate
  Vec2 contact;              ///< m
  Vec2 b;                    ///< m: likewise for body B
  double normalForce = 0.0;  ///< N
};

struct BoxForceRow {
  std::string box;
  Vec2 force;  ///< N
};

struct FieldStepRow {
  std::string step;        ///< "I" ... "V", or a number past the tenth
  double nominalDh = 0.0;  ///< m, the dh the step stands for
  double dh = 0.0;         ///< m, of the state measured
  double time = 0.0;       ///< s since the pull started
};

template <>
const ColumnTable<SamplingBoxRow>& columnsOf<SamplingBoxRow>();
template <>
const ColumnTable<PorosityCellRow>& columnsOf<PorosityCellRow>();
template <>
const ColumnTable<FieldGrainRow>& columnsOf<FieldGrainRow>();
template <>
const ColumnTable<ForceChainRow>& columnsOf<ForceChainRow>();
template <>
const ColumnTable<BoxForceRow>& columnsOf<BoxForceRow>();
template <>
const ColumnTable<FieldStepRow>& columnsOf<FieldStepRow>();

}  // namespace polydem
