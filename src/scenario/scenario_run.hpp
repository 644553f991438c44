// One scene run by one protocol: the state machine behind every experiment (the pullout
// is a protocol built from its settings, scenario/pullout; a scene file is a protocol
// too, scenario/scene).
//
// The scene's bodies are put in a World (grains, then walls, then driven bodies, each
// with its material); then the protocol's stages run in order (scenario/protocol.hpp).
// advance() returns at each stage's end, so that the caller sees every stage begin.
// Everything needed to continue is in serialize(): the world (with contact history),
// the stage and its clocks, the driven bodies, the records and the bed report; a
// resumed run is the same run, bit for bit. The protocol itself is not saved: it is
// rebuilt from the run's settings, which may have changed on a resume (followSettings).
#pragma once

#include "scenario/protocol.hpp"
#include "scenario/rotation_reference.hpp"
#include "scenario/scene_config.hpp"
#include "world/world.hpp"

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace polydem {

/// One record of the recorded driven body (a row of pullout.csv in a pullout, of the
/// body records' table in a scene).
///
/// Sign convention: force_y and force_x are the force needed to hold the body on its
/// path, i.e. minus the force the grains exert on it; a bed's resistance is positive.
struct DrivenBodyRecord {
  double time = 0.0;    ///< s since the recorded stage started
  double dh = 0.0;      ///< the body's displacement upwards since then (m)
  double forceY = 0.0;  ///< N, resistance (see above for the sign)
  double forceX = 0.0;  ///< N
  /// Contacts of the body (64 bits: the struct is written to checkpoints as bytes, and a
  /// 32-bit count would leave padding).
  std::int64_t contacts = 0;
  double dForce = 0.0;  ///< force-weighted mean |distance| of its contacts from its centre, in half widths
  double alphaDeg =
      std::numeric_limits<double>::quiet_NaN();  ///< cone side angle (deg), set by the record observer
  double alphaEdgeDeg =
      std::numeric_limits<double>::quiet_NaN();  ///< its outermost-corner variant (deg), set likewise
  double alphaPlateDeg =
      std::numeric_limits<double>::quiet_NaN();  ///< the plate-corner reading (deg), set likewise
  double alphaLeftDeg = std::numeric_limits<double>::quiet_NaN();   ///< alphaDeg's left side (deg)
  double alphaRightDeg = std::numeric_limits<double>::quiet_NaN();  ///< alphaDeg's right side (deg)
  /// Horizontal force of the grains on the left and right side walls, outward positive
  /// (N), set by the record observer (NaN without side walls); and their change since
  /// the first record (dh = 0), set when the record is taken.
  double wallLeftFx = std::numeric_limits<double>::quiet_NaN();
  double wallRightFx = std::numeric_limits<double>::quiet_NaN();
  double wallLeftDfx = std::numeric_limits<double>::quiet_NaN();
  double wallRightDfx = std::numeric_limits<double>::quiet_NaN();
  /// The free surfaces (analysis/surface_shape.hpp), set by the record observer: the
  /// backfill below the plate per side (deg from the horizontal; NaN before a cavity
  /// opens), the bed's mean surface height (m), the heap's height above the surface at
  /// the first record (m) and its slope (deg; NaN without a heap).
  double backfillLeftDeg = std::numeric_limits<double>::quiet_NaN();
  double backfillRightDeg = std::numeric_limits<double>::quiet_NaN();
  double surfaceMean = std::numeric_limits<double>::quiet_NaN();
  double heapHeight = std::numeric_limits<double>::quiet_NaN();
  double heapSlopeDeg = std::numeric_limits<double>::quiet_NaN();
};
static_assert(sizeof(DrivenBodyRecord) == 20 * sizeof(double),
              "DrivenBodyRecord is written to checkpoints as bytes: it must have no padding");

/// The deposited bed as measured when the deposits end (docs/deposition.md), kept in the
/// state so that a run from a cached bed reports it too. Heights from the region's floor
/// (y = 0). "Below" and "above" are the first and second deposit.
struct BedReport {
  double bedHeight = 0.0;            ///< mean surface height (m): mean top of the grains per column
  double plateDepth = 0.0;           ///< mean surface above the buried body's centre (m)
  double plateHeightFraction = 0.0;  ///< its centre height / bed height
  double packingFraction = 0.0;      ///< grain area / (region width * bed height - body area)
  double highestGrainCentre = 0.0;   ///< m
  std::int64_t grains = 0;
  double settleSecondsBelow = 0.0;  ///< simulated seconds each deposit settled (or ran) for
  double settleSecondsAbove = 0.0;
  double energyRatioBelow = 0.0;  ///< its settle measure at its end
  double energyRatioAbove = 0.0;
  std::uint32_t settledBelow = 0;  ///< 1 if the deposit met its criterion
  std::uint32_t settledAbove = 0;  ///< (32 bits: the struct is written as bytes, no padding)
  bool measured() const { return grains > 0; }
  bool settled() const { return settledBelow != 0 && settledAbove != 0; }
};

/// The held state: why the run is held (it takes no step until a resume lets it go on),
/// a deposit that did not settle in time and may not go on.
struct HeldState {
  int deposit = -1;        ///< ordinal of the deposit (0 = the first); -1: not held
  double seconds = 0.0;    ///< simulated seconds it settled for
  double measure = 0.0;    ///< its settle measure then
  double threshold = 0.0;  ///< the criterion
  bool cachedBed = false;  ///< found at the start of the stage after the deposits (a cached bed)
  explicit operator bool() const { return deposit >= 0 || cachedBed; }
};

/// Called with the world at every body record, before it is stored: the analysis layer
/// (which the scenario does not depend on) fills what it measures, such as the cone angle.
using RecordObserver = std::function<void(const World& world, std::uint32_t tag, DrivenBodyRecord& record)>;

/// A driven body's prescribed motion at one instant.
struct DrivenVelocity {
  Vec2 velocity;         ///< m/s
  double angular = 0.0;  ///< rad/s
};

class ScenarioRun {
 public:
  /// Builds the world and begins the first stage. The scene and protocol must be valid.
  ScenarioRun(const SceneConfig& scene, const Protocol& protocol, int threads);

  /// Advances by up to `maxSteps` steps; returns early when a stage ends. Does nothing
  /// while held (held()).
  void advance(long maxSteps);

  void setRecordObserver(RecordObserver observer) { observer_ = std::move(observer); }
  /// Times the steps by stage (null: none, the default) and the body records with their
  /// measurements (`polydem bench --preset`); not part of the state.
  void setProfile(StepProfile* steps, PhaseTime* records) {
    world_.setStepProfile(steps);
    recordTime_ = records;
  }

  const SceneConfig& scene() const { return scene_; }
  const Protocol& protocol() const { return protocol_; }
  const World& world() const { return world_; }
  /// Index of the present stage; protocol().stages.size() when done.
  std::size_t stageIndex() const { return stage_; }
  bool done() const { return stage_ >= protocol_.stages.size(); }
  /// Steps of the present stage so far (when done: of the last stage).
  long stageStepsDone() const { return world_.stepCount() - stageStartStep_; }
  /// Whether the scene's clock runs (the first relax or drive stage began).
  bool clockStarted() const { return clockStartStep_ != kNoClock; }
  /// Steps of the scene's clock (0 before it starts).
  long clockStepsDone() const { return clockStarted() ? world_.stepCount() - clockStartStep_ : 0; }
  /// Steps of every clocked stage together: the scene's whole clock.
  long clockStepsTotal() const;
  /// Steps of the present stage when it is clocked (relax, drive), else 0.
  long stageStepsTotal() const;
  /// Steps of a relax or drive stage at time step dt; 0 for the other kinds.
  static long stepsOfClockedStage(const ProtocolStage& stage, double dt);
  /// Fraction of the whole protocol done (0..1): each deposit counted as a quarter of
  /// its settle limit, the clocked stages in full.
  double progress() const;
  /// Steps of the present deposit's settle limit (0 outside a deposit).
  long settleLimitSteps() const;
  /// Ordinal of the present deposit (-1 outside a deposit).
  int depositOrdinal() const;

  /// Tags of the driven bodies: the scene's, then those placed by level_and_place.
  const std::vector<std::uint32_t>& drivenTags() const { return drivenTags_; }
  std::size_t grainCount() const;
  /// A dynamic body that is no driven one (a driven body placed free is dynamic for a while).
  bool isGrain(std::uint32_t tag) const;
  /// The velocity prescribed for driven body `driven` (index) at the present step.
  DrivenVelocity prescribedVelocity(std::size_t driven) const;
  /// Where body `tag` came from ("grain[2]", "grains.csv:17", "wall[0]", "deposit[0]").
  std::string sourceOf(std::uint32_t tag) const;
  /// Drives body `driven` (index) at `velocity` in every drive stage from now on, in place
  /// of its table; nullopt gives it back to its table. For a caller that steers the scene
  /// between steps (the Python module); not part of the state, so a resumed run follows
  /// its tables again.
  void steerDriven(std::size_t driven, std::optional<DrivenVelocity> velocity);
  /// A dynamic grain added between steps (the Python module): `shape` (strictly convex,
  /// counter-clockwise) with its centroid at `position`, turned by `angle`, of `material`
  /// at areal density `density`. Its tag is the next one. The world marks its candidate
  /// list and forces stale, so the grain collides from the next step on; it lives in the
  /// world, hence in serialize(). The energy ledger does not book its arrival.
  std::uint32_t addGrain(const ConvexPolygon& shape, Vec2 position, double angle, std::uint32_t material,
                         double density, Vec2 velocity, double angularVelocity);

  const std::vector<DrivenBodyRecord>& records() const { return records_; }
  /// The vertical velocity (m/s) the recorded stage's table prescribes for the recorded
  /// body at `stageTime` (s since the stage began); 0 without records or a table for it.
  /// What its records' velocity fields are relative to, in the run and in a re-analysis
  /// of its snapshots alike (a snapshot after the stage's end holds the body at rest).
  double recordedBodyVelocity(double stageTime) const;
  /// The recorded body's centre height when its records began (m).
  double recordStartHeight() const { return recordStartY_; }
  /// World time when the records began; NaN before.
  double recordStartTime() const { return recordStartTime_; }
  /// Every grain's angle when the records began (empty before).
  const RotationReference& rotationReference() const { return rotationReference_; }
  const BedReport& bed() const { return bed_; }
  const HeldState& held() const { return held_; }

  std::vector<std::string> takeLog();
  void log(std::string line) { log_.push_back(std::move(line)); }

  double wallSeconds() const { return wallSeconds_; }
  void addWallSeconds(double seconds) { wallSeconds_ += seconds; }
  /// Lengths of the output files when the state was saved (bookkeeping of the run
  /// directory, kept with the state so that a resume cuts them back to match).
  const std::vector<std::uint64_t>& outputMarks() const { return outputMarks_; }
  void setOutputMarks(std::vector<std::uint64_t> marks) { outputMarks_ = std::move(marks); }

  std::vector<char> serialize() const;
  /// The run saved in `data`, going on with `scene` and `protocol` (rebuilt from the
  /// settings, which may have changed since: followSettings). FormatError for anything
  /// that is not a state of this protocol.
  static ScenarioRun deserialize(const SceneConfig& scene, const Protocol& protocol, const char* data,
                                 std::size_t size, int threads);
  /// Only the world of a saved state.
  static World worldOfState(const char* data, std::size_t size, int threads);

  /// True when deserialize() changed the time step or the contact laws to follow the
  /// settings: such a run is not the one its settings describe from the start.
  bool settingsChanged() const { return settingsChanged_; }
  /// Forget the wall time, the records and the log of a saved state (a cached bed
  /// becoming a new run).
  void restartBookkeeping();

 private:
  static constexpr long kNoClock = std::numeric_limits<long>::min();

  ScenarioRun(const SceneConfig& scene, const Protocol& protocol, World world);
  void enterStage(std::size_t index);
  void beginDeposit(const DepositStage& deposit);
  void finishDeposit(bool settled, double measure);
  void levelAndPlace(const LevelAndPlaceStage& stage);
  void beginDrive(const DriveStage& drive);
  void setDriveVelocities(const DriveStage& drive, World& world) const;
  void record();
  double settleMeasure(const DepositSettings& deposit) const;
  void measureBed();
  /// The contact laws the protocol prescribes at the present stage.
  std::vector<ContactParams> prescribedContacts() const;
  void followSettings();
  bool isRecordedStage() const { return protocol_.bodyRecords && protocol_.bodyRecords->stage == stage_; }

  SceneConfig scene_;
  Protocol protocol_;
  World world_;
  std::size_t stage_ = 0;
  long stageStartStep_ = 0;
  long clockStartStep_ = kNoClock;
  std::vector<std::uint32_t> drivenTags_;
  std::vector<std::optional<DrivenVelocity>> steered_;  ///< by index of drivenTags_ (steerDriven)
  std::vector<Vec2> placedSizes_;  ///< width and thickness of each body placed by level_and_place
  std::vector<std::uint32_t> depositFirstTags_;
  std::vector<DrivenBodyRecord> records_;
  double recordStartY_ = 0.0;
  double recordStartTime_ = std::numeric_limits<double>::quiet_NaN();
  RotationReference rotationReference_;
  BedReport bed_;
  HeldState held_;
  double wallSeconds_ = 0.0;
  std::vector<std::uint64_t> outputMarks_;
  std::vector<std::string> log_;
  RecordObserver observer_;
  PhaseTime* recordTime_ = nullptr;  ///< setProfile
  bool settingsChanged_ = false;
};

}  // namespace polydem
