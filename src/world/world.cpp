// World: the step (velocity Verlet, world/world.hpp), the candidate list and its rebuild,
// the pair forces compiled per tangential law and their gather. Bodies are added and
// removed in world_bodies.cpp, read in world_queries.cpp, saved in
// world_serialization.cpp, booked in world_energy.cpp.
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

constexpr double kInfinity = std::numeric_limits<double>::infinity();

inline std::uint64_t pairKey(std::uint32_t tagLow, std::uint32_t tagHigh) {
  return (static_cast<std::uint64_t>(tagLow) << 32) | tagHigh;
}

}  // namespace

World::World(const WorldSettings& settings) : settings_(settings) {
  if (!(settings.timeStep > 0.0)) throw std::invalid_argument("time step must be positive");
  if (!(settings.verletSkin >= 0.0)) throw std::invalid_argument("Verlet skin must be >= 0");
  if (settings.threads < 1) throw std::invalid_argument("threads must be >= 1");
  contactTable_.assign(1, settings.contact);
  pool_ = std::make_shared<ThreadPool>(settings.threads);  // its threads start at the first parallel loop
}

void World::placeCornersOf(std::int64_t i, double sine, double cosine) {
  const double px = x_[i];
  const double py = y_[i];
  const std::uint32_t end = vertexBegin_[i] + vertexCount_[i];
  for (std::uint32_t k = vertexBegin_[i]; k < end; ++k) {
    const double lx = localVertexX_[k];
    const double ly = localVertexY_[k];
    worldVertexX_[k] = px + (cosine * lx - sine * ly);
    worldVertexY_[k] = py + (sine * lx + cosine * ly);
  }
}

void World::updateWorldVerticesIn(std::int64_t begin, std::int64_t end) {
  std::int64_t i = begin;
  // Four angles per sinCosFour: its polynomials are a chain of dependent operations
  // whose latency one body at a time paid in full.
  for (; i + 4 <= end; i += 4) {
    double sine[4], cosine[4];
    sinCosFour(angle_.data() + i, sine, cosine);
    for (int k = 0; k < 4; ++k) placeCornersOf(i + k, sine[k], cosine[k]);
  }
  for (; i < end; ++i) updateWorldVerticesOf(i);
}

void World::updateWorldVerticesOf(std::int64_t i) {
  double sine = 0.0;
  double cosine = 0.0;
  sinCos(angle_[i], sine, cosine);
  placeCornersOf(i, sine, cosine);
}

