// A protocol: what happens to a scene, as a closed list of stage kinds run in order by
// one ScenarioRun (scenario/scenario_run.hpp), and the measurements it schedules.
//
// Stage kinds:
//   deposit          random grains of the paper's kind dropped in rows into [left, right]
//                    from a height (absolute, or the top of a driven body plus a gap) and
//                    settled under gravity by a kinetic-energy criterion, capped in time;
//                    an unsettled deposit holds the run unless allowed to go on
//   level_and_place  the surface of the grains in [left, right] levelled at its lowest
//                    column (grains reaching above it removed) and a rectangle laid on it,
//                    centred, as a new driven body: held, or free (moving under gravity
//                    and contacts) until a drive stage drives it
//   set_friction     the friction coefficient of every contact law changed
//   hold             time passes with the driven bodies at rest (a free one moves on)
//   drive            time passes with driven bodies moving by their velocity tables
//                    (scene time from the stage's start); a free body it moves is driven
//                    from the stage's start on
// The instant kinds (level_and_place, set_friction) take no step. The scene's clock (the
// tables of a scene run, its duration) starts with the first hold or drive stage.
//
// Measurements scheduled by the protocol, besides those of the run's own tables:
//   body records     the force on one driven body and its contacts, at the start of one
//                    drive stage and every `interval` of it (and at its end); the grains'
//                    angles at that start are the rotation reference
//   bed report       the deposited bed measured at the end of the deposits (surface,
//                    packing, the depth of a driven body below the surface)
// Rejected: recorders as callbacks registered at run time: a protocol is data, written to
// and read from scene files and rebuilt on a resume, so its schedule must be data too.
#pragma once

#include "geometry/convex_polygon.hpp"
#include "scenario/piecewise_table.hpp"

#include <polydem/vec2.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace polydem {

/// What a deposit's settle criterion measures.
enum class SettleMeasure : std::uint8_t {
  EnergyPerGrain = 0,  ///< kinetic energy per dynamic body (J per metre of depth)
  EnergyRatio = 1,     ///< kinetic energy / (M g r_mean): M all dynamic mass, r_mean the deposit's
};

struct DepositStage {
  int grains = 100;
  std::int64_t seed = 1;
  std::int64_t firstIndex = 0;  ///< grain i gets shape stream firstIndex + i
  GrainShapeSettings shape;
  double left = 0.0;    ///< m
  double right = 0.1;   ///< m
  double bottom = 0.0;  ///< m, lower edge of the first row (unless onTopOfDriven >= 0)
  /// >= 0: the rows start `gap` above the top of this driven body (index in the run's
  /// driven bodies: the scene's, then those placed by level_and_place).
  int onTopOfDriven = -1;
  double gap = 1e-4;  ///< m, clearance between the loose grains
  std::uint32_t material = 0;
  SettleMeasure measure = SettleMeasure::EnergyPerGrain;
  double settleThreshold = 1e-6;  ///< settled below this value of the measure
  double maxSettleTime = 1.0;     ///< s (simulated)
  bool allowUnsettled = true;     ///< go on after max_settle_time; false: the run is held
};

struct LevelAndPlaceStage {
  double left = 0.0;         ///< m, the levelled region
  double right = 0.1;        ///< m
  double columnWidth = 0.0;  ///< m, the surface's columns (their count: whole columns in the region, >= 1)
  double width = 0.04;       ///< m, the rectangle laid on the level
  double thickness = 0.002;  ///< m
  std::uint32_t material = 0;
  /// The rectangle is a rigid body under gravity and its contacts (its material's density)
  /// until a drive stage drives it; false: it is held where it was laid.
  bool free = false;
};

struct SetFrictionStage {
  double friction = 0.5;
};

struct HoldStage {
  double duration = 0.0;  ///< s
};

/// A driven body's motion during a drive stage.
struct DrivenMotion {
  std::uint32_t driven = 0;                ///< index in the run's driven bodies
  PiecewiseTable<Vec2> velocity;           ///< m/s of the centroid, at stage time
  PiecewiseTable<double> angularVelocity;  ///< rad/s
};

struct DriveStage {
  double duration = 0.0;  ///< s
  std::vector<DrivenMotion> motions;
  bool restAtEnd = false;  ///< the driven bodies stopped when the stage ends
};

using ProtocolStage = std::variant<DepositStage, LevelAndPlaceStage, SetFrictionStage, HoldStage, DriveStage>;

/// Records of one driven body during one drive stage (pullout.csv's rows).
struct BodyRecordSchedule {
  std::uint32_t stage = 0;   ///< index of the drive stage
  std::uint32_t driven = 0;  ///< index of the driven body
  double interval = 0.01;    ///< s between records
};

/// The bed report, measured at the end of the last deposit stage.
struct BedReportSchedule {
  double left = 0.0;  ///< m, the bed's region
  double right = 0.1;
  double columnWidth = 0.0;  ///< m, as level_and_place's
  std::uint32_t driven = 0;  ///< the buried body (its depth below the surface); placed by level_and_place
};

struct Protocol {
  std::vector<ProtocolStage> stages;
  std::optional<BodyRecordSchedule> bodyRecords;
  std::optional<BedReportSchedule> bedReport;
  bool energyLedger = false;  ///< the energy ledger runs from the scene's clock start on
};

/// The stage kind's name, as scene files spell it.
const char* stageKindName(const ProtocolStage& stage);

inline bool isInstant(const ProtocolStage& stage) {
  return std::holds_alternative<LevelAndPlaceStage>(stage) || std::holds_alternative<SetFrictionStage>(stage);
}
inline bool isClocked(const ProtocolStage& stage) {
  return std::holds_alternative<HoldStage>(stage) || std::holds_alternative<DriveStage>(stage);
}

}  // namespace polydem
