// ThreadPool (thread_pool.hpp has the design and the defined behaviour).
//
// Memory ordering. The caller writes the job (invoke_, context_, count_, granules_,
// errors_) and then stores each lane's claim word with release; a thread reads
// the job only after an acquire compare-exchange on a claim word gave it a granule of
// that job, and the job cannot end (so the caller cannot overwrite it) before that
// granule's done_ increment. Every claim word carries the job's sequence, so a thread
// still busy with an older job never claims a granule of a newer one. Granule results
// and errors_ are published by the increment of done_, which the caller reads with
// acquire before it returns. Sleeping: a waiter announces itself (sleepers_,
// callerSleeping_) before its futex wait, and the notifier reads that announcement after
// its own store of the futex word; both sides are sequentially consistent, so either the
// notifier sees the waiter or the waiter's wait sees the new word and does not sleep.
#include "world/thread_pool.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string_view>
#include <system_error>

#ifdef __linux__
#include <sched.h>
#endif

namespace polydem {
namespace {

/// How long a waiting thread spins before it blocks in the kernel. Long enough to
/// catch the next loop of a step when the other threads are running (the gap between
/// two loops is the caller's serial work, well under a microsecond, plus the imbalance
/// of the chunks), short enough that a thread waiting for a descheduled one gives its
/// core back almost at once. A late wake-up costs no time beyond the futex call: the
/// caller claims the chunks nobody has taken.
constexpr std::chrono::nanoseconds kSpinLimit{10'000};

inline void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

/// Spins until ready() or kSpinLimit has passed; returns ready().
template <class Ready>
bool spinUntil(Ready ready) {
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    for (int k = 0; k < 16; ++k) {
      if (ready()) return true;
      cpuRelax();
    }
    if (std::chrono::steady_clock::now() - start > kSpinLimit) return ready();
  }
}

constexpr std::uint64_t packClaim(std::uint32_t sequence, int front, int back) {
  return (std::uint64_t{sequence} << 32) | (std::uint64_t(static_cast<std::uint32_t>(front)) << 16) |
         static_cast<std::uint32_t>(back);
}

}  // namespace

ThreadPool::ThreadPool(int threads) : threads_(threads) {
  if (threads < 1) throw std::invalid_argument("threads must be >= 1");
  if (threads > 0xffff) throw std::invalid_argument("threads must be < 65536");
  lanes_ = std::vector<Lane>(static_cast<std::size_t>(threads));
  errors_.resize(static_cast<std::size_t>(threads) * kGranulesPerLane);
#ifdef POLYDEM_THREADING_TBB
  const char* partitioner = std::getenv("POLYDEM_TBB_PARTITIONER");
  tbbStaticPartitioner_ = partitioner != nullptr && std::string_view(partitioner) == "static";
#endif
}

ThreadPool::~ThreadPool() {
  stop_.store(true, std::memory_order_seq_cst);
  wake_.fetch_add(1, std::memory_order_seq_cst);
  wake_.notify_all();
  for (std::thread& worker : workers_) worker.join();
}

void ThreadPool::startWorkers() {
  workers_.reserve(static_cast<std::size_t>(threads_ - 1));
  while (static_cast<int>(workers_.size()) < threads_ - 1) {
    try {
      const int thread = static_cast<int>(workers_.size()) + 1;
      workers_.emplace_back([this, thread, seen = sequence_] { workerMain(thread, seen); });
    } catch (const std::system_error&) {
      break;  // no more threads from the system: the others steal the lanes of the missing ones
    }
  }
}

void ThreadPool::run(std::int64_t count, Invoke invoke, void* context) {
  if (count <= 0) return;
  const int lanes = static_cast<int>(std::min<std::int64_t>(threads_, count));
  bool idle = false;
  if (lanes < 2 || !busy_.compare_exchange_strong(idle, true, std::memory_order_acquire)) {
    invoke(context, 0, count);  // nested or concurrent use: inline, same iterations
    return;
  }
  struct Release {
    std::atomic<bool>& busy;
    ~Release() { busy.store(false, std::memory_order_release); }
  } release{busy_};
  if (!workersStarted_) {
    workersStarted_ = true;
    startWorkers();
  }

  invoke_ = invoke;
  context_ = context;
  count_ = count;
  std::fill(errors_.begin(), errors_.begin() + std::ptrdiff_t{lanes} * kGranulesPerLane, nullptr);
  done_.store(0, std::memory_order_relaxed);
  const std::uint32_t sequence = ++sequence_;
  const auto granulesOfLane = [&](int l) {
    std::int64_t begin = 0;
    std::int64_t end = 0;
    chunkRange(count, lanes, l, begin, end);
    return granulesOf(end - begin);
  };
  std::uint32_t granules = 0;
  for (int l = 0; l < lanes; ++l) granules += static_cast<std::uint32_t>(granulesOfLane(l));
  granules_ = granules;
  // Lanes past the job's (fewer iterations than threads) are published empty.
  for (int l = 0; l < threads_; ++l)
    lanes_[static_cast<std::size_t>(l)].claim.store(packClaim(sequence, 0, l < lanes ? granulesOfLane(l) : 0),
                                                    std::memory_order_release);
  wake_.store(sequence, std::memory_order_seq_cst);
  if (sleepers_.load(std::memory_order_seq_cst) > 0) wake_.notify_all();

  claimAndRun(0, sequence);

  const auto allDone = [&] { return done_.load(std::memory_order_acquire) == granules; };
  if (!spinUntil(allDone)) {
    callerSleeping_.store(true, std::memory_order_seq_cst);
    for (std::uint32_t seen = done_.load(std::memory_order_seq_cst); seen != granules;
         seen = done_.load(std::memory_order_seq_cst))
      done_.wait(seen, std::memory_order_seq_cst);
    callerSleeping_.store(false, std::memory_order_relaxed);
    (void)allDone();  // the acquire of the final count
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(lanes) * kGranulesPerLane; ++k)
    if (errors_[k]) std::rethrow_exception(errors_[k]);
}

bool ThreadPool::claim(int lane, std::uint32_t sequence, bool fromFront, int& granule) {
  std::atomic<std::uint64_t>& word = lanes_[static_cast<std::size_t>(lane)].claim;
  std::uint64_t claim = word.load(std::memory_order_acquire);
  for (;;) {
    if (static_cast<std::uint32_t>(claim >> 32) != sequence) return false;  // not this job's lane
    const int front = static_cast<int>((claim >> 16) & 0xffff);
    const int back = static_cast<int>(claim & 0xffff);
    if (front >= back) return false;
    const std::uint64_t claimed =
        fromFront ? packClaim(sequence, front + 1, back) : packClaim(sequence, front, back - 1);
    if (word.compare_exchange_weak(claim, claimed, std::memory_order_acq_rel, std::memory_order_acquire)) {
      granule = fromFront ? front : back - 1;
      return true;
    }
  }
}

void ThreadPool::claimAndRun(int thread, std::uint32_t sequence) {
  int granule = 0;
  // Our own lane first, front to back (a thread whose number is past the job's lanes
  // finds its lane empty and only steals).
  while (claim(thread, sequence, true, granule)) runGranule(thread, granule);
  // Then the others' lanes from their back, the next thread's first. One pass drains
  // them all: a lane only shrinks during a job, so one seen empty stays empty.
  for (int k = 1; k < threads_; ++k) {
    const int lane = (thread + k) % threads_;
    while (claim(lane, sequence, false, granule)) runGranule(lane, granule);
  }
}

void ThreadPool::runGranule(int lane, int granule) {
  const std::uint32_t granules = granules_;  // read before done_ moves: the job may end with our increment
  std::int64_t begin = 0;
  std::int64_t end = 0;
  granuleRange(count_, threads_, lane, granule, begin, end);
  try {
    invoke_(context_, begin, end);
  } catch (...) {
    errors_[static_cast<std::size_t>(lane) * kGranulesPerLane + static_cast<std::size_t>(granule)] =
        std::current_exception();
  }
  if (done_.fetch_add(1, std::memory_order_seq_cst) + 1 == granules &&
      callerSleeping_.load(std::memory_order_seq_cst))
    done_.notify_all();
}

void ThreadPool::workerMain(int thread, std::uint32_t seen) {
  for (;;) {
    const auto woken = [&] { return wake_.load(std::memory_order_acquire) != seen; };
    if (!spinUntil(woken)) {
      sleepers_.fetch_add(1, std::memory_order_seq_cst);
      while (wake_.load(std::memory_order_seq_cst) == seen) wake_.wait(seen, std::memory_order_seq_cst);
      sleepers_.fetch_sub(1, std::memory_order_relaxed);
    }
    seen = wake_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    claimAndRun(thread, seen);
  }
}

int hardwareThreads() {
#ifdef __linux__
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
#endif
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

}  // namespace polydem