void World::updateWorldVertices() {
  parallelForChunks(pool_.get(), settings_.minParallelIterations, static_cast<std::int64_t>(tag_.size()),
                    [this](std::int64_t begin, std::int64_t end) { updateWorldVerticesIn(begin, end); });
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
  // In a rank's domain (world/domain_decomposition.hpp) a pair without one of the
  // rank's own grains is another rank's: two ghosts, a wall and a ghost.
  const bool domain = !domainOwned_.empty();
  auto addPair = [this, domain](std::vector<std::uint64_t>& keys, std::uint32_t i, std::uint32_t j) {
    if (domain && domainOwned_[i] == 0 && domainOwned_[j] == 0) return;
    keys.push_back(tag_[i] < tag_[j] ? pairKey(tag_[i], tag_[j]) : pairKey(tag_[j], tag_[i]));
  };
  // Walls and driven bodies: grain circle against the body's box widened by the skin
  // (a turning body uses its bounding circle's box).
  struct BoundsOfBody {
    std::uint32_t body;
    double lo[2], hi[2];
  };
  std::vector<BoundsOfBody> walls;
  for (std::size_t w = 0; w < tag_.size(); ++w) {
    if (motion_[w] == Motion::Dynamic) continue;
    BoundsOfBody b{static_cast<std::uint32_t>(w), {kInfinity, kInfinity}, {-kInfinity, -kInfinity}};
    if (omega_[w] != 0.0) {
      b.lo[0] = x_[w] - radius_[w], b.hi[0] = x_[w] + radius_[w];
      b.lo[1] = y_[w] - radius_[w], b.hi[1] = y_[w] + radius_[w];
    } else {
      for (std::uint32_t k = vertexBegin_[w]; k < vertexBegin_[w] + vertexCount_[w]; ++k) {
        b.lo[0] = std::min(b.lo[0], worldVertexX_[k]), b.hi[0] = std::max(b.hi[0], worldVertexX_[k]);
        b.lo[1] = std::min(b.lo[1], worldVertexY_[k]), b.hi[1] = std::max(b.hi[1], worldVertexY_[k]);
      }
    }
    walls.push_back(b);
  }

  // The search in blocks, each with keys of its own: block b takes the b-th share of the
  // grid's rows and of the grains (against the walls), and sorts its keys. Keys are
  // unique (each pair is found once), so the merged list is the same sorted list for
  // any number of blocks: the bits do not depend on the threads.
  cellList_.sort(circles, skin);
  const int threads = pool_ ? pool_->threads() : 1;
  const bool parallel =
      threads > 1 && static_cast<std::int64_t>(circles.count) >= settings_.minParallelIterations;
  const int blocks = parallel ? 4 * threads : 1;
  if (blockKeys_.size() < static_cast<std::size_t>(blocks))
    blockKeys_.resize(static_cast<std::size_t>(blocks));
  const std::size_t expected = pairA_.size() + pairA_.size() / 8 + 16;
  parallelFor(pool_.get(), 1, blocks, [&](std::int64_t b) {
    std::vector<std::uint64_t>& keys = blockKeys_[static_cast<std::size_t>(b)];
    keys.clear();
    keys.reserve(expected / static_cast<std::size_t>(blocks) + 16);
    std::int64_t rowBegin = 0, rowEnd = 0, first = 0, last = 0;
    ThreadPool::chunkRange(cellList_.rows(), blocks, static_cast<int>(b), rowBegin, rowEnd);
    cellList_.forEachPairInRows(
        static_cast<std::uint32_t>(rowBegin), static_cast<std::uint32_t>(rowEnd),
        [&](std::uint32_t i, std::uint32_t j) { addPair(keys, circleBody[i], circleBody[j]); });
    ThreadPool::chunkRange(circles.count, blocks, static_cast<int>(b), first, last);
    for (const BoundsOfBody& wall : walls) {
      for (std::int64_t c = first; c < last; ++c) {
        const double reach = circleR[c] + skin;
        const double dx = std::max({wall.lo[0] - circleX[c], 0.0, circleX[c] - wall.hi[0]});
        const double dy = std::max({wall.lo[1] - circleY[c], 0.0, circleY[c] - wall.hi[1]});
        if (dx * dx + dy * dy < reach * reach) addPair(keys, wall.body, circleBody[c]);
      }
    }
    std::sort(keys.begin(), keys.end());
  });
  cellList_.release();
  mergeBlockKeys(blocks);
  circleX = {}, circleY = {}, circleR = {}, circleBody = {};

  // Merge with the old list (also sorted by key): surviving pairs keep their history.
  // The records move within their own arrays instead of into new ones, so that the
  // old and the new list are never both held. Sources increase with the new index
  // (both lists are sorted), so the records that move to a lower or the same index can
  // go in ascending order and the others in descending order, and neither pass
  // overwrites a record that is still to move; new pairs start from zero after both.
  const std::size_t oldCount = pairA_.size();
  const std::size_t newCount = newKeys_.size();
  sourceOfPair_.resize(newCount);
  parallelForChunks(pool_.get(), settings_.minParallelIterations, static_cast<std::int64_t>(newCount),
                    [&](std::int64_t begin, std::int64_t end) {
                      // The first old pair not below this chunk's first key, then a walk.
                      std::size_t old = 0, past = oldCount;
                      while (old < past) {
                        const std::size_t mid = old + (past - old) / 2;
                        if (keyOfPair(mid) < newKeys_[static_cast<std::size_t>(begin)]) {
                          old = mid + 1;
                        } else {
                          past = mid;
                        }
                      }
                      for (auto p = static_cast<std::size_t>(begin); p < static_cast<std::size_t>(end); ++p) {
                        while (old < oldCount && keyOfPair(old) < newKeys_[p]) ++old;
                        sourceOfPair_[p] = old < oldCount && keyOfPair(old) == newKeys_[p]
                                               ? static_cast<std::uint32_t>(old)
                                               : kNoIndex;
                      }
                    });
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
  parallelFor(pool_.get(), settings_.minParallelIterations, static_cast<std::int64_t>(newCount),
              [this](std::int64_t q) {
                const auto p = static_cast<std::size_t>(q);
                pairA_[p] = indexOfTag_[newKeys_[p] >> 32];
                pairB_[p] = indexOfTag_[newKeys_[p] & 0xffffffffU];
              });
  newKeys_ = {};
  sourceOfPair_ = {};

  rebuildIncidence();
  buildX_ = x_;
  buildY_ = y_;
  candidatesCurrent_ = true;
  ++listBuilds_;
}

