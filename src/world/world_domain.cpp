// World's steps shared out over the ranks (world/domain_decomposition.hpp): the slabs,
// a rank's domain cut from the whole state, the ghosts' exchange, the state gathered
// back, and the loop of the ranks that serve rank 0.
#include "parallel/communicator.hpp"
#include "world/domain_decomposition.hpp"
#include "world/thread_pool.hpp"
#include "world/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <type_traits>
#include <utility>

namespace polydem {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

enum class Command : std::uint8_t { Advance = 1, Quit = 2 };

/// What rank 0 asks of the others, before the state it sends.
struct CommandHeader {
  Command command = Command::Quit;
  std::uint8_t drivenEachStep = 0;         ///< rank 0 sets driven velocities before every step
  std::int32_t threads = 1;                ///< the threads of rank 0's World, so of every rank
  std::int64_t minParallelIterations = 0;  ///< and its parallel threshold
  std::int64_t steps = 0;
};

class Packer {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t at = bytes_.size();
    bytes_.resize(at + sizeof(T));
    std::memcpy(bytes_.data() + at, &value, sizeof(T));
  }
  std::vector<char>& bytes() { return bytes_; }

 private:
  std::vector<char> bytes_;
};

class Unpacker {
 public:
  explicit Unpacker(const std::vector<char>& bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  bool atEnd() const { return at_ >= bytes_.size(); }

 private:
  const std::vector<char>& bytes_;
  std::size_t at_ = 0;
};

DomainCounters counters;

/// The owner of a wall, a driven body, or a tag not in the world.
constexpr std::size_t kNobody = std::numeric_limits<std::size_t>::max();

/// x as the slabs sort it: NaN (a blown-up grain, reported after the chunk) last.
double slabKey(double x) { return std::isnan(x) ? kInfinity : x; }

}  // namespace

class DomainStepper {
 public:
  DomainStepper(World& whole, const Communicator& comm) : whole_(whole), comm_(comm) {}

  /// `steps` steps of the whole world, shared with the other ranks; `beforeEachStep`
  /// (rank 0's, when drivenEachStep) sets the driven velocities, which rank 0 then sends.
  void run(long steps, const World::BeforeStep* beforeEachStep, bool drivenEachStep);
  static World wholeFrom(const std::vector<char>& state, int threads) {
    return World::deserializeState(state.data(), state.size(), threads, false);
  }

 private:
  void decompose();
  void countMoves(const std::vector<std::size_t>& owner);
  void cutDomain(const std::vector<char>& keep, const std::vector<char>& owned);
  void exchangeGhosts();
  void shareDrivenVelocities();
  std::vector<char> packOwned() const;
  std::vector<std::size_t> pairsOfThisRank() const;
  void bookStepEnergy();
  /// The whole state from the domains: on every rank (a rebuild cuts again) or on rank 0.
  void gatherWhole(bool everywhere);

  World& whole_;
  const Communicator& comm_;
  std::unique_ptr<World> local_;
  std::vector<std::size_t> previousOwner_;  ///< by tag, at the last cut (for the counters)
  /// Per rank, in the whole world's storage order: the local indices of my grains that
  /// are its ghosts, and of my ghosts that are its grains.
  std::vector<std::vector<std::uint32_t>> sendTo_, receiveFrom_;
};

