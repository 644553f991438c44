#include "run/runner.hpp"

#include "io/files.hpp"
#include "parallel/communicator.hpp"
#include "run/stop_signal.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace polydem {
namespace {

/// The blow-up report: what, the setting at fault, and how to go on.
std::string blowUpReport(const BlowUp& blowUp, const RunDirectory& dir) {
  const std::string root = dir.root().string();
  std::string next;
  if (blowUp.changeableOnResume) {
    next = "polydem resume " + root + " --set " + blowUp.setting + "=" + blowUp.suggestedValue +
           "   (continues from the last good checkpoint; the key is updated in run.toml)";
  } else {
    next = "polydem run " + dir.configPath().string() + " --set " + blowUp.setting + "=" +
           blowUp.suggestedValue + " --out NEW_DIRECTORY   (" + blowUp.setting +
           " shapes the run from its start)";
  }
  char head[160];
  std::snprintf(head, sizeof(head), "polydem: numerical blow-up, run stopped at step %ld (t = %.6g s)\n",
                blowUp.step, blowUp.time);
  return head + ("  what: " + blowUp.what + "\n  most likely at fault: " + blowUp.setting + " = " +
                 blowUp.settingValue + ": " + blowUp.reason +
                 "\n  last good checkpoint, kept: " + newestCheckpointName(dir) + "\n  to go on: " + next);
}

/// Under mpirun, how long a chunk may take. mpirun ends a job on SIGINT, SIGTERM or
/// SIGHUP by sending every rank SIGTERM and, odls_base_sigkill_timeout seconds later (1
/// by default), SIGKILL: the stop's checkpoint must be written within that second, so a
/// chunk is cut to a fraction of it at the pace of the chunks before. Where a chunk ends
/// changes no bit of the run. But every chunk on several ranks costs the state sent out
/// and gathered back whatever its steps (world/domain_decomposition.hpp), seconds for a
/// bed of 10^5 grains: where that cost alone would be a fifth of a chunk's time, chunks go
/// back to kRunnerChunkSteps, and a stop needs a longer odls_base_sigkill_timeout.
constexpr double kMpirunChunkSeconds = 0.25;

class Runner {
 public:
  Runner(Experiment& experiment, RunDirectory& dir, const RunnerDisplay& display, JobProfile* profile)
      : job_(experiment),
        dir_(dir),
        display_(display),
        profile_(profile),
        session_(experiment.world().stepCount()) {}

  int run() {
    bool checkpointNow = false;
    {
      const PhaseTimer timer(phase(&JobProfile::begin));
      checkpointNow = job_.begin(dir_);
    }
    if (checkpointNow) checkpoint();
    display_.begin(job_.progress(session_));
    sayLog();
    while (!job_.done()) {
      const long steps = std::min(chunkSteps_, job_.stepsToNextEvent());
      const auto start = std::chrono::steady_clock::now();
      advance(steps);
      paceChunks(steps, std::chrono::steady_clock::now() - start);
      sayLog();
      if (const std::string held = job_.heldReason(); !held.empty()) {
        stopWithCheckpoint();
        dir_.log(held);
        for (const std::string& line : job_.heldAdvice(dir_)) display_.say(line);
        return kExitFailure;
      }
      {
        const PhaseTimer timer(stagePhase(&StageProfile::tables));
        job_.writeTables(dir_);
      }
      if (const BlowUp blowUp = job_.findBlowUp()) {
        display_.endProgressLine();
        dir_.log("numerical blow-up: " + blowUp.what + "; most likely at fault: " + blowUp.setting + " = " +
                 blowUp.settingValue + " (" + blowUp.reason + ")");
        job_.writeSummary(dir_, session_, false);
        display_.blowUp(blowUp);
        display_.say(blowUpReport(blowUp, dir_));
        return kExitFailure;
      }
      {
        const PhaseTimer timer(stagePhase(&StageProfile::snapshots));
        job_.writeSnapshots(dir_);
      }
      if (job_.checkpointDue()) checkpoint();
      display_.progress(job_.progress(session_));
      if (const int signal = stopRequested(); signal != 0 && !job_.done()) {
        stopWithCheckpoint();
        dir_.log("stopped by signal " + std::to_string(signal) + " at step " +
                 std::to_string(job_.world().stepCount()) + "; checkpoint written");
        display_.say(std::string("polydem: stopped by ") + signalName(signal) +
                     "; checkpoint written. Continue with: polydem resume " + dir_.root().string());
        return 128 + signal;
      }
    }
    display_.endProgressLine();
    checkpoint();
    FinishReport report;
    {
      const PhaseTimer timer(phase(&JobProfile::finish));
      report = job_.finish(dir_, session_);
    }
    if (profile_) {
      const World& world = job_.world();
      const auto grains = static_cast<double>(world.grainCount());
      profile_->grains = world.grainCount();
      profile_->contactsPerGrain = grains > 0 ? 2.0 * static_cast<double>(world.contactCount()) / grains : 0;
      profile_->candidatesPerGrain =
          grains > 0 ? 2.0 * static_cast<double>(world.candidatePairCount()) / grains : 0;
    }
    for (const std::string& warning : report.warnings) {
      dir_.log(warning);
      display_.say("polydem: " + warning);
    }
    dir_.log(report.logLine);
    display_.say("polydem: finished; results in " + dir_.root().string());
    return kExitOk;
  }

