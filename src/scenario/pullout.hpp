// The pullout experiment of the paper as a resumable state machine.
//
// Stages (SPEC.md section 2):
//   DepositBelow  grains_below grains dropped in rows into the empty box, frictionless
//                 (deposition.friction), settled by the kinetic-energy criterion; then the
//                 top is flattened (grains reaching above the lowest point of the surface
//                 are removed) and the plate is laid centred on that flat surface
//   DepositAbove  grains_above grains dropped on top, settled the same way
//   Relax         friction switched to contact.mu, relaxation for deposition.relax_time
//   Pull          the plate moves up at plate.velocity for pull.duration; a record every
//                 pull.record_interval
//   Done
// Everything the machine needs to continue is in serialize(): the world (with contact
// history), the stage and its clock, and every record so far, so a resumed run writes
// the same bytes as one never stopped.
//
// Sign convention of the records: force_y and force_x are the force needed to hold the
// plate on its path, i.e. minus the force the grains exert on it; the bed's resistance
// to the pullout is positive.
#pragma once

#include "scenario/blow_up.hpp"
#include "scenario/packing.hpp"
#include "scenario/pullout_config.hpp"
#include "scenario/rotation_reference.hpp"
#include "scenario/settling.hpp"
#include "world/world.hpp"

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace polydem {

enum class PulloutStage : std::uint8_t { DepositBelow = 0, DepositAbove = 1, Relax = 2, Pull = 3, Done = 4 };
const char* stageName(PulloutStage stage);

struct PulloutRecord {
  double time = 0.0;    ///< s since the pull started
  double dh = 0.0;      ///< plate displacement (m)
  double forceY = 0.0;  ///< N, resistance (see the header comment for the sign)
  double forceX = 0.0;  ///< N
  std::int32_t plateContacts = 0;
  std::int32_t unused = 0;  ///< keeps the struct free of padding: it is written to checkpoints as bytes
  double dForce = 0.0;  ///< force-weighted mean |distance| of plate contacts from its centre, in half widths
  double alphaDeg =
      std::numeric_limits<double>::quiet_NaN();  ///< cone side angle (deg), set by the record observer
  double alphaEdgeDeg =
      std::numeric_limits<double>::quiet_NaN();  ///< its outermost-corner variant (deg), set likewise
};
static_assert(sizeof(PulloutRecord) == 4 * sizeof(double) + 2 * sizeof(std::int32_t) + 3 * sizeof(double),
              "PulloutRecord is written to checkpoints as bytes: it must have no padding");

/// The deposited bed as measured when deposition ends (SPEC.md section 2), kept in the
/// state so that a run from a cached bed reports it too. Heights from the box floor.
struct BedReport {
  double bedHeight = 0.0;            ///< mean surface height (m): mean top of the grains per column
  double plateDepth = 0.0;           ///< mean surface above the plate centre (m)
  double plateHeightFraction = 0.0;  ///< plate centre height / bed height
  double packingFraction = 0.0;      ///< grain area / (box width * bed height - plate area)
  double highestGrainCentre = 0.0;   ///< m
  std::int64_t grains = 0;
  double settleSecondsBelow = 0.0;  ///< simulated seconds each stage settled (or ran) for
  double settleSecondsAbove = 0.0;
  double energyRatioBelow = 0.0;  ///< kinetic energy per grain / (m_mean g r_mean) at its end
  double energyRatioAbove = 0.0;
  std::uint32_t settledBelow = 0;  ///< 1 if the stage met deposition.settle_energy_ratio
  std::uint32_t settledAbove = 0;  ///< (32 bits: the struct is written as bytes, no padding)
  bool measured() const { return grains > 0; }
  bool settled() const { return settledBelow != 0 && settledAbove != 0; }
};

/// Called with the world at every record, before the record is stored: the analysis
/// layer (which the scenario does not depend on) fills what it measures, such as the
/// cone angle, and may write its own per-record output.
using RecordObserver = std::function<void(const World& world, std::uint32_t plateTag, PulloutRecord& record)>;

class Pullout {
 public:
  /// Builds the box and drops the first grains. The configuration must be valid.
  Pullout(const RunConfig& config, int threads);

  /// Advances by up to `maxSteps` steps; returns early at a stage transition, so that
  /// the caller sees every stage begin. New records are appended to records().
  void advance(long maxSteps);

  /// Observer of every record from now on (not part of the state: set it again after
  /// a resume).
  void setRecordObserver(RecordObserver observer) { observer_ = std::move(observer); }

  bool done() const { return stage_ == PulloutStage::Done; }
  PulloutStage stage() const { return stage_; }
  /// Fraction of the whole job done (0..1), by the expected steps of each stage.
  double progress() const;
  /// Steps done in the current stage (for progress estimates).
  long stageStepCount() const { return stageSteps(); }
  double pullDisplacement() const;                          ///< dh now (m); 0 before the pull
  double plateStartHeight() const { return plateStartY_; }  ///< plate centre's y (m) when the pull started
  /// Time since the pull started (s), on the clock of the records; NaN before the pull.
  double pullTime() const;
  /// World time (s) at which the pull started; NaN before the pull.
  double pullStartTime() const { return pullStartTime_; }
  /// True right at the start of the pull, when its first record has just been made.
  bool atPullStart() const { return stage_ == PulloutStage::Pull && stageSteps() == 0; }
  /// Every grain's angle at the start of the pull: the rotation field is measured from
  /// it (empty before the pull). Part of the checkpoint.
  const RotationReference& rotationReference() const { return pullStartAngles_; }
  const World& world() const { return world_; }
  std::uint32_t plateTag() const { return plate_; }
  std::size_t grainCount() const;
  const std::vector<PulloutRecord>& records() const { return records_; }
  /// The bed as it was at the end of deposition (measured() is false before).
  const BedReport& bed() const { return bed_; }
  /// Non-empty while the run is held at the end of a deposition stage that did not
  /// settle within deposition.max_settle_time and deposition.allow_unsettled is false:
  /// advance() does nothing until the run is resumed with settings that let it go on.
  const std::string& unsettledStop() const { return unsettledStop_; }
  /// Log lines of what happened since the last call (settling, flattening, plate).
  std::vector<std::string> takeLog();

  /// A numerical blow-up (false if none): what went wrong (step, tags, values) and the
  /// setting most likely at fault. Also catches grains leaving the box.
  BlowUp findBlowUp() const;

  /// Wall-clock seconds spent on this run in all sessions (bookkeeping, not physics).
  double wallSeconds() const { return wallSeconds_; }
  void addWallSeconds(double seconds) { wallSeconds_ += seconds; }

  std::vector<char> serialize() const;
  static Pullout deserialize(const RunConfig& config, const char* data, std::size_t size, int threads);

  /// Hash of every setting that shapes the deposited bed: the same for configurations
  /// that differ only in what comes after deposition (contact.mu, plate.velocity, pull,
  /// output). The bed cache's key adds the revisions (io/bed_cache).
  static std::uint64_t depositionKey(const RunConfig& config);
  /// True right after deposition, before the relaxation: the state worth caching.
  bool atDepositedBed() const;
  /// True when deserialize() changed the time step or the contact law to follow the
  /// configuration: the bed of such a run is not the one its settings would deposit,
  /// so it must not be cached under their key.
  bool settingsChangedOnResume() const { return settingsChangedOnResume_; }
  /// A run continuing from a cached deposited bed, with this configuration's mu.
  static Pullout fromDepositedBed(const RunConfig& config, const char* data, std::size_t size, int threads);

 private:
  Pullout(const RunConfig& config, World world);
  void beginStage(PulloutStage stage);
  void finishDeposition(bool settled, double energyRatio);
  void measureBed();
  /// The top of the bed in columns four mean radii wide (the highest grain corner in each)
  /// and each grain's top, by tag: what flattening and the bed report measure.
  struct SurfaceProfile {
    std::vector<double> columnTop;
    std::vector<double> topOfTag;
  };
  SurfaceProfile surfaceProfile() const;
  /// Kinetic energy per grain over m_mean g r_mean: the settle criterion's measure.
  double kineticEnergyRatio() const;
  void flattenAndPlacePlate();
  void record();
  /// Applies the configuration's time step and contact law to a deserialized run.
  void followConfig(const RunConfig& config, int threads);
  long stageSteps() const { return world_.stepCount() - stageStartStep_; }
  long settleLimitSteps() const;
  SettleRule settleRule() const;

  RunConfig config_;
  World world_;
  BoxWalls walls_;
  std::uint32_t plate_ = 0;
  bool hasPlate_ = false;
  PulloutStage stage_ = PulloutStage::DepositBelow;
  long stageStartStep_ = 0;
  double plateStartY_ = 0.0;
  double wallSeconds_ = 0.0;
  std::vector<PulloutRecord> records_;
  BedReport bed_;
  std::string unsettledStop_;
  double pullStartTime_ = std::numeric_limits<double>::quiet_NaN();
  RotationReference pullStartAngles_;
  std::vector<std::string> log_;
  RecordObserver observer_;
  bool settingsChangedOnResume_ = false;
};

}  // namespace polydem
