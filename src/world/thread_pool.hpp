// ThreadPool: the threads that run the step's loops, created once and woken per loop.
//
// A pool of `threads - 1` workers plus the calling thread. A loop of `count` iterations
// is cut into `lanes = min(threads, count)` contiguous lanes by the static rule of
// OpenMP's schedule(static) (lane l gets count / lanes iterations, one more for the first
// count % lanes lanes), and each lane into up to kGranulesPerLane granules by the same
// rule. Every boundary depends only on (count, threads), never on timing.
//
// Thread t owns lane t (the caller is thread 0, worker k is thread k + 1) and takes its
// granules from the front, in order; a thread whose own lane is empty steals granules of
// the other lanes from their back. On an idle machine the owners do nearly all of their
// lanes, so a thread's bodies and pairs stay in its core's cache from loop to loop and
// from step to step, and the steals at the lanes' ends even out what the static rule
// balances only statistically (the pair loop's cost per pair varies). On a shared machine
// a thread whose core is taken by another process leaves most of its lane to the others
// instead of making them wait for it. Iteration i does the same work whoever runs it, so
// the results are bit-identical for any thread count and any schedule.
//
// Waking: the caller publishes the job and bumps a generation counter; workers spin on
// it for at most kSpinLimit, then block in the futex behind std::atomic::wait. The
// caller waits for the last granule the same way. A waiting thread therefore burns at
// most a few microseconds of a core before it sleeps, safe on a shared machine without
// any setting. OpenMP's barriers did the opposite: libgomp spins for up to ~1e5
// iterations at every region end (unless OMP_WAIT_POLICY=passive), and a chunk assigned
// to a descheduled thread waits for it, so a 2-thread run beside one busy process fell
// to a third of a 1-thread run.
//
// Defined behaviour (tests/world/test_thread_pool.cpp):
// - count 0 calls nothing; every iteration runs exactly once.
// - An exception in a granule stops that granule; the other granules run to their end;
//   then the exception of the lowest-numbered granule that threw (in iteration order) is
//   rethrown on the caller (the same one whatever the schedule). The pool stays usable.
// - A run that finds the pool busy (a run inside a running granule, or another thread's
//   run on the same pool, e.g. two copies of a World stepped at once) runs all its
//   iterations inline on its own thread: never a deadlock, same results.
// - Workers start at the first run that needs them; if the system refuses a thread,
//   the pool goes on with those it has (the others steal the lanes of the missing ones).
// - The destructor wakes and joins the workers; it never waits for work, because a
//   run returns only when all its granules are done.
//
// Rejected: OpenMP regions (above); std::barrier (every thread must arrive, so a
// descheduled worker stalls the caller; no bounded spin of our choosing); one chunk per
// thread claimed by whoever comes first (a worker descheduled inside its chunk holds the
// whole half of the loop); fine chunks claimed from
// one shared counter (balances, but deals each thread other bodies every loop: measured
// 20 % slower on 2 idle cores, worker-pool.md in bench/results); one process-wide pool
// (several Worlds stepped from different threads would contend for it).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <thread>
#include <type_traits>
#include <vector>

#ifdef POLYDEM_THREADING_TBB
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>
#endif

namespace polydem {

class ThreadPool {
 public:
  /// A pool for `threads` threads in all (the caller included); no thread starts yet.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return threads_; }
  /// Workers started so far (at most threads - 1).
  int startedWorkers() const { return static_cast<int>(workers_.size()); }

  /// Most granules a lane is cut into, and the fewest iterations a granule is given
  /// (a claim is one compare-exchange on a lane's cache line).
  static constexpr int kGranulesPerLane = 16;
  static constexpr std::int64_t kMinGranuleIterations = 64;

  /// Chunk c of the static partition of `count` iterations into `chunks` chunks.
  static void chunkRange(std::int64_t count, int chunks, int c, std::int64_t& begin, std::int64_t& end) {
    const std::int64_t base = count / chunks;
    const std::int64_t extra = count % chunks;
    begin = c * base + (c < extra ? c : extra);
    end = begin + base + (c < extra ? 1 : 0);
  }

  /// Granules of a lane of `laneSize` iterations.
  static int granulesOf(std::int64_t laneSize) {
    const std::int64_t byMinimum = laneSize / kMinGranuleIterations;
    return static_cast<int>(byMinimum < 1 ? 1
                                          : (byMinimum > kGranulesPerLane ? kGranulesPerLane : byMinimum));
  }

  /// Granule g of lane `lane` when `count` iterations run on `threads` threads.
  static void granuleRange(std::int64_t count, int threads, int lane, int g, std::int64_t& begin,
                           std::int64_t& end) {
    const int lanes = static_cast<int>(count < threads ? count : threads);
    std::int64_t laneBegin = 0;
    std::int64_t laneEnd = 0;
    chunkRange(count, lanes, lane, laneBegin, laneEnd);
    chunkRange(laneEnd - laneBegin, granulesOf(laneEnd - laneBegin), g, begin, end);
    begin += laneBegin;
    end += laneBegin;
  }

