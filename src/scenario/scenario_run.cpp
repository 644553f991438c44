// ScenarioRun: the stage machine, the bed's measurement when the deposits end, and the
// saved state with its validation. One file over 600 lines on purpose: the reading of a
// state (deserialize, followSettings) checks exactly the invariants the stage machine keeps
// (which stage may hold a free placed body, which clocks run, what each stage's records
// hold), with the same private helpers; split, each half would have to restate them.
#include "scenario/scenario_run.hpp"

#include "scenario/packing.hpp"
#include "scenario/settling.hpp"
#include "scenario/time_step.hpp"
#include "world/byte_stream.hpp"
#include "world/sealed_state.hpp"
#include "world/surface_profile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace polydem {
namespace {

// Format versions: 1: the first (the pullout's and the scenes' states were two kinds before).
// Version 2: records carry the plate-corner and per-side cone angles and the side walls'
// horizontal forces. Version 3: records carry the backfill slopes, the mean surface and
// the heap.
constexpr StateKind kRunCheckpoint{{'P', 'O', 'L', 'Y', 'R', 'U', 'N', 'S'}, 3, "checkpoint"};
constexpr long kMaxStageSteps = 1L << 53;  // exact in a double, no overflow in stage arithmetic

/// The scalar state, written as one block (no padding: it goes to disk as bytes).
struct StateHeader {
  std::uint64_t stage;
  std::int64_t stageStartStep;
  std::int64_t clockStartStep;
  double wallSeconds;
  double recordStartY;
  double recordStartTime;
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

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buffer[640];
  std::snprintf(buffer, sizeof(buffer), fmt, a, b, c, d);
  return buffer;
}

/// Whether a drive stage up to `stage` (included: entering it drives its bodies) moves
/// the driven body `driven`.
bool drivenBefore(const Protocol& protocol, std::size_t driven, std::size_t stage) {
  for (std::size_t k = 0; k <= stage && k < protocol.stages.size(); ++k)
    if (const auto* drive = std::get_if<DriveStage>(&protocol.stages[k]))
      for (const DrivenMotion& m : drive->motions)
        if (m.driven == driven) return true;
  return false;
}

const char* measureUnit(SettleMeasure measure) {
  return measure == SettleMeasure::EnergyRatio ? " m g r_mean per grain" : " J per grain";
}

}  // namespace

ScenarioRun::ScenarioRun(const SceneConfig& scene, const Protocol& protocol, World world)
    : scene_(scene), protocol_(protocol), world_(std::move(world)) {}

ScenarioRun::ScenarioRun(const SceneConfig& scene, const Protocol& protocol, int threads)
    : scene_(scene), protocol_(protocol), world_(worldSettingsOf(scene, threads)) {
  world_.setContactTable(static_cast<std::uint32_t>(scene.materials.size()), scene.contactTable());
  for (const SceneGrain& g : scene.grains) {
    const double density = scene.materials[g.material].density;
    const std::uint32_t tag =
        world_.addGrain(g.shape, g.position, g.angle, density, g.velocity, g.angularVelocity);
    world_.setMaterial(tag, g.material);
  }
  for (const SceneWall& w : scene.walls) world_.setMaterial(world_.addWall(w.shape), w.material);
  for (const SceneDriven& d : scene.driven) {
    drivenTags_.push_back(world_.addDrivenBody(d.shape, {0.0, 0.0}, 0.0));
    world_.setMaterial(drivenTags_.back(), d.material);
  }
  enterStage(0);
}

// ---- stages -------------------------------------------------------------------------

