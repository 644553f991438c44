// What the runner drives: one experiment of any kind (the pullout, a scene) behind one
// interface, in the manner of LAMMPS's styles. The runner (run/runner.hpp) owns the
// loop, the chunking, the checkpoints, the stop signals, the blow-up check and the
// messages; an experiment says how far it may go in one chunk, advances, and writes its
// own tables, snapshots and summary into the run directory when asked.
//
// A chunk ends at the experiment's next event (stepsToNextEvent: a row of a table, a
// snapshot, a checkpoint), at most kRunnerChunkSteps; after it the runner calls, in this
// order: takeLog, heldReason, writeTables, findBlowUp, writeSnapshots, checkpointDue,
// progress. So the tables of the chunk that blew up are on disk for the diagnosis, and
// a checkpoint of a blown-up state is never written: the newest one is the last good one.
#pragma once

#include "io/run_directory.hpp"
#include "run/run_progress.hpp"
#include "scenario/blow_up.hpp"
#include "world/world.hpp"

#include <chrono>
#include <string>
#include <vector>

namespace polydem {

/// What a finished experiment has to say: warnings for run.log and stderr, then the
/// last line of run.log.
struct FinishReport {
  std::vector<std::string> warnings;
  std::string logLine = "finished";
};

/// The wall clock of one session of a run (a run or a resume).
class SessionClock {
 public:
  explicit SessionClock(long startStep) : start_(std::chrono::steady_clock::now()), startStep_(startStep) {}
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  long startStep() const { return startStep_; }
  /// Particle-steps per second of this session, for `grains` grains, at `stepNow`.
  double particleStepsPerSecond(long stepNow, std::size_t grains) const {
    const double seconds = elapsed();
    return seconds > 0 ? static_cast<double>(stepNow - startStep_) * static_cast<double>(grains) / seconds
                       : 0.0;
  }

 private:
  std::chrono::steady_clock::time_point start_;
  long startStep_;
};

class Experiment {
 public:
  virtual ~Experiment() = default;

  virtual const World& world() const = 0;
  virtual bool done() const = 0;
  /// The clock that prefixes its log lines in run.log ("[t = ...] "), with its format.
  virtual std::string logPrefix() const = 0;

  /// Called once before the first chunk of a session; returns true when a checkpoint is
  /// due right away (a scene whose clock starts at its first step).
  virtual bool begin(RunDirectory& dir) = 0;
  /// Steps to the experiment's next event (> 0).
  virtual long stepsToNextEvent() const = 0;
  /// Advances by up to `maxSteps` steps (less at a stage's end).
  virtual void advance(long maxSteps) = 0;
  /// What happened since the last call, one line each.
  virtual std::vector<std::string> takeLog() = 0;
  /// Non-empty while the experiment is held (a pullout bed that did not settle), as the
  /// line run.log gets: the runner checkpoints, writes the summary, says `heldAdvice` and
  /// stops with status 1.
  virtual std::string heldReason() const { return ""; }
  virtual std::vector<std::string> heldAdvice(const RunDirectory& /*dir*/) const { return {}; }
  /// Appends the rows due now to the tables of the run directory.
  virtual void writeTables(RunDirectory& dir) = 0;
  /// The first numerical blow-up, diagnosed (false when none).
  virtual BlowUp findBlowUp() const = 0;
  /// Writes the snapshots due now.
  virtual void writeSnapshots(RunDirectory& dir) = 0;
  /// Whether a checkpoint is due after this chunk.
  virtual bool checkpointDue() const = 0;
  /// The state to resume from, with this session's wall time so far added.
  virtual std::vector<char> checkpoint(double sessionSeconds) const = 0;
  /// summary.json as of now.
  virtual void writeSummary(RunDirectory& dir, const SessionClock& session, bool finished) const = 0;
  /// The final outputs of a finished experiment (summary, analysis, figures).
  virtual FinishReport finish(RunDirectory& dir, const SessionClock& session) = 0;
  virtual RunProgress progress(const SessionClock& session) const = 0;
  /// Times the next chunks' steps by stage and their body records (null: stop timing);
  /// an experiment without either ignores it.
  virtual void setProfile(StepProfile* /*steps*/, PhaseTime* /*records*/) {}
};

}  // namespace polydem
