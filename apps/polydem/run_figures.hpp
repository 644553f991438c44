// The figures of a pullout run (figures/ of the run directory, docs/outputs.md): drawn by the command line
// from what the run measured, with the figures module.
#pragma once

#include "analysis/force_curve.hpp"
#include "figures/figures.hpp"
#include "io/csv_table.hpp"
#include "measure/field_steps.hpp"
#include "measure/sampling_boxes.hpp"
#include "run/record_tables.hpp"
#include "world/world.hpp"

#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace polydem::app {

/// A sampling box's colour: one for the box in every figure (its outline in the box
/// location picture, its curves, its roses), so that a reader can follow a box by colour.
struct BoxColour {
  std::string_view box;
  Rgb colour;
};
/// The boxes of samplingBoxes, in the order of their definition.
inline constexpr std::array<BoxColour, 5> kBoxColours{{{"1", {0.84, 0.15, 0.16}},
                                                       {"2", {0.12, 0.47, 0.71}},
                                                       {"3", {0.58, 0.40, 0.74}},
                                                       {"c", {0.17, 0.63, 0.17}},
                                                       {"b", {1.00, 0.50, 0.05}}}};
/// The colour of a box not in kBoxColours.
inline constexpr Rgb kUnknownBoxColour{0.35, 0.35, 0.35};
/// `box`'s colour in kBoxColours, kUnknownBoxColour for a name not in it.
Rgb boxColour(std::string_view box);

/// The width (pt) of a force-chain segment carrying `force` of the step's largest
/// `maxForce`: from a hairline to 1.8 pt, in proportion.
double chainWidthPt(double force, double maxForce);

/// The grains of a step as its grains table (fields/step-<N>-grains.csv) recorded them,
/// drawn with the shapes of `world` now: each grain's shape turned back by its rotation
/// between the step and now (from `reference`) and moved to its recorded centre; the
/// walls and driven bodies, the driven ones moved by `dhShift` (m, the step's dh minus
/// now's), everything cut at `ceilingAbove` over the highest grain centre.
struct StepGrains {
  std::vector<std::vector<Vec2>> polygons;  ///< per grain of the table present in `world`
  std::vector<Vec2> centres;
  std::vector<double> vyRelative;
  std::vector<double> rotation;  ///< rad since the pull started (0 where not recorded)
  std::vector<std::vector<Vec2>> solids;
  double top = 0.0;  ///< the highest grain centre (m)
};
StepGrains grainsAtStep(const World& world, const RotationReference& reference, const CsvTable& grains,
                        double dhShift, double ceilingAbove);

/// At step `in.step` (I..V), from its files: porosity (per grain, that of the cell its
/// centre lies in), v_y / v_plate with force chains (their widths in proportion to F_N,
/// with a key), and rotation since the start of the pull pictures of the bed, two journal
/// columns wide. Titles give the dh of the state drawn, in mm. Then drawFieldStepsFigure
/// with the steps so far. (The boxes' force roses are drawn at the end, all on one scale:
/// drawRoseFigures.)
void drawStepFigures(const StepFigureInput& in);

/// The v_y / v_plate pictures with force chains of every step I..V measured so far, one
/// panel each, on one colour scale and one force-chain width scale (the largest F_N of all
/// those steps), from `fields` (the steps' grains, chains and steps.csv) and the grains'
/// shapes in `world`, whose recorded body is at displacement `dhNow` (grainsAtStep). No
/// panels when no step's grains.csv exists.
/// With `steps`, only those steps (in that order; one not measured is left out); with
/// `maxForce` > 0, the chain widths on that scale instead (several runs on one scale).
GrainPanels fieldStepsFigure(const World& world, const RecordSettings& settings, double dhNow,
                             const RotationReference& reference, const std::filesystem::path& fields,
                             const std::vector<std::string>& steps = {}, double maxForce = 0.0);
/// The largest F_N of the force chains of `steps` in `fields` (step-<N>-chains.csv); 0
/// when none is there.
double largestChainForce(const std::filesystem::path& fields, const std::vector<std::string>& steps);
/// The key to the chain widths of a figure whose largest force is `maxForce` (N).
SegmentKey chainKey(double maxForce);
/// figures/fields_steps.png (and its PDF and SVG): fieldStepsFigure side by side
/// (drawGrainPanels); nothing when it has no panels.
void drawFieldStepsFigure(const World& world, const RecordSettings& settings, double dhNow,
                          const RotationReference& reference, const std::filesystem::path& fields,
                          const std::filesystem::path& png);

/// At the pull's start (step "0"), from fields/step-0-grains.csv: figures/box_locations.png,
/// boxLocationPicture with the dh of the state in its title.
void drawPullStartFigures(const StepFigureInput& in);

