#include "scenario/pullout.hpp"

#include "world/byte_stream.hpp"
#include "world/fnv_hash.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace polydem {
namespace {

constexpr double kRowGap = 1e-4;   // clearance between loose grains (m)
constexpr double kGravity = 9.81;  // m/s^2, downwards

// The protocol's stages, in order (pulloutScenario).
constexpr std::size_t kDepositBelowStage = 0;
constexpr std::size_t kDepositAboveStage = 2;
constexpr std::size_t kRelaxStage = 4;
constexpr std::size_t kPullStage = 5;
constexpr std::uint32_t kPlate = 0;  // the plate is the run's first (and only) driven body

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buffer[640];
  std::snprintf(buffer, sizeof(buffer), fmt, a, b, c);
  return buffer;
}

}  // namespace

const char* stageName(PulloutStage stage) {
  switch (stage) {
    case PulloutStage::DepositBelow:
      return "deposit";
    case PulloutStage::DepositAbove:
      return "deposit";
    case PulloutStage::Relax:
      return "settle";
    case PulloutStage::Pull:
      return "pull";
    case PulloutStage::Done:
      return "done";
  }
  return "?";
}

PulloutScenario pulloutScenario(const PulloutConfig& c) {
  PulloutScenario s;
  SceneConfig& scene = s.scene;
  scene.name = "pullout (preset " + c.run.preset + ")";
  scene.dt = c.time.dt;
  scene.gravity = {0.0, -kGravity};
  scene.skin = c.broadphase.skin;
  scene.maxOverlapFraction = c.health.maxOverlapFraction;
  scene.materials = {{"default", c.grains.density}};  // the material of every body that names none
  scene.defaultContact = c.contact;
  scene.defaultContact.tangential.friction = c.deposition.friction;
  // Left, bottom and right walls around [0, width] x [0, height] (as packing's addBox).
  const double w = c.box.width, h = c.box.height, t = c.box.wallThickness;
  scene.walls = {{rectangle({-t, -t}, {0.0, h}), 0, "wall[left]"},
                 {rectangle({0.0, -t}, {w, 0.0}), 0, "wall[bottom]"},
                 {rectangle({w, -t}, {w + t, h}), 0, "wall[right]"}};
  scene.duration = c.deposition.relaxTime + c.pull.duration;

  DepositStage below;
  DepositSettings& rows = below.settings;
  rows.grains = c.deposition.grainsBelow;
  rows.seed = c.run.seed;
  rows.shape = grainShapeOf(c.grains);
  rows.left = 0.0;
  rows.right = w;
  rows.gap = kRowGap;
  rows.measure = SettleMeasure::EnergyRatio;
  rows.settleThreshold = c.deposition.settleEnergyRatio;
  rows.maxSettleTime = c.deposition.maxSettleTime;
  rows.allowUnsettled = c.deposition.allowUnsettled;
  DepositStage above = below;
  above.settings.grains = c.deposition.grainsAbove;
  above.settings.firstIndex = c.deposition.grainsBelow;
  above.onTopOfDriven = static_cast<int>(kPlate);
  // Columns four mean radii wide: the surface the plate is laid on and the bed report measure.
  const double columnWidth = 4.0 * c.grains.meanRadius;
  DriveStage pull;
  pull.duration = c.pull.duration;
  DrivenMotion plate;
  plate.driven = kPlate;
  plate.velocity.times = {0.0};
  plate.velocity.values = {Vec2{0.0, c.plate.velocity}};
  plate.angularVelocity.times = {0.0};
  plate.angularVelocity.values = {0.0};
  pull.motions = {plate};
  pull.restAtEnd = true;
  s.protocol.stages = {
      below,
      LevelAndPlaceStage{0.0, w, columnWidth, c.plate.width, c.plate.thickness, 0, c.deposition.plateFree},
      above,
      SetFrictionStage{c.contact.tangential.friction},
      RelaxStage{c.deposition.relaxTime},
      pull};
  s.protocol.bodyRecords =
      BodyRecordSchedule{static_cast<std::uint32_t>(kPullStage), kPlate, c.pull.recordInterval};
  s.protocol.bedReport = BedReportSchedule{0.0, w, columnWidth, kPlate};
  return s;
}