void World::mergeBlockKeys(int blocks) {
  // The blocks' sorted runs side by side in newKeys_, then merged two by two (the
  // merges of a round in parallel) until one run is left.
  std::vector<std::size_t> bounds{0};
  for (int b = 0; b < blocks; ++b)
    bounds.push_back(bounds.back() + blockKeys_[static_cast<std::size_t>(b)].size());
  newKeys_.resize(bounds.back());
  for (int b = 0; b < blocks; ++b) {
    std::vector<std::uint64_t>& keys = blockKeys_[static_cast<std::size_t>(b)];
    std::copy(keys.begin(), keys.end(),
              newKeys_.begin() + static_cast<std::ptrdiff_t>(bounds[static_cast<std::size_t>(b)]));
    keys = {};
  }
  if (blocks <= 1) return;
  std::vector<std::uint64_t> scratch(newKeys_.size());
  std::vector<std::uint64_t>* from = &newKeys_;
  std::vector<std::uint64_t>* to = &scratch;
  while (bounds.size() > 2) {
    const std::size_t runs = bounds.size() - 1;
    const std::size_t merged = (runs + 1) / 2;
    parallelFor(pool_.get(), 1, static_cast<std::int64_t>(merged), [&](std::int64_t k) {
      const std::size_t lo = bounds[2 * static_cast<std::size_t>(k)];
      const std::size_t mid = bounds[std::min(2 * static_cast<std::size_t>(k) + 1, runs)];
      const std::size_t hi = bounds[std::min(2 * static_cast<std::size_t>(k) + 2, runs)];
      const auto at = [](std::vector<std::uint64_t>* v, std::size_t i) {
        return v->begin() + static_cast<std::ptrdiff_t>(i);
      };
      std::merge(at(from, lo), at(from, mid), at(from, mid), at(from, hi), at(to, lo));
    });
    std::vector<std::size_t> next;
    for (std::size_t k = 0; k < runs; k += 2) next.push_back(bounds[k]);
    next.push_back(bounds[runs]);
    bounds = std::move(next);
    std::swap(from, to);
  }
  if (from != &newKeys_) newKeys_.swap(scratch);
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

void World::computePairForces() {
  // One law per world (setContactTable), so one per batch.
  const TangentialLawKind law = contactTable_.front().tangentialLaw;
  const double dt = settings_.timeStep;
  parallelForChunks(pool_.get(), settings_.minParallelIterations, static_cast<std::int64_t>(pairA_.size()),
                    [&](std::int64_t begin, std::int64_t end) {
                      ContactBatch batch;
                      TouchingPair touching[ContactBatch::kCapacity];
                      for (std::int64_t p = begin; p < end; ++p) {
                        if (!addTouchingPair(p, batch, touching[batch.count])) continue;
                        if (batch.full()) writeContactBatch(batch, touching, dt, law);
                      }
                      writeContactBatch(batch, touching, dt, law);
                    });
}

bool World::addTouchingPair(std::int64_t p, ContactBatch& batch, TouchingPair& touching) {
  const std::uint32_t a = pairA_[p];
  const std::uint32_t b = pairB_[p];
  const Vec2 centreA{x_[a], y_[a]};
  const Vec2 centreB{x_[b], y_[b]};
  const PolygonView viewA{worldVertexX_.data() + vertexBegin_[a], worldVertexY_.data() + vertexBegin_[a],
                          static_cast<int>(vertexCount_[a])};
  const PolygonView viewB{worldVertexX_.data() + vertexBegin_[b], worldVertexY_.data() + vertexBegin_[b],
                          static_cast<int>(vertexCount_[b])};
  Overlap overlap;
  if (!convexOverlapCached(viewA, centreA, viewB, centreB, pairHistory_[p].overlapCache, overlap)) {
    pairHistory_[p].spring = 0.0;  // contact opened: the spring goes with it
    pairResult_[p] = {0.0, 0.0, 0.0, 0.0};
    pairInfo_[p].area = 0.0;
    return false;
  }
  const int k = batch.add(contactTable_[material_[a] * materialCount_ + material_[b]]);
  const Vec2 rA = overlap.centroid - centreA;
  const Vec2 rB = overlap.centroid - centreB;
  const Vec2 n = overlap.normal;
  const Vec2 t = perpendicular(n);
  const Vec2 velocityA = Vec2{vx_[a], vy_[a]} + crossScalar(omega_[a], rA);
  const Vec2 velocityB = Vec2{vx_[b], vy_[b]} + crossScalar(omega_[b], rB);
  batch.squaredLengthA[k] = dot(rA, rA);
  batch.squaredLengthB[k] = dot(rB, rB);
  batch.area[k] = overlap.area;
  batch.previousArea[k] = pairInfo_[p].area;
  batch.inverseMass[k] = inverseMass_[a] + inverseMass_[b];
  batch.inverseInertiaA[k] = inverseInertia_[a];
  batch.inverseInertiaB[k] = inverseInertia_[b];
  batch.sliding[k] = dot(velocityA - velocityB, t);
  batch.spring[k] = pairHistory_[p].spring;
  touching = {static_cast<std::uint32_t>(p), rA, rB, overlap.centroid, n, overlap.area};
  return true;
}

void World::writeContactBatch(ContactBatch& batch, const TouchingPair* touching, double dt,
                              TangentialLawKind law) {
  if (batch.count == 0) return;
  evaluateContactBatch(batch, dt, law);
  for (int k = 0; k < batch.count; ++k) {
    const TouchingPair& c = touching[k];
    const double normalForce = batch.normalForce[k];
    const double tangentialForce = batch.tangentialForce[k];
    const Vec2 forceOnA = tangentialForce * perpendicular(c.normal) - normalForce * c.normal;
    pairResult_[c.pair] = {forceOnA.x, forceOnA.y, cross(c.armA, forceOnA), -cross(c.armB, forceOnA)};
    pairHistory_[c.pair].spring = batch.spring[k];
    pairInfo_[c.pair] = {c.area, c.point, c.normal, normalForce, tangentialForce};
  }
  batch.count = 0;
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

void World::kickDriftOf(std::int64_t i, double dt, double halfDt) {
  if (motion_[i] == Motion::Fixed) return;
  if (motion_[i] == Motion::Dynamic) {
    vx_[i] += halfDt * fx_[i] * inverseMass_[i];
    vy_[i] += halfDt * fy_[i] * inverseMass_[i];
    omega_[i] += halfDt * torque_[i] * inverseInertia_[i];
  }
  x_[i] += dt * vx_[i];
  y_[i] += dt * vy_[i];
  angle_[i] += dt * omega_[i];
}

void World::kickOf(std::int64_t i, double halfDt) {
  if (motion_[i] != Motion::Dynamic) return;
  vx_[i] += halfDt * fx_[i] * inverseMass_[i];
  vy_[i] += halfDt * fy_[i] * inverseMass_[i];
  omega_[i] += halfDt * torque_[i] * inverseInertia_[i];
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
  const auto kickDrift = [&](std::int64_t i) { kickDriftOf(i, dt, halfDt); };
  const auto kick = [&](std::int64_t i) { kickOf(i, halfDt); };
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
      // In blocks of a few dozen bodies, so that the corners are placed four angles at
      // a time while the block's bodies are still in cache.
      constexpr std::int64_t kBlock = 32;
      for (std::int64_t blockBegin = begin; blockBegin < end; blockBegin += kBlock) {
        const std::int64_t blockEnd = std::min(end, blockBegin + kBlock);
        for (std::int64_t i = blockBegin; i < blockEnd; ++i) kickDrift(i);
        updateWorldVerticesIn(blockBegin, blockEnd);
        if (check)
          for (std::int64_t i = blockBegin; i < blockEnd; ++i) moved = moved || movedPastHalfSkin(i);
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

void World::advance(long steps) { advance(steps, {}); }

void World::advance(long steps, const BeforeStep& beforeEachStep) {
  if (advanceDecomposed(steps, beforeEachStep)) return;
  for (long s = 0; s < steps; ++s) {
    if (beforeEachStep) beforeEachStep(*this);
    step();
  }
}

}  // namespace polydem
