// The grains' orientations at one instant (the start of the pull), so that the
// rotation field of the paper, "cumulative rotation theta (integrated, not wrapped)",
// can be measured from it: theta(tag) = angle(tag, now) - angle(tag, reference).
//
// World's angle is integrated (theta += omega dt, never wrapped), so the difference is
// the cumulative, unwrapped turn since the reference. The absolute angle alone is not
// that field: it holds each grain's random placement angle and its spin while it fell
// and settled (tens of radians at the start of the pull).
//
// Plain sorted arrays keyed by tag (never by storage index), so the reference survives
// reorderStorage and is written to checkpoints byte for byte. Rejected: a snapshot file
// of the pull's first state as the only reference (a re-analysis of a run directory
// whose snapshots were pruned would lose it; the checkpoint always holds it).
#pragma once

#include "world/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace polydem {

struct RotationReference {
  std::vector<std::uint32_t> tags;  ///< dynamic bodies at the reference instant, ascending
  std::vector<double> angles;       ///< their angles then (rad), aligned with tags

  /// The angles of every dynamic body of `world` now.
  static RotationReference of(const World& world) {
    RotationReference r;
    std::vector<std::uint32_t> all = world.tags();
    std::sort(all.begin(), all.end());
    for (std::uint32_t tag : all) {
      const BodyState b = world.body(tag);
      if (b.motion != Motion::Dynamic) continue;
      r.tags.push_back(tag);
      r.angles.push_back(b.angle);
    }
    return r;
  }

  bool empty() const { return tags.empty(); }

  /// Rotation since the reference (rad, counter-clockwise > 0) of a body whose angle is
  /// `angleNow`; nullopt for a body the reference does not hold (walls, the plate, or
  /// any body before the reference was taken).
  std::optional<double> rotation(std::uint32_t tag, double angleNow) const {
    const auto at = std::lower_bound(tags.begin(), tags.end(), tag);
    if (at == tags.end() || *at != tag) return std::nullopt;
    return angleNow - angles[static_cast<std::size_t>(at - tags.begin())];
  }

  /// Sorted, unique tags, one finite angle each: what a checkpoint must hold.
  bool wellFormed() const {
    if (tags.size() != angles.size()) return false;
    for (std::size_t i = 1; i < tags.size(); ++i)
      if (!(tags[i - 1] < tags[i])) return false;
    return std::all_of(angles.begin(), angles.end(), [](double a) { return std::isfinite(a); });
  }
};

}  // namespace polydem
