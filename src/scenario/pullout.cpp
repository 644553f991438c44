#include "scenario/pullout.hpp"

#include "world/byte_stream.hpp"
#include "world/fnv_hash.hpp"
#include "world/sealed_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace polydem {
namespace {

constexpr double kRowGap = 1e-4;  // clearance between loose grains (m)
// Format versions: 2: records carry the cone angle; 3: the bed report (settling, height,
// depth, packing), the pull's start time and the grains' angles then; 4: records carry the
// edge variant of the cone angle
constexpr StateKind kPulloutCheckpoint{{'P', 'O', 'L', 'Y', 'P', 'U', 'L', 'L'}, 4, "checkpoint"};
constexpr long kMaxStageSteps = 1L << 53;  // exact in a double, no overflow in stage arithmetic

WorldSettings worldSettingsOf(const RunConfig& c, int threads) {
  WorldSettings s;
  s.timeStep = c.time.dt;
  s.gravity = {0.0, -9.81};
  s.contact.normal.youngModulus = c.contact.youngModulus;
  s.contact.normal.damping = c.contact.damping;
  s.contact.tangential.friction = c.deposition.friction;
  s.contact.tangential.stiffnessRatio = c.contact.tangentialStiffnessRatio;
  s.contact.tangential.tangentialDamping = c.contact.tangentialDamping;
  s.verletSkin = c.broadphase.skin;
  s.threads = threads;
  return s;
}

RowFillSettings rowsOf(const RunConfig& c, int grains, std::uint64_t firstIndex, double bottom) {
  RowFillSettings fill;
  fill.grains = grains;
  fill.shape = grainShapeOf(c.grains);
  fill.density = c.grains.density;
  fill.seed = static_cast<std::uint64_t>(c.run.seed);
  fill.gap = kRowGap;
  fill.bottom = bottom;
  fill.firstIndex = firstIndex;
  return fill;
}

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buffer[640];
  std::snprintf(buffer, sizeof(buffer), fmt, a, b, c, d);
  return buffer;
}

