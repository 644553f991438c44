// Whole-step benchmarks on dense settled beds (the workload of the pullout).
//
// Beds: 2000 grains deposited with the paper's grains and contact law (cached on disk
// after the first run), and 12000 grains as six copies of it side by side, as in the
// LAMMPS reference benchmark. Friction mu = 0.5 as in the pullout. Reported:
// particle_steps_per_s (grains x steps / wall second) and the contacts per grain.
// Before timing, 20 steps on T threads must hash equal to 20 steps on one thread:
// a fast run that is not the same run does not count.
#include "io/bed_cache.hpp"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <map>

namespace polydem {
namespace {

std::filesystem::path benchCacheDirectory() {
  if (const char* env = std::getenv("POLYDEM_BED_CACHE")) return env;
  return POLYDEM_BENCH_CACHE_DIR;
}

const Bed& bedOf(int grains) {
  static std::map<int, Bed> beds;
  auto found = beds.find(grains);
  if (found != beds.end()) return found->second;
  BedSettings settings;
  settings.deposit.grains = 2000;
  Bed base = loadOrDepositBed(settings, BedCache(benchCacheDirectory()), 2);
  Bed bed = grains == 2000 ? std::move(base) : replicateBed(base, grains / 2000, 2);
  bed.world.setFriction(0.5);
  // Let the copies settle against each other before anything is timed.
  if (grains != 2000) bed.world.advance(2000);
  return beds.emplace(grains, std::move(bed)).first->second;
}

void BM_StepDenseBed(benchmark::State& state) {
  const int grains = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const std::vector<char> snapshot = bedOf(grains).world.serialize();
  {
    World one = World::deserialize(snapshot.data(), snapshot.size(), 1);
    World many = World::deserialize(snapshot.data(), snapshot.size(), threads);
    one.advance(20);
    many.advance(20);
    if (one.stateHash() != many.stateHash()) {
      state.SkipWithError("state differs between 1 and N threads");
      return;
    }
  }
  World world = World::deserialize(snapshot.data(), snapshot.size(), threads);
  for (auto _ : state) world.step();
  const auto bodies = static_cast<double>(grains);
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(bodies * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["contacts_per_grain"] = 2.0 * static_cast<double>(world.contactCount()) / bodies;
  state.counters["candidates_per_grain"] = 2.0 * static_cast<double>(world.candidatePairCount()) / bodies;
}
BENCHMARK(BM_StepDenseBed)
    ->ArgNames({"grains", "threads"})
    ->Args({2000, 1})
    ->Args({2000, 2})
    ->Args({12000, 1})
    ->Args({12000, 2})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime();

// One candidate-list rebuild of the bed (cell list, blocks of keys, merge, history,
// incidence), on 1 and 2 threads: what a falling or fast-moving bed pays every few
// dozen steps.
void BM_ListRebuild(benchmark::State& state) {
  const int grains = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const std::vector<char> snapshot = bedOf(grains).world.serialize();
  World world = World::deserialize(snapshot.data(), snapshot.size(), threads);
  world.advance(1);
  for (auto _ : state) world.rebuildCandidateList();
  state.counters["candidates_per_grain"] =
      2.0 * static_cast<double>(world.candidatePairCount()) / static_cast<double>(grains);
}
BENCHMARK(BM_ListRebuild)
    ->ArgNames({"grains", "threads"})
    ->Args({12000, 1})
    ->Args({12000, 2})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();

}  // namespace
}  // namespace polydem

BENCHMARK_MAIN();
