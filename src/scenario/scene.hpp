// A scene: the bodies of a SceneConfig in a World, driven to the end of its duration.
//
// Stages:
//   Deposit  each SceneDeposit in turn: its grains dropped in rows and settled under
//            gravity by the kinetic-energy criterion (checked every 1000 steps, capped by
//            its max_settle_time), with the driven bodies at rest
//   Run      the scene's clock runs from 0 to its duration: before every step each
//            driven body gets the velocity of its table at the middle of the step (exact
//            displacement for piecewise-linear tables); the energy ledger runs
//   Done
// A scene without deposits starts in Run. Everything needed to continue is in
// serialize(), so a resumed scene is the same scene, bit for bit.
//
// Body tags follow the configuration: grains in order, then walls, then driven bodies,
// then the grains of each deposit. Grain mass is the material's density times the area.
#pragma once

#include "scenario/blow_up.hpp"
#include "scenario/scene_config.hpp"
#include "world/world.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace polydem {

enum class SceneStage : std::uint8_t { Deposit = 0, Run = 1, Done = 2 };

class Scene {
 public:
  /// Builds the world; the configuration must be valid (io/scene_toml checks it).
  Scene(const SceneConfig& config, int threads);

  /// Advances by up to `maxSteps` steps; returns early when a stage (or a deposit)
  /// ends, so that the caller sees the scene's clock start.
  void advance(long maxSteps);

  SceneStage stage() const { return stage_; }
  bool done() const { return stage_ == SceneStage::Done; }
  bool running() const { return stage_ == SceneStage::Run; }
  /// Steps of scene time so far (0 until the clock starts).
  long sceneSteps() const;
  /// Scene time (s): sceneSteps() * dt.
  double sceneTime() const { return static_cast<double>(sceneSteps()) * config_.dt; }
  long totalSteps() const { return config_.totalSteps(); }
  /// Fraction of the whole job done (0..1); a deposit counts as a quarter of its limit.
  double progress() const;

  const World& world() const { return world_; }
  const SceneConfig& config() const { return config_; }
  /// Tags of the driven bodies, in the order of config().driven.
  const std::vector<std::uint32_t>& drivenTags() const { return drivenTags_; }
  std::size_t grainCount() const;
  /// Velocity and angular velocity that driven body `index` is given at scene time t.
  Vec2 drivenVelocityAt(std::size_t index, double t) const { return config_.driven[index].velocity.at(t); }
  double drivenAngularVelocityAt(std::size_t index, double t) const {
    return config_.driven[index].angularVelocity.at(t);
  }
  /// Where body `tag` came from ("grain[2]", "grains.csv:17", "wall[0]", "deposit[0]").
  std::string sourceOf(std::uint32_t tag) const;

  /// Log lines of what happened since the last call.
  std::vector<std::string> takeLog();
  /// A numerical blow-up (false if none), with the setting most likely at fault.
  BlowUp findBlowUp() const;

  /// Wall-clock seconds spent in all sessions (bookkeeping, not physics).
  double wallSeconds() const { return wallSeconds_; }
  void addWallSeconds(double seconds) { wallSeconds_ += seconds; }
  /// Lengths of the output files when the state was saved (bookkeeping of the run
  /// directory, kept with the state so that a resume cuts them back to match).
  const std::vector<std::uint64_t>& outputMarks() const { return outputMarks_; }
  void setOutputMarks(std::vector<std::uint64_t> marks) { outputMarks_ = std::move(marks); }

  std::vector<char> serialize() const;
  /// Throws FormatError for anything that is not this scene's state.
  static Scene deserialize(const SceneConfig& config, const char* data, std::size_t size, int threads);
  /// Only the world of a saved scene state (to take its grains into another scene).
  static World worldOfState(const char* data, std::size_t size, int threads);

 private:
  Scene(const SceneConfig& config, World world);
  static Scene readState(const SceneConfig& config, const char* data, std::size_t size, int threads,
                         bool worldOnly);
  /// Applies the configuration's time step and contact laws to a deserialized scene.
  void followConfig(const SceneConfig& config);
  void beginDeposit(std::size_t index);
  void beginRun();
  void stepRun();
  long depositLimitSteps() const;

  SceneConfig config_;
  World world_;
  SceneStage stage_ = SceneStage::Run;
  std::uint32_t depositIndex_ = 0;
  long stageStartStep_ = 0;
  std::vector<std::uint32_t> drivenTags_;
  std::uint32_t firstDepositTag_ = 0;            ///< tags from here on are deposit grains
  std::vector<std::uint32_t> depositFirstTags_;  ///< first tag of each deposit dropped so far
  double wallSeconds_ = 0.0;
  std::vector<std::uint64_t> outputMarks_;
  std::vector<std::string> log_;
};

}  // namespace polydem
