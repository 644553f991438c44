// The CSV row `polydem bench` prints, for both of its benches (the replicated bed,
// bench_command.cpp; a preset's job, bench_preset.cpp), so that a script reads either
// with the same columns.
#pragma once

#include "world/step_profile.hpp"

#include <cstddef>
#include <optional>

namespace polydem::app {

struct BenchRow {
  std::size_t grains = 0;
  int threads = 1;
  long steps = 0;
  double contactsPerGrain = 0.0;
  double wallSeconds = 0.0;
  double candidatesPerGrain = 0.0;
  long listBuilds = 0;
  bool plate = true;
  long peakBytes = 0;
  long baselineBytes = 0;
  std::optional<StepProfile> stages;  ///< --profile: the step's stages over the timed steps
  int mpiRanks = 1;
};

/// The header and the row on stdout.
void printBenchRow(const BenchRow& row);

/// Peak resident set of this process so far (bytes).
long peakResidentBytes();

}  // namespace polydem::app
