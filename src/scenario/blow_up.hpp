// Numerical blow-ups of a pullout run: what went wrong, and the setting most likely at
// fault.
//
// The checks (World::findNumericalProblem: a non-finite state, an overlap above
// health.max_overlap_fraction; here: a grain outside the box) say *what* happened, with
// the step, the tags and the values. The diagnosis then names one setting, from the
// evidence in this order:
//   health.max_overlap_fraction  the limit is below what a settled bed overlaps (~0.1 %)
//                                 and the offending overlap is small: nothing blew up
//   plate.velocity               the plate moves more than 1 % of the smallest grain
//                                 radius per step: the bed cannot follow it
//   box.wall_thickness           walls are thinner than the smallest grain radius: grains
//                                 pass through them, and the length l of the contact law
//                                 (to the wall's centre) gets tiny, the force huge
//   time.dt                      otherwise, as usual: the step is too large for the
//                                 contact stiffness (with dt against sqrt(m_min / Y))
// and whether the setting can be changed on `polydem resume` (time step, contact law,
// health limit) or needs a new run (the plate, the box).
// Rejected: a list of all plausible causes (the user needs one thing to try first).
#pragma once

#include "scenario/pullout_config.hpp"
#include "world/world.hpp"

#include <string>

namespace polydem {

struct BlowUp {
  long step = 0;                   ///< the step at which the check found it
  double time = 0.0;               ///< s
  std::string what;                ///< the step, the tags and the values, in words ("" = no blow-up)
  std::string setting;             ///< the key most likely at fault, e.g. "time.dt"
  std::string settingValue;        ///< its value now, as in run.toml
  std::string reason;              ///< why that key, with the numbers
  std::string suggestedValue;      ///< a value to try
  bool changeableOnResume = true;  ///< `polydem resume --set` can change it; otherwise a new run
  explicit operator bool() const { return !what.empty(); }
};

/// The state of the run that the diagnosis needs besides the world and the settings.
struct BlowUpContext {
  bool pulling = false;  ///< the plate is being pulled
};

/// The first blow-up in `world`, diagnosed; false (empty `what`) when there is none.
BlowUp findBlowUp(const World& world, const PulloutConfig& config, const BlowUpContext& context);

}  // namespace polydem
