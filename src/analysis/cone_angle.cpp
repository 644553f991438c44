// Cone side angle alpha; definitions in cone_angle.hpp.
#include "analysis/cone_angle.hpp"

#include "world/world.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace polydem {
namespace {

struct BinSum {
  double sumX = 0.0;
  double sumY = 0.0;
  std::size_t count = 0;
};

std::vector<ConeProfilePoint> toProfile(const std::map<long, BinSum>& bins) {
  std::vector<ConeProfilePoint> profile;
  profile.reserve(bins.size());
  for (const auto& [bin, sum] : bins) {
    const double n = static_cast<double>(sum.count);
    profile.push_back({bin, sum.sumX / n, sum.sumY / n, sum.count});
  }
  return profile;
}

/// Signed angle (rad) of the line from the lowest to the highest bin, + inward.
/// `inwardSign` is +1 on the left (inward = +x) and -1 on the right. `run` scales the
/// horizontal run (1: the mean line, 2: the surface estimate 2 mean - c).
double sideAngle(const std::vector<ConeProfilePoint>& profile, double inwardSign, double run) {
  const ConeProfilePoint& low = profile.front();
  const ConeProfilePoint& high = profile.back();
  return std::atan2(inwardSign * run * (high.meanX - low.meanX), high.meanY - low.meanY);
}

/// The same for the outermost corners (edge variant); `run` is always 1.
double edgeAngle(const std::vector<ConeEdgePoint>& profile, double inwardSign) {
  const ConeEdgePoint& low = profile.front();
  const ConeEdgePoint& high = profile.back();
  return std::atan2(inwardSign * (high.x - low.x), high.y - low.y);
}

/// The main text's reading of one side: from the plate's upper corner (cornerX, topY)
/// to the highest bin's mean, + inward.
double plateCornerAngle(const ConeProfilePoint& highest, double cornerX, double topY, double inwardSign) {
  return std::atan2(inwardSign * (highest.meanX - cornerX), highest.meanY - topY);
}

constexpr double kDegrees = 180.0 / std::numbers::pi;

}  // namespace

