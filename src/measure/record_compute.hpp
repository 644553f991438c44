// A measurement made at a driven body's records: a compute with its own trigger
// (measure/trigger.hpp), reading the World and filling the record or a table of its own.
// The computes of a run are listed in order in RecordMeasurements
// (measure/record_measurements.hpp); a new measurement is one class here and one line
// there (ARCHITECTURE.md, "Recipe: a new measurement").
#pragma once

#include "measure/trigger.hpp"
#include "scenario/rotation_reference.hpp"
#include "scenario/scenario_run.hpp"
#include "world/world.hpp"

#include <cstdint>
#include <string_view>

namespace polydem {

/// What a compute sees at a record.
struct RecordContext {
  const World& world;
  std::uint32_t body;                 ///< tag of the recorded driven body (the plate)
  DrivenBodyRecord& record;           ///< the record being taken (its force, dh and time are set)
  double friction;                    ///< the grains' friction coefficient now, from the World's contact law
  double bodyVelocity;                ///< m/s, the recorded body's prescribed vertical velocity now
  const RotationReference* rotation;  ///< the grains' angles at the pull's start; may be null
};

class RecordCompute {
 public:
  virtual ~RecordCompute() = default;
  virtual std::string_view name() const = 0;
  virtual const Trigger& trigger() const = 0;
  /// Called once per mark the trigger fired at this record.
  virtual void compute(const RecordContext& context, const TriggerMark& mark) = 0;
};

}  // namespace polydem
