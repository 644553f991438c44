#include "scenario/scene.hpp"

#include "scenario/packing.hpp"
#include "scenario/pullout_config.hpp"
#include "scenario/settling.hpp"
#include "scenario/time_step.hpp"
#include "world/byte_stream.hpp"
#include "world/sealed_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace polydem {
namespace {

constexpr double kRowGap = 1e-4;  // clearance between the loose grains of a deposit (m)
constexpr StateKind kSceneCheckpoint{{'P', 'O', 'L', 'Y', 'S', 'C', 'E', 'N'}, 1, "scene checkpoint"};

/// The scalar state, written as one block (no padding: it goes to disk as bytes).
struct StateHeader {
  std::uint32_t stage;
  std::uint32_t depositIndex;
  std::int64_t stageStartStep;
  std::uint32_t firstDepositTag;
  std::uint32_t unused;
  double wallSeconds;
};

WorldSettings worldSettingsOf(const SceneConfig& c, int threads) {
  WorldSettings s;
  s.timeStep = c.dt;
  s.gravity = c.gravity;
  s.contact = c.defaultContact;
  s.verletSkin = c.skin;
  s.threads = threads;
  return s;
}

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buffer[400];
  std::snprintf(buffer, sizeof(buffer), fmt, a, b, c);
  return buffer;
}

}  // namespace

Scene::Scene(const SceneConfig& config, World world) : config_(config), world_(std::move(world)) {}

Scene::Scene(const SceneConfig& config, int threads)
    : config_(config), world_(worldSettingsOf(config, threads)) {
  world_.setContactTable(static_cast<std::uint32_t>(config.materials.size()), config.contactTable());
  for (const SceneGrain& g : config.grains) {
    const double density = config.materials[g.material].density;
    const std::uint32_t tag =
        world_.addGrain(g.shape, g.position, g.angle, density, g.velocity, g.angularVelocity);
    world_.setMaterial(tag, g.material);
  }
  for (const SceneWall& w : config.walls) world_.setMaterial(world_.addWall(w.shape), w.material);
  for (const SceneDriven& d : config.driven) {
    drivenTags_.push_back(world_.addDrivenBody(d.shape, {0.0, 0.0}, 0.0));
    world_.setMaterial(drivenTags_.back(), d.material);
  }
  firstDepositTag_ = static_cast<std::uint32_t>(world_.bodyCount());
  if (config.deposits.empty()) {
    beginRun();
  } else {
    beginDeposit(0);
  }
}

void Scene::beginDeposit(std::size_t index) {
  stage_ = SceneStage::Deposit;
  depositIndex_ = static_cast<std::uint32_t>(index);
  stageStartStep_ = world_.stepCount();
  const SceneDeposit& d = config_.deposits[index];
  RowFillSettings fill;
  fill.grains = d.grains;
  fill.shape = d.shape;
  fill.density = config_.materials[d.material].density;
  fill.seed = static_cast<std::uint64_t>(d.seed);
  fill.gap = kRowGap;
  fill.bottom = d.bottom;
  fill.left = d.left;
  depositFirstTags_.push_back(static_cast<std::uint32_t>(world_.bodyCount()));
  for (std::uint32_t tag : addGrainsInRows(world_, d.right - d.left, fill))
    world_.setMaterial(tag, d.material);
  log_.push_back(format("deposit %.0f: dropped %.0f grains in rows from %g m up", static_cast<double>(index),
                        static_cast<double>(d.grains), d.bottom));
}

void Scene::beginRun() {
  stage_ = SceneStage::Run;
  stageStartStep_ = world_.stepCount();
  // Velocities of the first step, then the ledger from this state on.
  for (std::size_t k = 0; k < drivenTags_.size(); ++k)
    world_.setDrivenVelocity(drivenTags_[k], drivenVelocityAt(k, 0.5 * config_.dt),
                             drivenAngularVelocityAt(k, 0.5 * config_.dt));
  world_.enableEnergyLedger();
  log_.push_back(format("run: %.0f grains, the scene's clock starts (%.6g s in %.0f steps)",
                        static_cast<double>(grainCount()), config_.duration,
                        static_cast<double>(config_.totalSteps())));
}

long Scene::sceneSteps() const {
  return stage_ == SceneStage::Deposit ? 0 : world_.stepCount() - stageStartStep_;
}

long Scene::depositLimitSteps() const {
  return stepsFor(config_.deposits[depositIndex_].maxSettleTime, config_.dt);
}

std::size_t Scene::grainCount() const {
  std::size_t count = 0;
  for (std::uint32_t tag : world_.tags()) count += world_.body(tag).motion == Motion::Dynamic ? 1 : 0;
  return count;
}

