#include "scenario/blow_up.hpp"

#include "scenario/time_step.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace polydem {
namespace {

std::string number(double value) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.6g", value);
  return text;
}

/// A setting's value as run.toml writes it (the shortest text that reads back as the
/// same double), so that the message shows the number to look for in the file.
std::string settingNumber(double value) {
  char text[40];
  const auto [end, error] = std::to_chars(text, text + sizeof(text), value);
  return std::string(text, error == std::errc() ? end : text);
}

/// The first grain whose centre is outside the box (beyond a wall's outer face, or
/// above twice the wall height), as words; "" if none or without a box.
std::string grainOutsideTheBox(const World& world, const BlowUpSettings& settings) {
  if (settings.wallThickness.key.empty()) return "";
  const double t = settings.wallThickness.value;
  for (std::uint32_t tag : world.grainTags()) {
    const BodyState b = world.body(tag);
    const bool belowOrBeside = b.position.x < -t || b.position.x > settings.boxWidth + t || b.position.y < -t;
    const bool above = b.position.y > 2.0 * settings.boxHeight;
    if (!belowOrBeside && !above) continue;
    char text[320];
    std::snprintf(text, sizeof(text),
                  "step %ld (t = %.6g s): grain %u left the box at (%g, %g) m with velocity (%g, %g) m/s",
                  world.stepCount(), world.time(), tag, b.position.x, b.position.y, b.velocity.x,
                  b.velocity.y);
    return text;
  }
  return "";
}

/// The diagnosis names `setting` as the one at fault.
void blame(BlowUp& blowUp, const NamedSetting& setting) {
  blowUp.setting = setting.key;
  blowUp.settingValue = settingNumber(setting.value);
}

}  // namespace

BlowUpSettings blowUpSettingsOf(const PulloutConfig& config, bool pulling) {
  BlowUpSettings s;
  s.timeStep = {"time.dt", config.time.dt};
  s.maxOverlapFraction = {"health.max_overlap_fraction", config.health.maxOverlapFraction};
  s.youngModulus = {"contact.youngs_modulus", config.contact.normal.youngModulus};
  s.wallThickness = {"box.wall_thickness", config.box.wallThickness};
  s.boxWidth = config.box.width;
  s.boxHeight = config.box.height;
  s.drivenVelocity = {"plate.velocity", config.plate.velocity};
  s.pulling = pulling;
  s.smallestRadius = config.grains.meanRadius * (1.0 - config.grains.radiusSpread);
  s.meanRadius = config.grains.meanRadius;
  return s;
}

BlowUp findBlowUp(const World& world, const BlowUpSettings& settings) {
  BlowUp blowUp;
  blowUp.step = world.stepCount();
  blowUp.time = world.time();
  const NumericalProblem problem = world.findNumericalProblem(settings.maxOverlapFraction.value);
  blowUp.what = problem ? problem.description : grainOutsideTheBox(world, settings);
  if (blowUp.what.empty()) return blowUp;

  double lightest = std::numeric_limits<double>::infinity();
  for (std::uint32_t tag : world.grainTags()) lightest = std::min(lightest, world.body(tag).mass);
  const double smallestRadius = settings.smallestRadius;
  const double drivenStep = std::abs(settings.drivenVelocity.value) * settings.timeStep.value;

  // Nothing blew up: the limit is stricter than what a settled bed overlaps.
  if (problem.kind == NumericalProblem::Kind::Overlap && settings.maxOverlapFraction.value < 0.01 &&
      problem.overlapFraction < 0.05) {
    blame(blowUp, settings.maxOverlapFraction);
    blowUp.reason =
        "the limit is below the overlaps of a settled bed (about 0.1 % of a grain's area); this one, " +
        number(100.0 * problem.overlapFraction) + " %, is no sign of a blow-up";
    blowUp.suggestedValue = "0.2";
    return blowUp;
  }
  if (!settings.drivenVelocity.key.empty() && settings.pulling && drivenStep > 0.01 * smallestRadius) {
    blame(blowUp, settings.drivenVelocity);
    blowUp.reason =
        "the plate moves " + number(drivenStep) + " m per step, " +
        number(100.0 * drivenStep / smallestRadius) +
        " % of the smallest grain radius: the grains cannot follow it (the paper pulls at 0.01 m/s)";
    blowUp.suggestedValue = number(std::copysign(0.01, settings.drivenVelocity.value));
    blowUp.changeableOnResume = false;
    return blowUp;
  }
  if (!settings.wallThickness.key.empty() && settings.wallThickness.value < smallestRadius) {
    blame(blowUp, settings.wallThickness);
    blowUp.reason =
        "walls thinner than the smallest grain radius (" + number(smallestRadius) +
        " m) are unsafe: a grain can pass through them, and the contact law's length l, measured to "
        "the wall's centre just under its surface, becomes tiny, so the contact force explodes";
    blowUp.suggestedValue = number(std::max(4.0 * settings.meanRadius, 0.01));
    blowUp.changeableOnResume = false;
    return blowUp;
  }
  const double dt = settings.timeStep.value;
  const double bound = stableTimeStep(lightest, settings.youngModulus.value);
  blame(blowUp, settings.timeStep);
  blowUp.reason = "the time step is too large for " + settings.youngModulus.key + " = " +
                  number(settings.youngModulus.value) + " N/m: dt is " + number(dt / bound) +
                  " x sqrt(m_min / Y) = " + number(bound) +
                  " s for the lightest grain (m_min = " + number(lightest) + " kg)" + settings.timeStepAlso;
  blowUp.suggestedValue = number(0.5 * dt);
  return blowUp;
}

}  // namespace polydem