void ScenarioRun::enterStage(std::size_t index) {
  stage_ = index;
  if (done()) return;  // stageStepsDone() goes on counting the last stage's steps
  stageStartStep_ = world_.stepCount();
  const ProtocolStage& stage = protocol_.stages[index];
  // What entering each kind does; a clocked kind then steps in advance().
  std::visit(Overloaded{
                 [&](const DepositStage& deposit) { beginDeposit(deposit); },
                 [&](const LevelAndPlaceStage& level) { levelAndPlace(level); },
                 [&](const SetFrictionStage& friction) {
                   world_.setFriction(friction.friction);
                   log_.push_back(format("set_friction: mu = %g", friction.friction));
                 },
                 [&](const RelaxStage&) {
                   for (std::uint32_t tag : drivenTags_)
                     if (world_.body(tag).motion == Motion::Driven) world_.setDrivenVelocity(tag, {0.0, 0.0});
                 },
                 [&](const DriveStage& drive) { beginDrive(drive); },
             },
             stage);
  if (isInstant(stage)) {
    enterStage(index + 1);
    return;
  }
  if (isClocked(stage) && !clockStarted()) {
    // The ledger from this state on, the driven bodies' first velocities included.
    clockStartStep_ = world_.stepCount();
    if (protocol_.energyLedger) world_.enableEnergyLedger();
    log_.push_back(format("clock: %.0f grains, the scene's clock starts (%.6g s in %.0f steps)",
                          static_cast<double>(grainCount()),
                          static_cast<double>(clockStepsTotal()) * scene_.dt,
                          static_cast<double>(clockStepsTotal())));
  }
  if (isClocked(stage) && isRecordedStage()) {
    const std::uint32_t tag = drivenTags_[protocol_.bodyRecords->driven];
    recordStartY_ = world_.body(tag).position.y;
    recordStartTime_ = world_.time();
    rotationReference_ = RotationReference::of(world_);
    record();
  }
}

void ScenarioRun::beginDeposit(const DepositStage& stage) {
  DepositSettings rows = stage.settings;
  if (stage.onTopOfDriven >= 0) {
    const auto k = static_cast<std::size_t>(stage.onTopOfDriven);
    const BodyState body = world_.body(drivenTags_[k]);
    double top = -std::numeric_limits<double>::infinity();
    if (k >= scene_.driven.size()) {
      top = body.position.y + 0.5 * placedSizes_[k - scene_.driven.size()].y;
    } else {
      for (const Vec2& v : world_.worldShape(drivenTags_[k]).vertices) top = std::max(top, v.y);
    }
    rows.bottom = top + rows.gap;
  }
  const std::vector<std::uint32_t> tags =
      addGrainsInRows(world_, rows, scene_.materials[rows.material].density);
  for (std::uint32_t tag : tags) world_.setMaterial(tag, rows.material);
  // Tags are never reused, so a deposit's grains are the tags from its first on, up to the next's.
  depositFirstTags_.push_back(tags.empty() ? std::numeric_limits<std::uint32_t>::max() : tags.front());
  log_.push_back(format("deposit %.0f: dropped %.0f grains in rows from %g m up (friction %g)",
                        static_cast<double>(depositOrdinal()), static_cast<double>(rows.grains), rows.bottom,
                        world_.contactParams(rows.material, rows.material).tangential.friction));
}

void ScenarioRun::levelAndPlace(const LevelAndPlaceStage& stage) {
  const SurfaceProfile profile =
      surfaceProfile(world_, stage.left, stage.right, stage.columnWidth, drivenTags_);
  const double level = *std::min_element(profile.columnTop.begin(), profile.columnTop.end());
  std::size_t removed = 0;
  world_.removeBodiesIf([&](std::uint32_t tag) {
    const bool remove = tag < profile.topOfTag.size() && profile.topOfTag[tag] > level;
    removed += remove ? 1 : 0;
    return remove;
  });
  const double halfWidth = 0.5 * stage.width;
  const double centre = 0.5 * (stage.left + stage.right);
  drivenTags_.push_back(world_.addDrivenBody(
      rectangle({centre - halfWidth, level}, {centre + halfWidth, level + stage.thickness}), {0.0, 0.0}));
  world_.setMaterial(drivenTags_.back(), stage.material);
  if (stage.free) world_.releaseDrivenBody(drivenTags_.back(), scene_.materials[stage.material].density);
  placedSizes_.push_back({stage.width, stage.thickness});
  log_.push_back(
      format("level_and_place: levelled the surface at %.4g m (removed %.0f grains), a %g m wide "
             "body laid on it",
             level, static_cast<double>(removed), stage.width));
}

void ScenarioRun::beginDrive(const DriveStage& drive) {
  // A free body is driven from here on; velocities of the first step (see setDriveVelocities).
  for (const DrivenMotion& m : drive.motions)
    if (world_.body(drivenTags_[m.driven]).motion == Motion::Dynamic) world_.driveBody(drivenTags_[m.driven]);
  for (const DrivenMotion& m : drive.motions)
    world_.setDrivenVelocity(drivenTags_[m.driven], m.velocity.at(0.5 * scene_.dt),
                             m.angularVelocity.at(0.5 * scene_.dt));
}