void Scene::stepRun() {
  // The velocity of a driven body over a step is its table's value at the middle of the
  // step: for a piecewise-linear table that is the exact mean, so the displacement is exact.
  const double middle = (static_cast<double>(sceneSteps()) + 0.5) * config_.dt;
  for (std::size_t k = 0; k < drivenTags_.size(); ++k)
    world_.setDrivenVelocity(drivenTags_[k], drivenVelocityAt(k, middle), drivenAngularVelocityAt(k, middle));
  world_.step();
}

void Scene::advance(long maxSteps) {
  const SceneStage startStage = stage_;
  const std::uint32_t startDeposit = depositIndex_;
  while (maxSteps > 0 && stage_ == startStage && depositIndex_ == startDeposit && !done()) {
    if (stage_ == SceneStage::Deposit) {
      const SceneDeposit& d = config_.deposits[depositIndex_];
      const SettleRule rule = depositSettleRule(d.settleEnergy, depositLimitSteps());
      maxSteps -= advanceSettling(world_, world_.stepCount() - stageStartStep_, maxSteps, rule);
      const long steps = world_.stepCount() - stageStartStep_;
      if (!atSettleCheck(steps, rule)) continue;
      const double energy = kineticEnergyPerGrain(world_);
      const SettleVerdict verdict = judgeSettling(steps, energy, rule);
      if (verdict == SettleVerdict::Settling) continue;
      const bool settled = verdict == SettleVerdict::Settled;
      log_.push_back(
          format(settled ? "deposit: settled after %.4g s: kinetic energy %.3g J per grain < %.3g J"
                         : "deposit: NOT settled after %.4g s (max_settle_time): kinetic energy %.3g J "
                           "per grain, criterion %.3g J",
                 static_cast<double>(steps) * config_.dt, energy, d.settleEnergy));
      if (depositIndex_ + 1 < config_.deposits.size()) {
        beginDeposit(depositIndex_ + 1);
      } else {
        beginRun();
      }
    } else {
      const long chunk = std::min(maxSteps, config_.totalSteps() - sceneSteps());
      for (long s = 0; s < chunk; ++s) stepRun();
      maxSteps -= chunk;
      if (sceneSteps() >= config_.totalSteps()) {
        stage_ = SceneStage::Done;
        log_.push_back(format("run: done at t = %.6g s", sceneTime()));
      }
    }
  }
}

double Scene::progress() const {
  double deposits = 0.0;
  for (const SceneDeposit& d : config_.deposits)
    deposits += 0.25 * static_cast<double>(stepsFor(d.maxSettleTime, config_.dt));
  const double total = deposits + static_cast<double>(config_.totalSteps());
  switch (stage_) {
    case SceneStage::Deposit: {
      double before = 0.0;
      for (std::uint32_t k = 0; k < depositIndex_; ++k)
        before += 0.25 * static_cast<double>(stepsFor(config_.deposits[k].maxSettleTime, config_.dt));
      const double inStage = static_cast<double>(world_.stepCount() - stageStartStep_);
      return std::min(before + inStage, deposits) / total;
    }
    case SceneStage::Run:
      return (deposits + static_cast<double>(sceneSteps())) / total;
    case SceneStage::Done:
      return 1.0;
  }
  return 0.0;
}

std::string Scene::sourceOf(std::uint32_t tag) const {
  std::size_t k = tag;
  if (k < config_.grains.size()) return config_.grains[k].source;
  k -= config_.grains.size();
  if (k < config_.walls.size()) return config_.walls[k].source;
  k -= config_.walls.size();
  if (k < config_.driven.size()) return config_.driven[k].source;
  for (std::size_t d = depositFirstTags_.size(); d-- > 0;)
    if (tag >= depositFirstTags_[d]) return "deposit[" + std::to_string(d) + "]";
  return "";
}

std::vector<std::string> Scene::takeLog() {
  std::vector<std::string> lines;
  lines.swap(log_);
  return lines;
}

BlowUp Scene::findBlowUp() const {
  BlowUp blowUp;
  const NumericalProblem problem = world_.findNumericalProblem(config_.maxOverlapFraction);
  if (!problem) return blowUp;
  double lightest = std::numeric_limits<double>::infinity();
  for (std::uint32_t tag : world_.tags())
    if (world_.body(tag).motion == Motion::Dynamic) lightest = std::min(lightest, world_.body(tag).mass);
  const double stiffest = config_.stiffestYoungModulus();
  blowUp.step = world_.stepCount();
  blowUp.time = world_.time();
  blowUp.what = problem.description;
  blowUp.setting = "scene.dt";
  blowUp.settingValue = format("%g", config_.dt);
  blowUp.reason = format(
      "the time step is too large for youngs_modulus = %g N/m (stable bound sqrt(m_min/Y) = %g s for the "
      "lightest grain), or bodies start deep in each other",
      stiffest, stableTimeStep(lightest, stiffest));
  blowUp.suggestedValue = format("%g", 0.5 * config_.dt);
  blowUp.changeableOnResume = true;
  return blowUp;
}

