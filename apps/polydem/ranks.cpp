#include "ranks.hpp"

#include "parallel/communicator.hpp"
#include "polydem/error.hpp"
#include "run/sweep_groups.hpp"
#include "world/domain_decomposition.hpp"

#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <optional>
#include <string>

namespace polydem::app {
namespace {

/// The whole number given to `polydem sweep ... --ranks-per-run K` (or --ranks-per-run=K);
/// none for any other command, or a value that is not a whole number (the command line
/// refuses that one with its own message).
std::optional<int> ranksPerRunOf(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "sweep") != 0) return std::nullopt;
  const std::string option = "--ranks-per-run";
  std::optional<std::string> text;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == option && i + 1 < argc)
      text = argv[++i];
    else if (arg.starts_with(option + "="))
      text = arg.substr(option.size() + 1);
  }
  if (!text) return std::nullopt;
  try {
    std::size_t used = 0;
    const int value = std::stoi(*text, &used);
    if (used == text->size()) return value;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

/// The steps are rank 0's to stop (see ranks.hpp).
void ignoreStopSignals() {
  for (const int stop : {SIGINT, SIGTERM, SIGHUP}) std::signal(stop, SIG_IGN);
}

}  // namespace

int runRanks(int argc, char** argv, const std::function<int()>& commandLine) {
  const Communicator& world = Communicator::world();
  const std::optional<int> ranksPerRun = world.distributed() ? ranksPerRunOf(argc, argv) : std::nullopt;
  if (!ranksPerRun) {
    if (!Communicator::instance().isRoot()) {
      ignoreStopSignals();
      serveDecomposedSteps();
      return kExitOk;
    }
    const int status = commandLine();
    endDecomposedSteps();
    return status;
  }
  try {
    splitSweepRanks(*ranksPerRun);
  } catch (const UserError& e) {
    // Every rank finds the same: rank 0 says it.
    if (world.isRoot()) std::fprintf(stderr, "polydem: error: %s\n", e.what());
    return kExitUserError;
  }
  if (!Communicator::instance().isRoot()) {
    ignoreStopSignals();
    return serveSweepGroup();
  }
  // The other leaders read the command once rank 0 of mpirun has checked it and every
  // point (run/sweep_groups.hpp): bad input is said once.
  if (!world.isRoot() && !meetPlanned(true)) return kExitOk;
  return endSweepGroup(commandLine());
}

}  // namespace polydem::app