  /// Calls body(begin, end) once for every granule of [0, count), on the pool's threads;
  /// returns when all are done.
  template <class Body>
  void forEachChunk(std::int64_t count, Body&& body) {
#ifdef POLYDEM_THREADING_TBB
    runOnTbb(count, body);
#else
    using BodyType = std::remove_reference_t<Body>;
    run(
        count,
        [](void* context, std::int64_t begin, std::int64_t end) {
          (*static_cast<BodyType*>(context))(begin, end);
        },
        const_cast<void*>(static_cast<const void*>(&body)));
#endif
  }

 private:
  using Invoke = void (*)(void* context, std::int64_t begin, std::int64_t end);

  /// One lane's claim word, alone on its cache line: sequence << 32 | front << 16 | back,
  /// the granules [front, back) not yet claimed in job `sequence`.
  struct alignas(64) Lane {
    std::atomic<std::uint64_t> claim{0};
  };

  void run(std::int64_t count, Invoke invoke, void* context);
  void startWorkers();
  void workerMain(int thread, std::uint32_t seen);
  /// Runs granules of job `sequence` as thread `thread` until none is left to claim.
  void claimAndRun(int thread, std::uint32_t sequence);
  /// Claims a granule of `lane` in job `sequence`, from the front or from the back.
  bool claim(int lane, std::uint32_t sequence, bool fromFront, int& granule);
  void runGranule(int lane, int granule);

  const int threads_;
  std::vector<std::thread> workers_;
  std::vector<Lane> lanes_;
  // The job; written by the caller before it publishes the lanes' claim words, read by a
  // thread only after it has claimed a granule of that job (the job cannot end before
  // that granule is done).
  Invoke invoke_ = nullptr;
  void* context_ = nullptr;
  std::int64_t count_ = 0;
  std::uint32_t granules_ = 0;               ///< in all lanes of the current job
  std::vector<std::exception_ptr> errors_;   ///< per granule, lane * kGranulesPerLane + g
  std::uint32_t sequence_ = 0;               ///< caller only: the last job's number
  std::atomic<std::uint32_t> wake_{0};       ///< the sequence of the newest job (futex word)
  std::atomic<std::uint32_t> done_{0};       ///< granules of the current job finished (futex word)
  std::atomic<int> sleepers_{0};             ///< workers blocked (or about to block) on wake_
  std::atomic<bool> callerSleeping_{false};  ///< the caller blocked (or about to) on done_
  std::atomic<bool> busy_{false};
  std::atomic<bool> stop_{false};
  bool workersStarted_ = false;

#ifdef POLYDEM_THREADING_TBB
  // The build that measures oneTBB against the pool (cmake -DPOLYDEM_THREADING=tbb). The
  // same granules' size, in an arena of `threads` threads; POLYDEM_TBB_PARTITIONER=static
  // gives TBB's static partitioner (one range per thread, no stealing), anything else its
  // default auto partitioner (work stealing). Not the pool's defined behaviour: an
  // exception cancels the rest of the loop, and a nested loop may run on other threads.
  template <class Body>
  void runOnTbb(std::int64_t count, Body& body) {
    const std::int64_t grain =
        std::max<std::int64_t>(kMinGranuleIterations, count / (std::int64_t{threads_} * kGranulesPerLane));
    const tbb::blocked_range<std::int64_t> range(0, count, static_cast<std::size_t>(grain));
    const auto rangeBody = [&body](const tbb::blocked_range<std::int64_t>& r) { body(r.begin(), r.end()); };
    arena_.execute([&] {
      if (tbbStaticPartitioner_)
        tbb::parallel_for(range, rangeBody, tbb::static_partitioner());
      else
        tbb::parallel_for(range, rangeBody, tbb::auto_partitioner());
    });
  }
  tbb::task_arena arena_{threads_};
  bool tbbStaticPartitioner_ = false;
#endif
};

/// The threads this process may run on (its CPU affinity mask, as omp_get_num_procs
/// reported it): the default thread count of the command line. Safe on a shared
/// machine because waiting threads sleep after a few microseconds (above).
int hardwareThreads();

/// Calls body(begin, end) over [0, count) in the pool's granules, or once with
/// (0, count) on the calling thread when the loop is too short to pay for waking the
/// workers (fewer than `minIterations`, WorldSettings::minParallelIterations).
template <class Body>
inline void parallelForChunks(ThreadPool* pool, std::int64_t minIterations, std::int64_t count, Body&& body) {
  if (count <= 0) return;
  if (pool == nullptr || pool->threads() <= 1 || count < minIterations || count < 2) {
    body(std::int64_t{0}, count);
    return;
  }
  pool->forEachChunk(count, body);
}

/// Calls body(i) for every i in [0, count), as parallelForChunks.
template <class Body>
inline void parallelFor(ThreadPool* pool, std::int64_t minIterations, std::int64_t count, Body&& body) {
  parallelForChunks(pool, minIterations, count, [&body](std::int64_t begin, std::int64_t end) {
    for (std::int64_t i = begin; i < end; ++i) body(i);
  });
}

}  // namespace polydem