std::vector<char> Scene::serialize() const {
  ByteWriter w = beginSealedState(kSceneCheckpoint);
  w.put(StateHeader{static_cast<std::uint32_t>(stage_), depositIndex_, stageStartStep_, firstDepositTag_, 0,
                    wallSeconds_});
  w.putArray(drivenTags_);
  w.putArray(depositFirstTags_);
  w.putArray(outputMarks_);
  w.putArray(world_.serialize());
  return sealState(w);
}

World Scene::worldOfState(const char* data, std::size_t size, int threads) {
  SceneConfig any;
  any.driven.clear();
  return readState(any, data, size, threads, /*worldOnly=*/true).world_;
}

Scene Scene::deserialize(const SceneConfig& config, const char* data, std::size_t size, int threads) {
  return readState(config, data, size, threads, /*worldOnly=*/false);
}

Scene Scene::readState(const SceneConfig& config, const char* data, std::size_t size, int threads,
                       bool worldOnly) {
  struct Fields {
    StateHeader header;
    std::vector<std::uint32_t> drivenTags, depositFirstTags;
    std::vector<std::uint64_t> marks;
    std::vector<char> world;
  };
  Fields f = openSealedState(data, size, kSceneCheckpoint, [](ByteReader& r) {
    Fields fields;
    fields.header = r.get<StateHeader>("scene state");
    fields.drivenTags = r.getArray<std::uint32_t>("driven tags");
    fields.depositFirstTags = r.getArray<std::uint32_t>("deposit tags");
    fields.marks = r.getArray<std::uint64_t>("output marks");
    fields.world = r.getArray<char>("world");
    if (r.remaining() != 0) throw FormatError("trailing bytes in the scene state");
    if (fields.header.stage > static_cast<std::uint32_t>(SceneStage::Done))
      throw FormatError("unknown stage in the scene state");
    return fields;
  });
  const StateHeader& header = f.header;
  const auto stage = static_cast<SceneStage>(header.stage);
  std::vector<std::uint32_t>& drivenTags = f.drivenTags;
  std::vector<std::uint32_t>& depositFirstTags = f.depositFirstTags;
  std::vector<std::uint64_t>& marks = f.marks;
  const std::vector<char>& worldBytes = f.world;
  Scene scene(config, World::deserialize(worldBytes.data(), worldBytes.size(), threads));
  if (worldOnly) return scene;
  if (drivenTags.size() != config.driven.size())
    throw FormatError("the state has " + std::to_string(drivenTags.size()) + " driven bodies, the scene " +
                      std::to_string(config.driven.size()));
  if (stage == SceneStage::Deposit && header.depositIndex >= config.deposits.size())
    throw FormatError("the state is in a deposit the scene does not have");
  for (std::uint32_t tag : drivenTags) {
    try {
      if (scene.world_.body(tag).motion != Motion::Driven)
        throw FormatError("a driven body of the state is not driven");
    } catch (const std::out_of_range&) {
      throw FormatError("the state lacks a driven body of the scene");
    }
  }
  scene.stage_ = stage;
  scene.depositIndex_ = header.depositIndex;
  scene.stageStartStep_ = static_cast<long>(header.stageStartStep);
  scene.firstDepositTag_ = header.firstDepositTag;
  scene.wallSeconds_ = header.wallSeconds;
  scene.drivenTags_ = std::move(drivenTags);
  scene.depositFirstTags_ = std::move(depositFirstTags);
  scene.outputMarks_ = std::move(marks);
  scene.followConfig(config);
  return scene;
}

void Scene::followConfig(const SceneConfig& config) {
  // A resumed scene follows its run.toml: a user who changed the time step or a contact
  // law after a blow-up (resume --set) continues with the new values (logged).
  const double oldDt = world_.settings().timeStep;
  if (oldDt != config.dt) {
    // The stage clock counts steps: keep the simulated time spent in the stage, so that
    // the scene's clock (and its driven bodies' tables) go on from the same time.
    const double spent = static_cast<double>(world_.stepCount() - stageStartStep_) * oldDt;
    stageStartStep_ = world_.stepCount() - static_cast<long>(std::llround(spent / config.dt));
    log_.push_back(format("resume: time step changed from %g s to %g s (run.toml)", oldDt, config.dt));
    world_.setTimeStep(config.dt);
  }
  const std::vector<ContactParams> table = config.contactTable();
  const std::uint32_t n = world_.materialCount();
  bool same = table.size() == static_cast<std::size_t>(n) * n;
  for (std::uint32_t a = 0; same && a < n; ++a)
    for (std::uint32_t b = 0; same && b < n; ++b)
      same = std::memcmp(&table[a * n + b], &world_.contactParams(a, b), sizeof(ContactParams)) == 0;
  if (!same) {
    log_.push_back("resume: contact parameters changed to those of run.toml");
    world_.setContactTable(static_cast<std::uint32_t>(config.materials.size()), table);
  }
}

}  // namespace polydem