void ScenarioRun::setDriveVelocities(const DriveStage& drive, World& world) const {
  // The velocity of a driven body over a step is its table's value at the middle of the
  // step: for a piecewise-linear table that is the exact mean, so the displacement is exact.
  // `world` is the one taking the step (under mpirun a rank's domain, World::advance).
  const double middle = (static_cast<double>(world.stepCount() - stageStartStep_) + 0.5) * scene_.dt;
  for (const DrivenMotion& m : drive.motions)
    world.setDrivenVelocity(drivenTags_[m.driven], m.velocity.at(middle), m.angularVelocity.at(middle));
  for (std::size_t i = 0; i < steered_.size(); ++i)
    if (steered_[i]) world.setDrivenVelocity(drivenTags_[i], steered_[i]->velocity, steered_[i]->angular);
}

void ScenarioRun::steerDriven(std::size_t driven, std::optional<DrivenVelocity> velocity) {
  if (steered_.size() < drivenTags_.size()) steered_.resize(drivenTags_.size());
  steered_.at(driven) = velocity;
}

double ScenarioRun::recordedBodyVelocity(double stageTime) const {
  if (!protocol_.bodyRecords || protocol_.bodyRecords->stage >= protocol_.stages.size()) return 0.0;
  const auto* drive = std::get_if<DriveStage>(&protocol_.stages[protocol_.bodyRecords->stage]);
  if (drive == nullptr) return 0.0;
  for (const DrivenMotion& m : drive->motions)
    if (m.driven == protocol_.bodyRecords->driven) return m.velocity.at(stageTime).y;
  return 0.0;
}

std::uint32_t ScenarioRun::addGrain(const ConvexPolygon& shape, Vec2 position, double angle,
                                    std::uint32_t material, double density, Vec2 velocity,
                                    double angularVelocity) {
  if (material >= world_.materialCount()) throw std::out_of_range("no material " + std::to_string(material));
  const std::uint32_t tag = world_.addGrain(shape, position, angle, density, velocity, angularVelocity);
  world_.setMaterial(tag, material);
  return tag;
}

DrivenVelocity ScenarioRun::prescribedVelocity(std::size_t driven) const {
  // The present drive stage's, or the last one's when the run ended in it and its bodies
  // were not stopped; at rest otherwise.
  const std::size_t k = done() ? protocol_.stages.size() - 1 : stage_;
  if (protocol_.stages.empty()) return {};
  const auto* drive = std::get_if<DriveStage>(&protocol_.stages[k]);
  if (drive == nullptr || (done() && drive->restAtEnd)) return {};
  const double t = static_cast<double>(stageStepsDone()) * scene_.dt;
  for (const DrivenMotion& m : drive->motions)
    if (m.driven == driven) return {m.velocity.at(t), m.angularVelocity.at(t)};
  return {};
}

long ScenarioRun::stepsOfClockedStage(const ProtocolStage& stage, double dt) {
  return isClocked(stage) ? stepsFor(clockedDuration(stage), dt) : 0;
}

long ScenarioRun::clockStepsTotal() const {
  long steps = 0;
  for (const ProtocolStage& stage : protocol_.stages) steps += stepsOfClockedStage(stage, scene_.dt);
  return steps;
}

long ScenarioRun::stageStepsTotal() const {
  return done() ? 0 : stepsOfClockedStage(protocol_.stages[stage_], scene_.dt);
}

double ScenarioRun::progress() const {
  // Expected steps: each deposit a quarter of its limit, the clocked stages in full.
  std::vector<double> expected;
  double total = 0.0;
  for (const ProtocolStage& stage : protocol_.stages) {
    const auto* deposit = std::get_if<DepositStage>(&stage);
    expected.push_back(deposit != nullptr
                           ? 0.25 * static_cast<double>(stepsFor(deposit->settings.maxSettleTime, scene_.dt))
                           : static_cast<double>(stepsOfClockedStage(stage, scene_.dt)));
    total += expected.back();
  }
  if (done() || total <= 0.0) return 1.0;
  double doneSteps = 0.0;
  for (std::size_t k = 0; k < stage_; ++k) doneSteps += expected[k];
  doneSteps += std::min(static_cast<double>(stageStepsDone()), expected[stage_]);
  return doneSteps / total;
}

