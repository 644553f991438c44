// The colour maps (colour_map.hpp): each a few colour stops (viridis and ColorBrewer's RdBu
// sampled, the paper's key of v_y), interpolated linearly per channel; a diverging or
// co-moving map is two three-stop halves that meet at the centre value.
#include "figures/colour_map.hpp"

#include <algorithm>
#include <array>
#include <cstddef>

namespace polydem {
namespace {

// Viridis sampled at 9 points (matplotlib's _viridis_data at 0, 1/8, ..., 1).
constexpr std::array<Rgb, 9> kViridis{{{0.267004, 0.004874, 0.329415},
                                       {0.277018, 0.185228, 0.489898},
                                       {0.229739, 0.322361, 0.545706},
                                       {0.172719, 0.448791, 0.557885},
                                       {0.127568, 0.566949, 0.550556},
                                       {0.157851, 0.683765, 0.501686},
                                       {0.369214, 0.788888, 0.382914},
                                       {0.678489, 0.863742, 0.189503},
                                       {0.993248, 0.906157, 0.143936}}};

// Blue-white-red (ColorBrewer RdBu ends, white centre).
constexpr Rgb kBlue{0.020, 0.188, 0.380};
constexpr Rgb kLightBlue{0.263, 0.576, 0.765};
constexpr Rgb kWhite{1.0, 1.0, 1.0};
constexpr Rgb kLightRed{0.839, 0.376, 0.302};
constexpr Rgb kRed{0.404, 0.0, 0.122};
// The paper's key of v_y: blue (down or slower), green (with the plate), yellow (faster).
constexpr Rgb kCoMovingSlow{0.129, 0.4, 0.675};
constexpr Rgb kCoMovingSlower{0.3, 0.6, 0.85};
constexpr Rgb kCoMovingGreen{0.2, 0.63, 0.17};
constexpr Rgb kCoMovingFaster{0.7, 0.84, 0.2};
constexpr Rgb kCoMovingFast{0.99, 0.85, 0.1};

Rgb mix(Rgb a, Rgb b, double t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

/// t in [0, 1] along three stops: a (0), b (0.5), c (1).
Rgb threeStops(Rgb a, Rgb b, Rgb c, double t) {
  return t < 0.5 ? mix(a, b, 2.0 * t) : mix(b, c, 2.0 * t - 1.0);
}

}  // namespace

Rgb colourOf(ColourMap map, double value, double valueMin, double valueMax, double centre) {
  if (!(valueMax > valueMin)) {
    valueMax = valueMin + 1.0;
  }
  value = std::clamp(value, valueMin, valueMax);
  if (map == ColourMap::Sequential) {
    const double t = (value - valueMin) / (valueMax - valueMin);
    const double scaled = t * static_cast<double>(kViridis.size() - 1);
    const auto i = std::min(static_cast<std::size_t>(scaled), kViridis.size() - 2);
    return mix(kViridis[i], kViridis[i + 1], scaled - static_cast<double>(i));
  }
  centre = std::clamp(centre, valueMin, valueMax);
  const bool coMoving = map == ColourMap::CoMoving;
  if (value <= centre) {
    const double t = centre > valueMin ? (centre - value) / (centre - valueMin) : 0.0;
    return coMoving ? threeStops(kCoMovingGreen, kCoMovingSlower, kCoMovingSlow, t)
                    : threeStops(kWhite, kLightBlue, kBlue, t);
  }
  const double t = valueMax > centre ? (value - centre) / (valueMax - centre) : 0.0;
  return coMoving ? threeStops(kCoMovingGreen, kCoMovingFaster, kCoMovingFast, t)
                  : threeStops(kWhite, kLightRed, kRed, t);
}

}  // namespace polydem
