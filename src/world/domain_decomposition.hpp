// The step shared out over the ranks of mpirun: slabs of grains along x, ghosts in a
// halo, and the same bits as one process (ARCHITECTURE.md, "Domain decomposition").
//
// Rank 0 runs the program; the other ranks serve its World::advance calls. In each, rank
// 0 sends its whole state, every rank cuts the grains sorted by (x, tag) into equal
// counts (slab edges along x: rank r owns the grains between edges r and r + 1) and
// keeps its own grains, the grains within a halo of 2 R_max + 2 skin of its slab
// (ghosts: a pair's centres are closer than R_i + R_j + skin, the second skin is
// margin), every wall and driven body, and the pairs that touch one of its grains, with
// their history. Per step, after the drift, each rank sends its grains' positions,
// angles and velocities to the neighbour slabs that hold them as ghosts (point to
// point). A list rebuild (decided by all ranks together: any body moved more than
// skin/2) moves the edges to even out the counts (world_domain_rebuild.cpp: two small
// all-gathers, the same numbers on every rank), sends each grain that left a slab to
// its new owner with the history of its pairs, and refreshes the ghost lists from the
// slabs around; each rank's World is updated in place. At the end, rank 0 takes the
// grains back from their owners and the pairs from the rank of their lower grain, and
// sums the walls' and driven bodies' forces from the pair records in key order, as one
// process does.
//
// Each grain's force is the sum of its pair records in key order, and every rank that
// computes a pair computes it from the same bits, so the state is the same on any
// number of ranks. With the energy ledger on, each step's work per pair and gravity's
// per grain go to rank 0, which books them in key and tag order.
// Rejected: summed partial forces of a body split between ranks (the order of the sum
// would depend on the cut); the whole state gathered on every rank at a rebuild and cut
// again (serial O(N) work and traffic per rank: 1.46x on 2 ranks); recursive bisection
// (ARCHITECTURE.md says what it changes).
#pragma once

#include <string>
#include <vector>

namespace polydem {

/// What every rank but 0 runs instead of the program: it takes its share of rank 0's
/// World::advance calls until rank 0 calls endDecomposedSteps. Nothing on one rank.
void serveDecomposedSteps();
/// On rank 0, once, when the program ends: the other ranks leave serveDecomposedSteps.
void endDecomposedSteps();

/// Bytes and messages this rank sent. A point-to-point send is one message; a
/// collective counts as one message carrying this rank's share (an all-gather, a
/// reduction) or, on rank 0, the whole buffer (a broadcast).
struct Traffic {
  long bytes = 0;
  long messages = 0;
};

/// What the shared steps of this process have done so far (the tests check that grains
/// did change ranks while touching and how much a rebuild sends; `polydem bench` prints
/// them per rank under mpirun).
struct DomainCounters {
  long decompositions = 0;        ///< slabs cut (once per advance, once per list rebuild)
  long grainsMoved = 0;           ///< grains given to another rank by a new cut
  long grainsMovedInContact = 0;  ///< of those, grains with a loaded tangential spring
  long steps = 0;                 ///< shared steps taken
  long rebuilds = 0;              ///< of those, steps with a list rebuild
  long ownedAtCuts = 0;           ///< this rank's grains, summed over the cuts
  long ghostsAtCuts = 0;          ///< its ghosts, summed over the cuts (halo fraction: / owned)
  long pairsMigrated = 0;         ///< pair histories sent with the grains that moved
  Traffic ghosts;                 ///< per step: ghosts' positions and velocities, neighbours only
  Traffic migration;              ///< at rebuilds: the grains that changed ranks, with their pairs
  Traffic halo;                   ///< at rebuilds: the new ghost lists, from their owners
  Traffic reductions;             ///< the list check's "any", the edges' and sizes' exchanges
  Traffic root;                   ///< to and from rank 0: the state at a call's start and end,
                                  ///< driven velocities, the energy ledger's works
  // Wall seconds in the parts that wait for other ranks (a wait includes the other
  // side's lag: imbalance shows here) and in the cuts; the rest is the step's compute.
  double secondsCallStart = 0.0;  ///< the state's broadcast and the first cut
  double secondsCallEnd = 0.0;    ///< the grains and pairs gathered to rank 0
  double secondsGhosts = 0.0;     ///< the steps' ghost exchanges
  double secondsAny = 0.0;        ///< the steps' list-check allreduce
  double secondsRebuild = 0.0;    ///< edges, migration and ghost lists (not the list rebuild)
};
DomainCounters domainCounters();
/// On rank 0: every rank's counters, indexed by rank (the others take part from
/// serveDecomposedSteps); domainCounters() alone on one rank.
std::vector<DomainCounters> domainCountersOfAllRanks();
/// Lines for a log, one per rank, each after `prefix`: the traffic per step, the halo
/// fraction and the rebuilds between two domainCountersOfAllRanks() of the same run.
std::string describeDomainTraffic(const std::vector<DomainCounters>& before,
                                  const std::vector<DomainCounters>& after, const std::string& prefix = "");

}  // namespace polydem
