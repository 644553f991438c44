// ThreadPool: the threads that run the step's loops, created once and woken per loop.
//
// A pool of `threads - 1` workers plus the calling thread. A loop of `count` iterations
// is cut into `chunks = min(threads, count)` contiguous chunks by the static rule of
// OpenMP's schedule(static) (chunk c gets count / chunks iterations, one more for the
// first count % chunks chunks), so chunk boundaries depend only on (count, threads) and
// never on timing. The calling thread runs chunk 0; chunks 1.. are claimed, each exactly
// once, by whichever thread gets to them first: a worker that was woken, or the caller
// once chunk 0 is done. Iteration i does the same work whoever runs it, so the results
// are bit-identical for any thread count and any schedule (STYLE.md).
//
// Waking: the caller publishes the job and bumps a generation counter; workers spin on
// it for at most kSpinLimit, then block in the futex behind std::atomic::wait. The
// caller waits for the last chunk the same way. Why this is safe on a shared machine
// without any setting: a waiting thread burns at most a few microseconds of a core
// before it sleeps, and a worker that is not running (its core taken by another
// process) delays nothing, because the caller takes its chunk. OpenMP's barriers did
// the opposite: libgomp spins for up to ~1e5 iterations at every region end (unless
// OMP_WAIT_POLICY=passive), and a chunk assigned to a descheduled thread waits for
// it, so a 2-thread run beside one busy process fell to a third of a 1-thread run.
//
// Defined behaviour (tests/world/test_thread_pool.cpp):
// - count 0 calls nothing; every iteration runs exactly once.
// - An exception in a chunk stops that chunk; the other chunks run to their end; then
//   the exception of the lowest-numbered chunk that threw is rethrown on the caller
//   (the same one whatever the schedule). The pool stays usable.
// - A run that finds the pool busy (a run inside a running chunk, or another thread's
//   run on the same pool, e.g. two copies of a World stepped at once) runs all its
//   iterations inline on its own thread: never a deadlock, same results.
// - Workers start at the first run that needs them; if the system refuses a thread,
//   the pool goes on with those it has (the caller claims their chunks).
// - The destructor wakes and joins the workers; it never waits for work, because a
//   run returns only when all its chunks are done.
//
// Rejected: OpenMP regions (above); std::barrier (every thread must arrive, so a
// descheduled worker stalls the caller; no bounded spin of our choosing); a task queue
// with finer dynamic chunks (would balance the pair loop better, but changes which
// iterations share a chunk, and needs allocation per loop); one process-wide pool
// (several Worlds stepped from different threads would contend for it).
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <thread>
#include <type_traits>
#include <vector>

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

  /// Chunk c of the static partition of `count` iterations into `chunks` chunks.
  static void chunkRange(std::int64_t count, int chunks, int c, std::int64_t& begin, std::int64_t& end) {
    const std::int64_t base = count / chunks;
    const std::int64_t extra = count % chunks;
    begin = c * base + (c < extra ? c : extra);
    end = begin + base + (c < extra ? 1 : 0);
  }

  /// Calls body(begin, end) once for every chunk of [0, count), on the pool's threads;
  /// returns when all are done.
  template <class Body>
  void forEachChunk(std::int64_t count, Body&& body) {
    using BodyType = std::remove_reference_t<Body>;
    run(
        count,
        [](void* context, std::int64_t begin, std::int64_t end) {
          (*static_cast<BodyType*>(context))(begin, end);
        },
        const_cast<void*>(static_cast<const void*>(&body)));
  }

 private:
  using Invoke = void (*)(void* context, std::int64_t begin, std::int64_t end);

  void run(std::int64_t count, Invoke invoke, void* context);
  void startWorkers();
  void workerMain(std::uint32_t seen);
  /// Claims and runs chunks of job `sequence` until none is left; false if the job
  /// was already over.
  void claimAndRun(std::uint32_t sequence);
  void runChunk(int chunk);

  const int threads_;
  std::vector<std::thread> workers_;
  // The job; written by the caller before it publishes `claim_`, read by a thread only
  // after it has claimed a chunk of that job (the job cannot end before that chunk).
  Invoke invoke_ = nullptr;
  void* context_ = nullptr;
  std::int64_t count_ = 0;
  int chunks_ = 0;
  std::vector<std::exception_ptr> errors_;  ///< per chunk
  std::uint32_t sequence_ = 0;              ///< caller only: the last job's number
  /// sequence << 32 | chunks << 16 | next chunk to claim.
  std::atomic<std::uint64_t> claim_{0};
  std::atomic<std::uint32_t> wake_{0};       ///< the sequence of the newest job (futex word)
  std::atomic<std::uint32_t> done_{0};       ///< chunks of the current job finished (futex word)
  std::atomic<int> sleepers_{0};             ///< workers blocked (or about to block) on wake_
  std::atomic<bool> callerSleeping_{false};  ///< the caller blocked (or about to) on done_
  std::atomic<bool> busy_{false};
  std::atomic<bool> stop_{false};
  bool workersStarted_ = false;
};

/// The threads this process may run on (its CPU affinity mask, as omp_get_num_procs
/// reported it): the default thread count of the command line. Safe on a shared
/// machine because waiting threads sleep after a few microseconds (above).
int hardwareThreads();

/// Calls body(begin, end) over [0, count) in the pool's static chunks, or once with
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
