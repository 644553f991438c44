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
//   hold             (RelaxStage, the relax stage) time passes with the driven bodies at
//                    rest (a free one moves on)
//   drive            time passes with driven bodies moving by their velocity tables
//                    (scene time from the stage's start); a free body it moves is driven
//                    from the stage's start on
// The instant kinds (level_and_place, set_friction) take no step. The scene's clock (the
// tables of a scene run, its duration) starts with the first relax or drive stage.
//
// Each kind declares its name as scene files spell it (kName) and how it passes time
// (kTiming); code that decides by kind does so with std::visit, through these
// declarations or over an Overloaded set of one case per kind, so that a kind left out
// does not compile (where most kinds have nothing to add, a default case says so). A
// question about one kind's data (is stage k a drive, and what does it move?) stays a
// std::get_if: the other kinds have no answer to give there.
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

#include "scenario/deposit_settings.hpp"
#include "scenario/piecewise_table.hpp"

#include <polydem/vec2.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace polydem {

/// How a stage kind passes time.
enum class StageTiming : std::uint8_t {
  Settling,  ///< steps until a settle criterion holds, before the scene's clock (deposit)
  Instant,   ///< takes no step: the next stage begins at once
  Clocked,   ///< lasts its `duration` (s) on the scene's clock
};

struct DepositStage {
  static constexpr const char* kName = "deposit";
  static constexpr StageTiming kTiming = StageTiming::Settling;
  /// The grains, the rows and the settle criterion; its bottom is where the rows start
  /// unless onTopOfDriven >= 0.
  DepositSettings settings;
  /// >= 0: the rows start `settings.gap` above the top of this driven body (index in the
  /// run's driven bodies: the scene's, then those placed by level_and_place).
  int onTopOfDriven = -1;
};

struct LevelAndPlaceStage {
  static constexpr const char* kName = "level_and_place";
  static constexpr StageTiming kTiming = StageTiming::Instant;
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
  static constexpr const char* kName = "set_friction";
  static constexpr StageTiming kTiming = StageTiming::Instant;
  double friction = 0.5;
};

/// The relax stage: time passes with the driven bodies at rest (scene files call its
/// kind "hold"; the pullout's deposition.relax_time).
struct RelaxStage {
  static constexpr const char* kName = "hold";
  static constexpr StageTiming kTiming = StageTiming::Clocked;
  double duration = 0.0;  ///< s
};

/// A driven body's motion during a drive stage.
struct DrivenMotion {
  std::uint32_t driven = 0;                ///< index in the run's driven bodies
  PiecewiseTable<Vec2> velocity;           ///< m/s of the centroid, at stage time
  PiecewiseTable<double> angularVelocity;  ///< rad/s
};

struct DriveStage {
  static constexpr const char* kName = "drive";
  static constexpr StageTiming kTiming = StageTiming::Clocked;
  double duration = 0.0;  ///< s
  std::vector<DrivenMotion> motions;
  bool restAtEnd = false;  ///< the driven bodies stopped when the stage ends
};

using ProtocolStage =
    std::variant<DepositStage, LevelAndPlaceStage, SetFrictionStage, RelaxStage, DriveStage>;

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

/// The overload set of a std::visit over the stage kinds, one callable per kind:
/// std::visit(Overloaded{[](const DepositStage&) {...}, ...}, stage).
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

/// Calls `f(std::type_identity<Kind>{})` for every stage kind, in the order of ProtocolStage.
template <class F>
void forEachStageKind(F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (f(std::type_identity<std::variant_alternative_t<I, ProtocolStage>>{}), ...);
  }
  (std::make_index_sequence<std::variant_size_v<ProtocolStage>>{});
}

/// The stage kind's name, as scene files spell it.
inline const char* stageKindName(const ProtocolStage& stage) {
  return std::visit([](const auto& s) { return std::remove_cvref_t<decltype(s)>::kName; }, stage);
}

/// A stage of the kind that scene files call `name`, with its defaults; nullopt when no
/// kind has that name.
inline std::optional<ProtocolStage> stageOfKind(const std::string& name) {
  std::optional<ProtocolStage> stage;
  forEachStageKind([&](auto kind) {
    using Kind = typename decltype(kind)::type;
    if (name == Kind::kName) stage.emplace(Kind{});
  });
  return stage;
}

inline StageTiming stageTiming(const ProtocolStage& stage) {
  return std::visit([](const auto& s) { return std::remove_cvref_t<decltype(s)>::kTiming; }, stage);
}
inline bool isInstant(const ProtocolStage& stage) { return stageTiming(stage) == StageTiming::Instant; }
inline bool isClocked(const ProtocolStage& stage) { return stageTiming(stage) == StageTiming::Clocked; }

/// The time a clocked stage lasts (s); 0 for a stage off the clock.
inline double clockedDuration(const ProtocolStage& stage) {
  return std::visit(
      [](const auto& s) {
        if constexpr (std::remove_cvref_t<decltype(s)>::kTiming == StageTiming::Clocked)
          return s.duration;
        else
          return 0.0;
      },
      stage);
}

}  // namespace polydem
