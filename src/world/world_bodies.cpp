// World's bodies: adding grains, walls and driven bodies, releasing and driving them,
// their materials and contact laws, removing and reordering storage (every array of the
// structure of arrays moves together, and pairs keep their history by tag).
#include "world/world.hpp"

#include "world/thread_pool.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace polydem {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

void checkContactParams(const ContactParams& params) {
  if (!(params.normal.youngModulus > 0.0)) throw std::invalid_argument("Young's modulus must be positive");
  if (!(params.normal.damping >= 0.0)) throw std::invalid_argument("damping must be >= 0");
  if (!(params.tangential.friction >= 0.0)) throw std::invalid_argument("friction coefficient must be >= 0");
  if (params.tangentialLaw != TangentialLawKind::CundallStrack &&
      params.tangentialLaw != TangentialLawKind::HaffWerner)
    throw std::invalid_argument("unknown tangential law");
  if (params.tangentialLaw == TangentialLawKind::HaffWerner &&
      !(params.viscous.viscosity > 0.0 && std::isfinite(params.viscous.viscosity)))
    throw std::invalid_argument("the Haff-Werner law needs a positive tangential viscosity");
}

}  // namespace

void World::reserve(std::size_t bodies, std::size_t corners) {
  for (auto* v : {&x_, &y_, &angle_, &vx_, &vy_, &omega_, &fx_, &fy_, &torque_, &inverseMass_,
                  &inverseInertia_, &mass_, &inertia_, &area_, &radius_, &buildX_, &buildY_})
    v->reserve(bodies);
  for (auto* v : {&tag_, &material_, &vertexBegin_, &vertexCount_}) v->reserve(bodies);
  motion_.reserve(bodies);
  indexOfTag_.reserve(nextTag_ + (bodies > tag_.size() ? bodies - tag_.size() : 0));
  for (auto* v : {&localVertexX_, &localVertexY_, &worldVertexX_, &worldVertexY_}) v->reserve(corners);
}

std::uint32_t World::addBody(const ConvexPolygon& bodyShape, Vec2 position, double angle, Motion motion,
                             double density, Vec2 velocity, double angularVelocity) {
  if (bodyShape.vertices.size() < 3 ||
      bodyShape.vertices.size() > static_cast<std::size_t>(kMaxPolygonCorners))
    throw std::invalid_argument("a body needs 3 to 64 corners");
  if (!isStrictlyConvexCounterClockwise(bodyShape))
    throw std::invalid_argument("a body must be a strictly convex polygon with counter-clockwise corners");
  const MassProperties props = massProperties(bodyShape);
  // Growth by an eighth, not push_back's doubling: a bed is built one body at a time and
  // a doubled array (the corners of 12000 grains are 0.9 MB each) would leave the old
  // one in the heap and half of the new one unused.
  const std::size_t corners = localVertexX_.size() + bodyShape.vertices.size();
  if (tag_.size() == tag_.capacity() || corners > localVertexX_.capacity())
    reserve(std::max(tag_.capacity(), tag_.size() + tag_.size() / 8 + 16),
            std::max(localVertexX_.capacity(), corners + corners / 8 + 64));
  const std::uint32_t tag = nextTag_++;
  indexOfTag_.resize(nextTag_, kNoIndex);
  indexOfTag_[tag] = static_cast<std::uint32_t>(tag_.size());
  tag_.push_back(tag);
  motion_.push_back(motion);
  material_.push_back(0);
  x_.push_back(position.x);
  y_.push_back(position.y);
  angle_.push_back(angle);
  vx_.push_back(velocity.x);
  vy_.push_back(velocity.y);
  omega_.push_back(angularVelocity);
  fx_.push_back(0.0);
  fy_.push_back(0.0);
  torque_.push_back(0.0);
  buildX_.push_back(position.x);
  buildY_.push_back(position.y);
  area_.push_back(props.area);
  if (motion == Motion::Dynamic) {
    if (!(density > 0.0)) throw std::invalid_argument("grain density must be positive");
    const double mass = density * props.area;
    const double inertia = density * props.polarMomentOfArea;
    mass_.push_back(mass);
    inertia_.push_back(inertia);
    inverseMass_.push_back(1.0 / mass);
    inverseInertia_.push_back(1.0 / inertia);
  } else {
    mass_.push_back(kInfinity);
    inertia_.push_back(kInfinity);
    inverseMass_.push_back(0.0);
    inverseInertia_.push_back(0.0);
  }
  vertexBegin_.push_back(static_cast<std::uint32_t>(localVertexX_.size()));
  vertexCount_.push_back(static_cast<std::uint32_t>(bodyShape.vertices.size()));
  for (const Vec2& v : bodyShape.vertices) {
    const Vec2 local = v - props.centroid;
    localVertexX_.push_back(local.x);
    localVertexY_.push_back(local.y);
    worldVertexX_.push_back(0.0);
    worldVertexY_.push_back(0.0);
  }
  radius_.push_back(boundingRadius(bodyShape, props.centroid));
  forcesCurrent_ = false;
  candidatesCurrent_ = false;
  return tag;
}

