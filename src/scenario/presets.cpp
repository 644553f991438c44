#include "scenario/presets.hpp"

namespace polydem {
namespace {

/// SPEC.md section 2: ~12000 grains in a box 1 m wide, plate 0.4 x 0.02 m at 0.75 m
/// depth and 26.7 % of the bed height, mu = 0.5, v_plate = 0.01 m/s for 20 s. The struct
/// defaults are these, but for the grain counts: the paper's "3000, then ~9000" put the
/// plate at about 25 % of the height once flattening has removed the grains above the
/// lowest column (a settled bed of these grains packs at about 0.83-0.84), so the first
/// drop is 3250 grains and the second 8900 (12150 in all), which gives the paper's depth
/// and height fraction (measured values: README, "The paper preset's bed").
RunConfig paper() {
  RunConfig c;
  c.run.preset = "paper";
  c.deposition.grainsBelow = 3250;
  c.deposition.grainsAbove = 8900;
  return c;
}

/// The paper's grains and contact law with the geometry scaled by 1/5 (box 0.2 m,
/// plate 0.08 m; grain counts by 1/25), pulled at 0.02 m/s, the top of the paper's
/// rate-independent range, over 0.04 m = the paper's 0.2 m scaled. About 5e8
/// particle-steps: within 5 minutes on two cores, deposition included.
RunConfig scaledDefault() {
  RunConfig c;
  c.run.preset = "default";
  c.box.width = 0.2;
  c.box.height = 0.7;
  c.plate.width = 0.08;
  c.plate.thickness = 0.01;
  c.plate.velocity = 0.02;
  c.deposition.grainsBelow = 120;
  c.deposition.grainsAbove = 360;
  c.deposition.maxSettleTime = 1.5;  // each stage settles in about 0.9 s
  c.deposition.relaxTime = 0.02;
  c.pull.duration = 2.0;
  c.pull.recordInterval = 0.002;
  c.output.checkpointInterval = 0.25;
  c.output.snapshotInterval = 0.25;
  return c;
}

/// A few hundred grains with a softer contact law (Y = 1e8 N/m, so dt can be 5e-6 s)
/// and a short pull: the whole job in seconds, for tests and checks.
RunConfig tiny() {
  RunConfig c;
  c.run.preset = "tiny";
  c.contact.youngModulus = 1e8;
  c.time.dt = 5e-6;
  c.broadphase.skin = 1e-3;
  c.box.width = 0.12;
  c.box.height = 0.5;
  c.plate.width = 0.05;
  c.plate.thickness = 0.01;
  c.plate.velocity = 0.02;
  c.deposition.grainsBelow = 60;
  c.deposition.grainsAbove = 180;
  c.deposition.maxSettleTime = 1.5;  // each stage settles in about 0.8-0.95 s
  c.deposition.relaxTime = 0.01;
  c.pull.duration = 0.25;
  c.pull.recordInterval = 0.0025;
  c.output.checkpointInterval = 0.05;
  c.output.snapshotInterval = 0.05;
  return c;
}

}  // namespace

std::vector<PresetInfo> presets() {
  return {
      {"tiny", "240 grains, soft contacts (Y = 1e8 N/m), 5 mm of pull: seconds, for tests and checks"},
      {"default",
       "480 grains, the paper's physics with the geometry scaled by 1/5: under 5 minutes on 2 cores"},
      {"paper",
       "the paper's setup: ~12000 grains (3250 + 8900), 1 m box, plate 0.4 x 0.02 m, mu = 0.5, 20 s at 0.01 "
       "m/s"},
  };
}

std::optional<RunConfig> presetConfig(const std::string& name) {
  if (name == "tiny") return tiny();
  if (name == "default") return scaledDefault();
  if (name == "paper") return paper();
  return std::nullopt;
}

}  // namespace polydem
