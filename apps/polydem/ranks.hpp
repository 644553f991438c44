// What each rank of mpirun does with the command line (apps/polydem/main.cpp's main).
//
//   without mpirun          the command line, in this process alone
//   mpirun -np N polydem .. rank 0 runs the command line, the other ranks serve its
//                           World::advance calls (world/domain_decomposition.hpp)
//   mpirun -np N polydem sweep .. --ranks-per-run K
//                           N/K groups of K ranks (run/sweep_groups.hpp): each group's
//                           rank 0 runs the sweep's share of that group, its other ranks
//                           serve that group's steps
//
// Every rank reads --ranks-per-run from its own arguments (mpirun gives each the same),
// so the ranks are cut into groups before any of them parses the command. The serving
// ranks ignore SIGINT, SIGTERM and SIGHUP, which mpirun sends to every rank: the rank
// that runs the command stops at the end of its chunk with a checkpoint, and the others
// must go on serving its steps until it has.
#pragma once

#include <functional>

namespace polydem::app {

/// Runs `commandLine` on the ranks that run the command and serves steps on the others;
/// returns this process's exit status.
int runRanks(int argc, char** argv, const std::function<int()>& commandLine);

}  // namespace polydem::app
