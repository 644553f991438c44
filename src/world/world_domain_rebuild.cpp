// A list rebuild of the shared steps (world/domain_decomposition.hpp) without the whole
// state: new slab edges from two small all-gathers, the grains that left a rank's slab
// sent point to point to the rank that now owns them (with the history of their pairs),
// and the ghost lists refreshed from the slabs around, all in the rank's own World, in
// place. Every rank computes the same edges from the same gathered numbers, so the cut
// does not depend on who computes it; which rank owns a grain never changes a bit.
#include "world/domain_stepper.hpp"

#include <algorithm>
#include <utility>

namespace polydem {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

void count(Traffic& traffic, std::size_t bytes, long messages = 1) {
  traffic.bytes += static_cast<long>(bytes);
  traffic.messages += messages;
}

/// Sizes first (sparseAllToAll's MPI_Alltoall, counted with the reductions), then the
/// non-empty buffers.
std::vector<std::vector<char>> sendSparse(const Communicator& comm, const std::vector<std::vector<char>>& out,
                                          Traffic& traffic) {
  DomainCounters& counters = mutableDomainCounters();
  const auto me = static_cast<std::size_t>(comm.rank());
  for (std::size_t r = 0; r < out.size(); ++r)
    if (r != me && !out[r].empty()) count(traffic, out[r].size());
  count(counters.reductions, (out.size() - 1) * sizeof(std::uint64_t));
  return sparseAllToAll(comm, out);
}

}  // namespace

std::vector<double> DomainStepper::balancedEdges(const std::vector<double>& sortedKeys) {
  // Edge k (between ranks k-1 and k) goes where the first k ranks would own k N / R
  // grains: when they own fewer, rank k gives them its lowest; when more, rank k-1
  // gives rank k its highest. Each rank proposes the edges it can move from its own
  // grains (it keeps one at least), and every rank takes the same proposals.
  DomainCounters& counters = mutableDomainCounters();
  const auto ranks = static_cast<std::size_t>(comm_.size());
  const auto me = static_cast<std::size_t>(comm_.rank());
  const auto mine = static_cast<std::int64_t>(sortedKeys.size());
  Packer countPack;
  countPack.put(mine);
  count(counters.reductions, countPack.bytes().size());
  std::vector<std::int64_t> prefix(ranks + 1, 0);
  {
    const std::vector<std::vector<char>> counts = comm_.allGather(countPack.bytes());
    for (std::size_t r = 0; r < ranks; ++r)
      prefix[r + 1] = prefix[r] + Unpacker(counts[r]).get<std::int64_t>();
  }
  const std::int64_t total = prefix[ranks];
  const auto shortfall = [&](std::size_t edge) {  // grains the ranks below `edge` lack
    return static_cast<std::int64_t>(edge) * total / static_cast<std::int64_t>(ranks) - prefix[edge];
  };
  std::uint8_t lowerSet = 0;
  std::uint8_t upperSet = 0;
  double lower = 0.0;
  double upper = 0.0;
  if (me >= 1 && shortfall(me) > 0) {
    const std::int64_t give = std::min(shortfall(me), mine - 1);
    if (give > 0) lowerSet = 1, lower = sortedKeys[static_cast<std::size_t>(give)];
  }
  if (me + 1 < ranks && shortfall(me + 1) < 0) {
    const std::int64_t give = std::min(-shortfall(me + 1), mine - 1);
    if (give > 0) upperSet = 1, upper = sortedKeys[static_cast<std::size_t>(mine - give)];
  }
  Packer proposal;
  proposal.put(lowerSet), proposal.put(lower), proposal.put(upperSet), proposal.put(upper);
  count(counters.reductions, proposal.bytes().size());
  const std::vector<std::vector<char>> proposals = comm_.allGather(proposal.bytes());
  std::vector<double> edges = edges_;
  for (std::size_t r = 0; r < ranks; ++r) {
    Unpacker u(proposals[r]);
    const auto hasLower = u.get<std::uint8_t>();
    const auto lowerEdge = u.get<double>();
    const auto hasUpper = u.get<std::uint8_t>();
    const auto upperEdge = u.get<double>();
    if (hasLower != 0) edges[r] = lowerEdge;
    if (hasUpper != 0) edges[r + 1] = upperEdge;
  }
  edges[0] = -kInfinity;
  edges[ranks] = kInfinity;
  for (std::size_t k = 2; k < ranks; ++k) edges[k] = std::max(edges[k], edges[k - 1]);
  return edges;
}