void DomainStepper::decompose() {
  const World& w = whole_;
  const std::size_t n = w.tag_.size();
  const auto ranks = static_cast<std::size_t>(comm_.size());
  const auto me = static_cast<std::size_t>(comm_.rank());
  std::vector<std::uint32_t> grains;
  double maxRadius = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (w.motion_[i] != Motion::Dynamic) continue;
    grains.push_back(static_cast<std::uint32_t>(i));
    maxRadius = std::max(maxRadius, w.radius_[i]);
  }
  std::sort(grains.begin(), grains.end(), [&w](std::uint32_t a, std::uint32_t b) {
    const double xa = slabKey(w.x_[a]);
    const double xb = slabKey(w.x_[b]);
    return xa < xb || (xa == xb && w.tag_[a] < w.tag_[b]);
  });
  // Slab edges follow the grain count: rank r owns the r-th of `ranks` equal shares.
  std::vector<std::size_t> owner(n, kNobody);
  std::vector<double> lo(ranks, kInfinity), hi(ranks, -kInfinity);
  std::size_t r = 0;
  for (std::size_t k = 0; k < grains.size(); ++k) {
    while (k >= (r + 1) * grains.size() / ranks) ++r;
    owner[grains[k]] = r;
    lo[r] = std::min(lo[r], slabKey(w.x_[grains[k]]));
    hi[r] = std::max(hi[r], slabKey(w.x_[grains[k]]));
  }
  countMoves(owner);
  // Any pair a rank's grain may form before the next rebuild has its centres closer
  // than R_i + R_j + skin, so its other grain is within the halo; the second skin is a
  // margin for the rounding of the two tests.
  const double halo = 2.0 * maxRadius + 2.0 * w.settings_.verletSkin;
  const auto ghostOf = [&](std::size_t rank, std::size_t i) {
    const double x = w.x_[i];
    return owner[i] != rank && lo[rank] <= hi[rank] && x >= lo[rank] - halo && x <= hi[rank] + halo;
  };
  std::vector<char> keep(n, 0), owned(n, 0);
  std::vector<std::vector<std::uint32_t>> sendTo(ranks), receiveFrom(ranks);
  for (std::size_t i = 0; i < n; ++i) {
    if (w.motion_[i] != Motion::Dynamic) {
      keep[i] = 1;
      continue;
    }
    owned[i] = owner[i] == me ? 1 : 0;
    keep[i] = owned[i] != 0 || ghostOf(me, i) ? 1 : 0;
    if (owner[i] == me) {
      for (std::size_t q = 0; q < ranks; ++q)
        if (q != me && ghostOf(q, i)) sendTo[q].push_back(static_cast<std::uint32_t>(i));
    } else if (keep[i] != 0) {
      receiveFrom[owner[i]].push_back(static_cast<std::uint32_t>(i));
    }
  }
  cutDomain(keep, owned);
  const auto toLocal = [this](std::vector<std::uint32_t>& indices) {
    for (std::uint32_t& i : indices) i = local_->indexOfTag_[whole_.tag_[i]];
  };
  for (auto& list : sendTo) toLocal(list);
  for (auto& list : receiveFrom) toLocal(list);
  sendTo_ = std::move(sendTo);
  receiveFrom_ = std::move(receiveFrom);
}

void DomainStepper::countMoves(const std::vector<std::size_t>& owner) {
  const World& w = whole_;
  ++counters.decompositions;
  const auto loaded = [&w](std::size_t i) {
    if (!w.candidatesCurrent_) return false;
    for (std::uint32_t k = w.incidenceBegin_[i]; k < w.incidenceBegin_[i + 1]; ++k)
      if (w.pairHistory_[w.incidence_[k] >> 1].spring != 0.0) return true;
    return false;
  };
  if (!previousOwner_.empty()) {
    for (std::size_t i = 0; i < owner.size(); ++i) {
      const std::uint32_t tag = w.tag_[i];
      if (w.motion_[i] != Motion::Dynamic || tag >= previousOwner_.size() || previousOwner_[tag] == kNobody ||
          previousOwner_[tag] == owner[i])
        continue;
      ++counters.grainsMoved;
      if (loaded(i)) ++counters.grainsMovedInContact;
    }
  }
  previousOwner_.assign(w.indexOfTag_.size(), kNobody);
  for (std::size_t i = 0; i < owner.size(); ++i) previousOwner_[w.tag_[i]] = owner[i];
}

void DomainStepper::cutDomain(const std::vector<char>& keep, const std::vector<char>& owned) {
  local_ = std::make_unique<World>(whole_);
  World& l = *local_;
  const bool forcesCurrent = l.forcesCurrent_;
  const bool candidatesCurrent = l.candidatesCurrent_;
  std::vector<char> remove(keep.size());
  for (std::size_t i = 0; i < keep.size(); ++i) remove[i] = keep[i] == 0 ? 1 : 0;
  l.removeMarked(remove);  // keeps the storage order and the surviving pairs' history
  l.domainOwned_.assign(l.tag_.size(), 0);
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (owned[i] != 0) l.domainOwned_[l.indexOfTag_[whole_.tag_[i]]] = 1;
  // The pairs of two ghosts, or of a ghost and a wall, are other ranks'.
  std::size_t kept = 0;
  for (std::size_t p = 0; p < l.pairA_.size(); ++p) {
    if (l.domainOwned_[l.pairA_[p]] == 0 && l.domainOwned_[l.pairB_[p]] == 0) continue;
    l.pairA_[kept] = l.pairA_[p], l.pairB_[kept] = l.pairB_[p];
    l.pairHistory_[kept] = l.pairHistory_[p];
    l.pairInfo_[kept] = l.pairInfo_[p];
    l.pairResult_[kept] = l.pairResult_[p];
    if (l.energyLedgerOn_) l.pairEnergy_[kept] = l.pairEnergy_[p];
    ++kept;
  }
  l.pairA_.resize(kept), l.pairB_.resize(kept);
  l.pairHistory_.resize(kept), l.pairInfo_.resize(kept), l.pairResult_.resize(kept);
  if (l.energyLedgerOn_) l.pairEnergy_.resize(kept);
  l.forcesCurrent_ = forcesCurrent;
  l.candidatesCurrent_ = candidatesCurrent;
  l.updateWorldVertices();
  l.rebuildIncidence();
}