ConeAngleResult computeConeAngle(const std::vector<ConeGrain>& grains,
                                 const std::vector<ConeContact>& contacts, const ConePlate& plate,
                                 const ConeAngleSettings& settings) {
  if (!(settings.binHeight > 0.0) || !std::isfinite(settings.binHeight))
    throw std::invalid_argument("cone angle: binHeight must be positive and finite");
  if (!(settings.velocityTolerance >= 0.0) || !std::isfinite(settings.velocityTolerance))
    throw std::invalid_argument("cone angle: velocityTolerance must be >= 0 and finite");

  ConeAngleResult result;

  // Steps 1 and 2: above the plate, co-moving. candidate[tag] = index into grains.
  std::unordered_map<std::uint32_t, std::size_t> candidate;
  std::unordered_set<std::uint32_t> seen;
  seen.reserve(grains.size());
  candidate.reserve(grains.size());
  const double slowest = plate.velocityY - settings.velocityTolerance;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const ConeGrain& g = grains[i];
    if (g.tag == plate.tag)
      throw std::invalid_argument("cone angle: grain has the plate's tag " + std::to_string(g.tag));
    if (!seen.insert(g.tag).second)
      throw std::invalid_argument("cone angle: duplicate grain tag " + std::to_string(g.tag));
    if (!(g.centroid.y >= plate.topY)) continue;
    ++result.grainsAbovePlate;
    if (!(g.velocity.y >= slowest)) continue;
    candidate.emplace(g.tag, i);
  }
  result.grainsCoMoving = candidate.size();

  // Step 3: force path to the plate, breadth-first over contacts among the candidates.
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> neighbours;
  std::vector<std::uint32_t> frontier;
  for (const ConeContact& c : contacts) {
    const bool aIsPlate = c.tagA == plate.tag;
    const bool bIsPlate = c.tagB == plate.tag;
    const bool aCandidate = candidate.contains(c.tagA);
    const bool bCandidate = candidate.contains(c.tagB);
    if (aIsPlate && bCandidate) frontier.push_back(c.tagB);
    if (bIsPlate && aCandidate) frontier.push_back(c.tagA);
    if (aCandidate && bCandidate) {
      neighbours[c.tagA].push_back(c.tagB);
      neighbours[c.tagB].push_back(c.tagA);
    }
  }
  std::unordered_set<std::uint32_t> kept;
  kept.reserve(candidate.size());
  std::vector<std::uint32_t> queue;
  for (const std::uint32_t tag : frontier)
    if (kept.insert(tag).second) queue.push_back(tag);
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const auto it = neighbours.find(queue[head]);
    if (it == neighbours.end()) continue;
    for (const std::uint32_t next : it->second)
      if (kept.insert(next).second) queue.push_back(next);
  }
  result.keptTags = std::move(queue);
  std::sort(result.keptTags.begin(), result.keptTags.end());
  result.grainsKept = result.keptTags.size();

  // Step 4: corners by height bin, per side.
  std::map<long, BinSum> leftBins;
  std::map<long, BinSum> rightBins;
  std::map<long, ConeEdgePoint> leftEdge;
  std::map<long, ConeEdgePoint> rightEdge;
  for (const std::uint32_t tag : result.keptTags) {
    const ConeGrain& g = grains[candidate.at(tag)];
    for (const Vec2 corner : g.shape.vertices) {
      if (!std::isfinite(corner.x) || !std::isfinite(corner.y))
        throw std::invalid_argument("cone angle: grain " + std::to_string(tag) + " has a non-finite corner");
      if (corner.x == plate.centreX) continue;
      const double level = std::floor((corner.y - plate.topY) / settings.binHeight);
      const long bin = level <= 0.0 ? 0L : static_cast<long>(level);
      const bool left = corner.x < plate.centreX;
      BinSum& sum = (left ? leftBins : rightBins)[bin];
      sum.sumX += corner.x;
      sum.sumY += corner.y;
      ++sum.count;
      // Outermost: further from the centre, or as far and lower (a fixed tie rule).
      auto [it, added] =
          (left ? leftEdge : rightEdge).try_emplace(bin, ConeEdgePoint{bin, corner.x, corner.y});
      const double outward = left ? it->second.x - corner.x : corner.x - it->second.x;
      if (!added && (outward > 0.0 || (outward == 0.0 && corner.y < it->second.y)))
        it->second = {bin, corner.x, corner.y};
    }
  }
  result.left = toProfile(leftBins);
  result.right = toProfile(rightBins);
  for (const auto& [bin, point] : leftEdge) result.leftEdge.push_back(point);
  for (const auto& [bin, point] : rightEdge) result.rightEdge.push_back(point);

  // Steps 5 and 6.
  const bool leftValid = result.left.size() >= 2;
  const bool rightValid = result.right.size() >= 2;
  if (leftValid) {
    result.alphaLeftDeg = kDegrees * sideAngle(result.left, +1.0, 1.0);
    result.surfaceAlphaLeftDeg = kDegrees * sideAngle(result.left, +1.0, 2.0);
    result.edgeAlphaLeftDeg = kDegrees * edgeAngle(result.leftEdge, +1.0);
    result.plateAlphaLeftDeg =
        kDegrees * plateCornerAngle(result.left.back(), plate.centreX - plate.halfWidth, plate.topY, +1.0);
  }
  if (rightValid) {
    result.alphaRightDeg = kDegrees * sideAngle(result.right, -1.0, 1.0);
    result.surfaceAlphaRightDeg = kDegrees * sideAngle(result.right, -1.0, 2.0);
    result.edgeAlphaRightDeg = kDegrees * edgeAngle(result.rightEdge, -1.0);
    result.plateAlphaRightDeg =
        kDegrees * plateCornerAngle(result.right.back(), plate.centreX + plate.halfWidth, plate.topY, -1.0);
  }
  result.valid = leftValid && rightValid;
  if (result.valid) {
    result.alphaDeg = 0.5 * (result.alphaLeftDeg + result.alphaRightDeg);
    result.surfaceAlphaDeg = 0.5 * (result.surfaceAlphaLeftDeg + result.surfaceAlphaRightDeg);
    result.edgeAlphaDeg = 0.5 * (result.edgeAlphaLeftDeg + result.edgeAlphaRightDeg);
    result.plateAlphaDeg = 0.5 * (result.plateAlphaLeftDeg + result.plateAlphaRightDeg);
  }
  return result;
}