/// The bed's grains in grey, walls and plate dark, each sampling box of samplingBoxes for
/// a plate at [plateLo, plateHi] outlined in its own colour and labelled with its name, in
/// the order of their definition, then the dashed centre line.
GrainPicture boxLocationPicture(const StepGrains& grains, Vec2 plateLo, Vec2 plateHi,
                                const RecordSettings& settings);

/// The roses of every sampling box at the pull's start (step 0) and at the steps I..V,
/// from fields/step-<N>-box-forces.csv under `fields` (a step without its file:
/// "not reached"), one grid per box in the order of their definition, all with
/// commonRoseExtent over every rose of the run, which their titles state; each box's points
/// in its colour (boxColour). Empty when no
/// step file exists.
std::vector<RoseGrid> roseFigures(const RecordSettings& settings, const std::filesystem::path& fields);
/// figures/rose_box_<name>.png of roseFigures (nothing when there is no step file).
void drawRoseFigures(const RecordSettings& settings, const std::filesystem::path& fields,
                     const std::filesystem::path& figures);

/// The height (pt) of the three panels of the direction-evolution figure, one column wide.
inline constexpr int kDirectionEvolutionHeightPt = 420;

/// `phiDeg` (the orientation of an ellipse's axis, defined up to half turns) with each
/// finite value moved by whole half turns to lie within 90 degrees of the finite one before
/// it, then the whole series by whole half turns so that its median is in [0, 180); NaN
/// stays NaN.
std::vector<double> unwrappedOrientationDeg(const std::vector<double>& phiDeg);

/// The three panels of the direction-evolution figure without curves: their titles, axes
/// and guides (a) phi with guides at 0, 90 and 180 degrees, b) e on a log axis, c) the long
/// axis), for one run's boxes and for the spread across runs alike.
std::vector<LinePlot> directionEvolutionAxes();

/// The panels of the direction-evolution figure, per box in its colour: a) phi unwrapped
/// (unwrappedOrientationDeg) as markers, b) the elongation e on a log axis, c) the long
/// axis of the force ellipse, against dh (mm).
std::vector<LinePlot> directionEvolutionPanels(const std::vector<BoxSeries>& boxSeries);

/// The paper's direction-evolution figure from boxes.csv: directionEvolutionPanels stacked
/// one column wide; undefined cells are left out.
void drawDirectionEvolution(const std::vector<BoxSeries>& boxSeries, const std::filesystem::path& png);

/// The force-displacement figure against dh in mm ("Δh (mm)"; `dh` and the steps' dh are
/// in metres): the curve, its smoothed curve (the phase detection's LOESS), the phases
/// shaded, the linear fit over its range and the field `steps` (name, dh) within the
/// curve's range as labelled vertical lines, into `png` and its PDF and SVG.
void drawForceDisplacement(const std::vector<double>& dh, const std::vector<double>& force,
                           const ForceCurveReport& report, const std::filesystem::path& png,
                           const std::vector<std::pair<std::string, double>>& steps = {});

/// Records either side of each point in the moving mean and standard deviation of the
/// down-flow figure (a window of 11 records; at the default record interval a few
/// avalanches wide, short against the phases).
inline constexpr std::size_t kDownflowHalfWindow = 5;

/// Z per box against dh (mm), each box in its colour; a box with fewer than
/// kFewGrainsInBox grains says so in its legend entry and the title.
LinePlot coordinationPlot(const std::vector<BoxSeries>& boxSeries);
/// mu_eff per box against dh (mm), each box in its colour.
LinePlot frictionPlot(const std::vector<BoxSeries>& boxSeries);
/// The down-flow per box but c against dh (mm), each box in its colour: the moving mean
/// -+ one moving standard deviation over kDownflowHalfWindow records either side.
LinePlot downflowPlot(const std::vector<BoxSeries>& boxSeries);

/// Each figure as PNG, PDF and SVG (figures.hpp), line plots one journal column wide:
/// force_displacement.png (drawForceDisplacement, with config's field steps I..V),
/// alpha.png (alpha and its edge variant), d_force.png, and from boxes.csv against dh:
/// coordination.png (coordinationPlot), mu_eff.png (frictionPlot), downflow.png
/// (downflowPlot) and direction_evolution.png (drawDirectionEvolution); then the
/// roses from `fields` (drawRoseFigures).
void drawRunFigures(const std::vector<DrivenBodyRecord>& records, const ForceCurveReport& report,
                    const RecordSettings& settings, const std::filesystem::path& boxesCsv,
                    const std::filesystem::path& fields, const std::filesystem::path& figures);

/// The paper's colour key of v_y on `picture`: values in units of v_plate from -1 to 2,
/// green at 1 (moving with the plate), yellow faster, blue slower or downward.
void useVelocityKey(GrainPicture& picture);

}  // namespace polydem::app
