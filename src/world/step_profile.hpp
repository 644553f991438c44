// Wall time of each stage of World::step, for `polydem bench --profile`.
//
// A World given a StepProfile (World::setStepProfile) reads the steady clock at the
// stage boundaries of every step and adds the intervals here; without one (the
// default) the step reads no clock at all, the only cost is a null test per stage.
// The stages follow the pipeline of ARCHITECTURE.md. Each parallel loop ends when its
// last chunk is done, so a stage's time is the time until its slowest thread is done,
// and the stages add up to the step. A profiled step runs every stage as a loop of its
// own; an unprofiled one fuses stages 1-3 and 5-6 (World::step), so the profile's total
// is up to two loop ends per step above the unprofiled step's time.
//
// PhaseTime and PhaseTimer time the coarser phases of a job around the step (a body
// record with its measurements, the tables, a checkpoint: run/job_profile.hpp) in wall
// and process CPU seconds, whose ratio says how many cores a phase kept busy.
//
// Rejected: timing inside the pair loop (a clock read per pair would cost as much
// as a rejected pair); sampling profilers for this figure (they need a build with
// frame pointers and do not split by stage without symbol post-processing).
#pragma once

#include <chrono>
#include <ctime>

namespace polydem {

struct StepProfile {
  double kickDrift = 0.0;      ///< s: v += F/m dt/2, x += v dt (stage 1)
  double worldVertices = 0.0;  ///< s: world-frame corners (stage 2)
  double listCheck = 0.0;      ///< s: has any body moved more than skin/2 (stage 3)
  double listRebuild = 0.0;    ///< s: cell list, sort, history merge (stage 3, when due)
  double pairForces = 0.0;     ///< s: overlap + contact law per pair (stage 4)
  double gather = 0.0;         ///< s: per-body force sums (stage 5)
  double kick = 0.0;           ///< s: v += F/m dt/2 (stage 6)
  long steps = 0;              ///< steps timed
  long rebuilds = 0;           ///< candidate-list builds among them

  double total() const {
    return kickDrift + worldVertices + listCheck + listRebuild + pairForces + gather + kick;
  }
};

/// Adds the time since the previous lap to one stage of a StepProfile; does nothing
/// (reads no clock) when the profile is null.
class StageClock {
 public:
  explicit StageClock(StepProfile* profile) : profile_(profile) {
    if (profile_) last_ = std::chrono::steady_clock::now();
  }

  void lap(double StepProfile::*stage) {
    if (!profile_) return;
    const auto now = std::chrono::steady_clock::now();
    profile_->*stage += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

  StepProfile* profile() const { return profile_; }

 private:
  StepProfile* profile_;
  std::chrono::steady_clock::time_point last_{};
};

/// Wall and CPU time of one kind of phase, and how many times it ran.
struct PhaseTime {
  double wallSeconds = 0.0;
  double cpuSeconds = 0.0;  ///< of the whole process (all its threads)
  long count = 0;
  /// Cores kept busy on average (cpu / wall); 0 before any time was spent.
  double busyCores() const { return wallSeconds > 0.0 ? cpuSeconds / wallSeconds : 0.0; }
};

/// Adds its lifetime to a PhaseTime; does nothing (reads no clock) for a null one.
class PhaseTimer {
 public:
  explicit PhaseTimer(PhaseTime* phase) : phase_(phase) {
    if (phase_) wall_ = std::chrono::steady_clock::now(), cpu_ = processCpuSeconds();
  }
  ~PhaseTimer() {
    if (!phase_) return;
    phase_->wallSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_).count();
    phase_->cpuSeconds += processCpuSeconds() - cpu_;
    ++phase_->count;
  }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

  static double processCpuSeconds() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }

 private:
  PhaseTime* phase_;
  std::chrono::steady_clock::time_point wall_{};
  double cpu_ = 0.0;
};

}  // namespace polydem