std::uint32_t World::addGrain(const ConvexPolygon& shape, Vec2 position, double angle, double density,
                              Vec2 velocity, double angularVelocity) {
  return addBody(shape, position, angle, Motion::Dynamic, density, velocity, angularVelocity);
}

std::uint32_t World::addWall(const ConvexPolygon& worldShape) {
  const Vec2 centroid = massProperties(worldShape).centroid;
  return addBody(worldShape, centroid, 0.0, Motion::Fixed, 0.0, {}, 0.0);
}

std::uint32_t World::addDrivenBody(const ConvexPolygon& worldShape, Vec2 velocity, double angularVelocity) {
  const Vec2 centroid = massProperties(worldShape).centroid;
  return addBody(worldShape, centroid, 0.0, Motion::Driven, 0.0, velocity, angularVelocity);
}

std::size_t World::indexOf(std::uint32_t tag) const {
  if (tag >= indexOfTag_.size() || indexOfTag_[tag] == kNoIndex)
    throw std::out_of_range("no body with tag " + std::to_string(tag));
  return indexOfTag_[tag];
}

void World::setDrivenVelocity(std::uint32_t tag, Vec2 velocity, double angularVelocity) {
  const std::size_t i = indexOf(tag);
  if (motion_[i] != Motion::Driven)
    throw std::invalid_argument("body " + std::to_string(tag) + " is not driven");
  vx_[i] = velocity.x;
  vy_[i] = velocity.y;
  omega_[i] = angularVelocity;
}

double World::bodyKineticEnergy(std::size_t i) const {
  return 0.5 * mass_[i] * (vx_[i] * vx_[i] + vy_[i] * vy_[i]) + 0.5 * inertia_[i] * omega_[i] * omega_[i];
}

void World::releaseDrivenBody(std::uint32_t tag, double density) {
  const std::size_t i = indexOf(tag);
  if (motion_[i] != Motion::Driven)
    throw std::invalid_argument("body " + std::to_string(tag) + " is not driven");
  if (!(density > 0.0)) throw std::invalid_argument("the density of a released body must be positive");
  const double inertia = density * massProperties(localShape(tag)).polarMomentOfArea;
  motion_[i] = Motion::Dynamic;
  mass_[i] = density * area_[i];
  inertia_[i] = inertia;
  inverseMass_[i] = 1.0 / mass_[i];
  inverseInertia_[i] = 1.0 / inertia;
  // Its force from now on includes its weight. The pair forces of the last evaluation
  // stay as they are (their damping saw the infinite mass): recomputing them here would
  // make the step after this differ from the same step after a checkpoint of this state.
  fx_[i] += mass_[i] * settings_.gravity.x;
  fy_[i] += mass_[i] * settings_.gravity.y;
  if (energyLedgerOn_)  // the driver hands its motion over: what it carries was put in by it
    energyTotals_.workDriven += bodyKineticEnergy(i);
}

void World::driveBody(std::uint32_t tag) {
  const std::size_t i = indexOf(tag);
  if (motion_[i] != Motion::Dynamic)
    throw std::invalid_argument("body " + std::to_string(tag) + " is not dynamic");
  if (energyLedgerOn_) energyTotals_.workDriven -= bodyKineticEnergy(i);
  // The force on a driven body is what its contacts exert, without its weight (as
  // releaseDrivenBody, the pair forces stay those of the last evaluation).
  fx_[i] -= mass_[i] * settings_.gravity.x;
  fy_[i] -= mass_[i] * settings_.gravity.y;
  motion_[i] = Motion::Driven;
  mass_[i] = inertia_[i] = kInfinity;
  inverseMass_[i] = inverseInertia_[i] = 0.0;
}

