// `mpirun -np N polydem sweep ... --ranks-per-run K`: the N ranks cut into N/K groups of K
// consecutive ranks (parallel/communicator's splitIntoGroups), group g running the points
// p of the sweep with p mod (N/K) = g (the --part rule, within a --part share when one is
// given), each point stepped on its group's K ranks by the domain decomposition
// (world/domain_decomposition.hpp), whose communicator is the group's. A group's rank 0,
// its leader, runs its points as a one-process sweep runs a share; the group's other
// ranks serve its steps. Every rank of mpirun meets the others twice (collectives over
// Communicator::world()):
//
//   planned   rank 0 of mpirun has parsed the command and checked every point (their
//             settings and what their folders hold) while the others wait, so bad input
//             is said once and stops every group before anything is written; only then
//             do the other leaders read the same command and inspect their own points
//   finished  every group has run its points, or stopped at a signal: each leader's exit
//             status goes to every rank, the group's serving ranks are released first,
//             and rank 0 of mpirun writes sweep.csv, sweep.md and the figures from what
//             every point's folder holds, once
//
// A point is an ordinary run directory, resumed alone as in a one-process sweep; its
// bytes do not depend on the group that ran it nor on K. Rejected: a queue of points
// handed out by rank 0 as groups come free (better balance when points differ in cost,
// but rank 0 steps a group's runs itself, so it would need a thread to answer, and which
// group ran a point would depend on timing); with the static share a point's group is
// known from the command, and a rerun after a stop finds the same points in the same
// groups.
#pragma once

namespace polydem {

/// This process's group of ranks for a sweep.
struct SweepGroup {
  int index = 0;         ///< from 0
  int count = 1;         ///< groups
  bool grouped = false;  ///< --ranks-per-run was given: the meetings above take place
};

/// On every rank of mpirun, before anything else: cuts the ranks into groups of
/// `ranksPerRun` (a collective over every rank). ConfigError, the same on every rank and
/// before any collective, when `ranksPerRun` < 1 or does not divide the ranks.
SweepGroup splitSweepRanks(int ranksPerRun);

/// The group a sweep given `--ranks-per-run ranksPerRun` (0: not given) runs in: the one
/// of splitSweepRanks, or, in a process that was not split (no mpirun, the Python
/// module), the one group of that process (ConfigError when ranksPerRun > 1 there).
SweepGroup sweepGroupOf(int ranksPerRun);

/// The "planned" meeting: `ok` is this leader's word (false: it failed and said why).
/// True when every rank's was; a second call returns the first's answer.
bool meetPlanned(bool ok);
/// The "finished" meeting, on a leader: its group's serving ranks released, `status` its
/// exit status; returns the sweep's (128 + a signal when a group stopped at one, 1 when
/// a point failed, else 0). A second call returns the first's answer.
int meetFinished(int status);

/// What a rank that is not its group's leader runs after splitSweepRanks: the meetings,
/// and its group's steps between them. Returns its exit status (0: the leaders speak).
int serveSweepGroup();
/// On a leader whose command returned `status`: the meetings it has not come to (a
/// command that failed before it planned); returns the exit status this process gives
/// (rank 0 of mpirun the sweep's, the other leaders 0).
int endSweepGroup(int status);

}  // namespace polydem
