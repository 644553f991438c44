// `polydem bench`: particle-steps per second of the full step on a dense settled bed
// with the plate moving through it, as one CSV row on stdout (header first).
//
// The bed (io/bench_bed, which the Python module's bench_bed builds too): a 2000-grain
// bed deposited with the paper's grains and contact law (cached on disk after the first
// run, see cacheDirectory()), repeated side by side to reach about the requested size (as LAMMPS's reference
// benchmark does), friction 0.5. A plate 0.4 of the width wide replaces the grains where it lies, at a
// quarter of the height, moving up at 0.01 m/s (--no-plate: the bed alone, as in the LAMMPS comparison).
//
// Side by side and not a grid of stacked copies: every grain of a side-by-side bed
// lies at the depth, under the load and with the contacts it has in the base bed, so
// the work per grain is the same at every size and what the sizes compare is how the
// step scales. A stacked copy would lie with its flat bottom on the rough top of the one
// below (voids that collapse while timed) and load it with its weight (deeper overlaps,
// more contacts per grain). Locality does not suffer either: copies are stored one
// after the other and pairs are sorted by tag, so both bodies of a pair lie in the
// same copy's stretch of storage except at the seams. The cell list over a wide, thin
// bed has more cells per grain row, but it is built only every few hundred steps.
//
// Also reported: ns per particle-step, candidate pairs per grain and list builds over
// the timed steps, the peak resident memory of the process (getrusage ru_maxrss) and
// that per grain, and with --profile the wall time per stage of the step, in ns per
// particle-step (World::setStepProfile; the default path reads no clock). --write-state
// keeps the world at the end, so that another stepper of the same bed can be compared
// with it bit for bit.
#include "bench_table.hpp"
#include "commands.hpp"

#include "formats/lammps_data.hpp"
#include "geometry/convex_polygon.hpp"
#include "io/bed_cache.hpp"
#include "io/bench_bed.hpp"
#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "parallel/communicator.hpp"
#include "scenario/bed.hpp"
#include "world/domain_decomposition.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace polydem::app {
namespace {

double topOf(const World& world, std::uint32_t tag) {
  double top = -1e300;
  for (const Vec2& v : world.worldShape(tag).vertices) top = std::max(top, v.y);
  return top;
}

void writeLammps(const Bed& bed, const std::string& file) {
  const LammpsBox box{0.0, bed.width, 0.0, topOf(bed.world, bed.walls.left)};
  std::ostringstream text;
  const LammpsDataSummary summary = writeLammpsBodyData(text, bed.world, box);
  writeFileAtomically(file, text.str());
  std::fprintf(stderr, "polydem bench: wrote %zu bodies to %s (%zu insets scaled, the rest exact)\n",
               summary.bodies, file.c_str(), summary.scaledInsets);
}

}  // namespace

int benchCommand(const BenchArguments& args) {
  if (!args.lammpsFile.empty() && args.plate)
    throw ConfigError("--write-lammps needs --no-plate: the LAMMPS bed has no driven plate");
  if (args.seconds > 0.0 && args.warmup < 10)
    throw ConfigError("--seconds needs --warmup of at least 10 steps: it sizes the run from their pace");
  const long baselineBytes = peakResidentBytes();
  const int threads = args.threads > 0 ? args.threads : defaultThreads();
  BenchBedSettings settings;
  settings.grains = args.grains;
  settings.baseGrains = args.baseGrains;
  settings.plate = args.plate;
  std::fprintf(stderr, "polydem bench: loading or depositing the %d-grain bed (cache %s)\n",
               settings.baseGrains, (cacheDirectory() / "beds").c_str());
  Bed bed = benchBed(settings, threads);
  World& world = bed.world;
  if (!args.lammpsFile.empty()) writeLammps(bed, args.lammpsFile);
  const std::size_t grains = world.grainCount();

  // Warm-up: candidate list, first contacts, caches; with --seconds it also sets the pace.
  auto start = std::chrono::steady_clock::now();
  world.advance(args.warmup);
  const double warmupWall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  long steps = args.steps > 0 ? args.steps : 200;
  if (args.seconds > 0.0)
    steps = std::max(10L, std::lround(args.seconds * static_cast<double>(args.warmup) / warmupWall));

  StepProfile profile;
  if (args.profile) world.setStepProfile(&profile);
  const long buildsBefore = world.candidateListBuilds();
  const std::vector<DomainCounters> trafficBefore = domainCountersOfAllRanks();
  start = std::chrono::steady_clock::now();
  world.advance(steps);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Under mpirun: each rank's traffic per timed step, its halo and its rebuilds, on stderr.
  if (Communicator::instance().distributed())
    std::fputs(describeDomainTraffic(trafficBefore, domainCountersOfAllRanks(), "polydem bench: ").c_str(),
               stderr);
  world.setStepProfile(nullptr);

  BenchRow row;
  row.grains = grains;
  row.threads = threads;
  row.steps = steps;
  const double perGrain = 1.0 / static_cast<double>(grains);
  row.contactsPerGrain = 2.0 * static_cast<double>(world.contactCount()) * perGrain;
  row.wallSeconds = wall;
  row.candidatesPerGrain = 2.0 * static_cast<double>(world.candidatePairCount()) * perGrain;
  row.listBuilds = world.candidateListBuilds() - buildsBefore;
  row.plate = args.plate;
  row.peakBytes = peakResidentBytes();
  row.baselineBytes = baselineBytes;
  if (args.profile) row.stages = profile;
  // Under mpirun the steps are shared out (world/domain_decomposition.hpp); the stages
  // of shared steps are not timed (--profile's columns are then 0).
  row.mpiRanks = Communicator::instance().size();
  printBenchRow(row);
  if (!args.stateFile.empty()) writeFileAtomically(args.stateFile, world.serialize());
  return kExitOk;
}

}  // namespace polydem::app
