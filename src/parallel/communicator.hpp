// The processes of one run: a thin wrapper over the few MPI collectives polydem uses.
//
// Built with POLYDEM_MPI, a process started by mpirun (Open MPI's environment says so)
// calls MPI_Init in initialize(); every other process, and every process of a build
// without MPI, is rank 0 of a world of one, and each collective is then the identity.
// So polydem without mpirun behaves exactly as a build without MPI.
//
// Only byte buffers cross: the callers (world/domain_decomposition) pack their own
// records, so this layer knows nothing of the engine and needs no MPI datatypes.
// Rejected: Boost.MPI (a serialization framework for a few flat buffers) and one
// MPI_Comm per layer (every collective here runs on all the ranks of the run).
//
// Groups of ranks: `mpirun -np N polydem sweep --ranks-per-run K` cuts the N ranks into
// N/K groups (splitIntoGroups), each stepping its own runs; instance(), the communicator
// the engine uses, is then the group's, and world() stays every rank of mpirun.
#pragma once

#include <cstdint>
#include <vector>

namespace polydem {

class Communicator {
 public:
  /// The process's communicator; size 1 until initialize() found mpirun.
  static Communicator& instance();
  /// MPI_Init when this process was started by mpirun; otherwise nothing. Call once,
  /// before any other use.
  static void initialize(int& argc, char**& argv);
  /// MPI_Finalize when initialize() called MPI_Init.
  static void finalize();
  /// Ends the run on every rank at once (MPI_Abort), after a failure on one of them.
  [[noreturn]] static void abort(int status);

  /// Every rank of mpirun, whichever group instance() is (the same ranks until a split).
  static const Communicator& world();
  /// Cuts world() into groups of `ranksPerGroup` consecutive ranks (MPI_Comm_split, a
  /// collective over every rank; `ranksPerGroup` must divide world().size()) and makes
  /// instance() this process's group. Returns the group's index. Call at most once.
  static int splitIntoGroups(int ranksPerGroup);

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool isRoot() const { return rank_ == 0; }
  /// True when the run has more than one rank.
  bool distributed() const { return size_ > 1; }

  /// Rank 0's `bytes`, on every rank (resized there).
  void broadcast(std::vector<char>& bytes) const;
  /// Every rank's `mine`, indexed by rank, on every rank.
  std::vector<std::vector<char>> allGather(const std::vector<char>& mine) const;
  /// Every rank's `mine`, indexed by rank, on rank 0; empty on the others.
  std::vector<std::vector<char>> gatherToRoot(const std::vector<char>& mine) const;
  /// `out[r]` goes to rank r; returns what each rank sent here, indexed by rank.
  std::vector<std::vector<char>> allToAll(const std::vector<std::vector<char>>& out) const;
  /// True on every rank when `mine` is true on any.
  bool any(bool mine) const;
  /// Whether this communicator is a group of splitIntoGroups (else every rank of mpirun):
  /// the point-to-point exchanges below address the group's ranks.
  bool isGroup() const { return group_; }

 private:
  int rank_ = 0;
  int size_ = 1;
  bool initialized_ = false;
  bool group_ = false;  ///< its collectives run on the group of splitIntoGroups, not every rank
};

}  // namespace polydem

namespace polydem {

// Point-to-point exchanges (the domain decomposition's neighbours). Free functions on
// the communicator's ranks, so that they leave the class's collectives as they are.

/// `out[k]` goes to rank `partners[k]`; returns, at k, what that rank sent here. Every
/// partner must call it at the same time with this rank among its own partners; one
/// message each way per partner (MPI_Isend, MPI_Probe for the size, MPI_Recv).
std::vector<std::vector<char>> exchangeWithPartners(const Communicator& comm,
                                                    const std::vector<int>& partners,
                                                    const std::vector<std::vector<char>>& out);
/// `out[r]` goes to rank r, but only the non-empty buffers travel: the sizes first (one
/// MPI_Alltoall of a 64-bit count per rank), then the non-empty buffers point to point.
/// Returns what each rank sent here, indexed by rank (empty for those that sent nothing).
std::vector<std::vector<char>> sparseAllToAll(const Communicator& comm,
                                              const std::vector<std::vector<char>>& out);

}  // namespace polydem
