// `polydem sweep`: run/sweep_launch.hpp with the points run as `polydem run` and
// `polydem resume` run them (progress, figures) and the overlay figures drawn.
#include "commands.hpp"
#include "overlay_figures.hpp"

#include "run/sweep_launch.hpp"

namespace polydem::app {

int sweepCommand(const SweepArguments& args) {
  SweepHooks hooks;
  hooks.run = [](const RunRequest& request) { return runCommand(request); };
  hooks.resume = [](const ResumeRequest& request) { return resumeCommand(request); };
  hooks.overlay = [](const std::vector<SweepRun>& runs, const std::filesystem::path& folder) {
    std::vector<OverlayRun> overlay;
    for (const SweepRun& run : runs) overlay.push_back({run.directory, run.label});
    drawOverlayFigures(overlay, folder);
  };
  return sweepRequested(args, hooks);
}

}  // namespace polydem::app
