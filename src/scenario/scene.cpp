#include "scenario/scene.hpp"

#include "scenario/packing.hpp"
#include "scenario/pullout_config.hpp"
#include "scenario/time_step.hpp"
#include "world/byte_stream.hpp"
#include "world/fnv_hash.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace polydem {
namespace {

constexpr long kSettleCheckInterval = 1000;  // steps between kinetic-energy checks of a deposit
constexpr double kRowGap = 1e-4;             // clearance between the loose grains of a deposit (m)
constexpr char kMagic[8] = {'P', 'O', 'L', 'Y', 'S', 'C', 'E', 'N'};
constexpr std::uint32_t kFormatVersion = 1;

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
      const long inStage = world_.stepCount() - stageStartStep_;
      const long chunk = std::min(maxSteps, kSettleCheckInterval - inStage % kSettleCheckInterval);
      world_.advance(chunk);
      maxSteps -= chunk;
      const long steps = world_.stepCount() - stageStartStep_;
      if (steps % kSettleCheckInterval != 0) continue;
      const double energy =
          world_.kineticEnergy() / static_cast<double>(std::max<std::size_t>(grainCount(), 1));
      const SceneDeposit& d = config_.deposits[depositIndex_];
      // Grains that have barely started to fall have little kinetic energy too: the
      // criterion counts from the second check on.
      const bool settled = energy < d.settleEnergy && steps >= 2 * kSettleCheckInterval;
      if (!settled && steps < depositLimitSteps()) continue;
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

std::string Scene::findBlowUp() const {
  const NumericalProblem problem = world_.findNumericalProblem(config_.maxOverlapFraction);
  if (!problem) return "";
  double lightest = std::numeric_limits<double>::infinity();
  for (std::uint32_t tag : world_.tags()) lightest = std::min(lightest, world_.body(tag).mass);
  const double stiffest = config_.stiffestYoungModulus();
  return problem.description +
         format(
             ". Most likely cause: scene.dt = %g s is too large for youngs_modulus = %g N/m "
             "(stable bound sqrt(m_min/Y) = %g s for the lightest grain), or bodies start deep in "
             "each other; reduce scene.dt (in the scene file, or with --set scene.dt=...) and run it again",
             config_.dt, stiffest, stableTimeStep(lightest, stiffest));
}

std::vector<char> Scene::serialize() const {
  ByteWriter w;
  w.put(kMagic);
  w.put(kFormatVersion);
  w.put(StateHeader{static_cast<std::uint32_t>(stage_), depositIndex_, stageStartStep_, firstDepositTag_, 0,
                    wallSeconds_});
  w.putArray(drivenTags_);
  w.putArray(depositFirstTags_);
  w.putArray(outputMarks_);
  w.putArray(world_.serialize());
  Fnv1a checksum;
  checksum.add(w.bytes().data(), w.bytes().size());
  w.put(checksum.value());
  return w.bytes();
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
  if (size < sizeof(kMagic) + sizeof(std::uint64_t))
    throw FormatError("too short to be a polydem scene state");
  ByteReader r(data, size - sizeof(std::uint64_t));
  char magic[8];
  for (char& c : magic) c = r.get<char>("magic");
  if (std::memcmp(magic, kMagic, sizeof(kMagic)) != 0)
    throw FormatError("not a polydem scene state (bad magic)");
  const auto version = r.get<std::uint32_t>("format version");
  if (version != kFormatVersion)
    throw FormatError("scene state format version " + std::to_string(version) +
                      ", this polydem reads version " + std::to_string(kFormatVersion));
  Fnv1a checksum;
  checksum.add(data, size - sizeof(std::uint64_t));
  std::uint64_t stored = 0;
  std::memcpy(&stored, data + size - sizeof(stored), sizeof(stored));
  if (stored != checksum.value()) throw FormatError("checksum mismatch: the scene state is corrupted");
  const auto header = r.get<StateHeader>("scene state");
  if (header.stage > static_cast<std::uint32_t>(SceneStage::Done))
    throw FormatError("unknown stage in the scene state");
  const auto stage = static_cast<SceneStage>(header.stage);
  auto drivenTags = r.getArray<std::uint32_t>("driven tags");
  auto depositFirstTags = r.getArray<std::uint32_t>("deposit tags");
  auto marks = r.getArray<std::uint64_t>("output marks");
  const std::vector<char> worldBytes = r.getArray<char>("world");
  if (r.remaining() != 0) throw FormatError("trailing bytes in the scene state");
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
  if (scene.world_.settings().timeStep != config.dt)
    throw FormatError(
        "the state's time step differs from scene.dt of the scene file; a scene continues with the "
        "time step it started with");
  scene.stage_ = stage;
  scene.depositIndex_ = header.depositIndex;
  scene.stageStartStep_ = static_cast<long>(header.stageStartStep);
  scene.firstDepositTag_ = header.firstDepositTag;
  scene.wallSeconds_ = header.wallSeconds;
  scene.drivenTags_ = std::move(drivenTags);
  scene.depositFirstTags_ = std::move(depositFirstTags);
  scene.outputMarks_ = std::move(marks);
  return scene;
}

}  // namespace polydem
