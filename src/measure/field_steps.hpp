// The fields at the paper's steps I-V (dh = 5e-4, 1e-2, 3e-2, 7.5e-2, 1.5e-1 m, scaled
// by plate width / 0.4 m, or analysis.field_steps_dh) and at the pull's start, and their
// files under fields/ (docs/outputs.md has the columns):
//   step-<N>-porosity.csv    exact porosity on cells one mean grain radius wide, coarse-grained
//   step-<N>-grains.csv      per grain: position, v_y / v of the recorded body, rotation since
//                            the pull started, contacts
//   step-<N>-chains.csv      force chains: centre A, contact point, centre B, F_N
//   step-<N>-box-forces.csv  per sampling box its rose: the symmetrised force vectors
//   steps.csv                the steps written: name, nominal dh, dh and time of the state
// At the pull's start (step "0", the first record at dh >= 0) only the roses and the
// grains are written; step 0 is not a row of steps.csv. The figures of a step are drawn
// from these files after they are written (apps/polydem/run_figures.hpp), by the run and
// by `polydem analyze` alike. Each file is a column table's (formats/measurement_columns.hpp):
// the writers here convert the analysis's results into its rows.
//
// Rotation: the paper's "cumulative rotation theta (integrated, not wrapped)" is the turn
// since the pull started, angle(now) - angle(pull start) per tag, from the run's
// RotationReference; the world's absolute angle also holds each grain's placement angle
// and its spin during deposition.
#pragma once

#include "analysis/fields.hpp"
#include "formats/csv_table.hpp"
#include "formats/measurement_columns.hpp"
#include "measure/record_compute.hpp"
#include "scenario/record_settings.hpp"

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace polydem {

/// A step as it was measured: its name, the dh it stands for, and the dh and pull time
/// of the state it was measured on (the first record or snapshot at or past it).
struct FieldStep {
  std::string name;
  double nominalDh = 0.0;  ///< m
  double dh = 0.0;         ///< m
  double time = 0.0;       ///< s since the pull started
};

/// The name of the pull start among the rose steps: "0".
inline constexpr const char* kPullStartStep = "0";
/// The files' headers: their tables' names (formats/measurement_columns.hpp), which also
/// write their rows and give the HDF5 export each column's type and unit.
inline const std::string kStepsHeader = csvHeader(columnsOf<FieldStepRow>());
inline const std::string kBoxForcesHeader = csvHeader(columnsOf<BoxForceRow>());
inline const std::string kGrainsFieldHeader = csvHeader(columnsOf<FieldGrainRow>());
inline const std::string kChainsFieldHeader = csvHeader(columnsOf<ForceChainRow>());
inline const std::string kPorosityFieldHeader = csvHeader(columnsOf<PorosityCellRow>());

/// The paper's steps I-V scaled to these settings' plate: (name, dh in m).
std::vector<std::pair<std::string, double>> fieldSteps(const RecordSettings& settings);
/// Exact porosity over [0, boxWidth] on cells one mean grain radius wide, up to two
/// cells above the highest grain centre, coarse-grained over analysis.porosity_width
/// (three mean diameters by default), the driven bodies masked.
PorosityField bedPorosity(const RecordSettings& settings, const World& world);
/// fields/step-<N>-box-forces.csv of `world`: per sampling box, the force vectors of its
/// rose (BoxStatistics::forceVectors, +F_N n and -F_N n per contact in the box).
std::string boxForcesCsv(const RecordSettings& settings, const World& world, std::uint32_t plate,
                         double friction);

/// Writes the fields of one step (or of the pull start) into a folder and lists what it
/// wrote, so that the figures can be drawn from the files afterwards.
class FieldStepCompute final : public RecordCompute {
 public:
  /// `pullStart`: the compute of step 0 (roses and grains at the first record at
  /// dh >= 0); else that of the steps I-V.
  FieldStepCompute(const RecordSettings& settings, std::filesystem::path folder, bool pullStart);
  std::string_view name() const override { return pullStart_ ? "pull_start_fields" : "step_fields"; }
  const Trigger& trigger() const override { return trigger_; }
  void compute(const RecordContext& context, const TriggerMark& mark) override;
  /// The steps written since the last call, in order.
  std::vector<FieldStep> takeWritten();

 private:
  RecordSettings settings_;
  std::filesystem::path folder_;
  bool pullStart_;
  Trigger trigger_;
  std::vector<FieldStep> written_;
};

/// The rose of each sampling box at one step, from fields/step-<N>-box-forces.csv text:
/// (box, its force vectors), boxes in order of first appearance. Rows that do not parse
/// are skipped; no header: empty.
std::vector<std::pair<std::string, std::vector<Vec2>>> parseBoxForcesCsv(std::string_view text);
/// The same from a file; a missing file gives none.
std::vector<std::pair<std::string, std::vector<Vec2>>> readBoxForcesCsv(const std::filesystem::path& path);

/// The width of the co-moving zone at the surface (m, analysis/surface_shape.hpp:
/// comovingSurfaceWidth over [0, boxWidth], columns one mean grain diameter wide, a top
/// layer two diameters deep) of the grains of a step's fields/step-<N>-grains.csv; NaN
/// when the file is missing or holds no grain.
double comovingSurfaceWidthAtStep(const std::filesystem::path& grainsCsv, double boxWidth, double meanRadius);

}  // namespace polydem