void World::setFriction(double mu) {
  if (!(mu >= 0.0)) throw std::invalid_argument("friction coefficient must be >= 0");
  settings_.contact.tangential.friction = mu;
  for (ContactParams& params : contactTable_) params.tangential.friction = mu;
}

void World::setContactParams(const ContactParams& params) {
  checkContactParams(params);
  settings_.contact = params;
  contactTable_.assign(contactTable_.size(), params);
}

void World::setContactTable(std::uint32_t materialCount, const std::vector<ContactParams>& table) {
  if (materialCount < 1 || table.size() != static_cast<std::size_t>(materialCount) * materialCount)
    throw std::invalid_argument("the contact table needs materialCount^2 entries, materialCount >= 1");
  for (std::uint32_t i = 0; i < materialCount; ++i) {
    for (std::uint32_t j = 0; j < materialCount; ++j) {
      checkContactParams(table[i * materialCount + j]);
      if (std::memcmp(&table[i * materialCount + j], &table[j * materialCount + i], sizeof(ContactParams)) !=
          0)
        throw std::invalid_argument("the contact table must be symmetric");
      if (table[i * materialCount + j].tangentialLaw != table.front().tangentialLaw)
        throw std::invalid_argument("every pair of materials must use the same tangential law");
    }
  }
  for (std::uint32_t m : material_)
    if (m >= materialCount)
      throw std::invalid_argument("a body has a material outside the new contact table");
  materialCount_ = materialCount;
  contactTable_ = table;
}

const ContactParams& World::contactParams(std::uint32_t materialA, std::uint32_t materialB) const {
  if (materialA >= materialCount_ || materialB >= materialCount_) throw std::out_of_range("no such material");
  return contactTable_[materialA * materialCount_ + materialB];
}

void World::setMaterial(std::uint32_t tag, std::uint32_t material) {
  if (material >= materialCount_)
    throw std::invalid_argument("material " + std::to_string(material) + " is not in the contact table");
  material_[indexOf(tag)] = material;
}

std::uint32_t World::material(std::uint32_t tag) const { return material_[indexOf(tag)]; }

void World::setThreads(int threads, std::int64_t minParallelIterations) {
  if (threads < 1) throw std::invalid_argument("threads must be >= 1");
  settings_.threads = threads;
  settings_.minParallelIterations = minParallelIterations;
  if (!pool_ || pool_->threads() != threads) pool_ = std::make_shared<ThreadPool>(threads);
}

void World::setTimeStep(double dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("time step must be positive");
  settings_.timeStep = dt;
}

void World::removeMarked(const std::vector<char>& removeByIndex) {
  // Compact every per-body array in place, keeping storage order.
  std::vector<std::uint32_t> newIndex(tag_.size(), kNoIndex);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < tag_.size(); ++i)
    if (!removeByIndex[i]) newIndex[i] = static_cast<std::uint32_t>(kept++);
  auto compact = [&](auto& array) {
    for (std::size_t i = 0; i < removeByIndex.size(); ++i)
      if (newIndex[i] != kNoIndex) array[newIndex[i]] = array[i];
    array.resize(kept);
  };
  // Corner arrays are ragged, stored in body order: compacted in place too, keeping their
  // capacity (a body added next, like a plate after the grains that made room for it,
  // then needs no new array).
  std::uint32_t cornerCursor = 0;
  for (std::size_t i = 0; i < tag_.size(); ++i) {
    if (newIndex[i] == kNoIndex) continue;
    const std::uint32_t from = vertexBegin_[i];
    vertexBegin_[newIndex[i]] = cornerCursor;
    for (std::uint32_t k = 0; k < vertexCount_[i]; ++k, ++cornerCursor) {
      localVertexX_[cornerCursor] = localVertexX_[from + k];
      localVertexY_[cornerCursor] = localVertexY_[from + k];
    }
  }
  vertexBegin_.resize(kept);
  for (std::size_t i = 0; i < tag_.size(); ++i)
    if (newIndex[i] == kNoIndex) indexOfTag_[tag_[i]] = kNoIndex;
  forEachBodyArray(compact);
  for (std::size_t i = 0; i < tag_.size(); ++i) indexOfTag_[tag_[i]] = static_cast<std::uint32_t>(i);
  for (auto* corners : {&localVertexX_, &localVertexY_, &worldVertexX_, &worldVertexY_})
    corners->resize(cornerCursor);
  std::fill(worldVertexX_.begin(), worldVertexX_.end(), 0.0);
  std::fill(worldVertexY_.begin(), worldVertexY_.end(), 0.0);

  // Drop the pairs of removed bodies, keep the history of the others.
  std::size_t p = 0;
  for (std::size_t q = 0; q < pairA_.size(); ++q) {
    const std::uint32_t a = newIndex[pairA_[q]];
    const std::uint32_t b = newIndex[pairB_[q]];
    if (a == kNoIndex || b == kNoIndex) continue;
    pairA_[p] = a;
    pairB_[p] = b;
    pairHistory_[p] = pairHistory_[q];
    pairInfo_[p] = pairInfo_[q];
    pairResult_[p] = pairResult_[q];
    if (energyLedgerOn_) pairEnergy_[p] = pairEnergy_[q];
    ++p;
  }
  pairA_.resize(p), pairB_.resize(p);
  pairHistory_.resize(p), pairInfo_.resize(p), pairResult_.resize(p);
  if (energyLedgerOn_) pairEnergy_.resize(p);
  forcesCurrent_ = false;
  candidatesCurrent_ = false;
}

