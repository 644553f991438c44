// Numerical blow-ups of a run, a pullout or a scene: what went wrong, and the setting
// most likely at fault.
//
// The checks (World::findNumericalProblem: a non-finite state, an overlap above the
// overlap limit; here: a grain outside the box, where there is one) say *what* happened,
// with the step, the tags and the values. The diagnosis then names one setting, from the
// evidence in this order:
//   the overlap limit    below what a settled bed overlaps (~0.1 %) and the offending
//                        overlap is small: nothing blew up
//   the driven speed     the pulled body moves more than 1 % of the smallest grain
//                        radius per step: the bed cannot follow it (pullout)
//   the wall thickness   walls thinner than the smallest grain radius: grains pass
//                        through them, and the length l of the contact law (to the
//                        wall's centre) gets tiny, the force huge (pullout)
//   the time step        otherwise, as usual: too large for the contact stiffness
//                        (dt against sqrt(m_min / Y))
// each named by the key its run's file spells (BlowUpSettings), with whether `polydem
// resume --set` can change it (time step, contact law, limit) or a new run is needed.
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

/// A setting the diagnosis may name: its key as the run's file spells it, and its value.
struct NamedSetting {
  std::string key;
  double value = 0.0;
};

/// What the diagnosis reads, each setting under its own key: a pullout's ("time.dt") and
/// a scene's ("scene.dt") alike. The box and the driven speed are the pullout's; an empty
/// key leaves that check out.
struct BlowUpSettings {
  NamedSetting timeStep;
  NamedSetting maxOverlapFraction;
  NamedSetting youngModulus;    ///< the stiffest contact law's
  NamedSetting wallThickness;   ///< the box's walls (m); with boxWidth and boxHeight
  double boxWidth = 0.0;        ///< inner width (m): a grain beyond a wall left the box
  double boxHeight = 0.0;       ///< wall height (m): a grain above twice it left the box
  NamedSetting drivenVelocity;  ///< the pulled body's speed (m/s), checked while `pulling`
  bool pulling = false;
  double smallestRadius = 0.0;  ///< of the grains (m), for the driven speed and the walls
  double meanRadius = 0.0;      ///< of the grains (m), for a wall thickness to suggest
  /// Words added to the time step's reason (a scene's bodies may start overlapping).
  std::string timeStepAlso;
};

/// A pullout's settings for the diagnosis; `pulling` while the plate is pulled.
BlowUpSettings blowUpSettingsOf(const PulloutConfig& config, bool pulling);

/// The first blow-up in `world`, diagnosed; false (empty `what`) when there is none.
BlowUp findBlowUp(const World& world, const BlowUpSettings& settings);

}  // namespace polydem
