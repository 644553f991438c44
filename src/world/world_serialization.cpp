// Binary form of a World: header, settings, clock, bodies, pairs, checksum.
//
//   "POLYDEMW" | u32 format version | u32 byte-order mark 0x01020304
//   settings (dt, gravity, contact parameters, skin) | time, step count, flags
//   every per-body array | every per-pair array (history included)
//   material count, contact table | energy ledger flag, totals, per-pair parts
//   u64 FNV-1a of all bytes before it
//
// Version 3 (2 had no tangential law in the contact parameters; 1 had no overlap cache
// in the pair history, no materials and no energy ledger). A reader refuses other versions, a wrong byte
// order, a bad checksum and arrays whose sizes disagree, before any of it reaches the engine.
#include "world/byte_stream.hpp"
#include "world/sealed_state.hpp"
#include "world/world.hpp"

#include <algorithm>
#include <cmath>

namespace polydem {
namespace {

/// Whether every corner index of the cache exists in polygons of countA and countB
/// corners (the kernel reads them unchecked).
bool overlapCacheFits(const OverlapCache& c, std::uint32_t countA, std::uint32_t countB) {
  switch (c.kind) {
    case OverlapCache::kUnknown:
      return true;
    case OverlapCache::kTouching:
      return c.entryA < countA && c.exitA < countA && c.entryB < countB && c.exitB < countB;
    case OverlapCache::kSeparatedByEdgeOfA:
      return c.edge < countA && c.support < countB;
    case OverlapCache::kSeparatedByEdgeOfB:
      return c.edge < countB && c.support < countA;
    default:
      return false;
  }
}

// The pair history as the file holds it (the layout of version 2): with the previous
// area, which the engine keeps once, as ContactInfo::area.
struct StoredPairHistory {
  double spring;
  double previousArea;
  OverlapCache overlapCache;
};
static_assert(sizeof(StoredPairHistory) == 24);

constexpr StateKind kWorldState{{'P', 'O', 'L', 'Y', 'D', 'E', 'M', 'W'}, 3, "world state"};
constexpr std::uint32_t kByteOrderMark = 0x01020304;
constexpr std::uint32_t kNoIndexInState = 0xffffffffU;  // indexOfTag_ of a removed body

}  // namespace

std::vector<char> World::serialize() const {
  ByteWriter w = beginSealedState(kWorldState);
  writeBody(w);
  return sealState(w);
}

std::vector<char> World::serializeForRanks() const {
  ByteWriter w;
  writeBody(w);
  return w.take();
}

World World::deserializeForRanks(const char* data, std::size_t size, int threads) {
  ByteReader r(data, size);
  if (r.get<std::uint32_t>("byte order") != kByteOrderMark)
    throw FormatError("state written on a machine with another byte order");
  return readBody(r, threads);
}

void World::writeBody(ByteWriter& w) const {
  w.put(kByteOrderMark);
  w.put(settings_.timeStep);
  w.put(settings_.gravity);
  w.put(settings_.contact);
  w.put(settings_.verletSkin);
  w.put(time_);
  w.put(stepCount_);
  w.put(static_cast<std::uint8_t>(forcesCurrent_));
  w.put(static_cast<std::uint8_t>(candidatesCurrent_));
  w.put(listBuilds_);
  w.put(nextTag_);
  for (const auto* a : {&x_,
                        &y_,
                        &angle_,
                        &vx_,
                        &vy_,
                        &omega_,
                        &fx_,
                        &fy_,
                        &torque_,
                        &inverseMass_,
                        &inverseInertia_,
                        &mass_,
                        &inertia_,
                        &area_,
                        &radius_,
                        &buildX_,
                        &buildY_,
                        &localVertexX_,
                        &localVertexY_,
                        &worldVertexX_,
                        &worldVertexY_})
    w.putArray(*a);
  w.putArray(tag_);
  w.putArray(indexOfTag_);
  w.putArray(motion_);
  w.putArray(vertexBegin_);
  w.putArray(vertexCount_);
  const std::size_t pairs = pairA_.size();
  w.put(static_cast<std::uint64_t>(pairs));
  for (std::size_t p = 0; p < pairs; ++p) w.put(keyOfPair(p));
  w.putArray(pairA_);
  w.putArray(pairB_);
  w.put(static_cast<std::uint64_t>(pairs));
  for (std::size_t p = 0; p < pairs; ++p)
    w.put(StoredPairHistory{pairHistory_[p].spring, pairInfo_[p].area, pairHistory_[p].overlapCache});
  w.putArray(pairResult_);
  w.putArray(pairInfo_);
  w.putArray(incidenceBegin_);
  w.putArray(incidence_);
  w.putArray(material_);
  w.put(materialCount_);
  w.putArray(contactTable_);
  w.put(static_cast<std::uint8_t>(energyLedgerOn_));
  w.put(energyTotals_);
  w.putArray(pairEnergy_);
}

World World::deserialize(const char* data, std::size_t size, int threads) {
  return deserializeState(data, size, threads, true);
}

World World::deserializeState(const char* data, std::size_t size, int threads, bool validate) {
  return openSealedState(data, size, kWorldState, [threads, validate](ByteReader& r) {
    if (r.get<std::uint32_t>("byte order") != kByteOrderMark)
      throw FormatError("state written on a machine with another byte order");
    World world = readBody(r, threads);
    if (validate) world.validateLoadedState();
    return world;
  });
}

World World::readBody(ByteReader& r, int threads) {
  WorldSettings settings;
  settings.timeStep = r.get<double>("time step");
  settings.gravity = r.get<Vec2>("gravity");
  settings.contact = r.get<ContactParams>("contact parameters");
  settings.verletSkin = r.get<double>("Verlet skin");
  settings.threads = threads;
  const ContactParams& c = settings.contact;
  const bool settingsValid =
      settings.timeStep > 0.0 && std::isfinite(settings.timeStep) && std::isfinite(settings.gravity.x) &&
      std::isfinite(settings.gravity.y) && settings.verletSkin >= 0.0 && std::isfinite(settings.verletSkin) &&
      c.normal.youngModulus > 0.0 && std::isfinite(c.normal.youngModulus) && c.normal.damping >= 0.0 &&
      std::isfinite(c.normal.damping) && c.tangential.friction >= 0.0 &&
      std::isfinite(c.tangential.friction) && c.tangential.stiffnessRatio >= 0.0 &&
      std::isfinite(c.tangential.stiffnessRatio) && c.tangential.tangentialDamping >= 0.0 &&
      std::isfinite(c.tangential.tangentialDamping) && c.viscous.viscosity >= 0.0 &&
      std::isfinite(c.viscous.viscosity) &&
      (c.tangentialLaw == TangentialLawKind::CundallStrack ||
       c.tangentialLaw == TangentialLawKind::HaffWerner);
  if (!settingsValid) throw FormatError("invalid settings (time step, gravity, contact law or skin)");
  World world(settings);
  world.time_ = r.get<double>("time");
  world.stepCount_ = r.get<long>("step count");
  const auto forcesCurrent = r.get<std::uint8_t>("flags");
  const auto candidatesCurrent = r.get<std::uint8_t>("flags");
  if (forcesCurrent > 1 || candidatesCurrent > 1) throw FormatError("invalid flags");
  world.forcesCurrent_ = forcesCurrent != 0;
  world.candidatesCurrent_ = candidatesCurrent != 0;
  world.listBuilds_ = r.get<long>("list builds");
  world.nextTag_ = r.get<std::uint32_t>("next tag");
  for (auto* a : {&world.x_,
                  &world.y_,
                  &world.angle_,
                  &world.vx_,
                  &world.vy_,
                  &world.omega_,
                  &world.fx_,
                  &world.fy_,
                  &world.torque_,
                  &world.inverseMass_,
                  &world.inverseInertia_,
                  &world.mass_,
                  &world.inertia_,
                  &world.area_,
                  &world.radius_,
                  &world.buildX_,
                  &world.buildY_,
                  &world.localVertexX_,
                  &world.localVertexY_,
                  &world.worldVertexX_,
                  &world.worldVertexY_})
    *a = r.getArray<double>("body array");
  world.tag_ = r.getArray<std::uint32_t>("tags");
  world.indexOfTag_ = r.getArray<std::uint32_t>("tag index");
  world.motion_ = r.getArray<Motion>("motion");
  world.vertexBegin_ = r.getArray<std::uint32_t>("vertex offsets");
  world.vertexCount_ = r.getArray<std::uint32_t>("vertex counts");
  {
    const auto keys = r.getArray<std::uint64_t>("pair keys");
    world.pairA_ = r.getArray<std::uint32_t>("pair A");
    world.pairB_ = r.getArray<std::uint32_t>("pair B");
    const auto history = r.getArray<StoredPairHistory>("pair history");
    world.pairResult_ = r.getArray<PairResult>("pair forces");
    world.pairInfo_ = r.getArray<ContactInfo>("contact info");
    // The key and the previous area are not kept apart (world.hpp): check them here,
    // against what the engine will compute from the rest.
    const std::size_t pairs = keys.size();
    if (world.pairA_.size() != pairs || world.pairB_.size() != pairs || history.size() != pairs ||
        world.pairResult_.size() != pairs || world.pairInfo_.size() != pairs)
      throw FormatError("pair arrays of different lengths");
    world.pairHistory_.resize(pairs);
    for (std::size_t p = 0; p < pairs; ++p) {
      if (world.pairA_[p] >= world.tag_.size() || world.pairB_[p] >= world.tag_.size())
        throw FormatError("pair refers to a missing body");
      if (keys[p] != world.keyOfPair(p)) throw FormatError("pair key inconsistent with its bodies");
      const StoredPairHistory& h = history[p];
      for (double v : {h.spring, h.previousArea})
        if (!std::isfinite(v))
          throw FormatError("a contact holds a value that is not finite (NaN or infinity)");
      // The engine writes both from one value.
      if (std::memcmp(&h.previousArea, &world.pairInfo_[p].area, sizeof(double)) != 0)
        throw FormatError("pair history and contact info disagree on the overlap area");
      world.pairHistory_[p] = {h.spring, h.overlapCache};
    }
  }
  world.incidenceBegin_ = r.getArray<std::uint32_t>("incidence offsets");
  world.incidence_ = r.getArray<std::uint32_t>("incidence");
  world.material_ = r.getArray<std::uint32_t>("materials");
  world.materialCount_ = r.get<std::uint32_t>("material count");
  world.contactTable_ = r.getArray<ContactParams>("contact table");
  const auto ledgerFlag = r.get<std::uint8_t>("energy ledger flag");
  if (ledgerFlag > 1) throw FormatError("invalid energy ledger flag in world state");
  world.energyLedgerOn_ = ledgerFlag != 0;
  world.energyTotals_ = r.get<EnergyTotals>("energy totals");
  world.pairEnergy_ = r.getArray<PairEnergy>("pair energy");
  if (r.remaining() != 0) throw FormatError("trailing bytes after the state");
  return world;
}

void World::validateLoadedState() const {
  // Sizes and indices must agree, or the step would read out of bounds; values must be
  // finite, since polydem never writes a state that is not (the blow-up check runs
  // before every checkpoint and snapshot). A state that passes is safe to step.
  const std::size_t n = tag_.size();
  for (const auto* a : {&x_, &y_, &angle_, &vx_, &vy_, &omega_, &fx_, &fy_, &torque_, &inverseMass_,
                        &inverseInertia_, &mass_, &inertia_, &area_, &radius_, &buildX_, &buildY_})
    if (a->size() != n) throw FormatError("body arrays of different lengths");
  if (motion_.size() != n || vertexBegin_.size() != n || vertexCount_.size() != n || material_.size() != n)
    throw FormatError("body arrays of different lengths");
  if (materialCount_ < 1 || contactTable_.size() != static_cast<std::size_t>(materialCount_) * materialCount_)
    throw FormatError("contact table does not match the material count");
  for (const ContactParams& c : contactTable_) {
    // The pair loop trusts the law's tag and its parameters (World::setContactTable's rules).
    if (c.tangentialLaw != contactTable_.front().tangentialLaw ||
        (c.tangentialLaw != TangentialLawKind::CundallStrack &&
         c.tangentialLaw != TangentialLawKind::HaffWerner))
      throw FormatError("invalid tangential law in the contact table");
    if (c.tangentialLaw == TangentialLawKind::HaffWerner &&
        !(c.viscous.viscosity > 0.0 && std::isfinite(c.viscous.viscosity)))
      throw FormatError("invalid tangential viscosity in the contact table");
  }
  for (std::uint32_t m : material_)
    if (m >= materialCount_) throw FormatError("a body's material is not in the contact table");
  const std::size_t corners = localVertexX_.size();
  if (localVertexY_.size() != corners || worldVertexX_.size() != corners || worldVertexY_.size() != corners)
    throw FormatError("corner arrays of different lengths");
  // 2^53 steps: exact as a double, and far from overflowing a long as the run goes on.
  constexpr long kMaxSteps = 1L << 53;
  if (!std::isfinite(time_) || stepCount_ < 0 || stepCount_ > kMaxSteps || listBuilds_ < 0 ||
      listBuilds_ > kMaxSteps)
    throw FormatError("invalid clock");
  if (indexOfTag_.size() != nextTag_) throw FormatError("tag index does not match the tag counter");
  for (std::size_t i = 0; i < n; ++i) {
    if (tag_[i] >= nextTag_ || indexOfTag_[tag_[i]] != i) throw FormatError("tag index inconsistent");
    if (static_cast<std::uint8_t>(motion_[i]) > static_cast<std::uint8_t>(Motion::Driven))
      throw FormatError("unknown motion kind");
    if (vertexCount_[i] < 3 || vertexCount_[i] > static_cast<std::uint32_t>(kMaxPolygonCorners) ||
        vertexBegin_[i] > corners || vertexCount_[i] > corners - vertexBegin_[i])
      throw FormatError("corner range out of bounds");
  }
  // Every entry names a body that names it back (or no body): lookups by tag stay in bounds.
  for (std::size_t tag = 0; tag < indexOfTag_.size(); ++tag)
    if (indexOfTag_[tag] != kNoIndexInState && (indexOfTag_[tag] >= n || tag_[indexOfTag_[tag]] != tag))
      throw FormatError("tag index inconsistent");
  auto finite = [](const std::vector<double>& values) {
    return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
  };
  for (const auto* a : {&x_, &y_, &angle_, &vx_, &vy_, &omega_, &fx_, &fy_, &torque_, &area_, &radius_,
                        &buildX_, &buildY_, &localVertexX_, &localVertexY_, &worldVertexX_, &worldVertexY_})
    if (!finite(*a)) throw FormatError("a body holds a value that is not finite (NaN or infinity)");
  for (std::size_t i = 0; i < n; ++i) {
    const bool dynamic = motion_[i] == Motion::Dynamic;
    const bool massValid = dynamic ? mass_[i] > 0.0 && std::isfinite(mass_[i]) && inertia_[i] > 0.0 &&
                                         std::isfinite(inertia_[i]) && inverseMass_[i] > 0.0 &&
                                         std::isfinite(inverseMass_[i]) && inverseInertia_[i] > 0.0 &&
                                         std::isfinite(inverseInertia_[i])
                                   : inverseMass_[i] == 0.0 && inverseInertia_[i] == 0.0;
    if (!massValid || !(area_[i] > 0.0) || !(radius_[i] > 0.0))
      throw FormatError("invalid mass or shape of a body");
  }
  const std::size_t pairs = pairA_.size();
  if (pairB_.size() != pairs || pairHistory_.size() != pairs || pairResult_.size() != pairs ||
      pairInfo_.size() != pairs)
    throw FormatError("pair arrays of different lengths");
  if (pairEnergy_.size() != (energyLedgerOn_ ? pairs : 0))
    throw FormatError("pair energy array of a wrong length");
  for (std::size_t p = 0; p < pairs; ++p) {
    if (pairA_[p] >= n || pairB_[p] >= n) throw FormatError("pair refers to a missing body");
    if (!overlapCacheFits(pairHistory_[p].overlapCache, vertexCount_[pairA_[p]], vertexCount_[pairB_[p]]))
      throw FormatError("pair history refers to a missing corner");
    // Sorted by the key of its two tags, lower tag first: the merge and gather rely on it.
    const std::uint32_t low = tag_[pairA_[p]];
    const std::uint32_t high = tag_[pairB_[p]];
    if (motion_[pairA_[p]] != Motion::Dynamic && motion_[pairB_[p]] != Motion::Dynamic)
      throw FormatError("pair of two bodies that do not move under forces");
    if (low >= high || (p > 0 && keyOfPair(p - 1) >= keyOfPair(p)))
      throw FormatError("pair list out of order or inconsistent with its bodies");
    const PairHistory& h = pairHistory_[p];
    const PairResult& f = pairResult_[p];
    const ContactInfo& c = pairInfo_[p];
    for (double v : {h.spring, f.forceX, f.forceY, f.torqueA, f.torqueB, c.area, c.point.x, c.point.y,
                     c.normal.x, c.normal.y, c.normalForce, c.tangentialForce})
      if (!std::isfinite(v))
        throw FormatError("a contact holds a value that is not finite (NaN or infinity)");
  }
  if (candidatesCurrent_) {
    if (incidenceBegin_.size() != n + 1 || incidenceBegin_.front() != 0 ||
        incidenceBegin_.back() != incidence_.size())
      throw FormatError("incidence lists inconsistent");
    for (std::size_t i = 0; i < n; ++i) {
      if (incidenceBegin_[i] > incidenceBegin_[i + 1]) throw FormatError("incidence lists inconsistent");
      for (std::uint32_t k = incidenceBegin_[i]; k < incidenceBegin_[i + 1]; ++k) {
        const std::uint32_t e = incidence_[k];
        if ((e >> 1) >= pairs) throw FormatError("incidence refers to a missing pair");
        if (((e & 1U) ? pairB_[e >> 1] : pairA_[e >> 1]) != i)
          throw FormatError("incidence lists inconsistent");
      }
    }
  }
}

}  // namespace polydem
