#include "world/world.hpp"

#include "geometry/fast_sincos.hpp"
#include "world/fnv_hash.hpp"
#include "world/thread_pool.hpp"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace polydem {
namespace {

constexpr std::uint32_t kNoIndex = std::numeric_limits<std::uint32_t>::max();
constexpr double kInfinity = std::numeric_limits<double>::infinity();

inline std::uint64_t pairKey(std::uint32_t tagLow, std::uint32_t tagHigh) {
  return (static_cast<std::uint64_t>(tagLow) << 32) | tagHigh;
}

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

World::World(const WorldSettings& settings) : settings_(settings) {
  if (!(settings.timeStep > 0.0)) throw std::invalid_argument("time step must be positive");
  if (!(settings.verletSkin >= 0.0)) throw std::invalid_argument("Verlet skin must be >= 0");
  if (settings.threads < 1) throw std::invalid_argument("threads must be >= 1");
  contactTable_.assign(1, settings.contact);
  pool_ = std::make_shared<ThreadPool>(settings.threads);  // its threads start at the first parallel loop
}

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

void World::updateWorldVerticesOf(std::int64_t i) {
  double s = 0.0;
  double c = 0.0;
  sinCos(angle_[i], s, c);
  const double px = x_[i];
  const double py = y_[i];
  const std::uint32_t end = vertexBegin_[i] + vertexCount_[i];
  for (std::uint32_t k = vertexBegin_[i]; k < end; ++k) {
    const double lx = localVertexX_[k];
    const double ly = localVertexY_[k];
    worldVertexX_[k] = px + (c * lx - s * ly);
    worldVertexY_[k] = py + (s * lx + c * ly);
  }
}

void World::updateWorldVertices() {
  parallelFor(pool_.get(), settings_.minParallelIterations, static_cast<std::int64_t>(tag_.size()),
              [this](std::int64_t i) { updateWorldVerticesOf(i); });
}

bool World::movedPastHalfSkin(std::int64_t i) const {
  const double limit2 = 0.25 * settings_.verletSkin * settings_.verletSkin;
  const double dx = x_[i] - buildX_[i];
  const double dy = y_[i] - buildY_[i];
  return dx * dx + dy * dy > limit2;
}

bool World::candidateListStale() const {
  if (!candidatesCurrent_) return true;
  const std::size_t n = tag_.size();
  for (std::size_t i = 0; i < n; ++i)
    if (movedPastHalfSkin(static_cast<std::int64_t>(i))) return true;
  return false;
}

void World::rebuildCandidates() {
  const double skin = settings_.verletSkin;
  std::vector<double> circleX, circleY, circleR;
  std::vector<std::uint32_t> circleBody;
  for (auto* v : {&circleX, &circleY, &circleR}) v->reserve(tag_.size());
  circleBody.reserve(tag_.size());
  for (std::size_t i = 0; i < tag_.size(); ++i) {
    if (motion_[i] != Motion::Dynamic) continue;
    circleX.push_back(x_[i]);
    circleY.push_back(y_[i]);
    circleR.push_back(radius_[i]);
    circleBody.push_back(static_cast<std::uint32_t>(i));
  }
  const CircleSet circles{circleX.data(), circleY.data(), circleR.data(),
                          static_cast<std::uint32_t>(circleX.size())};
  // Keys straight away: the list holds 8 bytes per candidate while it is built.
  newKeys_.clear();
  newKeys_.reserve(pairA_.size() + pairA_.size() / 8 + 16);
  auto addPair = [this](std::uint32_t i, std::uint32_t j) {
    newKeys_.push_back(tag_[i] < tag_[j] ? pairKey(tag_[i], tag_[j]) : pairKey(tag_[j], tag_[i]));
  };
  cellList_.forEachPair(circles, skin, [&](std::uint32_t first, std::uint32_t second) {
    addPair(circleBody[first], circleBody[second]);
  });
  cellList_.release();

  // Walls and driven bodies: grain circle against the body's box widened by the skin
  // (a turning body uses its bounding circle's box).
  for (std::size_t w = 0; w < tag_.size(); ++w) {
    if (motion_[w] == Motion::Dynamic) continue;
    double lo[2] = {kInfinity, kInfinity};
    double hi[2] = {-kInfinity, -kInfinity};
    if (omega_[w] != 0.0) {
      lo[0] = x_[w] - radius_[w], hi[0] = x_[w] + radius_[w];
      lo[1] = y_[w] - radius_[w], hi[1] = y_[w] + radius_[w];
    } else {
      for (std::uint32_t k = vertexBegin_[w]; k < vertexBegin_[w] + vertexCount_[w]; ++k) {
        lo[0] = std::min(lo[0], worldVertexX_[k]), hi[0] = std::max(hi[0], worldVertexX_[k]);
        lo[1] = std::min(lo[1], worldVertexY_[k]), hi[1] = std::max(hi[1], worldVertexY_[k]);
      }
    }
    for (std::size_t c = 0; c < circleBody.size(); ++c) {
      const double reach = circleR[c] + skin;
      const double dx = std::max({lo[0] - circleX[c], 0.0, circleX[c] - hi[0]});
      const double dy = std::max({lo[1] - circleY[c], 0.0, circleY[c] - hi[1]});
      if (dx * dx + dy * dy < reach * reach) addPair(static_cast<std::uint32_t>(w), circleBody[c]);
    }
  }
  circleX = {}, circleY = {}, circleR = {}, circleBody = {};
  // Keys are unique (each pair is found once), so any sort gives this order.
  std::sort(newKeys_.begin(), newKeys_.end());

  // Merge with the old list (also sorted by key): surviving pairs keep their history.
  // The records move within their own arrays instead of into new ones, so that the
  // old and the new list are never both held. Sources increase with the new index
  // (both lists are sorted), so the records that move to a lower or the same index can
  // go in ascending order and the others in descending order, and neither pass
  // overwrites a record that is still to move; new pairs start from zero after both.
  const std::size_t oldCount = pairA_.size();
  const std::size_t newCount = newKeys_.size();
  sourceOfPair_.resize(newCount);
  {
    std::size_t old = 0;
    for (std::size_t p = 0; p < newCount; ++p) {
      while (old < oldCount && keyOfPair(old) < newKeys_[p]) ++old;
      sourceOfPair_[p] =
          old < oldCount && keyOfPair(old) == newKeys_[p] ? static_cast<std::uint32_t>(old) : kNoIndex;
    }
  }
  auto moveRecords = [&](auto& records, const auto& fresh) {
    // Growing by an eighth (not resize's doubling): the list changes by a few per cent
    // between builds, and a reallocation holds the old and the new array at once.
    if (records.capacity() < newCount) records.reserve(newCount + newCount / 8);
    if (records.size() < newCount) records.resize(newCount, fresh);
    for (std::size_t p = 0; p < newCount; ++p)
      if (sourceOfPair_[p] != kNoIndex && sourceOfPair_[p] >= p) records[p] = records[sourceOfPair_[p]];
    for (std::size_t p = newCount; p-- > 0;)
      if (sourceOfPair_[p] != kNoIndex && sourceOfPair_[p] < p) records[p] = records[sourceOfPair_[p]];
    for (std::size_t p = 0; p < newCount; ++p)
      if (sourceOfPair_[p] == kNoIndex) records[p] = fresh;
    records.resize(newCount);
  };
  // A pair that touched and left the list had opened (bodies moved apart by more than
  // the skin), so dropping its history is what the law asks for.
  moveRecords(pairHistory_, PairHistory{0.0});
  moveRecords(pairInfo_, ContactInfo{});
  if (energyLedgerOn_) moveRecords(pairEnergy_, PairEnergy{});
  for (auto* indices : {&pairA_, &pairB_}) {
    if (indices->capacity() < newCount) indices->reserve(newCount + newCount / 8);
    indices->resize(newCount);
  }
  // Force records start from zero (the next pair loop writes every one), so the old
  // ones need not be kept while a larger array is allocated.
  if (pairResult_.capacity() < newCount) {
    pairResult_ = {};
    pairResult_.reserve(newCount + newCount / 8);
  }
  pairResult_.assign(newCount, PairResult{0.0, 0.0, 0.0, 0.0});
  for (std::size_t p = 0; p < newCount; ++p) {
    pairA_[p] = indexOfTag_[newKeys_[p] >> 32];
    pairB_[p] = indexOfTag_[newKeys_[p] & 0xffffffffU];
  }
  newKeys_ = {};
  sourceOfPair_ = {};

  rebuildIncidence();
  buildX_ = x_;
  buildY_ = y_;
  candidatesCurrent_ = true;
  ++listBuilds_;
}

std::uint64_t World::keyOfPair(std::size_t p) const { return pairKey(tag_[pairA_[p]], tag_[pairB_[p]]); }

void World::rebuildIncidence() {
  // CSR lists; filling in key order keeps every body's list in key order.
  const std::size_t n = tag_.size();
  incidenceBegin_.assign(n + 1, 0);
  for (std::size_t p = 0; p < pairA_.size(); ++p) {
    ++incidenceBegin_[pairA_[p] + 1];
    ++incidenceBegin_[pairB_[p] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) incidenceBegin_[i + 1] += incidenceBegin_[i];
  if (incidence_.capacity() < incidenceBegin_[n])
    incidence_.reserve(incidenceBegin_[n] + incidenceBegin_[n] / 8);
  incidence_.resize(incidenceBegin_[n]);
  std::vector<std::uint32_t> cursor(incidenceBegin_.begin(), incidenceBegin_.end() - 1);
  for (std::size_t p = 0; p < pairA_.size(); ++p) {
    const auto entry = static_cast<std::uint32_t>(p << 1);
    incidence_[cursor[pairA_[p]]++] = entry;
    incidence_[cursor[pairB_[p]]++] = entry | 1U;
  }
}

namespace {

// The tangential laws as the pair loop calls them: each a style with one evaluate, so
// that computePairForcesWith<Style> is the whole loop compiled for one law.
struct CundallStrackStyle {
  static CundallStrackTangentialLaw::Result evaluate(const ContactParams& p, double spring, double sliding,
                                                     double dt, double normalForce, double tangentialMass) {
    return CundallStrackTangentialLaw::evaluate(p.tangential, spring, sliding, dt, normalForce,
                                                tangentialMass, p.normal.youngModulus);
  }
};

struct HaffWernerStyle {
  static CundallStrackTangentialLaw::Result evaluate(const ContactParams& p, double, double sliding, double,
                                                     double normalForce, double) {
    return HaffWernerTangentialLaw::evaluate(p.viscous, p.tangential.friction, sliding, normalForce);
  }
};

}  // namespace

void World::computePairForces() {
  // One law per world (setContactTable): the choice is made once per step, not per pair.
  if (contactTable_.front().tangentialLaw == TangentialLawKind::HaffWerner) {
    computePairForcesWith<HaffWernerStyle>();
  } else {
    computePairForcesWith<CundallStrackStyle>();
  }
}

template <class TangentialStyle>
void World::computePairForcesWith() {
  const double dt = settings_.timeStep;
  const ContactParams* const contactTable = contactTable_.data();
  const std::uint32_t materialCount = materialCount_;
  parallelFor(
      pool_.get(), settings_.minParallelIterations, static_cast<std::int64_t>(pairA_.size()),
      [&](std::int64_t p) {
        const std::uint32_t a = pairA_[p];
        const std::uint32_t b = pairB_[p];
        const ContactParams& params = contactTable[material_[a] * materialCount + material_[b]];
        const OverlapAreaNormalLaw::Params& normalParams = params.normal;
        const Vec2 centreA{x_[a], y_[a]};
        const Vec2 centreB{x_[b], y_[b]};
        const PolygonView viewA{worldVertexX_.data() + vertexBegin_[a],
                                worldVertexY_.data() + vertexBegin_[a], static_cast<int>(vertexCount_[a])};
        const PolygonView viewB{worldVertexX_.data() + vertexBegin_[b],
                                worldVertexY_.data() + vertexBegin_[b], static_cast<int>(vertexCount_[b])};
        Overlap overlap;
        if (!convexOverlapCached(viewA, centreA, viewB, centreB, pairHistory_[p].overlapCache, overlap)) {
          pairHistory_[p].spring = 0.0;  // contact opened: the spring goes with it
          pairResult_[p] = {0.0, 0.0, 0.0, 0.0};
          pairInfo_[p].area = 0.0;
          return;
        }
        const Vec2 rA = overlap.centroid - centreA;
        const Vec2 rB = overlap.centroid - centreB;
        const double lengthA = length(rA);
        const double lengthB = length(rB);
        // l of the paper; kept away from 0 so a pathological overlap stays finite for the
        // blow-up diagnosis instead of turning into NaN here.
        const double characteristicLength = std::max(4.0 * lengthA * lengthB / (lengthA + lengthB), 1e-12);
        const double inverseReducedMass = inverseMass_[a] + inverseMass_[b];
        const double normalForce =
            OverlapAreaNormalLaw::evaluate(normalParams, overlap.area, pairInfo_[p].area, dt,
                                           characteristicLength, 1.0 / inverseReducedMass);
        const Vec2 n = overlap.normal;
        const Vec2 t = perpendicular(n);
        const Vec2 velocityA = Vec2{vx_[a], vy_[a]} + crossScalar(omega_[a], rA);
        const Vec2 velocityB = Vec2{vx_[b], vy_[b]} + crossScalar(omega_[b], rB);
        const double slidingVelocity = dot(velocityA - velocityB, t);
        const double inverseTangentialMass = inverseReducedMass + lengthA * lengthA * inverseInertia_[a] +
                                             lengthB * lengthB * inverseInertia_[b];
        const CundallStrackTangentialLaw::Result tangential = TangentialStyle::evaluate(
            params, pairHistory_[p].spring, slidingVelocity, dt, normalForce, 1.0 / inverseTangentialMass);
        const Vec2 forceOnA = tangential.force * t - normalForce * n;
        pairResult_[p] = {forceOnA.x, forceOnA.y, cross(rA, forceOnA), -cross(rB, forceOnA)};
        pairHistory_[p].spring = tangential.spring;
        pairInfo_[p] = {overlap.area, overlap.centroid, n, normalForce, tangential.force};
      });
}

void World::gatherForcesOf(std::int64_t i) {
  const Vec2 g = settings_.gravity;
  double fx = 0.0;
  double fy = 0.0;
  double torque = 0.0;
  for (std::uint32_t k = incidenceBegin_[i]; k < incidenceBegin_[i + 1]; ++k) {
    const std::uint32_t entry = incidence_[k];
    const PairResult& r = pairResult_[entry >> 1];
    if (entry & 1U) {
      fx -= r.forceX;
      fy -= r.forceY;
      torque += r.torqueB;
    } else {
      fx += r.forceX;
      fy += r.forceY;
      torque += r.torqueA;
    }
  }
  if (motion_[i] == Motion::Dynamic) {
    fx += mass_[i] * g.x;
    fy += mass_[i] * g.y;
  }
  fx_[i] = fx;
  fy_[i] = fy;
  torque_[i] = torque;
}

void World::gatherForces() {
  parallelFor(pool_.get(), settings_.minParallelIterations, static_cast<std::int64_t>(tag_.size()),
              [this](std::int64_t i) { gatherForcesOf(i); });
}

void World::pairForcesAfterListCheck(bool stale, StageClock& clock) {
  if (stale) {
    rebuildCandidates();
    clock.lap(&StepProfile::listRebuild);
    if (profile_) ++profile_->rebuilds;
  }
  computePairForces();
  clock.lap(&StepProfile::pairForces);
}

void World::computeForces(StageClock& clock) {
  const bool stale = candidateListStale();
  clock.lap(&StepProfile::listCheck);
  pairForcesAfterListCheck(stale, clock);
  gatherForces();
  clock.lap(&StepProfile::gather);
  forcesCurrent_ = true;
}

void World::step() {
  const double dt = settings_.timeStep;
  StageClock clock(profile_);
  if (!forcesCurrent_) {
    updateWorldVertices();
    clock.lap(&StepProfile::worldVertices);
    computeForces(clock);
    if (energyLedgerOn_) recordEnergyParts();
  }
  const auto n = static_cast<std::int64_t>(tag_.size());
  const std::int64_t minIterations = settings_.minParallelIterations;
  const double halfDt = 0.5 * dt;
  const auto kickDrift = [&](std::int64_t i) {
    if (motion_[i] == Motion::Fixed) return;
    if (motion_[i] == Motion::Dynamic) {
      vx_[i] += halfDt * fx_[i] * inverseMass_[i];
      vy_[i] += halfDt * fy_[i] * inverseMass_[i];
      omega_[i] += halfDt * torque_[i] * inverseInertia_[i];
    }
    x_[i] += dt * vx_[i];
    y_[i] += dt * vy_[i];
    angle_[i] += dt * omega_[i];
  };
  const auto kick = [&](std::int64_t i) {
    if (motion_[i] != Motion::Dynamic) return;
    vx_[i] += halfDt * fx_[i] * inverseMass_[i];
    vy_[i] += halfDt * fy_[i] * inverseMass_[i];
    omega_[i] += halfDt * torque_[i] * inverseInertia_[i];
  };
  // Fusions (ARCHITECTURE.md, "Threading"): each parallel loop ends in a wait for all
  // chunks, so loops over the same bodies with no dependency between bodies share one
  // dispatch. A profiled step keeps the stages apart to time them, at two more waits
  // per step; the bits are the same (test_step_profile compares the state hashes).
  const bool fuse = profile_ == nullptr;
  bool stale = !candidatesCurrent_;
  if (fuse) {
    // Fusion 1: kick + drift, world corners and the list check of body i read and
    // write only body i (its corners, its build position): one dispatch instead of two
    // and the serial list check. The check is an "any": its result does not depend on
    // which thread saw the body.
    std::atomic<bool> anyMoved{false};
    const bool check = candidatesCurrent_;
    parallelForChunks(pool_.get(), minIterations, n, [&](std::int64_t begin, std::int64_t end) {
      bool moved = false;
      for (std::int64_t i = begin; i < end; ++i) {
        kickDrift(i);
        updateWorldVerticesOf(i);
        moved = moved || (check && movedPastHalfSkin(i));
      }
      if (moved) anyMoved.store(true, std::memory_order_relaxed);
    });
    stale = stale || anyMoved.load(std::memory_order_relaxed);
  } else {
    parallelFor(pool_.get(), minIterations, n, kickDrift);
    clock.lap(&StepProfile::kickDrift);
    updateWorldVertices();
    clock.lap(&StepProfile::worldVertices);
    stale = candidateListStale();
    clock.lap(&StepProfile::listCheck);
  }
  pairForcesAfterListCheck(stale, clock);
  if (fuse && !energyLedgerOn_) {
    // Fusion 2: the gather of body i (its own incidence list, pair records that no
    // longer change) and its closing kick. The ledger's accounting needs the half-step
    // velocities between the two, so with the ledger on they stay apart.
    parallelFor(pool_.get(), minIterations, n, [&](std::int64_t i) {
      gatherForcesOf(i);
      kick(i);
    });
  } else {
    gatherForces();
    clock.lap(&StepProfile::gather);
    if (energyLedgerOn_) accountStepEnergy();
    parallelFor(pool_.get(), minIterations, n, kick);
  }
  clock.lap(&StepProfile::kick);
  forcesCurrent_ = true;
  if (profile_) ++profile_->steps;
  time_ += dt;
  ++stepCount_;
}

void World::advance(long steps) {
  for (long s = 0; s < steps; ++s) step();
}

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
