// World's steps shared out over the ranks (world/domain_decomposition.hpp): a rank's
// domain cut from the whole state at the start of a call, the ghosts' exchange with
// the neighbour slabs, the state gathered back on rank 0, the loop of the ranks that
// serve rank 0 and the counters. The rebuild's migration is world_domain_rebuild.cpp.
#include "world/domain_stepper.hpp"
#include "world/thread_pool.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <optional>
#include <utility>

namespace polydem {
namespace {

/// Adds the seconds since it was made to `seconds` when it goes.
class Stopwatch {
 public:
  explicit Stopwatch(double& seconds) : seconds_(seconds), start_(std::chrono::steady_clock::now()) {}
  ~Stopwatch() {
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  Stopwatch(const Stopwatch&) = delete;
  Stopwatch& operator=(const Stopwatch&) = delete;

 private:
  double& seconds_;
  std::chrono::steady_clock::time_point start_;
};

constexpr double kInfinity = std::numeric_limits<double>::infinity();

enum class Command : std::uint8_t { Advance = 1, Quit = 2, Counters = 3 };

/// What rank 0 asks of the others, before the state it sends.
struct CommandHeader {
  Command command = Command::Quit;
  std::uint8_t drivenEachStep = 0;         ///< rank 0 sets driven velocities before every step
  std::int32_t threads = 1;                ///< the threads of rank 0's World, so of every rank
  std::int64_t minParallelIterations = 0;  ///< and its parallel threshold
  std::int64_t steps = 0;
};

DomainCounters counters;

/// The owner of a wall, a driven body, or a tag not in the world.
constexpr std::size_t kNobody = std::numeric_limits<std::size_t>::max();

void count(Traffic& traffic, std::size_t bytes, long messages = 1) {
  traffic.bytes += static_cast<long>(bytes);
  traffic.messages += messages;
}

}  // namespace

DomainCounters& mutableDomainCounters() { return counters; }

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
  // Slab edges follow the grain count: rank r owns about the r-th of `ranks` equal shares
  // (grains at an edge's very x all go above it).
  edges_.assign(ranks + 1, kInfinity);
  edges_[0] = -kInfinity;
  for (std::size_t r = 1; r < ranks; ++r) {
    const std::size_t first = r * grains.size() / ranks;
    if (first < grains.size()) edges_[r] = slabKey(w.x_[grains[first]]);
  }
  // Any pair a rank's grain may form before the next rebuild has its centres closer
  // than R_i + R_j + skin, so its other grain is within the halo; the second skin is a
  // margin for the rounding of the two tests.
  halo_ = 2.0 * maxRadius + 2.0 * w.settings_.verletSkin;
  std::vector<std::size_t> owner(n, kNobody);
  for (std::uint32_t i : grains) owner[i] = ownerOf(slabKey(w.x_[i]));
  std::vector<char> keep(n, 0), owned(n, 0);
  std::vector<std::vector<std::uint32_t>> sendTo(ranks), receiveFrom(ranks);
  for (std::size_t i = 0; i < n; ++i) {
    if (w.motion_[i] != Motion::Dynamic) {
      keep[i] = 1;
      continue;
    }
    owned[i] = owner[i] == me ? 1 : 0;
    keep[i] = owned[i] != 0 || inHaloOf(me, w.x_[i]) ? 1 : 0;
    if (owner[i] == me) {
      forEachHaloRank(w.x_[i], [&](std::size_t q) { sendTo[q].push_back(static_cast<std::uint32_t>(i)); });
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
  setPartners();
  countCut();
}

void DomainStepper::setPartners() {
  partners_.clear();
  for (std::size_t q = 0; q < sendTo_.size(); ++q)
    if (!sendTo_[q].empty() || !receiveFrom_[q].empty()) partners_.push_back(static_cast<int>(q));
}

void DomainStepper::countCut() const {
  const World& l = *local_;
  long owned = 0;
  long ghosts = 0;
  for (std::size_t i = 0; i < l.tag_.size(); ++i) {
    if (l.motion_[i] != Motion::Dynamic) continue;
    if (l.domainOwned_[i] != 0) {
      ++owned;
    } else {
      ++ghosts;
    }
  }
  ++counters.decompositions;
  counters.ownedAtCuts += owned;
  counters.ghostsAtCuts += ghosts;
}

std::size_t DomainStepper::ownerOf(double key) const {
  // edges_[1..ranks-1] never decrease: the owner is how many of them are <= key.
  const auto inner = edges_.begin() + 1;
  const auto end = edges_.end() - 1;
  return static_cast<std::size_t>(std::upper_bound(inner, end, key) - inner);
}

bool DomainStepper::inHaloOf(std::size_t rank, double x) const {
  return x >= edges_[rank] - halo_ && x <= edges_[rank + 1] + halo_;  // false for NaN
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
  // Neighbours only: the partners are the slabs whose halo holds one of my grains or
  // that own one of my ghosts (two at most while slabs are wider than the halo).
  World& l = *local_;
  std::vector<std::vector<char>> out(partners_.size());
  for (std::size_t k = 0; k < partners_.size(); ++k) {
    Packer p;
    for (std::uint32_t i : sendTo_[static_cast<std::size_t>(partners_[k])])
      for (double v : {l.x_[i], l.y_[i], l.angle_[i], l.vx_[i], l.vy_[i], l.omega_[i]}) p.put(v);
    out[k] = std::move(p.bytes());
    count(counters.ghosts, out[k].size());
  }
  const std::vector<std::vector<char>> in = exchangeWithPartners(comm_, partners_, out);
  for (std::size_t k = 0; k < partners_.size(); ++k) {
    Unpacker u(in[k]);
    for (std::uint32_t i : receiveFrom_[static_cast<std::size_t>(partners_[k])]) {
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
  if (comm_.isRoot()) {
    count(counters.root, p.bytes().size());
    return;
  }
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
  count(counters.root, p.bytes().size());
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

void DomainStepper::gatherWhole() {
  const std::vector<char> mine = packOwned();
  count(counters.root, mine.size());
  const std::vector<std::vector<char>> packs = comm_.gatherToRoot(mine);
  if (!comm_.isRoot()) return;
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
  {
    const Stopwatch watch(counters.secondsCallStart);
    decompose();
  }
  const double dt = whole_.settings_.timeStep;
  const double halfDt = 0.5 * dt;
  for (long s = 0; s < steps; ++s) {
    if (drivenEachStep) {
      if (beforeEachStep != nullptr && *beforeEachStep) (*beforeEachStep)(*local_);
      shareDrivenVelocities();
    }
    // Kick, drift, corners and the list check in one pass, as one process fuses them.
    // The check reads this rank's grains and the walls and driven bodies (its ghosts'
    // positions arrive after it): every body is some rank's grain or on every rank, so
    // the "any" over the ranks is one process's.
    bool moved = !local_->candidatesCurrent_;
    {
      World& l = *local_;
      std::atomic<bool> anyMoved{false};
      const bool check = l.candidatesCurrent_;
      parallelForChunks(l.pool_.get(), l.settings_.minParallelIterations,
                        static_cast<std::int64_t>(l.tag_.size()), [&](std::int64_t begin, std::int64_t end) {
                          bool mine = false;
                          for (std::int64_t i = begin; i < end; ++i) {
                            l.kickDriftOf(i, dt, halfDt);
                            l.updateWorldVerticesOf(i);
                            mine = mine ||
                                   (check && (l.domainOwned_[i] != 0 || l.motion_[i] != Motion::Dynamic) &&
                                    l.movedPastHalfSkin(i));
                          }
                          if (mine) anyMoved.store(true, std::memory_order_relaxed);
                        });
      moved = moved || anyMoved.load(std::memory_order_relaxed);
    }
    {
      const Stopwatch watch(counters.secondsGhosts);
      exchangeGhosts();
    }
    bool stale = false;
    {
      const Stopwatch watch(counters.secondsAny);
      stale = comm_.any(moved);
    }
    count(counters.reductions, sizeof(int));
    if (stale) {
      const Stopwatch watch(counters.secondsRebuild);
      redistribute();
      ++counters.rebuilds;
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
    ++counters.steps;
  }
  const Stopwatch watch(counters.secondsCallEnd);
  gatherWhole();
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
  {
    const Stopwatch watch(counters.secondsCallStart);
    std::vector<char> state = serializeForRanks();
    comm.broadcast(state);
    count(counters.root, p.bytes().size() + state.size(), 2);
  }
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
    if (header.command == Command::Counters) {
      Packer p;
      p.put(counters);
      comm.gatherToRoot(p.bytes());
      continue;
    }
    if (header.command != Command::Advance) return;
    std::vector<char> state;
    std::optional<World> received;
    {
      const Stopwatch watch(counters.secondsCallStart);
      comm.broadcast(state);
      received.emplace(DomainStepper::wholeFrom(state, header.threads));
    }
    World& whole = *received;
    whole.setThreads(header.threads, header.minParallelIterations);
    DomainStepper(whole, comm).run(header.steps, nullptr, header.drivenEachStep != 0);
  }
}

DomainCounters domainCounters() { return counters; }

std::vector<DomainCounters> domainCountersOfAllRanks() {
  const Communicator& comm = Communicator::instance();
  if (!comm.distributed()) return {counters};
  if (!comm.isRoot()) return {};
  CommandHeader header;
  header.command = Command::Counters;
  Packer command;
  command.put(header);
  comm.broadcast(command.bytes());
  Packer mine;
  mine.put(counters);
  std::vector<DomainCounters> all;
  for (const std::vector<char>& pack : comm.gatherToRoot(mine.bytes()))
    all.push_back(Unpacker(pack).get<DomainCounters>());
  return all;
}

std::string describeDomainTraffic(const std::vector<DomainCounters>& before,
                                  const std::vector<DomainCounters>& after, const std::string& prefix) {
  std::string text;
  for (std::size_t r = 0; r < after.size() && r < before.size(); ++r) {
    const DomainCounters& a = after[r];
    const DomainCounters& b = before[r];
    const double steps = static_cast<double>(std::max(1L, a.steps - b.steps));
    const long cuts = a.decompositions - b.decompositions;
    const long calls = cuts - (a.rebuilds - b.rebuilds);
    const double owned =
        static_cast<double>(a.ownedAtCuts - b.ownedAtCuts) / static_cast<double>(std::max(1L, cuts));
    const double ghosts =
        static_cast<double>(a.ghostsAtCuts - b.ghostsAtCuts) / static_cast<double>(std::max(1L, cuts));
    const auto perStep = [steps](const Traffic& x, const Traffic& y, const char* name) {
      char part[128];
      std::snprintf(part, sizeof part, ", %s %.0f B in %.3g msg", name,
                    static_cast<double>(x.bytes - y.bytes) / steps,
                    static_cast<double>(x.messages - y.messages) / steps);
      return std::string(part);
    };
    char line[512];
    std::snprintf(
        line, sizeof line,
        "%srank %zu of %zu: %.0f grains, %.0f ghosts (halo fraction %.4f), %ld rebuilds in %ld steps, "
        "%ld grains and %ld pairs migrated; sent per step",
        prefix.c_str(), r, after.size(), owned, ghosts, owned > 0.0 ? ghosts / owned : 0.0,
        a.rebuilds - b.rebuilds, a.steps - b.steps, a.grainsMoved - b.grainsMoved,
        a.pairsMigrated - b.pairsMigrated);
    text += line;
    text += perStep(a.ghosts, b.ghosts, "ghosts") + perStep(a.migration, b.migration, "migration") +
            perStep(a.halo, b.halo, "halo") + perStep(a.reductions, b.reductions, "reductions") +
            perStep(a.root, b.root, "rank 0");
    std::snprintf(line, sizeof line,
                  "; us per step in ghost exchange %.1f, list-check allreduce %.1f, redistribution %.1f; "
                  "ms per call at start %.2f, at end %.2f\n",
                  1e6 * (a.secondsGhosts - b.secondsGhosts) / steps,
                  1e6 * (a.secondsAny - b.secondsAny) / steps,
                  1e6 * (a.secondsRebuild - b.secondsRebuild) / steps,
                  1e3 * (a.secondsCallStart - b.secondsCallStart) / static_cast<double>(std::max(1L, calls)),
                  1e3 * (a.secondsCallEnd - b.secondsCallEnd) / static_cast<double>(std::max(1L, calls)));
    text += line;
  }
  return text;
}

void endDecomposedSteps() {
  const Communicator& comm = Communicator::instance();
  if (!comm.distributed() || !comm.isRoot()) return;
  Packer p;
  p.put(CommandHeader{});
  comm.broadcast(p.bytes());
}

}  // namespace polydem
