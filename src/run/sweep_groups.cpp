#include "run/sweep_groups.hpp"

#include "io/config_error.hpp"
#include "parallel/communicator.hpp"
#include "polydem/error.hpp"
#include "world/domain_decomposition.hpp"

#include <cstring>
#include <string>
#include <vector>

namespace polydem {
namespace {

/// This process's group and how far its meetings have come.
struct GroupState {
  bool split = false;
  int ranksPerRun = 0;
  SweepGroup group;
  int meetings = 0;     ///< 0, 1 (planned), 2 (finished)
  bool planOk = false;  ///< the planned meeting's answer
  int finished = 0;     ///< the finished meeting's answer
};
GroupState state;

/// A serving rank's word at the finished meeting: it has no status of its own.
constexpr int kNoStatus = -1;

/// The sweep's status from every leader's: a stop by a signal first (a rerun goes on),
/// then a failed point.
int sweepStatusOf(const std::vector<int>& statuses) {
  for (const int status : statuses)
    if (status > 128) return status;
  for (const int status : statuses)
    if (status != kExitOk && status != kNoStatus) return kExitFailure;
  return kExitOk;
}

int finishedMeeting(int mine) {
  if (state.meetings >= 2) return state.finished;
  // The group's serving ranks leave serveDecomposedSteps for the meeting.
  endDecomposedSteps();
  std::vector<char> bytes(sizeof mine);
  std::memcpy(bytes.data(), &mine, sizeof mine);
  std::vector<int> statuses;
  for (const std::vector<char>& theirs : Communicator::world().allGather(bytes)) {
    int status = kNoStatus;
    if (theirs.size() == sizeof status) std::memcpy(&status, theirs.data(), sizeof status);
    statuses.push_back(status);
  }
  state.meetings = 2;
  state.finished = sweepStatusOf(statuses);
  return state.finished;
}

}  // namespace

SweepGroup splitSweepRanks(int ranksPerRun) {
  const int ranks = Communicator::world().size();
  if (ranksPerRun < 1)
    throw ConfigError("sweep --ranks-per-run " + std::to_string(ranksPerRun) +
                      ": a run needs at least one rank");
  if (ranks % ranksPerRun != 0)
    throw ConfigError("sweep --ranks-per-run " + std::to_string(ranksPerRun) + ": it does not divide the " +
                      std::to_string(ranks) + " rank" + (ranks == 1 ? "" : "s") +
                      " of mpirun (give -np a multiple of " + std::to_string(ranksPerRun) + ")");
  state.split = true;
  state.ranksPerRun = ranksPerRun;
  state.group.index = Communicator::splitIntoGroups(ranksPerRun);
  state.group.count = ranks / ranksPerRun;
  state.group.grouped = true;
  return state.group;
}

SweepGroup sweepGroupOf(int ranksPerRun) {
  if (ranksPerRun == 0) return {};
  if (state.split) {
    if (ranksPerRun != state.ranksPerRun)
      throw ConfigError("sweep --ranks-per-run " + std::to_string(ranksPerRun) +
                        ": the ranks are in groups of " + std::to_string(state.ranksPerRun));
    return state.group;
  }
  if (ranksPerRun < 1)
    throw ConfigError("sweep --ranks-per-run " + std::to_string(ranksPerRun) +
                      ": a run needs at least one rank");
  if (ranksPerRun > 1)
    throw ConfigError("sweep --ranks-per-run " + std::to_string(ranksPerRun) +
                      ": this process is one rank; start the sweep with mpirun -np N, N a multiple of " +
                      std::to_string(ranksPerRun));
  return {0, 1, true};
}

bool meetPlanned(bool ok) {
  if (state.meetings >= 1) return state.planOk;
  state.planOk = !Communicator::world().any(!ok);
  state.meetings = 1;
  return state.planOk;
}

int meetFinished(int status) {
  if (!meetPlanned(false)) return status;  // no group ran a step: nobody comes to this one
  return finishedMeeting(status);
}

int serveSweepGroup() {
  if (!meetPlanned(true)) return kExitOk;
  serveDecomposedSteps();
  finishedMeeting(kNoStatus);
  return kExitOk;
}

int endSweepGroup(int status) {
  // After the sweep's own finished meeting, `status` is the sweep's (and a table that
  // could not be written on top of it).
  const bool met = state.meetings >= 2;
  if (state.meetings == 0) meetPlanned(false);  // failed before it planned: nobody runs
  const int sweep = met ? status : meetFinished(status);
  return Communicator::world().isRoot() ? sweep : kExitOk;
}

}  // namespace polydem