SceneConfig pulloutAsScene(const PulloutConfig& config) {
  PulloutScenario s = pulloutScenario(config);
  SceneConfig scene = std::move(s.scene);
  scene.protocol = std::move(s.protocol);
  // The stages (in pulloutScenario's order) by what they do, the plate by its name: the
  // scene file refers to them by these.
  scene.names.stages = {"deposit below plate", "place plate", "deposit above plate",
                        "set friction",        "relax",       "pull"};
  scene.names.driven = {"plate"};
  scene.analysis = config.analysis;
  SceneOutput& o = scene.output;
  o.snapshotPeriod = config.output.snapshotInterval;
  o.checkpointPeriod = config.output.checkpointInterval;
  o.vtkFormat = config.output.vtkFormat;
  o.trajectoryPeriod = o.contactPeriod = o.energyPeriod = o.drivenPeriod = scene.duration;
  return scene;
}

namespace {

ScenarioRun newRun(const PulloutConfig& config, int threads) {
  const PulloutScenario s = pulloutScenario(config);
  return ScenarioRun(s.scene, s.protocol, threads);
}

}  // namespace

Pullout::Pullout(const PulloutConfig& config, int threads) : config_(config), run_(newRun(config, threads)) {}

PulloutStage Pullout::stage() const {
  switch (run_.stageIndex()) {
    case kDepositBelowStage:
      return PulloutStage::DepositBelow;
    case kDepositAboveStage:
      return PulloutStage::DepositAbove;
    case kRelaxStage:
      return PulloutStage::Relax;
    case kPullStage:
      return PulloutStage::Pull;
    default:
      return PulloutStage::Done;  // the instant stages are never a resting point
  }
}

std::uint32_t Pullout::plateTag() const {
  const std::vector<std::uint32_t>& driven = run_.drivenTags();
  return driven.empty() ? 0 : driven[kPlate];
}

std::string Pullout::heldReason() const {
  const HeldState& held = run_.held();
  if (!held) return "";
  const BedReport& bed = run_.bed();
  if (held.cachedBed)
    return "the deposited bed did not settle (first stage " +
           std::string(bed.settledBelow ? "settled" : "not settled") + ", second stage " +
           (bed.settledAbove ? "settled" : "not settled") + ")";
  std::string stop = "deposition did not settle: the ";
  stop.append(held.deposit == 0 ? "first stage (below the plate)" : "second stage (above the plate)");
  stop.append(" still holds a kinetic energy of " + format("%.3g", held.measure));
  stop.append(" m g r_mean per grain after " + format("%.4g", held.seconds));
  stop.append(" s (deposition.max_settle_time), above deposition.settle_energy_ratio = ");
  stop.append(format("%g", held.threshold));
  return stop;
}

double Pullout::pullDisplacement() const {
  const PulloutStage now = stage();
  if (now != PulloutStage::Pull && now != PulloutStage::Done) return 0.0;
  return world().body(plateTag()).position.y - plateStartHeight();
}

double Pullout::pullTime() const {
  const PulloutStage now = stage();
  if (now == PulloutStage::Pull) return static_cast<double>(run_.stageStepsDone()) * config_.time.dt;
  // Done begins at the last record, whose time is the pull's whole number of steps.
  if (now == PulloutStage::Done)
    return static_cast<double>(stepsFor(config_.pull.duration, config_.time.dt)) * config_.time.dt;
  return std::numeric_limits<double>::quiet_NaN();
}

BlowUp Pullout::findBlowUp() const {
  return polydem::findBlowUp(world(), blowUpSettingsOf(config_, stage() == PulloutStage::Pull));
}

Pullout Pullout::deserialize(const PulloutConfig& config, const char* data, std::size_t size, int threads) {
  const PulloutScenario s = pulloutScenario(config);
  Pullout run(config, ScenarioRun::deserialize(s.scene, s.protocol, data, size, threads));
  const std::size_t stage = run.run_.stageIndex();
  if (stage != kDepositBelowStage && stage != kDepositAboveStage && stage != kRelaxStage &&
      stage != kPullStage && stage != s.protocol.stages.size())
    throw FormatError("the checkpoint rests in an instant stage of the pullout");
  return run;
}

Pullout Pullout::fromDepositedBed(const PulloutConfig& config, const char* data, std::size_t size,
                                  int threads) {
  Pullout run = deserialize(config, data, size, threads);
  if (!run.atDepositedBed())
    throw FormatError("not a deposited bed (the state is not at the end of deposition)");
  // The cache key holds every setting that shaped the bed: nothing was changed, except
  // the friction that follows this configuration's mu.
  run.run_.restartBookkeeping();
  return run;
}

}  // namespace polydem
