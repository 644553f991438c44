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
/// above twice the wall height), as words; "" if none.
std::string grainOutsideTheBox(const World& world, const PulloutConfig& config) {
  const double t = config.box.wallThickness;
  for (std::uint32_t tag : world.tags()) {
    const BodyState b = world.body(tag);
    if (b.motion != Motion::Dynamic) continue;
    const bool belowOrBeside = b.position.x < -t || b.position.x > config.box.width + t || b.position.y < -t;
    const bool above = b.position.y > 2.0 * config.box.height;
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

}  // namespace

BlowUp findBlowUp(const World& world, const PulloutConfig& config, const BlowUpContext& context) {
  BlowUp blowUp;
  blowUp.step = world.stepCount();
  blowUp.time = world.time();
  const NumericalProblem problem = world.findNumericalProblem(config.health.maxOverlapFraction);
  blowUp.what = problem ? problem.description : grainOutsideTheBox(world, config);
  if (blowUp.what.empty()) return blowUp;

  double lightest = std::numeric_limits<double>::infinity();
  for (std::uint32_t tag : world.tags()) {
    const BodyState b = world.body(tag);
    if (b.motion == Motion::Dynamic) lightest = std::min(lightest, b.mass);
  }
  const double smallestRadius = config.grains.meanRadius * (1.0 - config.grains.radiusSpread);
  const double plateStep = std::abs(config.plate.velocity) * config.time.dt;

  // Nothing blew up: the limit is stricter than what a settled bed overlaps.
  if (problem.kind == NumericalProblem::Kind::Overlap && config.health.maxOverlapFraction < 0.01 &&
      problem.overlapFraction < 0.05) {
    blowUp.setting = "health.max_overlap_fraction";
    blowUp.settingValue = settingNumber(config.health.maxOverlapFraction);
    blowUp.reason =
        "the limit is below the overlaps of a settled bed (about 0.1 % of a grain's area); this one, " +
        number(100.0 * problem.overlapFraction) + " %, is no sign of a blow-up";
    blowUp.suggestedValue = "0.2";
    return blowUp;
  }
  if (context.pulling && plateStep > 0.01 * smallestRadius) {
    blowUp.setting = "plate.velocity";
    blowUp.settingValue = settingNumber(config.plate.velocity);
    blowUp.reason =
        "the plate moves " + number(plateStep) + " m per step, " +
        number(100.0 * plateStep / smallestRadius) +
        " % of the smallest grain radius: the grains cannot follow it (the paper pulls at 0.01 m/s)";
    blowUp.suggestedValue = number(std::copysign(0.01, config.plate.velocity));
    blowUp.changeableOnResume = false;
    return blowUp;
  }
  if (config.box.wallThickness < smallestRadius) {
    blowUp.setting = "box.wall_thickness";
    blowUp.settingValue = settingNumber(config.box.wallThickness);
    blowUp.reason =
        "walls thinner than the smallest grain radius (" + number(smallestRadius) +
        " m) are unsafe: a grain can pass through them, and the contact law's length l, measured to "
        "the wall's centre just under its surface, becomes tiny, so the contact force explodes";
    blowUp.suggestedValue = number(std::max(4.0 * config.grains.meanRadius, 0.01));
    blowUp.changeableOnResume = false;
    return blowUp;
  }
  const double bound = stableTimeStep(lightest, config.contact.normal.youngModulus);
  blowUp.setting = "time.dt";
  blowUp.settingValue = settingNumber(config.time.dt);
  blowUp.reason = "the time step is too large for contact.youngs_modulus = " +
                  number(config.contact.normal.youngModulus) + " N/m: dt is " +
                  number(config.time.dt / bound) + " x sqrt(m_min / Y) = " + number(bound) +
                  " s for the lightest grain (m_min = " + number(lightest) + " kg)";
  blowUp.suggestedValue = number(0.5 * config.time.dt);
  return blowUp;
}

}  // namespace polydem
