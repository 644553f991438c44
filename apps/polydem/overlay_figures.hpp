// Several runs in one figure each: the figures `polydem compare` and `polydem sweep`
// draw from run directories (their pullout.csv, boxes.csv and summary.json).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace polydem::app {

struct OverlayRun {
  std::filesystem::path directory;  ///< a run directory
  std::string label;                ///< its legend entry
};

/// Into `out`: force_displacement.png (each run's force curve and, dashed in the same
/// colour, its phase-3 linear fit from summary.json over the fit's range), alpha.png,
/// d_force.png, and coordination_box_1.png and coordination_box_c.png (Z of those
/// boxes from boxes.csv), all against dh in mm, each with its PDF and SVG beside it (one
/// journal column, the legend below the axes). Returns the PNG files' names. FileError
/// when a run's pullout.csv cannot be read.
std::vector<std::string> drawOverlayFigures(const std::vector<OverlayRun>& runs,
                                            const std::filesystem::path& out);

}  // namespace polydem::app