/// The column (of `columns` across [0, width]) that holds x; a grain outside the box
/// (or a non-finite x, which the blow-up check reports) counts in the nearest edge column.
/// Clamped as a double: converting an out-of-range double to int is undefined.
int surfaceColumn(double x, double width, int columns) {
  const double column = x / width * columns;
  if (!(column >= 0.0)) return 0;
  if (column >= columns - 1.0) return columns - 1;
  return static_cast<int>(column);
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

Pullout::Pullout(const RunConfig& config, World world) : config_(config), world_(std::move(world)) {}

Pullout::Pullout(const RunConfig& config, int threads)
    : config_(config), world_(worldSettingsOf(config, threads)) {
  walls_ = addBox(world_, config.box.width, config.box.height, config.box.wallThickness);
  addGrainsInRows(world_, config.box.width, rowsOf(config, config.deposition.grainsBelow, 0, 0.0));
  log_.push_back("deposit: dropped " + std::to_string(config.deposition.grainsBelow) +
                 " grains below the plate level (friction " + format("%g", config.deposition.friction) + ")");
  beginStage(PulloutStage::DepositBelow);
}

void Pullout::beginStage(PulloutStage stage) {
  stage_ = stage;
  stageStartStep_ = world_.stepCount();
}

long Pullout::settleLimitSteps() const { return settleRule().limitSteps; }

std::size_t Pullout::grainCount() const { return world_.bodyCount() - 3 - (hasPlate_ ? 1 : 0); }

double Pullout::kineticEnergyRatio() const {
  double mass = 0.0;
  for (std::uint32_t tag : world_.tags())
    if (world_.body(tag).motion == Motion::Dynamic) mass += world_.body(tag).mass;
  constexpr double kGravity = 9.81;                                  // m/s^2, as in worldSettingsOf
  const double scale = mass * kGravity * config_.grains.meanRadius;  // N * (m_mean g r_mean)
  return scale > 0.0 ? world_.kineticEnergy() / scale : 0.0;
}

SettleRule Pullout::settleRule() const {
  return depositSettleRule(config_.deposition.settleEnergyRatio,
                           stepsFor(config_.deposition.maxSettleTime, config_.time.dt));
}

void Pullout::advance(long maxSteps) {
  unsettledStop_.clear();
  if (stage_ == PulloutStage::DepositBelow || stage_ == PulloutStage::DepositAbove) {
    // Held at an unsettled stage's limit by an earlier session: it goes on when the
    // limit was raised (settling continues) or unsettled beds are allowed.
    if (stageSteps() >= settleLimitSteps() && atSettleCheck(stageSteps(), settleRule())) {
      finishDeposition(false, kineticEnergyRatio());
      if (!unsettledStop_.empty()) return;
    }
  }
  const PulloutStage startStage = stage_;
  while (maxSteps > 0 && stage_ == startStage && stage_ != PulloutStage::Done && unsettledStop_.empty()) {
    switch (stage_) {
      case PulloutStage::DepositBelow:
      case PulloutStage::DepositAbove: {
        const SettleRule rule = settleRule();
        maxSteps -= advanceSettling(world_, stageSteps(), maxSteps, rule);
        if (!atSettleCheck(stageSteps(), rule)) break;
        const double ratio = kineticEnergyRatio();
        const SettleVerdict verdict = judgeSettling(stageSteps(), ratio, rule);
        if (verdict != SettleVerdict::Settling) finishDeposition(verdict == SettleVerdict::Settled, ratio);
        break;
      }
      case PulloutStage::Relax: {
        // A bed from the cache carries its settling; an unsettled one is pulled only when allowed.
        if (stageSteps() == 0 && bed_.measured() && !bed_.settled() && !config_.deposition.allowUnsettled) {
          unsettledStop_ = "the deposited bed did not settle (first stage " +
                           std::string(bed_.settledBelow ? "settled" : "not settled") + ", second stage " +
                           (bed_.settledAbove ? "settled" : "not settled") + ")";
          return;
        }
        // remaining <= 0 only after a resume with a larger time step: the relaxation is over.
        const long remaining = stepsFor(config_.deposition.relaxTime, config_.time.dt) - stageSteps();
        const long chunk = std::min(maxSteps, std::max(0L, remaining));
        world_.advance(chunk);
        maxSteps -= chunk;
        if (chunk >= remaining) {
          log_.push_back(
              format("settle: relaxed %.4g s with friction mu = %g; kinetic energy %.3g J per grain",
                     config_.deposition.relaxTime, config_.contact.mu,
                     world_.kineticEnergy() / static_cast<double>(grainCount())));
          world_.setDrivenVelocity(plate_, {0.0, config_.plate.velocity});
          plateStartY_ = world_.body(plate_).position.y;
          pullStartTime_ = world_.time();
          pullStartAngles_ = RotationReference::of(world_);
          beginStage(PulloutStage::Pull);
          record();
        }
        break;
      }
      case PulloutStage::Pull: {
        const long every = stepsFor(config_.pull.recordInterval, config_.time.dt);
        const long total = stepsFor(config_.pull.duration, config_.time.dt);
        const long nextRecord = std::min(total, (stageSteps() / every + 1) * every);
        const long chunk = std::min(maxSteps, std::max(0L, nextRecord - stageSteps()));
        world_.advance(chunk);
        maxSteps -= chunk;
        if (stageSteps() == nextRecord) record();
        if (stageSteps() >= total) {
          world_.setDrivenVelocity(plate_, {0.0, 0.0});
          log_.push_back(
              format("pull: done, dh = %.6g m after %.6g s", pullDisplacement(), config_.pull.duration));
          beginStage(PulloutStage::Done);
        }
        break;
      }
      case PulloutStage::Done:
        break;
    }
  }
}

void Pullout::finishDeposition(bool settled, double energyRatio) {
  const double seconds = static_cast<double>(stageSteps()) * config_.time.dt;
  const bool below = stage_ == PulloutStage::DepositBelow;
  const char* which = below ? "first stage (below the plate)" : "second stage (above the plate)";
  if (!settled && !config_.deposition.allowUnsettled) {
    unsettledStop_ = std::string("deposition did not settle: the ") + which +
                     " still holds a kinetic energy of " + format("%.3g", energyRatio) +
                     " m g r_mean per grain after " + format("%.4g", seconds) +
                     " s (deposition.max_settle_time), above deposition.settle_energy_ratio = " +
                     format("%g", config_.deposition.settleEnergyRatio);
    return;
  }
  log_.push_back(
      format(settled ? "deposit: settled after %.4g s: kinetic energy %.3g m g r_mean per grain < %.3g"
                     : "deposit: NOT settled after %.4g s (deposition.max_settle_time): kinetic energy "
                       "%.3g m g r_mean per grain, criterion %.3g; pulled anyway "
                       "(deposition.allow_unsettled = true)",
             seconds, energyRatio, config_.deposition.settleEnergyRatio));
  if (below) {
    bed_.settleSecondsBelow = seconds;
    bed_.energyRatioBelow = energyRatio;
    bed_.settledBelow = settled ? 1 : 0;
    flattenAndPlacePlate();
    const double plateTop = world_.body(plate_).position.y + 0.5 * config_.plate.thickness;
    addGrainsInRows(world_, config_.box.width,
                    rowsOf(config_, config_.deposition.grainsAbove,
                           static_cast<std::uint64_t>(config_.deposition.grainsBelow), plateTop + kRowGap));
    log_.push_back("deposit: dropped " + std::to_string(config_.deposition.grainsAbove) +
                   " grains above the plate");
    beginStage(PulloutStage::DepositAbove);
    return;
  }
  bed_.settleSecondsAbove = seconds;
  bed_.energyRatioAbove = energyRatio;
  bed_.settledAbove = settled ? 1 : 0;
  measureBed();
  log_.push_back(format("deposit: bed of %.0f grains, %.4g m high (mean surface), packing fraction %.4g",
                        static_cast<double>(bed_.grains), bed_.bedHeight, bed_.packingFraction));
  log_.push_back(
      format("deposit: plate centre at %.4g m: %.4g m below the mean surface, at %.4g %% of the bed "
             "height (highest grain centre at %.4g m)",
             world_.body(plate_).position.y, bed_.plateDepth, 100.0 * bed_.plateHeightFraction,
             bed_.highestGrainCentre));
  world_.setFriction(config_.contact.mu);
  beginStage(PulloutStage::Relax);
}

Pullout::SurfaceProfile Pullout::surfaceProfile() const {
  // Columns four mean radii wide across the box, the top corner of the highest grain in each.
  const int columns = std::max(1, static_cast<int>(config_.box.width / (4.0 * config_.grains.meanRadius)));
  SurfaceProfile profile;
  profile.columnTop.assign(static_cast<std::size_t>(columns), 0.0);
  for (std::uint32_t tag : world_.tags()) {
    const BodyState b = world_.body(tag);
    if (b.motion != Motion::Dynamic) continue;
    double top = -std::numeric_limits<double>::infinity();
    for (const Vec2& v : world_.worldShape(tag).vertices) top = std::max(top, v.y);
    double& columnTop =
        profile.columnTop[static_cast<std::size_t>(surfaceColumn(b.position.x, config_.box.width, columns))];
    columnTop = std::max(columnTop, top);
    if (profile.topOfTag.size() <= tag)
      profile.topOfTag.resize(tag + 1, -std::numeric_limits<double>::infinity());
    profile.topOfTag[tag] = top;
  }
  return profile;
}

void Pullout::measureBed() {
  // The mean over the surface profile's columns is the surface height.
  const std::vector<double> columnTop = surfaceProfile().columnTop;
  double area = 0.0;
  double highest = 0.0;
  std::int64_t grains = 0;
  for (std::uint32_t tag : world_.tags()) {
    const BodyState b = world_.body(tag);
    if (b.motion != Motion::Dynamic) continue;
    ++grains;
    area += b.area;
    highest = std::max(highest, b.position.y);
  }
  double surface = 0.0;
  for (double top : columnTop) surface += top;
  surface /= static_cast<double>(columnTop.size());
  const double width = config_.box.width;
  const double plateY = world_.body(plate_).position.y;
  bed_.grains = grains;
  bed_.bedHeight = surface;
  bed_.plateDepth = surface - plateY;
  bed_.plateHeightFraction = surface > 0.0 ? plateY / surface : 0.0;
  const double space = width * surface - config_.plate.width * config_.plate.thickness;
  bed_.packingFraction = space > 0.0 ? area / space : 0.0;
  bed_.highestGrainCentre = highest;
}

void Pullout::flattenAndPlacePlate() {
  // The lowest column top of the surface profile is the flat level; grains reaching above
  // it are removed.
  const double width = config_.box.width;
  const SurfaceProfile profile = surfaceProfile();
  const std::vector<double>& columnTop = profile.columnTop;
  const std::vector<double>& topOfTag = profile.topOfTag;
  const double level = *std::min_element(columnTop.begin(), columnTop.end());
  std::size_t removed = 0;
  world_.removeBodiesIf([&](std::uint32_t tag) {
    const bool remove = tag < topOfTag.size() && topOfTag[tag] > level;
    removed += remove ? 1 : 0;
    return remove;
  });
  const double halfWidth = 0.5 * config_.plate.width;
  const double centre = 0.5 * width;
  plate_ = world_.addDrivenBody(
      rectangle({centre - halfWidth, level}, {centre + halfWidth, level + config_.plate.thickness}),
      {0.0, 0.0});
  hasPlate_ = true;
  log_.push_back(format("deposit: flattened the surface at %.4g m (removed %.0f grains), plate laid on it",
                        level, static_cast<double>(removed)));
}

void Pullout::record() {
  const BodyState plate = world_.body(plate_);
  PulloutRecord r;
  r.time = static_cast<double>(stageSteps()) * config_.time.dt;
  r.dh = plate.position.y - plateStartY_;
  r.forceY = -plate.force.y;
  r.forceX = -plate.force.x;
  double weighted = 0.0;
  double total = 0.0;
  for (const ContactRecord& c : world_.contacts()) {
    if (c.tagA != plate_ && c.tagB != plate_) continue;
    ++r.plateContacts;
    weighted += c.normalForce * std::abs(c.point.x - plate.position.x);
    total += c.normalForce;
  }
  r.dForce = total > 0.0 ? weighted / total / (0.5 * config_.plate.width) : 0.0;
  if (observer_) observer_(world_, plate_, r);
  records_.push_back(r);
}

double Pullout::pullDisplacement() const {
  if (stage_ != PulloutStage::Pull && stage_ != PulloutStage::Done) return 0.0;
  return world_.body(plate_).position.y - plateStartY_;
}

double Pullout::pullTime() const {
  if (stage_ == PulloutStage::Pull) return static_cast<double>(stageSteps()) * config_.time.dt;
  // Done begins at the last record, whose time is the pull's whole number of steps.
  if (stage_ == PulloutStage::Done)
    return static_cast<double>(stepsFor(config_.pull.duration, config_.time.dt)) * config_.time.dt;
  return std::numeric_limits<double>::quiet_NaN();
}

double Pullout::progress() const {
  // Expected steps: each deposition stage a quarter of its limit, relax, pull.
  const double settle = 0.25 * static_cast<double>(settleLimitSteps());
  const double relax = static_cast<double>(stepsFor(config_.deposition.relaxTime, config_.time.dt));
  const double pull = static_cast<double>(stepsFor(config_.pull.duration, config_.time.dt));
  const double total = 2.0 * settle + relax + pull;
  const double inStage = static_cast<double>(stageSteps());
  switch (stage_) {
    case PulloutStage::DepositBelow:
      return std::min(inStage, settle) / total;
    case PulloutStage::DepositAbove:
      return (settle + std::min(inStage, settle)) / total;
    case PulloutStage::Relax:
      return (2.0 * settle + inStage) / total;
    case PulloutStage::Pull:
      return (2.0 * settle + relax + inStage) / total;
    case PulloutStage::Done:
      return 1.0;
  }
  return 0.0;
}

std::vector<std::string> Pullout::takeLog() {
  std::vector<std::string> lines;
  lines.swap(log_);
  return lines;
}

std::vector<char> Pullout::serialize() const {
  ByteWriter w = beginSealedState(kPulloutCheckpoint);
  w.put(walls_);
  w.put(plate_);
  w.put(static_cast<std::uint8_t>(hasPlate_));
  w.put(stage_);
  w.put(stageStartStep_);
  w.put(plateStartY_);
  w.put(wallSeconds_);
  w.putArray(records_);
  w.put(bed_);
  w.put(pullStartTime_);
  w.putArray(pullStartAngles_.tags);
  w.putArray(pullStartAngles_.angles);
  const std::vector<char> world = world_.serialize();
  w.putArray(world);
  return sealState(w);
}

BlowUp Pullout::findBlowUp() const {
  BlowUpContext context;
  context.pulling = stage_ == PulloutStage::Pull;
  return polydem::findBlowUp(world_, config_, context);
}

std::uint64_t Pullout::depositionKey(const RunConfig& c) {
  // Everything that shapes the deposited bed; not the friction of the pullout, the
  // plate's speed, the pull or the output (STYLE: a sweep over mu deposits once).
  // The revisions of the engine and of the deposition protocol are the bed cache's
  // (io/bed_cache: bedKeySeed); the state's format version is checked when it is read.
  Fnv1a h;
  h.add(c.run.seed);
  h.add(c.grains.minCorners), h.add(c.grains.maxCorners), h.add(c.grains.meanRadius);
  h.add(c.grains.radiusSpread), h.add(c.grains.density),
      h.add(static_cast<std::uint32_t>(grainShapeOf(c.grains).rule));
  h.add(c.contact.youngModulus), h.add(c.contact.damping), h.add(c.contact.tangentialStiffnessRatio);
  h.add(c.contact.tangentialDamping), h.add(c.time.dt), h.add(c.broadphase.skin);
  h.add(c.box.width), h.add(c.box.height), h.add(c.box.wallThickness);
  h.add(c.plate.width), h.add(c.plate.thickness);
  h.add(c.deposition.grainsBelow), h.add(c.deposition.grainsAbove), h.add(c.deposition.settleEnergyRatio);
  h.add(c.deposition.maxSettleTime), h.add(c.deposition.relaxTime), h.add(c.deposition.friction);
  return h.value();
}

bool Pullout::atDepositedBed() const { return stage_ == PulloutStage::Relax && stageSteps() == 0; }

Pullout Pullout::fromDepositedBed(const RunConfig& config, const char* data, std::size_t size, int threads) {
  Pullout run = deserialize(config, data, size, threads);
  if (!run.atDepositedBed())
    throw FormatError("not a deposited bed (the state is not at the end of deposition)");
  // The cache key holds every setting that shaped the bed: nothing was changed.
  run.log_.clear();
  run.settingsChangedOnResume_ = false;
  run.world_.setFriction(config.contact.mu);
  run.records_.clear();
  run.wallSeconds_ = 0.0;
  return run;
}

namespace {

/// The fields of a checkpoint after its header, as written by Pullout::serialize.
struct CheckpointFields {
  BoxWalls walls;
  std::uint32_t plate = 0;
  bool hasPlate = false;
  PulloutStage stage = PulloutStage::DepositBelow;
  long stageStart = 0;
  double plateStartY = 0.0;
  double wallSeconds = 0.0;
  std::vector<PulloutRecord> records;
  BedReport bed;
  double pullStartTime = 0.0;
  RotationReference pullStartAngles;
  std::vector<char> world;
};

CheckpointFields readCheckpointFields(ByteReader& r) {
  CheckpointFields f;
  f.walls = r.get<BoxWalls>("walls");
  f.plate = r.get<std::uint32_t>("plate");
  const auto plateFlag = r.get<std::uint8_t>("plate flag");
  if (plateFlag > 1) throw FormatError("invalid plate flag in checkpoint");
  f.hasPlate = plateFlag != 0;
  f.stage = r.get<PulloutStage>("stage");
  f.stageStart = r.get<long>("stage start");
  f.plateStartY = r.get<double>("plate start");
  f.wallSeconds = r.get<double>("wall seconds");
  f.records = r.getArray<PulloutRecord>("records");
  f.bed = r.get<BedReport>("bed report");
  if (f.bed.settledBelow > 1 || f.bed.settledAbove > 1)
    throw FormatError("invalid settle flag in checkpoint");
  for (double v : {f.bed.bedHeight, f.bed.plateDepth, f.bed.plateHeightFraction, f.bed.packingFraction,
                   f.bed.highestGrainCentre, f.bed.settleSecondsBelow, f.bed.settleSecondsAbove,
                   f.bed.energyRatioBelow, f.bed.energyRatioAbove})
    if (!std::isfinite(v))
      throw FormatError("the bed report of the checkpoint holds a value that is not finite");
  f.pullStartTime = r.get<double>("pull start time");
  f.pullStartAngles.tags = r.getArray<std::uint32_t>("pull start tags");
  f.pullStartAngles.angles = r.getArray<double>("pull start angles");
  f.world = r.getArray<char>("world");
  if (r.remaining() != 0) throw FormatError("trailing bytes in checkpoint");
  return f;
}

}  // namespace

Pullout Pullout::deserialize(const RunConfig& config, const char* data, std::size_t size, int threads) {
  CheckpointFields f = openSealedState(data, size, kPulloutCheckpoint, readCheckpointFields);
  if (static_cast<std::uint8_t>(f.stage) > static_cast<std::uint8_t>(PulloutStage::Done))
    throw FormatError("unknown stage in checkpoint");
  if (f.hasPlate != (f.stage != PulloutStage::DepositBelow))
    throw FormatError("plate inconsistent with the stage");
  if (!std::isfinite(f.plateStartY) || !std::isfinite(f.wallSeconds) || f.wallSeconds < 0.0)
    throw FormatError("invalid run clock or plate position");
  const bool pulled = f.stage == PulloutStage::Pull || f.stage == PulloutStage::Done;
  if (!f.pullStartAngles.wellFormed() || (!pulled && !f.pullStartAngles.empty()))
    throw FormatError("the grain angles at the start of the pull are inconsistent");
  if (pulled ? !std::isfinite(f.pullStartTime) : !std::isnan(f.pullStartTime))
    throw FormatError("invalid start time of the pull");
  for (const PulloutRecord& record : f.records)  // the cone angle is NaN where it was not measurable
    if (!std::isfinite(record.time) || !std::isfinite(record.dh) || !std::isfinite(record.forceY) ||
        !std::isfinite(record.forceX) || !std::isfinite(record.dForce) || std::isinf(record.alphaDeg) ||
        std::isinf(record.alphaEdgeDeg))
      throw FormatError("a record of the checkpoint holds a value that is not finite");
  Pullout run(config, World::deserialize(f.world.data(), f.world.size(), threads));
  // The stage may have begun "before step 0" in steps of a smaller time step set on a
  // resume; never after the clock, never absurdly long ago.
  if (f.stageStart < -kMaxStageSteps || f.stageStart > run.world_.stepCount())
    throw FormatError("stage clock out of range");
  const std::uint32_t fixedBodies[] = {f.walls.left, f.walls.bottom, f.walls.right};
  try {
    for (std::uint32_t tag : fixedBodies)
      if (run.world_.body(tag).motion != Motion::Fixed)
        throw FormatError("a wall of the checkpoint is not fixed");
    if (f.walls.left == f.walls.bottom || f.walls.left == f.walls.right || f.walls.bottom == f.walls.right)
      throw FormatError("walls of the checkpoint are not three bodies");
    if (f.hasPlate && run.world_.body(f.plate).motion != Motion::Driven)
      throw FormatError("the plate of the checkpoint is not a driven body");
  } catch (const std::out_of_range&) {
    throw FormatError("checkpoint refers to walls or a plate that its state does not hold");
  }
  run.walls_ = f.walls;
  run.plate_ = f.plate;
  run.hasPlate_ = f.hasPlate;
  run.stage_ = f.stage;
  run.stageStartStep_ = f.stageStart;
  run.plateStartY_ = f.plateStartY;
  run.wallSeconds_ = f.wallSeconds;
  run.records_ = std::move(f.records);
  run.bed_ = f.bed;
  run.pullStartTime_ = f.pullStartTime;
  run.pullStartAngles_ = std::move(f.pullStartAngles);
  run.followConfig(config, threads);
  return run;
}

void Pullout::followConfig(const RunConfig& config, int threads) {
  // A resumed run follows run.toml: a user who changed the time step or the contact
  // law after a blow-up continues with the new values (logged).
  const double oldDt = world_.settings().timeStep;
  if (oldDt != config.time.dt) {
    // Stage clocks count steps: keep the simulated time spent in the stage, so that
    // the stage lasts as long as planned and record times stay right.
    // (Capped at kMaxStageSteps: any real stage is far shorter.)
    const double spent = static_cast<double>(stageSteps()) * oldDt;
    const double steps = std::min(spent / config.time.dt, static_cast<double>(kMaxStageSteps));
    stageStartStep_ = world_.stepCount() - static_cast<long>(std::llround(steps));
    log_.push_back(format("resume: time step changed from %g s to %g s (run.toml)", oldDt, config.time.dt));
    world_.setTimeStep(config.time.dt);
    settingsChangedOnResume_ = true;
  }
  ContactParams params = worldSettingsOf(config, threads).contact;
  params.tangential.friction = stage_ >= PulloutStage::Relax ? config.contact.mu : config.deposition.friction;
  const ContactParams& current = world_.settings().contact;
  if (std::memcmp(&params, &current, sizeof(params)) != 0) {
    log_.push_back("resume: contact parameters changed to those of run.toml");
    world_.setContactParams(params);
    settingsChangedOnResume_ = true;
  }
}

}  // namespace polydem
