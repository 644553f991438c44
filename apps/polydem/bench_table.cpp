#include "bench_table.hpp"

#include <sys/resource.h>

#include <cstdio>

namespace polydem::app {

long peakResidentBytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss * 1024L;  // Linux reports KiB
}

void printBenchRow(const BenchRow& row) {
  const double particleSteps = static_cast<double>(row.grains) * static_cast<double>(row.steps);
  const double perGrain = row.grains > 0 ? 1.0 / static_cast<double>(row.grains) : 0.0;
  std::printf(
      "grains,threads,steps,contacts_per_grain,wall_s,particle_steps_per_s,ns_per_particle_step,"
      "candidates_per_grain,list_builds,plate,peak_rss_bytes,baseline_rss_bytes,bytes_per_grain,"
      "kick_drift_ns,world_vertices_ns,list_check_ns,list_rebuild_ns,pair_forces_ns,gather_ns,kick_ns,"
      "mpi_ranks\n");
  std::printf("%zu,%d,%ld,%.4f,%.6g,%.6g,%.2f,%.4f,%ld,%d,%ld,%ld,%.0f", row.grains, row.threads, row.steps,
              row.contactsPerGrain, row.wallSeconds, particleSteps / row.wallSeconds,
              1e9 * row.wallSeconds / particleSteps, row.candidatesPerGrain, row.listBuilds,
              row.plate ? 1 : 0, row.peakBytes, row.baselineBytes,
              static_cast<double>(row.peakBytes) * perGrain);
  if (row.stages) {
    const double toNs = 1e9 / particleSteps;
    const StepProfile& p = *row.stages;
    for (double stage :
         {p.kickDrift, p.worldVertices, p.listCheck, p.listRebuild, p.pairForces, p.gather, p.kick})
      std::printf(",%.2f", stage * toNs);
  } else {
    std::printf(",,,,,,,");
  }
  std::printf(",%d\n", row.mpiRanks);
}

}  // namespace polydem::app
