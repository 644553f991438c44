// The step shared out over the ranks of mpirun: slabs of grains along x, ghosts in a
// halo, and the same bits as one process (ARCHITECTURE.md, "Domain decomposition").
//
// Rank 0 runs the program; the other ranks serve its World::advance calls. In each, rank
// 0 sends its whole state, every rank cuts the grains sorted by (x, tag) into equal
// counts (rank r the r-th slab) and keeps its own grains, the grains within a halo of
// 2 R_max + 2 skin of them (ghosts: a pair's centres are closer than R_i + R_j + skin, the
// second skin is margin), every wall and driven body, and the pairs that touch one of
// its grains, with their history. Per step, after the drift, each rank sends its grains'
// positions, angles and velocities to the ranks that hold them as ghosts; a list rebuild
// (decided by all ranks together: any body moved more than skin/2) gathers the whole
// state on every rank and cuts the slabs again, which also migrates every grain that
// crossed a slab edge together with its contacts' history. At the end, rank 0 takes the
// grains back from their owners and the pairs from the rank of their lower grain, and
// sums the walls' and driven bodies' forces from the pair records in key order, as one
// process does.
//
// Each grain's force is the sum of its pair records in key order, and every rank that
// computes a pair computes it from the same bits, so the state is the same on any
// number of ranks. With the energy ledger on, each step's work per pair and gravity's
// per grain go to rank 0, which books them in key and tag order.
// Rejected: summed partial forces of a body split between ranks (the order of the sum
// would depend on the cut); recursive bisection (ARCHITECTURE.md says what it changes).
#pragma once

namespace polydem {

/// What every rank but 0 runs instead of the program: it takes its share of rank 0's
/// World::advance calls until rank 0 calls endDecomposedSteps. Nothing on one rank.
void serveDecomposedSteps();
/// On rank 0, once, when the program ends: the other ranks leave serveDecomposedSteps.
void endDecomposedSteps();

/// What the shared steps of this process have done so far (the tests check that grains
/// did change ranks while touching).
struct DomainCounters {
  long decompositions = 0;        ///< slabs cut (once per advance, once per list rebuild)
  long grainsMoved = 0;           ///< grains given to another rank by a new cut
  long grainsMovedInContact = 0;  ///< of those, grains with a loaded tangential spring
};
DomainCounters domainCounters();

}  // namespace polydem
