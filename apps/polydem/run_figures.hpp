// The figures of a pullout run (SPEC.md section 4, figures/): drawn by the command line
// from what the run measured, with the figures module.
#pragma once

#include "analysis/force_curve.hpp"
#include "io/pullout_measurements.hpp"
#include "scenario/pullout.hpp"
#include "world/world.hpp"

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace polydem::app {

/// At step `step` (I..V): porosity, v_y / v_plate with force chains, and rotation since
/// the start of the pull (from `reference`) pictures of the bed, and the
/// force-direction rose of each sampling box. Titles give the dh of the state drawn.
void drawStepFigures(const World& world, std::uint32_t plateTag, const RunConfig& config,
                     const PulloutMeasurements::FieldStep& step, const RotationReference& reference,
                     const std::filesystem::path& figures);

/// The force-displacement figure: the curve, its smoothed curve (the phase detection's
/// LOESS), the phases shaded and the linear fit over its range, into `png`.
void drawForceDisplacement(const std::vector<double>& dh, const std::vector<double>& force,
                           const ForceCurveReport& report, const std::filesystem::path& png);

/// Records either side of each point in the moving mean and standard deviation of the
/// down-flow figure (a window of 11 records; at the default record interval a few
/// avalanches wide, short against the phases).
inline constexpr std::size_t kDownflowHalfWindow = 5;

/// force_displacement.png (drawForceDisplacement), alpha.png (alpha and its edge
/// variant), d_force.png, and from boxes.csv against dh: coordination.png (Z per box),
/// mu_eff.png (mu_eff per box) and downflow.png (down-flow per box but c, moving mean
/// -+ one moving standard deviation over kDownflowHalfWindow records either side).
void drawRunFigures(const std::vector<PulloutRecord>& records, const ForceCurveReport& report,
                    const std::filesystem::path& boxesCsv, const std::filesystem::path& figures);

}  // namespace polydem::app