long ScenarioRun::settleLimitSteps() const {
  if (done()) return 0;
  const auto* deposit = std::get_if<DepositStage>(&protocol_.stages[stage_]);
  return deposit != nullptr ? stepsFor(deposit->settings.maxSettleTime, scene_.dt) : 0;
}

int ScenarioRun::depositOrdinal() const {
  if (done() || !std::holds_alternative<DepositStage>(protocol_.stages[stage_])) return -1;
  int ordinal = 0;
  for (std::size_t k = 0; k < stage_; ++k)
    ordinal += std::holds_alternative<DepositStage>(protocol_.stages[k]);
  return ordinal;
}

double ScenarioRun::settleMeasure(const DepositSettings& deposit) const {
  if (deposit.measure == SettleMeasure::EnergyPerGrain) return kineticEnergyPerGrain(world_);
  const double mass = world_.grainMass();
  const double gravity = std::hypot(scene_.gravity.x, scene_.gravity.y);
  const double scale = mass * gravity * deposit.shape.meanRadius;  // N * (m_mean g r_mean)
  return scale > 0.0 ? world_.kineticEnergy() / scale : 0.0;
}

void ScenarioRun::advance(long maxSteps) {
  held_ = {};
  if (const auto* deposit = done() ? nullptr : std::get_if<DepositStage>(&protocol_.stages[stage_])) {
    // Held at an unsettled deposit's limit by an earlier session: it goes on when the
    // limit was raised (settling continues) or unsettled deposits are allowed.
    const SettleRule rule = depositSettleRule(deposit->settings.settleThreshold, settleLimitSteps());
    if (stageStepsDone() >= rule.limitSteps && atSettleCheck(stageStepsDone(), rule)) {
      finishDeposit(false, settleMeasure(deposit->settings));
      if (held_) return;
    }
  }
  const std::size_t startStage = stage_;
  while (maxSteps > 0 && stage_ == startStage && !done() && !held_) {
    const ProtocolStage& stage = protocol_.stages[stage_];
    if (const auto* deposit = std::get_if<DepositStage>(&stage)) {
      const SettleRule rule = depositSettleRule(deposit->settings.settleThreshold, settleLimitSteps());
      maxSteps -= advanceSettling(world_, stageStepsDone(), maxSteps, rule);
      if (!atSettleCheck(stageStepsDone(), rule)) continue;
      const double measure = settleMeasure(deposit->settings);
      const SettleVerdict verdict = judgeSettling(stageStepsDone(), measure, rule);
      if (verdict != SettleVerdict::Settling) finishDeposit(verdict == SettleVerdict::Settled, measure);
      continue;
    }
    if (stageStepsDone() == 0 && bed_.measured()) {
      // A bed from the cache carries its settling: an unsettled one goes on only when allowed.
      bool allowed = true;
      int ordinal = 0;
      for (const ProtocolStage& s : protocol_.stages) {
        const auto* deposit = std::get_if<DepositStage>(&s);
        if (deposit == nullptr) continue;
        const std::uint32_t settled = ordinal == 0 ? bed_.settledBelow : ordinal == 1 ? bed_.settledAbove : 1;
        allowed = allowed && (settled != 0 || deposit->settings.allowUnsettled);
        ++ordinal;
      }
      if (!allowed) {
        held_.cachedBed = true;
        return;
      }
    }
    // remaining <= 0 only after a resume with a larger time step: the stage is over.
    const long total = stageStepsTotal();
    long next = total;
    if (isRecordedStage()) {
      const long every = stepsFor(protocol_.bodyRecords->interval, scene_.dt);
      next = std::min(total, (stageStepsDone() / every + 1) * every);
    }
    const long chunk = std::min(maxSteps, std::max(0L, next - stageStepsDone()));
    const auto* drive = std::get_if<DriveStage>(&stage);
    if (drive != nullptr) {
      world_.advance(chunk, [this, drive](World& world) { setDriveVelocities(*drive, world); });
    } else {
      world_.advance(chunk);
    }
    maxSteps -= chunk;
    if (isRecordedStage() && stageStepsDone() == next) record();
    if (stageStepsDone() >= total) {
      if (drive != nullptr && drive->restAtEnd)
        for (const DrivenMotion& m : drive->motions)
          world_.setDrivenVelocity(drivenTags_[m.driven], {0.0, 0.0});
      std::string line = stageKindName(stage);
      line.append(format(": done after %.6g s; kinetic energy %.3g J per grain",
                         static_cast<double>(total) * scene_.dt, kineticEnergyPerGrain(world_)));
      log_.push_back(std::move(line));
      enterStage(stage_ + 1);
    }
  }
}