void DomainStepper::exchangeGhosts() {
  World& l = *local_;
  std::vector<std::vector<char>> out(sendTo_.size());
  for (std::size_t q = 0; q < sendTo_.size(); ++q) {
    Packer p;
    for (std::uint32_t i : sendTo_[q])
      for (double v : {l.x_[i], l.y_[i], l.angle_[i], l.vx_[i], l.vy_[i], l.omega_[i]}) p.put(v);
    out[q] = std::move(p.bytes());
  }
  const std::vector<std::vector<char>> in = comm_.allToAll(out);
  for (std::size_t q = 0; q < receiveFrom_.size(); ++q) {
    Unpacker u(in[q]);
    for (std::uint32_t i : receiveFrom_[q]) {
      for (std::vector<double>* field : {&l.x_, &l.y_, &l.angle_, &l.vx_, &l.vy_, &l.omega_})
        (*field)[i] = u.get<double>();
      l.updateWorldVerticesOf(i);
    }
  }
}

void DomainStepper::shareDrivenVelocities() {
  // Every domain holds every wall and driven body, in the whole world's order.
  World& l = *local_;
  Packer p;
  if (comm_.isRoot())
    for (std::size_t i = 0; i < l.tag_.size(); ++i)
      if (l.motion_[i] != Motion::Dynamic)
        for (double v : {l.vx_[i], l.vy_[i], l.omega_[i]}) p.put(v);
  comm_.broadcast(p.bytes());
  if (comm_.isRoot()) return;
  Unpacker u(p.bytes());
  for (std::size_t i = 0; i < l.tag_.size(); ++i)
    if (l.motion_[i] != Motion::Dynamic)
      for (std::vector<double>* field : {&l.vx_, &l.vy_, &l.omega_}) (*field)[i] = u.get<double>();
}

std::vector<char> DomainStepper::packOwned() const {
  const World& l = *local_;
  Packer p;
  std::uint64_t grains = 0;
  for (char own : l.domainOwned_) grains += own != 0 ? 1 : 0;
  p.put(grains);
  for (std::size_t i = 0; i < l.tag_.size(); ++i) {
    if (l.domainOwned_[i] == 0) continue;
    p.put(l.tag_[i]);
    for (double v : {l.x_[i], l.y_[i], l.angle_[i], l.vx_[i], l.vy_[i], l.omega_[i], l.fx_[i], l.fy_[i],
                     l.torque_[i], l.buildX_[i], l.buildY_[i]})
      p.put(v);
  }
  const std::vector<std::size_t> mine = pairsOfThisRank();
  p.put(static_cast<std::uint64_t>(mine.size()));
  for (std::size_t q : mine) {
    p.put(l.keyOfPair(q));
    p.put(l.pairHistory_[q]);
    p.put(l.pairResult_[q]);
    p.put(l.pairInfo_[q]);
    if (l.energyLedgerOn_) p.put(l.pairEnergy_[q]);
  }
  return std::move(p.bytes());
}

std::vector<std::size_t> DomainStepper::pairsOfThisRank() const {
  // A pair is the rank's of its lower-tag grain (of its grain, with a wall): each pair
  // once over all ranks.
  const World& l = *local_;
  std::vector<std::size_t> mine;
  for (std::size_t q = 0; q < l.pairA_.size(); ++q) {
    const std::uint32_t a = l.pairA_[q];
    const std::uint32_t principal = l.motion_[a] == Motion::Dynamic ? a : l.pairB_[q];
    if (l.domainOwned_[principal] != 0) mine.push_back(q);
  }
  return mine;
}

