// World's read-only queries: bodies by tag, grain counts and heights, contacts, kinetic
// energy and momenta, the health check of the state and its hash.
#include "world/world.hpp"

#include "world/fnv_hash.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace polydem {

std::vector<std::uint32_t> World::tags() const { return tag_; }

std::vector<std::uint32_t> World::grainTags() const {
  std::vector<std::uint32_t> grains;
  grains.reserve(tag_.size());
  for (std::size_t i = 0; i < tag_.size(); ++i)
    if (motion_[i] == Motion::Dynamic) grains.push_back(tag_[i]);
  return grains;
}

std::size_t World::grainCount() const {
  return static_cast<std::size_t>(std::count(motion_.begin(), motion_.end(), Motion::Dynamic));
}

double World::highestGrainCentre() const {
  double top = 0.0;
  for (std::size_t i = 0; i < tag_.size(); ++i)
    if (motion_[i] == Motion::Dynamic) top = std::max(top, y_[i]);
  return top;
}

double World::grainMass() const {
  double mass = 0.0;
  for (std::size_t i = 0; i < tag_.size(); ++i)
    if (motion_[i] == Motion::Dynamic) mass += mass_[i];
  return mass;
}

BodyState World::body(std::uint32_t tag) const {
  const std::size_t i = indexOf(tag);
  BodyState s;
  s.tag = tag;
  s.motion = motion_[i];
  s.position = {x_[i], y_[i]};
  s.angle = angle_[i];
  s.velocity = {vx_[i], vy_[i]};
  s.angularVelocity = omega_[i];
  s.force = {fx_[i], fy_[i]};
  s.torque = torque_[i];
  s.mass = mass_[i];
  s.momentOfInertia = inertia_[i];
  s.area = area_[i];
  s.boundingRadius = radius_[i];
  return s;
}

ConvexPolygon World::localShape(std::uint32_t tag) const {
  const std::size_t i = indexOf(tag);
  ConvexPolygon local;
  for (std::uint32_t k = vertexBegin_[i]; k < vertexBegin_[i] + vertexCount_[i]; ++k)
    local.vertices.push_back({localVertexX_[k], localVertexY_[k]});
  return local;
}

ConvexPolygon World::worldShape(std::uint32_t tag) const {
  const std::size_t i = indexOf(tag);
  return transformed(localShape(tag), angle_[i], {x_[i], y_[i]});
}

std::vector<ContactRecord> World::contacts() const {
  std::vector<ContactRecord> result;
  for (std::size_t p = 0; p < pairA_.size(); ++p) {
    const ContactInfo& c = pairInfo_[p];
    if (!(c.area > 0.0)) continue;
    result.push_back({tag_[pairA_[p]], tag_[pairB_[p]], c.area, c.point, c.normal, c.normalForce,
                      c.tangentialForce, pairHistory_[p].spring});
  }
  return result;
}

std::size_t World::contactCount() const {
  std::size_t count = 0;
  for (const ContactInfo& c : pairInfo_) count += c.area > 0.0 ? 1 : 0;
  return count;
}

double World::kineticEnergy() const {
  double energy = 0.0;
  for (std::size_t i = 0; i < tag_.size(); ++i) {
    if (motion_[i] == Motion::Dynamic) energy += bodyKineticEnergy(i);
  }
  return energy;
}

Vec2 World::linearMomentum() const {
  Vec2 p;
  for (std::size_t i = 0; i < tag_.size(); ++i)
    if (motion_[i] == Motion::Dynamic) p += mass_[i] * Vec2{vx_[i], vy_[i]};
  return p;
}

double World::angularMomentum() const {
  double l = 0.0;
  for (std::size_t i = 0; i < tag_.size(); ++i)
    if (motion_[i] == Motion::Dynamic)
      l += mass_[i] * cross(Vec2{x_[i], y_[i]}, Vec2{vx_[i], vy_[i]}) + inertia_[i] * omega_[i];
  return l;
}

NumericalProblem World::findNumericalProblem(double maxOverlapFraction) const {
  NumericalProblem problem;
  char text[320];
  const std::string when = "step " + std::to_string(stepCount_) + " (t = " + std::to_string(time_) + " s): ";
  for (std::size_t i = 0; i < tag_.size(); ++i) {
    const double values[] = {x_[i], y_[i], angle_[i], vx_[i], vy_[i], omega_[i], fx_[i], fy_[i], torque_[i]};
    for (double v : values) {
      if (std::isfinite(v)) continue;
      std::snprintf(
          text, sizeof(text),
          "body %u has a non-finite state: position (%g, %g), velocity (%g, %g), omega %g, force (%g, %g)",
          tag_[i], x_[i], y_[i], vx_[i], vy_[i], omega_[i], fx_[i], fy_[i]);
      problem.kind = NumericalProblem::Kind::NotFinite;
      problem.tagA = tag_[i];
      problem.description = when + text;
      return problem;
    }
  }
  for (std::size_t p = 0; p < pairA_.size(); ++p) {
    const double area = pairInfo_[p].area;
    if (!(area > 0.0)) continue;
    const double smaller = std::min(area_[pairA_[p]], area_[pairB_[p]]);
    if (area <= maxOverlapFraction * smaller) continue;
    std::snprintf(text, sizeof(text),
                  "bodies %u and %u overlap by %.3g m^2, %.3g %% of the smaller one's area (limit %.3g %%), "
                  "normal force %.4g N",
                  tag_[pairA_[p]], tag_[pairB_[p]], area, 100.0 * area / smaller, 100.0 * maxOverlapFraction,
                  pairInfo_[p].normalForce);
    problem.kind = NumericalProblem::Kind::Overlap;
    problem.tagA = tag_[pairA_[p]];
    problem.tagB = tag_[pairB_[p]];
    problem.overlapFraction = area / smaller;
    problem.description = when + text;
    return problem;
  }
  return problem;
}

std::uint64_t World::stateHash() const {
  Fnv1a h;
  h.add(time_);
  h.add(stepCount_);
  for (std::uint32_t tag = 0; tag < indexOfTag_.size(); ++tag) {
    const std::uint32_t i = indexOfTag_[tag];
    if (i == kNoIndex) continue;
    h.add(tag);
    for (double v : {x_[i], y_[i], angle_[i], vx_[i], vy_[i], omega_[i], fx_[i], fy_[i], torque_[i]})
      h.add(v);
  }
  for (std::size_t p = 0; p < pairA_.size(); ++p) {
    if (!(pairInfo_[p].area > 0.0)) continue;
    h.add(keyOfPair(p));
    h.add(pairHistory_[p].spring);
    h.add(pairInfo_[p].area);
  }
  for (std::uint32_t tag = 0; tag < indexOfTag_.size(); ++tag)
    if (indexOfTag_[tag] != kNoIndex) h.add(material_[indexOfTag_[tag]]);
  if (energyLedgerOn_) {
    h.add(energyTotals_);
    for (const PairEnergy& e : pairEnergy_) h.add(e);
  }
  return h.value();
}

}  // namespace polydem