void ScenarioRun::finishDeposit(bool settled, double measure) {
  const DepositSettings& deposit = std::get<DepositStage>(protocol_.stages[stage_]).settings;
  const double seconds = static_cast<double>(stageStepsDone()) * scene_.dt;
  const int ordinal = depositOrdinal();
  if (!settled && !deposit.allowUnsettled) {
    held_ = {ordinal, seconds, measure, deposit.settleThreshold, false};
    return;
  }
  const char* unit = measureUnit(deposit.measure);
  std::string line = settled
                         ? format("deposit: settled after %.4g s: kinetic energy %.3g", seconds, measure)
                         : format("deposit: NOT settled after %.4g s (max_settle_time): kinetic energy %.3g",
                                  seconds, measure);
  line.append(unit);
  line.append(settled ? format(" < %.3g", deposit.settleThreshold)
                      : format(", criterion %.3g; going on (allow_unsettled)", deposit.settleThreshold));
  log_.push_back(std::move(line));
  if (ordinal == 0) {
    bed_.settleSecondsBelow = seconds;
    bed_.energyRatioBelow = measure;
    bed_.settledBelow = settled ? 1 : 0;
  } else if (ordinal == 1) {
    bed_.settleSecondsAbove = seconds;
    bed_.energyRatioAbove = measure;
    bed_.settledAbove = settled ? 1 : 0;
  }
  bool lastDeposit = true;
  for (std::size_t k = stage_ + 1; k < protocol_.stages.size(); ++k)
    lastDeposit = lastDeposit && !std::holds_alternative<DepositStage>(protocol_.stages[k]);
  if (lastDeposit && protocol_.bedReport) measureBed();
  enterStage(stage_ + 1);
}

void ScenarioRun::measureBed() {
  const BedReportSchedule& where = *protocol_.bedReport;
  // The mean over the surface profile's columns is the surface height.
  const std::vector<double> columnTop =
      surfaceProfile(world_, where.left, where.right, where.columnWidth, drivenTags_).columnTop;
  double area = 0.0;
  double highest = 0.0;
  std::int64_t grains = 0;
  for (std::uint32_t tag : world_.tags()) {
    const BodyState b = world_.body(tag);
    if (!isGrain(tag)) continue;
    ++grains;
    area += b.area;
    highest = std::max(highest, b.position.y);
  }
  double surface = 0.0;
  for (double top : columnTop) surface += top;
  surface /= static_cast<double>(columnTop.size());
  const double width = where.right - where.left;
  const std::uint32_t buried = drivenTags_[where.driven];
  const double buriedY = world_.body(buried).position.y;
  const std::size_t placed = where.driven - scene_.driven.size();
  const double buriedArea = where.driven >= scene_.driven.size()
                                ? placedSizes_[placed].x * placedSizes_[placed].y
                                : world_.body(buried).area;
  bed_.grains = grains;
  bed_.bedHeight = surface;
  bed_.plateDepth = surface - buriedY;
  bed_.plateHeightFraction = surface > 0.0 ? buriedY / surface : 0.0;
  const double space = width * surface - buriedArea;
  bed_.packingFraction = space > 0.0 ? area / space : 0.0;
  bed_.highestGrainCentre = highest;
  log_.push_back(format("deposit: bed of %.0f grains, %.4g m high (mean surface), packing fraction %.4g",
                        static_cast<double>(bed_.grains), bed_.bedHeight, bed_.packingFraction));
  log_.push_back(
      format("deposit: buried body's centre at %.4g m: %.4g m below the mean surface, at %.4g %% "
             "of the bed height (highest grain centre at %.4g m)",
             buriedY, bed_.plateDepth, 100.0 * bed_.plateHeightFraction, bed_.highestGrainCentre));
}