void DomainStepper::bookStepEnergy() {
  // The ledger's sums, on rank 0 in key order (pairs) and tag order (gravity) as one
  // process books them; the other ranks' totals are not used.
  World& l = *local_;
  l.computeStepWork();
  Packer p;
  const std::vector<std::size_t> mine = pairsOfThisRank();
  p.put(static_cast<std::uint64_t>(mine.size()));
  for (std::size_t q : mine) {
    p.put(l.keyOfPair(q));
    p.put(l.pairStepWork_[q]);
  }
  for (std::size_t i = 0; i < l.tag_.size(); ++i) {
    if (l.domainOwned_[i] == 0) continue;
    p.put(l.tag_[i]);
    p.put(l.gravityWorkOf(i));
  }
  const std::vector<std::vector<char>> packs = comm_.gatherToRoot(p.bytes());
  if (!comm_.isRoot()) return;
  std::vector<std::pair<std::uint64_t, PairStepWork>> works;
  std::vector<std::pair<std::uint32_t, double>> gravity;
  for (const std::vector<char>& pack : packs) {
    Unpacker u(pack);
    const auto count = u.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < count; ++k) {
      const auto key = u.get<std::uint64_t>();
      works.emplace_back(key, u.get<PairStepWork>());
    }
    while (!u.atEnd()) {
      const auto tag = u.get<std::uint32_t>();
      gravity.emplace_back(tag, u.get<double>());
    }
  }
  const auto byFirst = [](const auto& a, const auto& b) { return a.first < b.first; };
  std::sort(works.begin(), works.end(), byFirst);
  std::sort(gravity.begin(), gravity.end(), byFirst);
  EnergyTotals& t = whole_.energyTotals_;
  for (const auto& [key, work] : works) World::bookPairWork(t, work);
  for (const auto& [tag, work] : gravity) t.workGravity += work;
}

void DomainStepper::gatherWhole(bool everywhere) {
  const std::vector<std::vector<char>> packs =
      everywhere ? comm_.allGather(packOwned()) : comm_.gatherToRoot(packOwned());
  if (!everywhere && !comm_.isRoot()) return;
  World& w = whole_;
  const World& l = *local_;
  struct PairEntry {
    std::uint64_t key;
    World::PairHistory history;
    World::PairResult result;
    World::ContactInfo info;
    PairEnergy energy;
  };
  std::vector<PairEntry> pairs;
  for (const std::vector<char>& pack : packs) {
    Unpacker u(pack);
    const auto grains = u.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < grains; ++k) {
      const std::size_t i = w.indexOfTag_[u.get<std::uint32_t>()];
      for (std::vector<double>* field : {&w.x_, &w.y_, &w.angle_, &w.vx_, &w.vy_, &w.omega_, &w.fx_, &w.fy_,
                                         &w.torque_, &w.buildX_, &w.buildY_})
        (*field)[i] = u.get<double>();
    }
    const auto count = u.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < count; ++k) {
      PairEntry e{};
      e.key = u.get<std::uint64_t>();
      e.history = u.get<World::PairHistory>();
      e.result = u.get<World::PairResult>();
      e.info = u.get<World::ContactInfo>();
      if (w.energyLedgerOn_) e.energy = u.get<PairEnergy>();
      pairs.push_back(e);
    }
  }
  // Walls and driven bodies moved alike on every rank: this rank's copy is theirs.
  for (std::size_t j = 0; j < l.tag_.size(); ++j) {
    if (l.motion_[j] == Motion::Dynamic) continue;
    const std::size_t i = w.indexOfTag_[l.tag_[j]];
    w.x_[i] = l.x_[j], w.y_[i] = l.y_[j], w.angle_[i] = l.angle_[j];
    w.vx_[i] = l.vx_[j], w.vy_[i] = l.vy_[j], w.omega_[i] = l.omega_[j];
    w.buildX_[i] = l.buildX_[j], w.buildY_[i] = l.buildY_[j];
  }
  std::sort(pairs.begin(), pairs.end(), [](const PairEntry& a, const PairEntry& b) { return a.key < b.key; });
  const std::size_t m = pairs.size();
  w.pairA_.resize(m), w.pairB_.resize(m);
  w.pairHistory_.resize(m), w.pairResult_.resize(m), w.pairInfo_.resize(m);
  for (std::size_t q = 0; q < m; ++q) {
    w.pairA_[q] = w.indexOfTag_[pairs[q].key >> 32];
    w.pairB_[q] = w.indexOfTag_[pairs[q].key & 0xffffffffU];
    w.pairHistory_[q] = pairs[q].history;
    w.pairResult_[q] = pairs[q].result;
    w.pairInfo_[q] = pairs[q].info;
  }
  if (w.energyLedgerOn_) {
    w.pairEnergy_.resize(m);
    for (std::size_t q = 0; q < m; ++q) w.pairEnergy_[q] = pairs[q].energy;
  }
  w.time_ = l.time_;
  w.stepCount_ = l.stepCount_;
  w.listBuilds_ = l.listBuilds_;
  w.forcesCurrent_ = l.forcesCurrent_;
  w.candidatesCurrent_ = l.candidatesCurrent_;
  w.rebuildIncidence();
  w.updateWorldVertices();
  // The force on a wall or a driven body: its pair records summed in key order, here
  // where all of them are, as one process sums them.
  for (std::size_t i = 0; i < w.tag_.size(); ++i)
    if (w.motion_[i] != Motion::Dynamic) w.gatherForcesOf(static_cast<std::int64_t>(i));
}

