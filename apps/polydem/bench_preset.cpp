// `polydem bench --preset NAME`: the job a user runs, timed. The preset's run from its
// cached deposited bed (deposited first, with its progress, when the cache lacks it),
// with the records, measurements, tables, figures, snapshots and checkpoints the preset
// writes, into a run directory of its own (removed at the end unless --out names one),
// its pull cut to --steps steps. stdout gets the bench's CSV row for the pull (its wall
// time includes everything written during it, so its particle-steps per second are the
// pace a user sees); stderr gets where the time went (run/job_profile.hpp): per stage,
// the steps, the body records and their measurements, the tables and the figures drawn
// with them, snapshots and checkpoints, with the cores each kept busy, and, with
// --profile, the stages of the step and the list builds. Last, the pull's whole length
// at the measured costs: checkpoints and snapshots come every half second of a 20 s
// pull, far apart for a short bench, so they are counted at their measured cost each,
// and the tables' time (the pull start's fields and figures) once.
#include "bench_table.hpp"
#include "commands.hpp"
#include "progress.hpp"

#include "io/key_table.hpp"
#include "io/presets.hpp"
#include "parallel/communicator.hpp"
#include "run/job_profile.hpp"
#include "run/launch.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

namespace polydem::app {
namespace {

constexpr long kDefaultPullSteps = 20000;

void printPhase(const char* name, const PhaseTime& t, double particleSteps) {
  if (t.count == 0) return;
  std::fprintf(stderr, "  %-34s %9.3f s %5.2f cores %7ld x %10.3f ms", name, t.wallSeconds, t.busyCores(),
               t.count, 1e3 * t.wallSeconds / static_cast<double>(t.count));
  if (particleSteps > 0) std::fprintf(stderr, " %8.2f ns/particle-step", 1e9 * t.wallSeconds / particleSteps);
  std::fputc('\n', stderr);
}

void printStepStages(const StepProfile& p, double particleSteps) {
  const auto line = [&](const char* name, double seconds) {
    std::fprintf(stderr, "    %-32s %9.3f s %31s %8.2f ns/particle-step\n", name, seconds, "",
                 1e9 * seconds / particleSteps);
  };
  line("kick + drift", p.kickDrift);
  line("world corners", p.worldVertices);
  line("list check", p.listCheck);
  line("list rebuild", p.listRebuild);
  line("pair forces", p.pairForces);
  line("gather", p.gather);
  line("closing kick", p.kick);
}

void printStage(const StageProfile& s, bool profileSteps) {
  std::fprintf(stderr, "%s: %ld steps, %.4g particle-steps, %.3f s, %.3g particle-steps/s, %.2f cores busy\n",
               s.name.c_str(), s.steps, s.particleSteps, s.wallSeconds(),
               s.wallSeconds() > 0 ? s.particleSteps / s.wallSeconds() : 0.0,
               s.wallSeconds() > 0 ? s.cpuSeconds() / s.wallSeconds() : 0.0);
  PhaseTime stepping = s.chunks;
  stepping.wallSeconds -= s.records.wallSeconds;
  stepping.cpuSeconds -= s.records.cpuSeconds;
  printPhase("steps", stepping, s.particleSteps);
  if (profileSteps && s.step.steps > 0) printStepStages(s.step, s.particleSteps);
  std::fprintf(stderr, "    %-32s %9ld\n", "list builds", s.listBuilds);
  printPhase("body records and measurements", s.records, s.particleSteps);
  printPhase("tables, field steps, figures", s.tables, s.particleSteps);
  printPhase("snapshots (calls)", s.snapshots, s.particleSteps);
  printPhase("checkpoints", s.checkpoints, s.particleSteps);
}

std::size_t countSnapshots(const std::filesystem::path& folder) {
  std::size_t count = 0;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(folder, error))
    if (entry.path().filename().string().rfind("grains-", 0) == 0) ++count;
  return count;
}

/// The pull's whole length at the bench's costs: the steps and records at their pace,
/// the tables' time once (it is the pull start's fields and figures; each later field
/// step costs about as much again), each checkpoint and snapshot at its measured cost (the
/// bench's own first and last are among them).
void printWholePull(const StageProfile& pull, const PulloutConfig& config, const JobProfile& job,
                    std::size_t snapshots) {
  const double steps = std::round(config.pull.duration / config.time.dt);
  if (pull.steps <= 0 || steps <= 0) return;
  const double perStep = pull.chunks.wallSeconds / static_cast<double>(pull.steps);
  const long checkpointCalls = job.checkpoints.count + pull.checkpoints.count;
  const double checkpointCost = checkpointCalls > 0
                                    ? (job.checkpoints.wallSeconds + pull.checkpoints.wallSeconds) /
                                          static_cast<double>(checkpointCalls)
                                    : 0.0;
  const double snapshotCost =
      snapshots > 0 ? pull.snapshots.wallSeconds / static_cast<double>(snapshots) : 0.0;
  const double checkpoints = std::floor(config.pull.duration / config.output.checkpointInterval);
  const double snapshotCount = std::floor(config.pull.duration / config.output.snapshotInterval) + 1;
  const double wall =
      perStep * steps + pull.tables.wallSeconds + checkpoints * checkpointCost + snapshotCount * snapshotCost;
  const double particleSteps = steps * pull.particleSteps / static_cast<double>(pull.steps);
  std::fprintf(
      stderr,
      "the whole pull (%.4g s, %.0f steps) at these costs: %.0f s, %.3g particle-steps/s (steps and "
      "records at their pace, the tables' %.2f s once, %.0f checkpoints at %.2f s, %.0f snapshots at %.2f "
      "s; each field step the bench did not reach costs about as much as the pull start's)\n",
      config.pull.duration, steps, wall, particleSteps / wall, pull.tables.wallSeconds, checkpoints,
      checkpointCost, snapshotCount, snapshotCost);
}

}  // namespace