void ScenarioRun::record() {
  const PhaseTimer timer(recordTime_);
  const std::uint32_t tag = drivenTags_[protocol_.bodyRecords->driven];
  const BodyState body = world_.body(tag);
  const std::size_t k = protocol_.bodyRecords->driven;
  double halfWidth = 0.0;
  if (k >= scene_.driven.size()) {
    halfWidth = 0.5 * placedSizes_[k - scene_.driven.size()].x;
  } else {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec2& v : world_.worldShape(tag).vertices) lo = std::min(lo, v.x), hi = std::max(hi, v.x);
    halfWidth = 0.5 * (hi - lo);
  }
  DrivenBodyRecord r;
  r.time = static_cast<double>(stageStepsDone()) * scene_.dt;
  r.dh = body.position.y - recordStartY_;
  r.forceY = -body.force.y;
  r.forceX = -body.force.x;
  double weighted = 0.0;
  double total = 0.0;
  for (const ContactRecord& c : world_.contacts()) {
    if (c.tagA != tag && c.tagB != tag) continue;
    ++r.contacts;
    weighted += c.normalForce * std::abs(c.point.x - body.position.x);
    total += c.normalForce;
  }
  r.dForce = total > 0.0 ? weighted / total / halfWidth : 0.0;
  if (observer_) observer_(world_, tag, r);
  // The walls' change is against the pull's start, the first record (kept in the state,
  // so a resumed run measures from the same one).
  const DrivenBodyRecord& first = records_.empty() ? r : records_.front();
  r.wallLeftDfx = r.wallLeftFx - first.wallLeftFx;
  r.wallRightDfx = r.wallRightFx - first.wallRightFx;
  records_.push_back(r);
}

// ---- bookkeeping --------------------------------------------------------------------

std::size_t ScenarioRun::grainCount() const {
  std::size_t count = 0;
  for (std::uint32_t tag : world_.tags()) count += isGrain(tag) ? 1 : 0;
  return count;
}

bool ScenarioRun::isGrain(std::uint32_t tag) const {
  return world_.body(tag).motion == Motion::Dynamic &&
         std::find(drivenTags_.begin(), drivenTags_.end(), tag) == drivenTags_.end();
}

std::string ScenarioRun::sourceOf(std::uint32_t tag) const {
  std::size_t k = tag;
  if (k < scene_.grains.size()) return scene_.grains[k].source;
  k -= scene_.grains.size();
  if (k < scene_.walls.size()) return scene_.walls[k].source;
  k -= scene_.walls.size();
  if (k < scene_.driven.size()) return scene_.driven[k].source;
  for (std::size_t p = scene_.driven.size(); p < drivenTags_.size(); ++p)
    if (drivenTags_[p] == tag) return "level_and_place[" + std::to_string(p - scene_.driven.size()) + "]";
  for (std::size_t d = depositFirstTags_.size(); d-- > 0;)
    if (tag >= depositFirstTags_[d]) return "deposit[" + std::to_string(d) + "]";
  return "";
}

std::vector<std::string> ScenarioRun::takeLog() {
  std::vector<std::string> lines;
  lines.swap(log_);
  return lines;
}

void ScenarioRun::restartBookkeeping() {
  log_.clear();
  records_.clear();
  wallSeconds_ = 0.0;
  outputMarks_.clear();
  settingsChanged_ = false;
}

// ---- state --------------------------------------------------------------------------

std::vector<char> ScenarioRun::serialize() const {
  ByteWriter w = beginSealedState(kRunCheckpoint);
  w.put(StateHeader{static_cast<std::uint64_t>(stage_), stageStartStep_, clockStartStep_, wallSeconds_,
                    recordStartY_, recordStartTime_});
  w.putArray(drivenTags_);
  w.putArray(placedSizes_);
  w.putArray(depositFirstTags_);
  w.putArray(records_);
  w.put(bed_);
  w.putArray(rotationReference_.tags);
  w.putArray(rotationReference_.angles);
  w.putArray(outputMarks_);
  w.putArray(world_.serialize());
  return sealState(w);
}