void World::reorderStorage(const std::vector<std::uint32_t>& tagOrder) {
  const std::size_t n = tag_.size();
  if (tagOrder.size() != n) throw std::invalid_argument("reorderStorage needs every tag exactly once");
  std::vector<std::uint32_t> oldIndex(n);  // new position -> old position
  std::vector<std::uint32_t> newIndex(n, kNoIndex);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = indexOf(tagOrder[k]);
    if (newIndex[i] != kNoIndex) throw std::invalid_argument("reorderStorage needs every tag exactly once");
    oldIndex[k] = static_cast<std::uint32_t>(i);
    newIndex[i] = static_cast<std::uint32_t>(k);
  }
  auto permute = [&](auto& array) {
    auto copy = array;
    for (std::size_t k = 0; k < n; ++k) array[k] = copy[oldIndex[k]];
  };
  std::vector<double> lx, ly, wx, wy;
  std::vector<std::uint32_t> begin(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = oldIndex[k];
    begin[k] = static_cast<std::uint32_t>(lx.size());
    for (std::uint32_t c = vertexBegin_[i]; c < vertexBegin_[i] + vertexCount_[i]; ++c) {
      lx.push_back(localVertexX_[c]);
      ly.push_back(localVertexY_[c]);
      wx.push_back(worldVertexX_[c]);
      wy.push_back(worldVertexY_[c]);
    }
  }
  forEachBodyArray(permute);
  vertexBegin_ = std::move(begin);
  localVertexX_ = std::move(lx), localVertexY_ = std::move(ly);
  worldVertexX_ = std::move(wx), worldVertexY_ = std::move(wy);
  for (std::size_t k = 0; k < n; ++k) indexOfTag_[tag_[k]] = static_cast<std::uint32_t>(k);
  // Pairs stay in key order; only their storage indices change.
  for (std::size_t p = 0; p < pairA_.size(); ++p) {
    pairA_[p] = newIndex[pairA_[p]];
    pairB_[p] = newIndex[pairB_[p]];
  }
  if (candidatesCurrent_) rebuildIncidence();
}

void World::appendBodyOf(const World& from, std::size_t index) {
  forEachBodyArrayMember(
      [this, &from, index](auto member) { (this->*member).push_back((from.*member)[index]); });
  vertexBegin_.push_back(static_cast<std::uint32_t>(localVertexX_.size()));
  for (std::uint32_t k = from.vertexBegin_[index]; k < from.vertexBegin_[index] + from.vertexCount_[index];
       ++k) {
    localVertexX_.push_back(from.localVertexX_[k]);
    localVertexY_.push_back(from.localVertexY_[k]);
    worldVertexX_.push_back(0.0);
    worldVertexY_.push_back(0.0);
  }
  const std::uint32_t tag = from.tag_[index];
  if (indexOfTag_.size() <= tag) indexOfTag_.resize(tag + 1, kNoIndex);
  indexOfTag_[tag] = static_cast<std::uint32_t>(tag_.size() - 1);
}

}  // namespace polydem