void DomainStepper::redistribute() {
  World& l = *local_;
  DomainCounters& counters = mutableDomainCounters();
  const auto ranks = static_cast<std::size_t>(comm_.size());
  const auto me = static_cast<std::size_t>(comm_.rank());
  const bool ledger = l.energyLedgerOn_;

  // 1. The new edges, from my grains in slab order.
  std::vector<std::uint32_t> mine;
  for (std::size_t i = 0; i < l.tag_.size(); ++i)
    if (l.domainOwned_[i] != 0) mine.push_back(static_cast<std::uint32_t>(i));
  std::sort(mine.begin(), mine.end(), [&l](std::uint32_t a, std::uint32_t b) {
    const double xa = slabKey(l.x_[a]);
    const double xb = slabKey(l.x_[b]);
    return xa < xb || (xa == xb && l.tag_[a] < l.tag_[b]);
  });
  {
    std::vector<double> keys(mine.size());
    for (std::size_t k = 0; k < mine.size(); ++k) keys[k] = slabKey(l.x_[mine[k]]);
    edges_ = balancedEdges(keys);
  }

  // 2. The grains that left my slab go to their new owner with every pair they are in
  // (the history one process keeps; a pair the owner has already is the same bits).
  // Their results are not sent: the rebuild starts every force record from zero.
  std::vector<char> owned(l.domainOwned_.begin(), l.domainOwned_.end());
  std::vector<Packer> leaving(ranks);
  for (std::uint32_t i : mine) {
    const std::size_t to = ownerOf(slabKey(l.x_[i]));
    if (to == me) continue;
    Packer& p = leaving[to];
    p.put(l.tag_[i]);
    for (double v : {l.x_[i], l.y_[i], l.angle_[i], l.vx_[i], l.vy_[i], l.omega_[i]}) p.put(v);
    const std::uint32_t first = l.incidenceBegin_[i];
    const std::uint32_t last = l.incidenceBegin_[i + 1];
    p.put(last - first);
    bool loaded = false;
    for (std::uint32_t k = first; k < last; ++k) {
      const std::uint32_t q = l.incidence_[k] >> 1;
      p.put(l.keyOfPair(q));
      p.put(l.pairHistory_[q]);
      p.put(l.pairInfo_[q]);
      if (ledger) p.put(l.pairEnergy_[q]);
      loaded = loaded || l.pairHistory_[q].spring != 0.0;
    }
    owned[i] = 0;
    ++counters.grainsMoved;
    counters.grainsMovedInContact += loaded ? 1 : 0;
    counters.pairsMigrated += last - first;
  }
  std::vector<std::vector<char>> out(ranks);
  for (std::size_t r = 0; r < ranks; ++r) out[r] = std::move(leaving[r].bytes());
  const std::vector<std::vector<char>> arrived = sendSparse(comm_, out, counters.migration);

  // A body of a received tag: the one this rank holds (a ghost until now), or one
  // appended from the whole state, whose shapes every rank has.
  std::vector<char> ghost(l.tag_.size(), 0);
  const auto place = [&](std::uint32_t tag) {
    if (tag < l.indexOfTag_.size() && l.indexOfTag_[tag] != World::kNoIndex) return l.indexOfTag_[tag];
    l.appendBodyOf(whole_, whole_.indexOfTag_[tag]);
    owned.push_back(0);
    ghost.push_back(0);
    return static_cast<std::uint32_t>(l.tag_.size() - 1);
  };
  const auto readState = [&l](Unpacker& u, std::uint32_t i) {
    for (std::vector<double>* field : {&l.x_, &l.y_, &l.angle_, &l.vx_, &l.vy_, &l.omega_})
      (*field)[i] = u.get<double>();
  };
  struct PendingPair {
    std::uint64_t key;
    World::PairHistory history;
    World::ContactInfo info;
    PairEnergy energy;
  };
  std::vector<PendingPair> pending;
  for (const std::vector<char>& pack : arrived) {
    Unpacker u(pack);
    while (!u.atEnd()) {
      const std::uint32_t i = place(u.get<std::uint32_t>());
      readState(u, i);
      owned[i] = 1;
      const auto pairs = u.get<std::uint32_t>();
      for (std::uint32_t k = 0; k < pairs; ++k) {
        PendingPair e{};
        e.key = u.get<std::uint64_t>();
        e.history = u.get<World::PairHistory>();
        e.info = u.get<World::ContactInfo>();
        if (ledger) e.energy = u.get<PairEnergy>();
        pending.push_back(e);
      }
    }
  }

  // 3. The ghost lists of the new slabs: each rank sends its grains in another's halo,
  // in its storage order, which is then the order of the steps' exchanges.
  std::vector<std::vector<std::uint32_t>> sendTags(ranks), receiveTags(ranks);
  std::vector<Packer> haloOut(ranks);
  for (std::size_t i = 0; i < l.tag_.size(); ++i) {
    if (owned[i] == 0) continue;
    forEachHaloRank(l.x_[i], [&](std::size_t q) {
      haloOut[q].put(l.tag_[i]);
      for (double v : {l.x_[i], l.y_[i], l.angle_[i], l.vx_[i], l.vy_[i], l.omega_[i]}) haloOut[q].put(v);
      sendTags[q].push_back(l.tag_[i]);
    });
  }
  for (std::size_t r = 0; r < ranks; ++r) out[r] = std::move(haloOut[r].bytes());
  const std::vector<std::vector<char>> halo = sendSparse(comm_, out, counters.halo);
  for (std::size_t r = 0; r < ranks; ++r) {
    Unpacker u(halo[r]);
    while (!u.atEnd()) {
      const std::uint32_t tag = u.get<std::uint32_t>();
      const std::uint32_t i = place(tag);
      readState(u, i);
      ghost[i] = 1;
      receiveTags[r].push_back(tag);
    }
  }

  // 4. The domain in place: grains neither mine nor ghosts go (with their pairs), the
  // storage order of the others is kept; arrivals stand at the end. Storage order never
  // changes a bit: pairs are sorted by tag key and every body gathers in key order.
  std::vector<char> remove(l.tag_.size(), 0);
  std::vector<char> ownedAfter;
  ownedAfter.reserve(l.tag_.size());
  for (std::size_t i = 0; i < l.tag_.size(); ++i) {
    remove[i] = l.motion_[i] == Motion::Dynamic && owned[i] == 0 && ghost[i] == 0 ? 1 : 0;
    if (remove[i] == 0) ownedAfter.push_back(owned[i]);
  }
  const bool forcesCurrent = l.forcesCurrent_;
  const bool candidatesCurrent = l.candidatesCurrent_;
  l.removeMarked(remove);
  l.domainOwned_ = std::move(ownedAfter);

  // 5. The arrivals' pairs this rank did not hold, merged into the key-sorted list (the
  // rebuild then keeps the history of the pairs that stay candidates).
  std::sort(pending.begin(), pending.end(),
            [](const PendingPair& a, const PendingPair& b) { return a.key < b.key; });
  const auto present = [&l](std::uint32_t tag) {
    return tag < l.indexOfTag_.size() && l.indexOfTag_[tag] != World::kNoIndex;
  };
  const std::size_t held = l.pairA_.size();
  std::vector<std::uint32_t> pairA, pairB;
  std::vector<World::PairHistory> histories;
  std::vector<World::ContactInfo> infos;
  std::vector<World::PairResult> results;
  std::vector<PairEnergy> energies;
  std::size_t p = 0;
  const auto keepHeld = [&](std::size_t q) {
    pairA.push_back(l.pairA_[q]), pairB.push_back(l.pairB_[q]);
    histories.push_back(l.pairHistory_[q]), infos.push_back(l.pairInfo_[q]);
    results.push_back(l.pairResult_[q]);
    if (ledger) energies.push_back(l.pairEnergy_[q]);
  };
  for (std::size_t k = 0; k < pending.size(); ++k) {
    const PendingPair& e = pending[k];
    if (k > 0 && pending[k - 1].key == e.key) continue;  // both grains came here
    const auto low = static_cast<std::uint32_t>(e.key >> 32);
    const auto high = static_cast<std::uint32_t>(e.key & 0xffffffffU);
    if (!present(low) || !present(high)) continue;  // out of reach: not a candidate now
    while (p < held && l.keyOfPair(p) < e.key) keepHeld(p++);
    if (p < held && l.keyOfPair(p) == e.key) continue;  // held already, the same bits
    pairA.push_back(l.indexOfTag_[low]), pairB.push_back(l.indexOfTag_[high]);
    histories.push_back(e.history), infos.push_back(e.info);
    results.push_back(World::PairResult{0.0, 0.0, 0.0, 0.0});
    if (ledger) energies.push_back(e.energy);
  }
  while (p < held) keepHeld(p++);
  l.pairA_ = std::move(pairA), l.pairB_ = std::move(pairB);
  l.pairHistory_ = std::move(histories), l.pairInfo_ = std::move(infos), l.pairResult_ = std::move(results);
  if (ledger) l.pairEnergy_ = std::move(energies);
  l.forcesCurrent_ = forcesCurrent;
  l.candidatesCurrent_ = candidatesCurrent;
  l.updateWorldVertices();
  l.rebuildIncidence();

  const auto toLocal = [&l](const std::vector<std::uint32_t>& tags) {
    std::vector<std::uint32_t> indices(tags.size());
    for (std::size_t k = 0; k < tags.size(); ++k) indices[k] = l.indexOfTag_[tags[k]];
    return indices;
  };
  for (std::size_t r = 0; r < ranks; ++r) {
    sendTo_[r] = toLocal(sendTags[r]);
    receiveFrom_[r] = toLocal(receiveTags[r]);
  }
  setPartners();
  countCut();
}

}  // namespace polydem
