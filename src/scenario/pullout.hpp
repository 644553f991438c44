// The pullout experiment of the paper as a resumable state machine.
//
// Stages (the paper, section "Setup"):
//   DepositBelow  grains_below grains dropped in rows into the empty box, frictionless
//                 (deposition.friction), settled by the kinetic-energy criterion; then the
//                 top is flattened (grains reaching above the lowest point of the surface
//                 are removed) and the plate is laid centred on that flat surface
//   DepositAbove  grains_above grains dropped on top, settled the same way
//   Relax         friction switched to contact.mu, relaxation for deposition.relax_time
//   Pull          the plate moves up at plate.velocity for pull.duration; a record every
//                 pull.record_interval
//   Done
// The stages are a protocol (scenario/protocol.hpp) that pulloutScenario builds from the
// settings, run by a ScenarioRun; this class gives it the pullout's vocabulary (the
// plate, dh, the stages by name, the keys of its messages). Everything needed to
// continue is in the ScenarioRun's state, so a resumed run writes the same bytes as one
// never stopped.
//
// Sign convention of the records: force_y and force_x are the force needed to hold the
// plate on its path, i.e. minus the force the grains exert on it; the bed's resistance
// to the pullout is positive.
#pragma once

#include "scenario/blow_up.hpp"
#include "scenario/protocol.hpp"
#include "scenario/pullout_config.hpp"
#include "scenario/rotation_reference.hpp"
#include "scenario/scenario_run.hpp"
#include "world/world.hpp"

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace polydem {

enum class PulloutStage : std::uint8_t { DepositBelow = 0, DepositAbove = 1, Relax = 2, Pull = 3, Done = 4 };
const char* stageName(PulloutStage stage);

/// The pullout's scene (the box's walls, one material) and protocol (deposit below,
/// level and place the plate, deposit above, friction on, relax, pull), from its settings.
struct PulloutScenario {
  SceneConfig scene;
  Protocol protocol;
};
PulloutScenario pulloutScenario(const PulloutConfig& config);
/// The same as a scene file's settings (`polydem scene --preset NAME`): the scene with
/// the protocol, the records and [analysis] in it, snapshots and checkpoints at the
/// configuration's intervals, the scene's own tables at the clock's start and end only.
SceneConfig pulloutAsScene(const PulloutConfig& config);

class Pullout {
 public:
  /// Builds the box and drops the first grains. The configuration must be valid.
  Pullout(const PulloutConfig& config, int threads);

  /// Advances by up to `maxSteps` steps; returns early at a stage transition, so that
  /// the caller sees every stage begin. New records are appended to records().
  void advance(long maxSteps) { run_.advance(maxSteps); }

  /// Observer of every record from now on (not part of the state: set it again after
  /// a resume).
  void setRecordObserver(RecordObserver observer) { run_.setRecordObserver(std::move(observer)); }

  bool done() const { return run_.done(); }
  PulloutStage stage() const;
  /// Fraction of the whole job done (0..1), by the expected steps of each stage.
  double progress() const { return run_.progress(); }
  /// Steps done in the current stage (for progress estimates).
  long stageStepsDone() const { return run_.stageStepsDone(); }
  double pullDisplacement() const;  ///< dh now (m); 0 before the pull
  double plateStartHeight() const {
    return run_.recordStartHeight();
  }  ///< plate centre's y (m) when the pull started
  /// Time since the pull started (s), on the clock of the records; NaN before the pull.
  double pullTime() const;
  /// World time (s) at which the pull started; NaN before the pull.
  double pullStartTime() const { return run_.recordStartTime(); }
  /// True right at the start of the pull, when its first record has just been made.
  bool atPullStart() const { return stage() == PulloutStage::Pull && run_.stageStepsDone() == 0; }
  /// Every grain's angle at the start of the pull: the rotation field is measured from
  /// it (empty before the pull). Part of the checkpoint.
  const RotationReference& rotationReference() const { return run_.rotationReference(); }
  const World& world() const { return run_.world(); }
  std::uint32_t plateTag() const;
  std::size_t grainCount() const { return run_.grainCount(); }
  const std::vector<DrivenBodyRecord>& records() const { return run_.records(); }
  /// The bed as it was at the end of deposition (measured() is false before).
  const BedReport& bed() const { return run_.bed(); }
  /// Non-empty while the run is held at the end of a deposition stage that did not
  /// settle within deposition.max_settle_time and deposition.allow_unsettled is false:
  /// advance() does nothing until the run is resumed with settings that let it go on.
  std::string heldReason() const;
  /// Log lines of what happened since the last call (settling, flattening, plate).
  std::vector<std::string> takeLog() { return run_.takeLog(); }
  /// The scenario run underneath (the scene and protocol of pulloutScenario).
  const ScenarioRun& scenarioRun() const { return run_; }
  /// ScenarioRun::setProfile.
  void setProfile(StepProfile* steps, PhaseTime* records) { run_.setProfile(steps, records); }
  /// The settings it runs with (on a resume, those of the resume).
  const PulloutConfig& config() const { return config_; }

  /// A numerical blow-up (false if none): what went wrong (step, tags, values) and the
  /// setting most likely at fault. Also catches grains leaving the box.
  BlowUp findBlowUp() const;

  /// Wall-clock seconds spent on this run in all sessions (bookkeeping, not physics).
  double wallSeconds() const { return run_.wallSeconds(); }
  void addWallSeconds(double seconds) { run_.addWallSeconds(seconds); }

  std::vector<char> serialize() const { return run_.serialize(); }
  static Pullout deserialize(const PulloutConfig& config, const char* data, std::size_t size, int threads);

  /// True right after deposition, before the relaxation: the state worth caching.
  bool atDepositedBed() const { return stage() == PulloutStage::Relax && run_.stageStepsDone() == 0; }
  /// True when deserialize() changed the time step or the contact law to follow the
  /// configuration: the bed of such a run is not the one its settings would deposit,
  /// so it must not be cached under their key.
  bool settingsChangedOnResume() const { return run_.settingsChanged(); }
  /// A run continuing from a cached deposited bed, with this configuration's mu.
  static Pullout fromDepositedBed(const PulloutConfig& config, const char* data, std::size_t size,
                                  int threads);

 private:
  Pullout(const PulloutConfig& config, ScenarioRun run) : config_(config), run_(std::move(run)) {}

  PulloutConfig config_;
  ScenarioRun run_;
};

}  // namespace polydem