void DomainStepper::run(long steps, const World::BeforeStep* beforeEachStep, bool drivenEachStep) {
  decompose();
  const double dt = whole_.settings_.timeStep;
  const double halfDt = 0.5 * dt;
  for (long s = 0; s < steps; ++s) {
    if (drivenEachStep) {
      if (beforeEachStep != nullptr && *beforeEachStep) (*beforeEachStep)(*local_);
      shareDrivenVelocities();
    }
    {
      World& l = *local_;
      parallelFor(l.pool_.get(), l.settings_.minParallelIterations, static_cast<std::int64_t>(l.tag_.size()),
                  [&l, dt, halfDt](std::int64_t i) {
                    l.kickDriftOf(i, dt, halfDt);
                    l.updateWorldVerticesOf(i);
                  });
    }
    exchangeGhosts();
    // Every body is some rank's grain or on every rank: this is one process's "any".
    const bool stale = comm_.any(local_->candidateListStale());
    if (stale) {
      gatherWhole(true);
      decompose();
    }
    World& l = *local_;
    StageClock clock(nullptr);
    l.pairForcesAfterListCheck(stale, clock);
    const auto bodies = static_cast<std::int64_t>(l.tag_.size());
    if (l.energyLedgerOn_) {
      // The ledger needs the half-step velocities between the gather and the kick.
      parallelFor(l.pool_.get(), l.settings_.minParallelIterations, bodies,
                  [&l](std::int64_t i) { l.gatherForcesOf(i); });
      bookStepEnergy();
      parallelFor(l.pool_.get(), l.settings_.minParallelIterations, bodies,
                  [&l, halfDt](std::int64_t i) { l.kickOf(i, halfDt); });
    } else {
      parallelFor(l.pool_.get(), l.settings_.minParallelIterations, bodies, [&l, halfDt](std::int64_t i) {
        l.gatherForcesOf(i);
        l.kickOf(i, halfDt);
      });
    }
    l.forcesCurrent_ = true;
    l.time_ += dt;
    ++l.stepCount_;
  }
  gatherWhole(false);
  local_.reset();
}

bool World::advanceDecomposed(long steps, const BeforeStep& beforeEachStep) {
  const Communicator& comm = Communicator::instance();
  if (!comm.distributed() || !comm.isRoot() || steps <= 0) return false;
  // The first step of a fresh state computes its forces first: rank 0 takes it alone.
  if (!forcesCurrent_) {
    if (beforeEachStep) beforeEachStep(*this);
    step();
    if (--steps == 0) return true;
  }
  CommandHeader header;
  header.command = Command::Advance;
  header.drivenEachStep = beforeEachStep ? 1 : 0;
  header.threads = settings_.threads;
  header.minParallelIterations = settings_.minParallelIterations;
  header.steps = steps;
  Packer p;
  p.put(header);
  comm.broadcast(p.bytes());
  std::vector<char> state = serialize();
  comm.broadcast(state);
  DomainStepper(*this, comm).run(steps, &beforeEachStep, beforeEachStep != nullptr);
  return true;
}

void serveDecomposedSteps() {
  const Communicator& comm = Communicator::instance();
  if (!comm.distributed() || comm.isRoot()) return;
  for (;;) {
    std::vector<char> bytes;
    comm.broadcast(bytes);
    const auto header = Unpacker(bytes).get<CommandHeader>();
    if (header.command != Command::Advance) return;
    std::vector<char> state;
    comm.broadcast(state);
    World whole = DomainStepper::wholeFrom(state, header.threads);
    whole.setThreads(header.threads, header.minParallelIterations);
    DomainStepper(whole, comm).run(header.steps, nullptr, header.drivenEachStep != 0);
  }
}

DomainCounters domainCounters() { return counters; }

void endDecomposedSteps() {
  const Communicator& comm = Communicator::instance();
  if (!comm.distributed() || !comm.isRoot()) return;
  Packer p;
  p.put(CommandHeader{});
  comm.broadcast(p.bytes());
}

}  // namespace polydem
