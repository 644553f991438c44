// Several runs in one figure each: the figures `polydem compare` and `polydem sweep`
// draw from run directories (their pullout.csv, boxes.csv and summary.json).
#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace polydem::app {

struct OverlayRun {
  std::filesystem::path directory;  ///< a run directory
  std::string label;                ///< its legend entry
  /// Its value of the compared setting (e.g. contact.mu), the x of the figures against
  /// that setting; NaN: the run has no point there.
  double value = std::numeric_limits<double>::quiet_NaN();
};

/// One quantity of several runs against dh, each run on its own dh (m).
struct RunCurve {
  std::vector<double> dh;
  std::vector<double> values;
};

/// The spread of several runs' curves at each dh of the longest one (its records; runs of
/// one preset record at the same dh): each curve read by linear interpolation between its
/// records (NaN beyond its ends or next to a NaN), then the median, smallest and largest of
/// the finite readings; NaN where no run has one.
struct AcrossRuns {
  std::vector<double> dh;
  std::vector<double> median, low, high;
};
AcrossRuns acrossRuns(const std::vector<RunCurve>& curves);

/// The mean and sample standard deviation of `values` (NaN left out) over the records at
/// dh >= `from` (m): a steady-state value; NaN without such a record (a standard deviation
/// of 0 for one record).
std::pair<double, double> steadyMean(const std::vector<double>& dh, const std::vector<double>& values,
                                     double from);

/// Into `out`: force_displacement.png (each run's force curve and, dashed in the same
/// colour, its phase-3 linear fit from summary.json over the fit's range), alpha.png,
/// alpha_sides.png (alpha_left_deg and alpha_right_deg, a panel each), d_force.png,
/// coordination_box_1.png and coordination_box_c.png (Z of those boxes from boxes.csv),
/// mu_eff_box_1.png and mu_eff_box_c.png, and direction_evolution.png (per box the median
/// across the runs of phi, e and the long axis, shaded from the smallest to the largest:
/// acrossRuns), all against dh in mm; coordination_steady.png (Z_1 and Z_c in the steady
/// state, steadyMean from the phase-3 fit range's start, against each run's `value`,
/// labelled `valueLabel`); and velocity_steps_II_V.png (v_y / v_plate with force chains at
/// steps II and V, one row per run, on one colour and force scale, from each run's fields/
/// and newest checkpoint). Each with its PDF and SVG beside it. Returns the PNG files'
/// names. FileError when a run's pullout.csv cannot be read.
std::vector<std::string> drawOverlayFigures(const std::vector<OverlayRun>& runs,
                                            const std::filesystem::path& out,
                                            const std::string& valueLabel = "μ");

}  // namespace polydem::app
