// The stepper of a rank's domain (world/domain_decomposition.hpp), shared by
// world_domain.cpp (the first cut, the steps, the state gathered back, the loop of the
// serving ranks) and world_domain_rebuild.cpp (the slab edges, the migration and the
// ghost lists at a list rebuild). Private to the world layer.
#pragma once

#include "parallel/communicator.hpp"
#include "world/domain_decomposition.hpp"
#include "world/world.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <type_traits>
#include <vector>

namespace polydem {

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

/// This process's counters (world_domain.cpp).
DomainCounters& mutableDomainCounters();

/// x as the slabs sort it: NaN (a blown-up grain, reported after the chunk) last.
inline double slabKey(double x) { return std::isnan(x) ? std::numeric_limits<double>::infinity() : x; }

class DomainStepper {
 public:
  DomainStepper(World& whole, const Communicator& comm) : whole_(whole), comm_(comm) {}

  /// `steps` steps of the whole world, shared with the other ranks; `beforeEachStep`
  /// (rank 0's, when drivenEachStep) sets the driven velocities, which rank 0 then sends.
  void run(long steps, const World::BeforeStep* beforeEachStep, bool drivenEachStep);
  static World wholeFrom(const std::vector<char>& state, int threads) {
    return World::deserializeForRanks(state.data(), state.size(), threads);
  }

 private:
  // world_domain.cpp
  /// The first cut, from the whole state that every rank holds at the start of a call.
  void decompose();
  void exchangeGhosts();
  void shareDrivenVelocities();
  std::vector<char> packOwned() const;
  std::vector<std::size_t> pairsOfThisRank() const;
  void bookStepEnergy();
  /// The whole state on rank 0, from the domains.
  void gatherWhole();
  void setPartners();

  // world_domain_rebuild.cpp
  /// At a list rebuild: new slab edges, the grains that left a slab sent to their new
  /// owner with their pairs' history, the ghost lists refreshed from the slabs around.
  void redistribute();
  /// Slab edges that even out the grain counts, from the owned grains' keys in order.
  std::vector<double> balancedEdges(const std::vector<double>& sortedKeys);
  std::size_t ownerOf(double key) const;
  /// Whether a grain at x lies in rank `rank`'s slab widened by the halo.
  bool inHaloOf(std::size_t rank, double x) const;
  /// f(q) for every rank q but this one whose widened slab holds a grain at x. The
  /// ranks tried are those whose slab meets [x - 2 halo, x + 2 halo], a superset of the
  /// answer whatever the rounding of inHaloOf's sums.
  template <class F>
  void forEachHaloRank(double x, F&& f) const {
    if (std::isnan(x)) return;
    const auto me = static_cast<std::size_t>(comm_.rank());
    const std::size_t last = ownerOf(x + 2.0 * halo_);
    for (std::size_t q = ownerOf(x - 2.0 * halo_); q <= last; ++q)
      if (q != me && inHaloOf(q, x)) f(q);
  }
  void cutDomain(const std::vector<char>& keep, const std::vector<char>& owned);
  void countCut() const;

  World& whole_;
  const Communicator& comm_;
  std::unique_ptr<World> local_;
  /// ranks + 1 edges: rank r owns the grains with edges_[r] <= slabKey(x) < edges_[r + 1];
  /// edges_[0] = -inf, edges_[ranks] = +inf.
  std::vector<double> edges_;
  double halo_ = 0.0;
  /// Per rank: the local indices of my grains that are its ghosts, and of my ghosts
  /// that are its grains, in the order the owner sends them.
  std::vector<std::vector<std::uint32_t>> sendTo_, receiveFrom_;
  std::vector<int> partners_;  ///< the ranks with one of those lists not empty
};

}  // namespace polydem
