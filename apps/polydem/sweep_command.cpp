// `polydem sweep`: run/sweep_launch.hpp with the points run as `polydem run` and
// `polydem resume` run them (progress, figures) and the overlay figures drawn.
#include "commands.hpp"
#include "overlay_figures.hpp"

#include "run/sweep_launch.hpp"

#include <cstdlib>
#include <limits>
#include <string>

namespace polydem::app {

int sweepCommand(const SweepArguments& args) {
  SweepHooks hooks;
  hooks.run = [](const RunRequest& request) { return runCommand(request); };
  hooks.resume = [](const ResumeRequest& request) { return resumeCommand(request); };
  hooks.overlay = [](const std::vector<SweepRun>& runs, const std::filesystem::path& folder) {
    // The figures against the setting take the first axis's value, which each legend
    // ("mu = 0.25, seed = 2") begins with, and its short name as their x label.
    std::vector<OverlayRun> overlay;
    std::string axis;
    for (const SweepRun& run : runs) {
      const std::size_t equals = run.label.find(" = ");
      const std::string value = equals == std::string::npos
                                    ? ""
                                    : run.label.substr(equals + 3, run.label.find(", ", equals) - equals - 3);
      if (equals != std::string::npos) axis = run.label.substr(0, equals);
      char* end = nullptr;
      const double number = std::strtod(value.c_str(), &end);
      overlay.push_back(
          {run.directory, run.label,
           end != value.c_str() && *end == '\0' ? number : std::numeric_limits<double>::quiet_NaN()});
    }
    drawOverlayFigures(overlay, folder, axis.empty() ? "μ" : axis);
  };
  return sweepRequested(args, hooks);
}

}  // namespace polydem::app