namespace {

struct StateFields {
  StateHeader header{};
  std::vector<std::uint32_t> drivenTags, depositFirstTags;
  std::vector<Vec2> placedSizes;
  std::vector<DrivenBodyRecord> records;
  BedReport bed;
  RotationReference reference;
  std::vector<std::uint64_t> marks;
  std::vector<char> world;
};

StateFields readStateFields(ByteReader& r) {
  StateFields f;
  f.header = r.get<StateHeader>("run state");
  f.drivenTags = r.getArray<std::uint32_t>("driven tags");
  f.placedSizes = r.getArray<Vec2>("placed bodies");
  f.depositFirstTags = r.getArray<std::uint32_t>("deposit tags");
  f.records = r.getArray<DrivenBodyRecord>("records");
  f.bed = r.get<BedReport>("bed report");
  f.reference.tags = r.getArray<std::uint32_t>("rotation reference tags");
  f.reference.angles = r.getArray<double>("rotation reference angles");
  f.marks = r.getArray<std::uint64_t>("output marks");
  f.world = r.getArray<char>("world");
  if (r.remaining() != 0) throw FormatError("trailing bytes in the checkpoint");
  return f;
}

void checkFields(const StateFields& f) {
  const StateHeader& h = f.header;
  if (!std::isfinite(h.wallSeconds) || h.wallSeconds < 0.0 || !std::isfinite(h.recordStartY))
    throw FormatError("invalid run clock or record start in the checkpoint");
  if (f.bed.settledBelow > 1 || f.bed.settledAbove > 1)
    throw FormatError("invalid settle flag in the checkpoint");
  for (double v : {f.bed.bedHeight, f.bed.plateDepth, f.bed.plateHeightFraction, f.bed.packingFraction,
                   f.bed.highestGrainCentre, f.bed.settleSecondsBelow, f.bed.settleSecondsAbove,
                   f.bed.energyRatioBelow, f.bed.energyRatioAbove})
    if (!std::isfinite(v))
      throw FormatError("the bed report of the checkpoint holds a value that is not finite");
  for (const DrivenBodyRecord& record : f.records)  // the cone angle is NaN where it was not measurable
    if (!std::isfinite(record.time) || !std::isfinite(record.dh) || !std::isfinite(record.forceY) ||
        !std::isfinite(record.forceX) || !std::isfinite(record.dForce) || std::isinf(record.alphaDeg) ||
        std::isinf(record.alphaEdgeDeg) || std::isinf(record.alphaPlateDeg) ||
        std::isinf(record.alphaLeftDeg) || std::isinf(record.alphaRightDeg) ||
        std::isinf(record.backfillLeftDeg) || std::isinf(record.backfillRightDeg) ||
        std::isinf(record.surfaceMean) || std::isinf(record.heapHeight) || std::isinf(record.heapSlopeDeg))
      throw FormatError("a record of the checkpoint holds a value that is not finite");
  for (const Vec2& size : f.placedSizes)
    if (!(size.x > 0.0) || !(size.y > 0.0) || !std::isfinite(size.x) || !std::isfinite(size.y))
      throw FormatError("a placed body of the checkpoint has no size");
  if (!f.reference.wellFormed())
    throw FormatError("the rotation reference of the checkpoint is inconsistent");
  // Records, their start time and the rotation reference begin together.
  const bool started = !f.records.empty();
  if (started ? !std::isfinite(h.recordStartTime) : !std::isnan(h.recordStartTime) || !f.reference.empty())
    throw FormatError("invalid start time of the records");
}

}  // namespace

World ScenarioRun::worldOfState(const char* data, std::size_t size, int threads) {
  const StateFields f = openSealedState(data, size, kRunCheckpoint, readStateFields);
  return World::deserialize(f.world.data(), f.world.size(), threads);
}

