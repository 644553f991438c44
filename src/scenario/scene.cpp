#include "scenario/scene.hpp"

#include "scenario/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace polydem {
namespace {

constexpr double kRowGap = 1e-4;  // clearance between the loose grains of a deposit (m)

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buffer[400];
  std::snprintf(buffer, sizeof(buffer), fmt, a, b, c);
  return buffer;
}

}  // namespace

Protocol sceneProtocol(const SceneConfig& config) {
  Protocol protocol = config.protocol;
  protocol.energyLedger = true;
  if (!protocol.stages.empty()) return protocol;
  for (const DepositSettings& d : config.deposits) {
    // A [[deposit]]'s rows and criterion are fixed: its keys are the other fields.
    DepositStage stage{d};
    stage.settings.gap = kRowGap;
    stage.settings.measure = SettleMeasure::EnergyPerGrain;
    stage.settings.allowUnsettled = true;
    protocol.stages.emplace_back(stage);
  }
  DriveStage drive;
  drive.duration = config.duration;
  for (std::size_t k = 0; k < config.driven.size(); ++k)
    drive.motions.push_back(
        {static_cast<std::uint32_t>(k), config.driven[k].velocity, config.driven[k].angularVelocity});
  protocol.stages.emplace_back(drive);
  return protocol;
}

RecordSettings bodyRecordSettings(const SceneConfig& config) {
  RecordSettings settings;
  const Protocol& protocol = config.protocol;
  settings.analysis = config.analysis;
  if (!protocol.bodyRecords) return settings;
  const BodyRecordSchedule& records = *protocol.bodyRecords;
  if (records.driven < config.driven.size()) {
    // A [[driven]] body is the plate by its extent at t = 0: the sampling boxes, field
    // steps and fit range scale with its width as the pullout's with the plate's.
    const std::vector<Vec2>& corners = config.driven[records.driven].shape.vertices;
    const auto [left, right] =
        std::minmax_element(corners.begin(), corners.end(), [](Vec2 a, Vec2 b) { return a.x < b.x; });
    settings.plateWidth = right->x - left->x;
  }
  std::size_t placed = config.driven.size();
  bool meanRadiusSet = false;
  for (std::size_t k = 0; k < protocol.stages.size() && k <= records.stage; ++k) {
    std::visit(Overloaded{
                   [&](const DepositStage& d) {
                     if (meanRadiusSet) return;
                     settings.meanRadius = d.settings.shape.meanRadius;
                     settings.boxWidth = d.settings.right - d.settings.left;
                     meanRadiusSet = true;
                   },
                   [&](const LevelAndPlaceStage& l) {
                     if (placed++ == records.driven) settings.plateWidth = l.width;
                   },
                   // The other kinds leave the sizes as they are: a new kind that changes
                   // the plate, the grains or the box says so here.
                   [](const auto&) {},
               },
               protocol.stages[k]);
  }
  if (protocol.bedReport) settings.boxWidth = protocol.bedReport->right - protocol.bedReport->left;
  return settings;
}

Scene::Scene(const SceneConfig& config, int threads)
    : config_(config), run_(config, sceneProtocol(config), threads) {}

SceneStage Scene::stage() const {
  if (run_.done()) return SceneStage::Done;
  return run_.clockStarted() ? SceneStage::Run : SceneStage::Deposit;
}

BlowUp Scene::findBlowUp() const {
  BlowUpSettings settings;
  settings.timeStep = {"scene.dt", config_.dt};
  settings.maxOverlapFraction = {"scene.max_overlap_fraction", config_.maxOverlapFraction};
  settings.youngModulus = {"the stiffest [[contact]]'s youngs_modulus", config_.stiffestYoungModulus()};
  settings.timeStepAlso = ", or bodies start deep in each other";
  return polydem::findBlowUp(run_.world(), settings);
}

std::string Scene::heldReason() const {
  const HeldState& held = run_.held();
  if (!held) return "";
  if (held.cachedBed) return "the deposited bed did not settle";
  return "deposit[" + std::to_string(held.deposit) + "] did not settle: kinetic energy " +
         format("%.3g", held.measure) + " after " + format("%.4g", held.seconds) +
         " s (max_settle_time), above the criterion " + format("%g", held.threshold);
}

Scene Scene::deserialize(const SceneConfig& config, const char* data, std::size_t size, int threads) {
  return Scene(config, ScenarioRun::deserialize(config, sceneProtocol(config), data, size, threads));
}

}  // namespace polydem
