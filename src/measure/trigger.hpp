// When a measurement runs, as data (HOOMD-blue's Trigger is the model): at every record,
// at the pull's start (the first record at dh >= 0), or at the first record at or past
// each of a list of displacements (the paper's steps I-V). A trigger is evaluated from
// the dh of the record before (negative before the first) and of this one, so that a
// resumed run, which knows its last record's dh, fires each mark exactly once.
// Rejected: a period in steps: the records are already the measurements' clock, and a
// mark in dh is what the paper's steps are.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace polydem {

/// A mark the trigger fired at: its name and nominal dh (m); for an every-record or
/// pull-start trigger, an empty name and dh 0.
struct TriggerMark {
  std::string name;
  double dh = 0.0;
};

class Trigger {
 public:
  enum class Kind : std::uint8_t { EveryRecord, PullStart, DhCrossing };

  static Trigger everyRecord() { return Trigger(Kind::EveryRecord, {}); }
  static Trigger pullStart() { return Trigger(Kind::PullStart, {}); }
  /// At the first record at or past each mark's dh (m), in the marks' order.
  static Trigger dhCrossing(std::vector<TriggerMark> marks) {
    return Trigger(Kind::DhCrossing, std::move(marks));
  }

  Kind kind() const { return kind_; }
  const std::vector<TriggerMark>& marks() const { return marks_; }

  /// The marks fired by a record at `dh` after one at `previousDh` (< 0: no record yet).
  std::vector<TriggerMark> fired(double previousDh, double dh) const {
    switch (kind_) {
      case Kind::EveryRecord:
        return {TriggerMark{}};
      case Kind::PullStart:
        return dh >= 0.0 && previousDh < 0.0 ? std::vector<TriggerMark>{TriggerMark{}}
                                             : std::vector<TriggerMark>{};
      case Kind::DhCrossing: {
        std::vector<TriggerMark> fired;
        for (const TriggerMark& mark : marks_)
          if (dh >= mark.dh && previousDh < mark.dh) fired.push_back(mark);
        return fired;
      }
    }
    return {};
  }

 private:
  Trigger(Kind kind, std::vector<TriggerMark> marks) : kind_(kind), marks_(std::move(marks)) {}
  Kind kind_;
  std::vector<TriggerMark> marks_;
};

}  // namespace polydem