ScenarioRun ScenarioRun::deserialize(const SceneConfig& scene, const Protocol& protocol, const char* data,
                                     std::size_t size, int threads) {
  StateFields f = openSealedState(data, size, kRunCheckpoint, readStateFields);
  checkFields(f);
  const StateHeader& h = f.header;
  if (h.stage > protocol.stages.size())
    throw FormatError("the checkpoint is in stage " + std::to_string(h.stage) + " of a protocol of " +
                      std::to_string(protocol.stages.size()));
  ScenarioRun run(scene, protocol, World::deserialize(f.world.data(), f.world.size(), threads));
  const long now = run.world_.stepCount();
  // A stage may have begun "before step 0" in steps of a smaller time step set on a
  // resume; never after the clock, never absurdly long ago.
  for (std::int64_t start : {h.stageStartStep, h.clockStartStep})
    if (start != kNoClock && (start < -kMaxStageSteps || start > now))
      throw FormatError("stage clock out of range in the checkpoint");
  if (h.stageStartStep == kNoClock) throw FormatError("stage clock out of range in the checkpoint");
  // The driven bodies present at this stage: the scene's and one per level_and_place before it.
  std::size_t placedBefore = 0;
  for (std::size_t k = 0; k < h.stage; ++k)
    placedBefore += std::holds_alternative<LevelAndPlaceStage>(protocol.stages[k]) ? 1 : 0;
  if (f.drivenTags.size() != scene.driven.size() + placedBefore || f.placedSizes.size() != placedBefore)
    throw FormatError("the checkpoint has " + std::to_string(f.drivenTags.size()) +
                      " driven bodies, its protocol at this stage " +
                      std::to_string(scene.driven.size() + placedBefore));
  // A body placed free is dynamic until the drive stage that moves it.
  std::vector<bool> mayBeFree(scene.driven.size(), false);
  for (std::size_t k = 0; k < protocol.stages.size(); ++k)
    if (const auto* level = std::get_if<LevelAndPlaceStage>(&protocol.stages[k]))
      mayBeFree.push_back(level->free && !drivenBefore(protocol, mayBeFree.size(), h.stage));
  for (std::size_t k = 0; k < f.drivenTags.size(); ++k) {
    const std::uint32_t tag = f.drivenTags[k];
    try {
      const Motion motion = run.world_.body(tag).motion;
      if (motion != Motion::Driven && !(motion == Motion::Dynamic && mayBeFree[k]))
        throw FormatError("a driven body of the checkpoint is not driven");
    } catch (const std::out_of_range&) {
      throw FormatError("the checkpoint lacks a driven body of its protocol");
    }
  }
  run.stage_ = h.stage;
  run.stageStartStep_ = h.stageStartStep;
  run.clockStartStep_ = h.clockStartStep;
  run.wallSeconds_ = h.wallSeconds;
  run.recordStartY_ = h.recordStartY;
  run.recordStartTime_ = h.recordStartTime;
  run.drivenTags_ = std::move(f.drivenTags);
  run.placedSizes_ = std::move(f.placedSizes);
  run.depositFirstTags_ = std::move(f.depositFirstTags);
  run.records_ = std::move(f.records);
  run.bed_ = f.bed;
  run.rotationReference_ = std::move(f.reference);
  run.outputMarks_ = std::move(f.marks);
  run.followSettings();
  return run;
}

std::vector<ContactParams> ScenarioRun::prescribedContacts() const {
  std::vector<ContactParams> table = scene_.contactTable();
  for (std::size_t k = 0; k < std::min(stage_, protocol_.stages.size()); ++k)
    if (const auto* friction = std::get_if<SetFrictionStage>(&protocol_.stages[k]))
      for (ContactParams& p : table) p.tangential.friction = friction->friction;
  return table;
}

void ScenarioRun::followSettings() {
  // A resumed run follows its settings: a user who changed the time step or a contact
  // law after a blow-up (resume --set) continues with the new values (logged).
  const double oldDt = world_.settings().timeStep;
  if (oldDt != scene_.dt) {
    // Stage clocks count steps: keep the simulated time spent in the stage and on the
    // scene's clock, so that stages last as long as planned and record times stay right
    // (capped at kMaxStageSteps: any real stage is far shorter).
    const auto rescale = [&](long start) {
      const double spent = static_cast<double>(world_.stepCount() - start) * oldDt;
      const double steps = std::min(spent / scene_.dt, static_cast<double>(kMaxStageSteps));
      return world_.stepCount() - static_cast<long>(std::llround(steps));
    };
    stageStartStep_ = rescale(stageStartStep_);
    if (clockStarted()) clockStartStep_ = rescale(clockStartStep_);
    log_.push_back(format("resume: time step changed from %g s to %g s (run.toml)", oldDt, scene_.dt));
    world_.setTimeStep(scene_.dt);
    settingsChanged_ = true;
  }
  const std::vector<ContactParams> table = prescribedContacts();
  const std::uint32_t n = world_.materialCount();
  bool same = table.size() == static_cast<std::size_t>(n) * n;
  for (std::uint32_t a = 0; same && a < n; ++a)
    for (std::uint32_t b = 0; same && b < n; ++b)
      same = std::memcmp(&table[a * n + b], &world_.contactParams(a, b), sizeof(ContactParams)) == 0;
  if (!same) {
    log_.push_back("resume: contact parameters changed to those of run.toml");
    if (scene_.materials.size() == 1) {
      world_.setContactParams(table.front());
    } else {
      world_.setContactTable(static_cast<std::uint32_t>(scene_.materials.size()), table);
    }
    settingsChanged_ = true;
  }
}

}  // namespace polydem
