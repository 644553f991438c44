// What a pullout run measures at every record besides the plate force: the cone
// angle alpha (into pullout.csv) and the sampling boxes 1, 2, 3, c and b (rows of
// boxes.csv), following the paper's sections "Results" and appendix.
//
// Boxes, with s = plate width / 0.4 m scaling the paper's sizes and the plate's
// current position (boxes 1, 2, 3, c move with it; b stays at the bottom); a box side
// given as analysis.box_side replaces s*0.1:
//   1  s*0.1 x s*0.1, above the plate, outside its right edge
//   2  s*0.1 x s*0.1, above the plate, inside its right edge
//   3  s*0.1 x s*0.1, below the plate, outside its right edge
//   c  s*0.2 x s*0.1, centred above the plate
//   b  s*0.2 x s*0.1, fixed, centred on the bottom of the box
// boxes.csv columns (kBoxesHeader): time_s, dh_m, box, grains (grain centres in the
// box), grains_counted (those with >= 2 contacts, over which Z is the mean),
// coordination_number, porosity, contacts (contact points in the box), phi_deg,
// elongation (empty where undefined: fewer than two contacts, or all along one line),
// major_axis_N, mu_eff (median |F_T| / F_N over the box's contacts with F_N > 0, divided
// by contact.mu; empty without such a contact) and downflow_m_s (grains in the box with
// v_y < 0 times their mean |v_y|; analysis/fields.hpp has both definitions). Every
// statistic of a row is over that row's `grains`: in the default
// preset the boxes hold a handful of grains, so a box under kFewGrainsInBox is flagged once
// in run.log (fewGrainWarnings) and in the legend of figures/coordination.png.
//
// backfill_left_deg, backfill_right_deg, surface_mean_m, heap_height_m and heap_slope_deg
// are the free surfaces of analysis/surface_shape.hpp, in columns one mean grain diameter
// wide, the heap measured from the mean surface of the first record.
//
// alpha_deg is the appendix's definition read literally (ConeAngleResult::alphaDeg);
// alpha_edge_deg its variant by the outermost corner per height bin
// (ConeAngleResult::edgeAlphaDeg); both empty when there is no co-moving structure on
// both sides.
//
// Fields at the paper's steps I-V (dh = 5e-4, 1e-2, 3e-2, 7.5e-2, 1.5e-1 m, scaled by
// s): at the first record at or past each, fields/step-<N>-porosity.csv (exact
// porosity on a grid of cells one mean grain diameter wide), fields/step-<N>-grains.csv
// (per grain: position, v_y relative to v_plate, rotation since the start of the pull,
// contacts) and fields/step-<N>-chains.csv (force chains: centre A, contact point,
// centre B, F_N), fields/step-<N>-box-forces.csv (per sampling box its rose: the
// symmetrised force vectors, box,fx_N,fy_N). fields/steps.csv lists the steps written:
// name, the nominal dh, the dh and pull time of the state they were measured on (the
// first at or past it). At the pull's start (the first record, dh = 0) only
// fields/step-0-box-forces.csv is written, the roses' step 0; it is not a row of steps.csv.
//
// Rotation: the paper's "cumulative rotation theta (integrated, not wrapped)" is the
// turn since the pull started, angle(now) - angle(pull start) per tag, from the
// run's RotationReference (scenario/rotation_reference.hpp); the world's absolute
// angle also holds each grain's placement angle and its spin during deposition.
#pragma once

#include "analysis/fields.hpp"
#include "scenario/pullout.hpp"

#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace polydem {

class PulloutMeasurements {
 public:
  /// `fieldsDirectory`: where the step I-V fields go; `lastDh`: dh of the last record
  /// already made (a resumed run), so that a step is written once; `startSurface`: the
  /// mean surface height of the first record (m) that the heap is measured from, NaN
  /// when the first record is still to come (it then sets it).
  PulloutMeasurements(const PulloutConfig& config, std::filesystem::path fieldsDirectory,
                      double lastDh = -1.0, double startSurface = std::numeric_limits<double>::quiet_NaN())
      : config_(config),
        fieldsDirectory_(std::move(fieldsDirectory)),
        lastDh_(lastDh),
        startSurface_(startSurface) {}