StableAngle stableAngle(const std::vector<double>& dh, const std::vector<double>& angleDeg, double dhMin) {
  if (dh.size() != angleDeg.size()) throw std::invalid_argument("stableAngle: dh and angle differ in length");
  StableAngle s;
  double sum = 0.0;
  for (std::size_t i = 0; i < dh.size(); ++i)
    if (dh[i] >= dhMin && std::isfinite(angleDeg[i])) {
      sum += angleDeg[i];
      ++s.count;
    }
  if (s.count == 0) return s;
  s.meanDeg = sum / static_cast<double>(s.count);
  if (s.count < 2) return s;
  double squares = 0.0;  // two passes: no cancellation between large sums
  for (std::size_t i = 0; i < dh.size(); ++i)
    if (dh[i] >= dhMin && std::isfinite(angleDeg[i]))
      squares += (angleDeg[i] - s.meanDeg) * (angleDeg[i] - s.meanDeg);
  s.stdDeg = std::sqrt(squares / static_cast<double>(s.count - 1));

  std::vector<double> finite;
  for (std::size_t i = 0; i < dh.size(); ++i)
    if (dh[i] >= dhMin && std::isfinite(angleDeg[i])) finite.push_back(angleDeg[i]);
  const std::size_t perBatch = finite.size() / kStableAngleBatches;
  if (perBatch < 2) return s;
  std::vector<double> means(kStableAngleBatches, 0.0);
  for (std::size_t b = 0; b < kStableAngleBatches; ++b) {
    for (std::size_t k = 0; k < perBatch; ++k) means[b] += finite[b * perBatch + k];
    means[b] /= static_cast<double>(perBatch);
  }
  double grand = 0.0;
  for (double m : means) grand += m;
  grand /= static_cast<double>(kStableAngleBatches);
  double spread = 0.0;
  for (double m : means) spread += (m - grand) * (m - grand);
  const double batches = static_cast<double>(kStableAngleBatches);
  s.semDeg = std::sqrt(spread / (batches - 1.0) / batches);
  s.batches = kStableAngleBatches;
  return s;
}

ConeInputs coneInputsFromWorld(const World& world, std::uint32_t plateTag) {
  ConeInputs inputs;
  const BodyState plateBody = world.body(plateTag);  // throws std::out_of_range for an unknown tag
  const ConvexPolygon plateShape = world.worldShape(plateTag);
  if (plateShape.vertices.empty()) throw std::invalid_argument("cone angle: the plate has no corners");
  double minX = plateShape.vertices.front().x;
  double maxX = minX;
  double maxY = plateShape.vertices.front().y;
  for (const Vec2 v : plateShape.vertices) {
    minX = std::min(minX, v.x);
    maxX = std::max(maxX, v.x);
    maxY = std::max(maxY, v.y);
  }
  inputs.plate = {plateTag, 0.5 * (minX + maxX), maxY, 0.5 * (maxX - minX), plateBody.velocity.y};

  for (const std::uint32_t tag : world.grainTags()) {
    const BodyState body = world.body(tag);
    inputs.grains.push_back({tag, world.worldShape(tag), body.position, body.velocity});
  }
  for (const ContactRecord& c : world.contacts())
    if (c.normalForce > 0.0) inputs.contacts.push_back({c.tagA, c.tagB});
  return inputs;
}

ConeAngleResult computeConeAngle(const World& world, std::uint32_t plateTag,
                                 const ConeAngleSettings& settings) {
  const ConeInputs inputs = coneInputsFromWorld(world, plateTag);
  return computeConeAngle(inputs.grains, inputs.contacts, inputs.plate, settings);
}

}  // namespace polydem