int benchPresetCommand(const BenchArguments& args) {
  const long baselineBytes = peakResidentBytes();
  const int threads = args.threads > 0 ? args.threads : defaultThreads();
  RunRequest request;
  request.preset = args.preset;
  request.threads = threads;
  const PulloutConfig full = resolveConfig(request);  // ConfigError for an unknown preset
  const long pullSteps = args.steps > 0 ? args.steps : kDefaultPullSteps;
  char duration[64];
  std::snprintf(duration, sizeof(duration), "pull.duration=%.17g",
                static_cast<double>(pullSteps) * full.time.dt);
  request.overrides.push_back(duration);
  const bool keep = !args.out.empty();
  const std::filesystem::path out =
      keep ? std::filesystem::path(args.out)
           : std::filesystem::temp_directory_path() /
                 ("polydem-bench-" + args.preset + "-" + std::to_string(static_cast<long>(getpid())));
  request.out = out.string();
  request.force = !keep;
  std::fprintf(stderr, "polydem bench: the %s preset's job, its pull cut to %ld steps, in %s%s\n",
               args.preset.c_str(), pullSteps, out.c_str(), keep ? "" : " (removed at the end)");

  JobProfile profile;
  profile.profileSteps = args.profile;
  RunWatchers watchers;
  watchers.profile = &profile;
  int status = kExitOk;
  {
    ConsoleDisplay console;
    status = runRequested(request, pulloutFigures(), console.display(), watchers);
  }
  const std::size_t snapshots = countSnapshots(out / "snapshots");
  if (!keep) {
    std::error_code error;
    std::filesystem::remove_all(out, error);
  }
  if (status != kExitOk) {
    std::fprintf(stderr, "polydem bench: the run stopped (status %d): nothing timed\n", status);
    return status;
  }

  std::fprintf(stderr, "\nwhere the time went (%d thread(s), %d rank(s); cores busy = process CPU / wall):\n",
               threads, Communicator::instance().size());
  printPhase("session start (bed loaded)", profile.begin, 0);
  for (const StageProfile& s : profile.stages) printStage(s, args.profile);
  printPhase("first and last checkpoints", profile.checkpoints, 0);
  printPhase("end: analysis, figures, report", profile.finish, 0);
  const StageProfile* pull = profile.stages.empty() ? nullptr : &profile.stages.back();
  if (pull == nullptr || pull->steps == 0) {
    std::fprintf(stderr, "polydem bench: the job took no steps of its pull: nothing to report\n");
    return kExitFailure;
  }
  printWholePull(*pull, full, profile, snapshots);

  BenchRow row;
  row.grains = profile.grains;
  row.threads = threads;
  row.steps = pull->steps;
  row.contactsPerGrain = profile.contactsPerGrain;
  row.wallSeconds = pull->wallSeconds();
  row.candidatesPerGrain = profile.candidatesPerGrain;
  row.listBuilds = pull->listBuilds;
  row.plate = true;
  row.peakBytes = peakResidentBytes();
  row.baselineBytes = baselineBytes;
  if (args.profile) row.stages = pull->step;
  row.mpiRanks = Communicator::instance().size();
  printBenchRow(row);
  return kExitOk;
}

}  // namespace polydem::app
