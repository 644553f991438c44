// A scene: the bodies of a SceneConfig in a World, run by its protocol.
//
// The protocol is the scene file's [[stage]] list, or, for a file without one, its
// [[deposit]] tables followed by one drive for scene.duration:
//   deposit  each [[deposit]] in turn: its grains dropped in rows and settled under
//            gravity by the kinetic-energy criterion (checked every 1000 steps, capped by
//            its max_settle_time), with the driven bodies at rest
//   drive    the scene's clock runs from 0 to its duration: before every step each
//            driven body gets the velocity of its table at the middle of the step (exact
//            displacement for piecewise-linear tables); the energy ledger runs
// Both run in one ScenarioRun (scenario/scenario_run.hpp), as the pullout does; this
// class gives it the scene's vocabulary (its clock, its keys in messages).
//
// Body tags follow the configuration: grains in order, then walls, then driven bodies,
// then the grains of each deposit. Grain mass is the material's density times the area.
#pragma once

#include "scenario/blow_up.hpp"
#include "scenario/protocol.hpp"
#include "scenario/record_settings.hpp"
#include "scenario/scenario_run.hpp"
#include "scenario/scene_config.hpp"
#include "world/world.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace polydem {

enum class SceneStage : std::uint8_t { Deposit = 0, Run = 1, Done = 2 };

/// The protocol of a scene: its [[stage]] list, else its deposits and one drive.
Protocol sceneProtocol(const SceneConfig& config);

/// What the measurements of a scene's body records need: the region of its bed report
/// (else of its first deposit) as the box, the recorded body's width (a level_and_place
/// stage's rectangle, or a [[driven]] body's extent at t = 0) as the plate's, the first
/// deposit's mean radius and the scene's [analysis]. The friction and the body's velocity
/// are the World's and the stage's, as in a pullout.
RecordSettings bodyRecordSettings(const SceneConfig& config);

class Scene {
 public:
  /// Builds the world; the configuration must be valid (io/scene_toml checks it).
  Scene(const SceneConfig& config, int threads);

  /// Advances by up to `maxSteps` steps; returns early when a stage ends, so that the
  /// caller sees the scene's clock start.
  void advance(long maxSteps) { run_.advance(maxSteps); }

  SceneStage stage() const;
  bool done() const { return run_.done(); }
  bool running() const { return stage() == SceneStage::Run; }
  /// Steps of scene time so far (0 until the clock starts).
  long clockStepsDone() const { return run_.clockStepsDone(); }
  /// Scene time (s): clockStepsDone() * dt.
  double sceneTime() const { return static_cast<double>(clockStepsDone()) * config_.dt; }
  long clockStepsTotal() const { return run_.clockStepsTotal(); }
  /// Fraction of the whole job done (0..1); a deposit counts as a quarter of its limit.
  double progress() const { return run_.progress(); }

  const World& world() const { return run_.world(); }
  const SceneConfig& config() const { return config_; }
  /// Tags of the driven bodies: those of config().driven, then any placed by the protocol.
  const std::vector<std::uint32_t>& drivenTags() const { return run_.drivenTags(); }
  std::size_t grainCount() const { return run_.grainCount(); }
  /// Velocity and angular velocity prescribed for driven body `index` now.
  DrivenVelocity drivenVelocity(std::size_t index) const { return run_.prescribedVelocity(index); }
  /// Drives body `index` of drivenTags() at `velocity` in the drive stages from now on
  /// (ScenarioRun::steerDriven); nullopt: its table again.
  void steerDriven(std::size_t index, std::optional<DrivenVelocity> velocity) {
    run_.steerDriven(index, velocity);
  }
  /// A grain added between steps (ScenarioRun::addGrain); returns its tag.
  std::uint32_t addGrain(const ConvexPolygon& shape, Vec2 position, double angle, std::uint32_t material,
                         double density, Vec2 velocity, double angularVelocity) {
    return run_.addGrain(shape, position, angle, material, density, velocity, angularVelocity);
  }
  /// Where body `tag` came from ("grain[2]", "grains.csv:17", "wall[0]", "deposit[0]").
  std::string sourceOf(std::uint32_t tag) const { return run_.sourceOf(tag); }
  /// The scenario run underneath.
  const ScenarioRun& scenarioRun() const { return run_; }
  /// ScenarioRun::setProfile.
  void setProfile(StepProfile* steps, PhaseTime* records) { run_.setProfile(steps, records); }
  /// The body records of a protocol that makes them (pullout.csv's rows), and the
  /// grains' angles when they began.
  const std::vector<DrivenBodyRecord>& records() const { return run_.records(); }
  const RotationReference& rotationReference() const { return run_.rotationReference(); }
  /// Observer of every body record from now on (not part of the state).
  void setRecordObserver(RecordObserver observer) { run_.setRecordObserver(std::move(observer)); }

  /// Log lines of what happened since the last call.
  std::vector<std::string> takeLog() { return run_.takeLog(); }
  /// A numerical blow-up (false if none), with the setting most likely at fault.
  BlowUp findBlowUp() const;
  /// Non-empty while a deposit that did not settle holds the scene (allow_unsettled = false).
  std::string heldReason() const;

  /// Wall-clock seconds spent in all sessions (bookkeeping, not physics).
  double wallSeconds() const { return run_.wallSeconds(); }
  void addWallSeconds(double seconds) { run_.addWallSeconds(seconds); }
  /// Lengths of the output files when the state was saved (bookkeeping of the run
  /// directory, kept with the state so that a resume cuts them back to match).
  const std::vector<std::uint64_t>& outputMarks() const { return run_.outputMarks(); }
  void setOutputMarks(std::vector<std::uint64_t> marks) { run_.setOutputMarks(std::move(marks)); }

  std::vector<char> serialize() const { return run_.serialize(); }
  /// Throws FormatError for anything that is not this scene's state.
  static Scene deserialize(const SceneConfig& config, const char* data, std::size_t size, int threads);
  /// Only the world of a saved state (to take its grains into another scene).
  static World worldOfState(const char* data, std::size_t size, int threads) {
    return ScenarioRun::worldOfState(data, size, threads);
  }

 private:
  Scene(const SceneConfig& config, ScenarioRun run) : config_(config), run_(std::move(run)) {}

  SceneConfig config_;
  ScenarioRun run_;
};

}  // namespace polydem