  /// A step I-V as it was measured: its name, the dh it stands for, and the dh and pull
  /// time of the state it was measured on (the first record or snapshot at or past it).
  struct FieldStep {
    std::string name;
    double nominalDh = 0.0;  ///< m
    double dh = 0.0;         ///< m
    double time = 0.0;       ///< s since the pull started
  };
  /// Called at each step I-V after its CSV files are written, with the world as it is
  /// then (the command line draws the step's pictures here).
  using FieldStepHook = std::function<void(const World&, std::uint32_t plateTag, const FieldStep& step)>;
  void setFieldStepHook(FieldStepHook hook) { fieldStepHook_ = std::move(hook); }
  /// Called once at the pull's start (the first record at dh >= 0 of a run that had
  /// none), after fields/step-0-box-forces.csv is written, with step "0" (nominal dh 0).
  void setPullStartHook(FieldStepHook hook) { pullStartHook_ = std::move(hook); }
  /// The name of the pull start among the rose steps: "0".
  static constexpr const char* kPullStartStep = "0";
  static constexpr const char* kBoxForcesHeader = "box,fx_N,fy_N";
  /// fields/step-<N>-box-forces.csv of `world`: per sampling box, the force vectors of its
  /// rose (BoxStatistics::forceVectors, +F_N n and -F_N n per contact in the box), one row each.
  std::string boxForcesCsv(const World& world, std::uint32_t plateTag) const;
  /// The grains' angles at the start of the pull, which the rotation field is measured
  /// from; must outlive this object (the run's own, which it fills when the pull starts).
  void setRotationReference(const RotationReference* reference) { rotationReference_ = reference; }
  static constexpr const char* kStepsHeader = "step,nominal_dh_m,dh_m,time_s";

  /// The record observer: fills the cone angle, the side walls' forces and the free
  /// surfaces (backfill, surface, heap) of `record` and queues the boxes' rows.
  void measure(const World& world, std::uint32_t plateTag, DrivenBodyRecord& record);
  /// Rows of boxes.csv measured since the last call.
  std::vector<std::string> takeBoxRows();

  /// The paper's steps I-V scaled to this configuration's plate: (name, dh in m).
  std::vector<std::pair<std::string, double>> fieldSteps() const;

  /// The five boxes for a plate whose rectangle is [plateLo, plateHi].
  std::vector<std::pair<std::string, Box>> boxes(Vec2 plateLo, Vec2 plateHi) const;
  /// Exact porosity over the box on cells one mean grain diameter wide, up to one cell
  /// above the highest grain centre.
  PorosityField bedPorosity(const World& world) const;

  /// The five boxes around the plate of `world` as it is now.
  std::vector<std::pair<std::string, Box>> boxes(const World& world, std::uint32_t plateTag) const;

  static constexpr int kBoxCount = 5;
  /// The mean force vector is not a column: the vectors are symmetrised (+F and -F per
  /// contact), so it is zero by construction.
  static constexpr const char* kBoxesHeader =
      "time_s,dh_m,box,grains,grains_counted,coordination_number,porosity,contacts,"
      "phi_deg,elongation,major_axis_N,mu_eff,downflow_m_s";
  /// One row of boxes.csv (no line end). The elongation is an empty cell where it is
  /// undefined: fewer than two contacts in the box, or all their normals along one line;
  /// mu_eff is an empty cell where it is NaN (no contact with F_N > 0 in the box).
  static std::string formatBoxRow(double time, double dh, const std::string& box, const BoxStatistics& stats);

 private:
  void measureSurfaces(const World& world, std::uint32_t plateTag, DrivenBodyRecord& record);
  void writeFields(const World& world, std::uint32_t plateTag, const FieldStep& step) const;

  PulloutConfig config_;
  std::filesystem::path fieldsDirectory_;
  double lastDh_;
  double startSurface_;
  std::vector<std::string> rows_;
  FieldStepHook fieldStepHook_;
  FieldStepHook pullStartHook_;
  const RotationReference* rotationReference_ = nullptr;
};

