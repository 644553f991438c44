#include "io/presets.hpp"

#include "io/config_toml.hpp"

namespace polydem {
namespace {

// The paper's setup (section "Setup"): ~12000 grains, plate 0.4 x 0.02 m at 0.75 m depth
// and 26.7 % of the bed height, mu = 0.5, v_plate = 0.01 m/s for 20 s. The defaults are
// these but for the box width and the grain counts, which the paper does not give exactly
// and which are set from a measured deposition (docs/deposition.md, "The paper preset's
// bed").
constexpr const char* kPaper =
    R"(# The paper's setup. In a 1 m box, 3250 + 8900 grains of the ellipse rule settle at a
# packing fraction of 0.859 into a bed 0.985 m high with the plate 0.716 m deep at 27.3 %;
# the paper's "3000, then ~9000" would put the plate at about 25 % (flattening removes some
# 130 grains), and 0.96 m of width lifts the surface to the paper's depth.
[run]
preset = "paper"
[box]
width = 0.96
[deposition]
grains_below = 3250
grains_above = 8900
)";

constexpr const char* kHalf =
    R"(# The paper's grains, contact law and plate speed with the geometry halved: plate 0.2 x
# 0.01 m (20 grain diameters), the grain counts by 1/4 so that the plate sits at about half
# the paper's depth, and 10 s of pull (dh = 0.1 m, the paper's 0.2 m halved). About 1.2e10
# particle-steps of pull: about 40 minutes on two cores. The smallest bed on which the
# paper's three phases and its sampling boxes (>= 20 grains) appear.
[run]
preset = "half"
[box]
width = 0.48
height = 1.5
[plate]
width = 0.2
thickness = 0.01
[deposition]
grains_below = 812
grains_above = 2225
[pull]
duration = 10.0
[output]
checkpoint_interval = 0.5
snapshot_interval = 0.5
[analysis]
# The paper's boxes halved (0.05 m, 5 grain diameters) held 17-36 grains in box 1, the
# dilating one; 0.06 m lifts its fewest to >= 20 (area x 1.44).
box_side = 0.06
)";

constexpr const char* kDefault =
    R"(# The paper's grains and contact law with the geometry scaled by 1/5 (box 0.2 m, plate
# 0.08 m; grain counts by 1/25), pulled at 0.02 m/s, the top of the paper's
# rate-independent range, over 0.04 m = the paper's 0.2 m scaled. About 5e8 particle-steps:
# within 5 minutes on two cores, deposition included.
[run]
preset = "default"
[box]
width = 0.2
height = 0.7
[plate]
width = 0.08
thickness = 0.01
velocity = 0.02
[deposition]
grains_below = 120
grains_above = 360
max_settle_time = 1.5  # each stage settles in about 0.9 s
relax_time = 0.02
[pull]
duration = 2.0
record_interval = 0.002
[output]
checkpoint_interval = 0.25
snapshot_interval = 0.25
)";

constexpr const char* kTiny =
    R"(# A few hundred grains with a softer contact law (Y = 1e8 N/m, so dt can be 5e-6 s) and a
# short pull: the whole job in seconds, for tests and checks.
[run]
preset = "tiny"
[contact]
youngs_modulus = 1e8
[time]
dt = 5e-6
[broadphase]
skin = 1e-3
[box]
width = 0.12
height = 0.5
[plate]
width = 0.05
thickness = 0.01
velocity = 0.02
[deposition]
grains_below = 60
grains_above = 180
max_settle_time = 1.5  # each stage settles in about 0.8-0.95 s
relax_time = 0.01
[pull]
duration = 0.25
record_interval = 0.0025
[output]
checkpoint_interval = 0.05
snapshot_interval = 0.05
)";

}  // namespace

std::vector<PresetInfo> presets() {
  return {
      {"tiny",
       "240 grains, soft contacts (Y = 1e8 N/m), 5 mm of pull: 15 seconds, for tests and checks; none of the "
       "paper's physics",
       kTiny},
      {"default",
       "smoke test: 480 grains, the paper's physics with the geometry scaled by 1/5, too small for its "
       "phases (sampling boxes of 0-12 grains): about 1.5 minutes on 2 cores",
       kDefault},
      {"half",
       "the paper's physics with the geometry halved: ~3000 grains, box 0.48 m, plate 0.2 x 0.01 m at ~0.37 "
       "m depth, 10 s at 0.01 m/s. Scaled by 0.5 with the plate: box, plate, depth, pull distance, steps "
       "I-V, the fit range, the alpha_stable threshold and box c. Not scaled: the grains (the plate is 20 "
       "diameters, not 40), time step, contact law and plate speed; boxes 1-3 are 0.06 m, not 0.05, so that "
       "each holds >= 20 grains. Measured at mu = 0.5: peak at dh = 2.9 mm (scaled step II: 5 mm), 1->2 "
       "at 6.2 mm, 2->3 at 31.5 mm (before scaled step IV, 37.5 mm): the phases come earlier than the "
       "plate's scaling puts them. About 40 minutes on 2 cores",
       kHalf},
      {"paper",
       "the paper's setup: ~12000 grains (3250 + 8900), 0.96 m box, plate 0.4 x 0.02 m, mu = 0.5, 20 s at "
       "0.01 m/s: about 3.1 hours on 2 cores",
       kPaper},
  };
}

std::optional<PulloutConfig> presetConfig(const std::string& name) {
  for (const PresetInfo& preset : presets())
    if (preset.name == name) return parseConfig(preset.overrides, "preset " + name, PulloutConfig{});
  return std::nullopt;
}

}  // namespace polydem