  /// A file that could not be written stopped the run: the message and how to go on.
  int fileFailure(const std::exception& e) {
    display_.endProgressLine();
    display_.say(std::string("polydem: error: ") + e.what());
    display_.say("polydem: run stopped at step " + std::to_string(job_.world().stepCount()) +
                 "; the last checkpoint is intact: " + newestCheckpointName(dir_));
    display_.say("  to go on: make room (or fix the permissions), then: polydem resume " +
                 dir_.root().string());
    try {
      dir_.log(std::string("stopped: ") + e.what());
    } catch (const std::exception&) {
      // The log is on the same full disk: the message above is what the user gets.
    }
    return kExitFailure;
  }

 private:
  /// A stop the run can be resumed from: the progress line ended, a checkpoint, the summary.
  void stopWithCheckpoint() {
    display_.endProgressLine();
    checkpoint();
    job_.writeSummary(dir_, session_, false);
  }

  /// The next chunk under mpirun: as many steps as kMpirunChunkSeconds holds at the pace
  /// of the last chunk, unless a chunk's cost whatever its steps (a in t = a + b n, from
  /// this chunk and one at least twice as long before it) is a fifth of that time.
  void paceChunks(long steps, std::chrono::steady_clock::duration took) {
    const double seconds = std::chrono::duration<double>(took).count();
    if (!paced_ || steps <= 0 || seconds <= 0.0) return;
    const auto n = static_cast<double>(steps);
    if (lastSteps_ >= 2 * steps) {
      const auto n0 = static_cast<double>(lastSteps_);
      const double perChunk = (seconds * n0 - lastSeconds_ * n) / (n0 - n);
      if (perChunk > kMpirunChunkSeconds / 5) {
        paced_ = false;
        chunkSteps_ = kRunnerChunkSteps;
        return;
      }
    }
    lastSteps_ = steps;
    lastSeconds_ = seconds;
    const double fit = std::min(n * (kMpirunChunkSeconds / seconds), static_cast<double>(kRunnerChunkSteps));
    chunkSteps_ = std::clamp(static_cast<long>(fit), 1L, kRunnerChunkSteps);
  }

  void checkpoint() {
    // Between chunks, the stage's; before the first chunk and at the end, the job's.
    const bool betweenChunks = stage_ != kNoStage && !job_.done();
    const PhaseTimer timer(betweenChunks ? stagePhase(&StageProfile::checkpoints)
                                         : phase(&JobProfile::checkpoints));
    dir_.writeCheckpoint(job_.world().stepCount(), job_.checkpoint(session_.elapsed()));
  }

  /// One chunk, timed under its stage's name when profiled.
  void advance(long steps) {
    if (!profile_) {
      job_.advance(steps);
      return;
    }
    const World& world = job_.world();
    stage_ = profile_->stage(job_.progress(session_).stage);
    StageProfile& stage = profile_->stages[stage_];
    const long stepBefore = world.stepCount();
    const long buildsBefore = world.candidateListBuilds();
    const auto grains = static_cast<double>(world.grainCount());
    job_.setProfile(profile_->profileSteps ? &stage.step : nullptr, &stage.records);
    {
      const PhaseTimer timer(&stage.chunks);
      job_.advance(steps);
    }
    job_.setProfile(nullptr, nullptr);
    const long taken = world.stepCount() - stepBefore;
    stage.steps += taken;
    stage.particleSteps += static_cast<double>(taken) * grains;
    stage.listBuilds += world.candidateListBuilds() - buildsBefore;
  }

  PhaseTime* phase(PhaseTime JobProfile::*member) const { return profile_ ? &(profile_->*member) : nullptr; }
  /// The phase of the stage of the last chunk.
  PhaseTime* stagePhase(PhaseTime StageProfile::*member) const {
    return profile_ && stage_ != kNoStage ? &(profile_->stages[stage_].*member) : nullptr;
  }

  static constexpr std::size_t kNoStage = static_cast<std::size_t>(-1);

  void sayLog() {
    for (const std::string& line : job_.takeLog()) {
      display_.endProgressLine();
      dir_.log(job_.logPrefix() + line);
      display_.say(line);
    }
  }

  Experiment& job_;
  RunDirectory& dir_;
  const RunnerDisplay& display_;
  JobProfile* profile_;
  std::size_t stage_ = kNoStage;  ///< in profile_->stages, of the last chunk
  SessionClock session_;
  long chunkSteps_ = kRunnerChunkSteps;
  bool paced_ = Communicator::world().distributed();  ///< chunks cut to kMpirunChunkSeconds
  long lastSteps_ = 0;                                ///< the last chunk paced on
  double lastSeconds_ = 0.0;
};

}  // namespace

std::string newestCheckpointName(const RunDirectory& dir) {
  const std::vector<std::filesystem::path> files = dir.checkpoints();
  return files.empty() ? std::string("(none)") : files.back().string();
}

int runExperiment(Experiment& experiment, RunDirectory& dir, const RunnerDisplay& display,
                  JobProfile* profile) {
  installStopHandlers();
  Runner runner(experiment, dir, display, profile);
  try {
    return runner.run();
  } catch (const FileError& e) {
    return runner.fileFailure(e);
  } catch (const RunFailure& e) {  // a figure that could not be drawn or written
    return runner.fileFailure(e);
  }
}

}  // namespace polydem