/// The bounding box (lower-left, upper-right corner) of the plate `plateTag` as it is now.
std::pair<Vec2, Vec2> plateRectangle(const World& world, std::uint32_t plateTag);

/// The width of the co-moving zone at the surface (m, analysis/surface_shape.hpp:
/// comovingSurfaceWidth over [0, boxWidth], columns one mean grain diameter wide, a top
/// layer two diameters deep) of the grains of a step's fields/step-<N>-grains.csv; NaN
/// when the file is missing or holds no grain.
double comovingSurfaceWidthAtStep(const std::filesystem::path& grainsCsv, double boxWidth, double meanRadius);

/// Fewer grain centres than this in a sampling box make its statistics (Z above all: a
/// mean over the grains with >= 2 contacts) averages over a handful of grains; such a
/// box is flagged in run.log and in the Z-per-box figure.
constexpr std::size_t kFewGrainsInBox = 20;

/// One box's rows of boxes.csv, in file order.
struct BoxSeries {
  std::string box;                         ///< "1", "2", "3", "c", "b"
  std::vector<double> dh;                  ///< m
  std::vector<double> coordinationNumber;  ///< Z
  std::vector<std::size_t> grains;         ///< grain centres in the box
  std::vector<double> effectiveFriction;   ///< mu_eff; NaN for an empty cell or no such column
  std::vector<double> downflow;            ///< downflow_m_s (m/s); NaN likewise
  std::vector<std::size_t> contacts;       ///< contacts (contact points in the box); 0 when missing
  std::vector<double> phiDeg;              ///< phi_deg; NaN where contacts < 2 (undefined) or missing
  std::vector<double> elongation;          ///< elongation; NaN for an empty cell (undefined) or missing
  std::vector<double> majorAxis;           ///< major_axis_N (N); NaN where contacts < 2 or missing
  std::size_t minGrains() const;           ///< 0 when there are no rows
  std::size_t maxGrains() const;
  bool fewGrains() const { return !grains.empty() && minGrains() < kFewGrainsInBox; }
  /// "box 1", with " (4-11 grains)" appended when fewGrains().
  std::string label() const;
};

/// The series of boxes.csv text, boxes in order of first appearance. Columns are found
/// by header name (dh_m, box, grains, coordination_number; contacts, phi_deg, elongation,
/// major_axis_N, mu_eff and downflow_m_s when present, NaN otherwise), so added or removed columns do not
/// break it; rows that are cut short or do not parse are skipped (a run killed mid-row leaves one; resume
/// rewrites it). No header or a missing column: empty.
std::vector<BoxSeries> parseBoxesCsv(std::string_view text);
/// The same from a file; a missing file gives no series.
std::vector<BoxSeries> readBoxesCsv(const std::filesystem::path& path);

/// The rose of each sampling box at one step, from fields/step-<N>-box-forces.csv text:
/// (box, its force vectors), boxes in order of first appearance. Rows that do not parse
/// are skipped; no header: empty.
std::vector<std::pair<std::string, std::vector<Vec2>>> parseBoxForcesCsv(std::string_view text);
/// The same from a file; a missing file gives none.
std::vector<std::pair<std::string, std::vector<Vec2>>> readBoxForcesCsv(const std::filesystem::path& path);

/// One line per box that ever held fewer than kFewGrainsInBox grains, naming the box
/// and its smallest and largest grain count; none when every box had enough.
std::vector<std::string> fewGrainWarnings(const std::vector<BoxSeries>& series);

/// The horizontal force of the grains on the box's side walls (N), outward positive:
/// the fixed bodies entirely left of x = 0 and entirely right of x = boxWidth. NaN for
/// a side without such a wall.
struct SideWallForces {
  double left = std::numeric_limits<double>::quiet_NaN();
  double right = std::numeric_limits<double>::quiet_NaN();
};
SideWallForces sideWallForces(const World& world, double boxWidth);

}  // namespace polydem
