// Where a job's wall time goes, phase by phase (`polydem bench --preset`): the runner
// (run/runner.hpp) times each chunk of steps under the name of the stage it stepped,
// with the list builds it made, and each phase after a chunk (the tables with the
// figures drawn with them, snapshots, checkpoints); the job times its body records with
// their measurements (inside the chunks), and when `profileSteps` is set the World
// times the stages of each step (world/step_profile.hpp). Every phase has its process
// CPU time beside its wall time: their ratio is how many cores it kept busy.
//
// Rejected: a sampling profiler for this table (it needs symbols and post-processing,
// and does not know which stage of the job a sample fell in); timing only the whole
// run (the pace a user sees, without where it goes).
#pragma once

#include "world/step_profile.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace polydem {

/// The chunks of steps of one stage of a job (deposit, relax, pull, a scene's stage).
struct StageProfile {
  std::string name;
  PhaseTime chunks;          ///< the chunks stepped in the stage, body records included
  long steps = 0;            ///< steps taken
  double particleSteps = 0;  ///< steps times the grains stepped
  long listBuilds = 0;       ///< candidate-list builds among them
  PhaseTime records;         ///< the body records and their measurements (part of `chunks`)
  StepProfile step;          ///< the stages of the step (JobProfile::profileSteps)
  // After the stage's chunks, once per chunk (each call counted, whether it wrote or not):
  PhaseTime tables;       ///< rows of the tables, field steps, and the figures drawn with them
  PhaseTime snapshots;    ///< VTK / HDF5 snapshots
  PhaseTime checkpoints;  ///< sealed state files (each call writes one)

  /// The stage's wall time: its chunks and what was written after them.
  double wallSeconds() const {
    return chunks.wallSeconds + tables.wallSeconds + snapshots.wallSeconds + checkpoints.wallSeconds;
  }
  double cpuSeconds() const {
    return chunks.cpuSeconds + tables.cpuSeconds + snapshots.cpuSeconds + checkpoints.cpuSeconds;
  }
};

struct JobProfile {
  bool profileSteps = false;         ///< time the step's stages (the step then runs unfused, a little slower)
  std::vector<StageProfile> stages;  ///< in the order the job reached them
  PhaseTime begin;                   ///< the session's start: the bed loaded or the first stage entered
  PhaseTime checkpoints;             ///< before the first chunk and at the end
  PhaseTime finish;                  ///< the end: analysis, figures, report.html
  std::size_t grains = 0;            ///< at the end
  double contactsPerGrain = 0.0;     ///< at the end
  double candidatesPerGrain = 0.0;

  /// The index in `stages` of the stage called `name`, added at the end when it is new.
  std::size_t stage(const std::string& name) {
    for (std::size_t k = 0; k < stages.size(); ++k)
      if (stages[k].name == name) return k;
    stages.push_back(StageProfile{});
    stages.back().name = name;
    return stages.size() - 1;
  }
};

}  // namespace polydem
