// ThreadPool (src/world/thread_pool.hpp): every iteration exactly once, the static granule
// rule, a stuck thread's lane finished by the others, reuse across many loops and several Worlds, nesting,
// concurrent callers, the exception rule, destruction at any point. Nothing here is timed; a hang would show
// as the test's CTest timeout.
#include "world/thread_pool.hpp"
#include "world_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace polydem {
namespace {

constexpr std::int64_t kMinIterations = 4096;  // WorldSettings' default inline threshold

std::vector<int> visitCounts(ThreadPool* pool, std::int64_t minIterations, std::int64_t count) {
  std::vector<std::atomic<int>> visits(static_cast<std::size_t>(count));
  parallelFor(pool, minIterations, count, [&](std::int64_t i) { visits[static_cast<std::size_t>(i)]++; });
  std::vector<int> counts;
  for (const auto& v : visits) counts.push_back(v.load());
  return counts;
}

TEST(ThreadPool, VisitsEveryIndexExactlyOnce) {
  for (int threads : {1, 2, 3, 8}) {
    ThreadPool pool(threads);
    for (std::int64_t count : {0, 1, 2, 3, 7, 100, 4095, 4096, 4097, 100'003}) {
      for (std::int64_t minIterations : {std::int64_t{1}, kMinIterations}) {
        const std::vector<int> counts = visitCounts(&pool, minIterations, count);
        EXPECT_EQ(std::count(counts.begin(), counts.end(), 1), count)
            << threads << " threads, count " << count << ", inline below " << minIterations;
      }
    }
  }
  EXPECT_EQ(visitCounts(nullptr, 1, 50), std::vector<int>(50, 1));  // no pool: inline
}

TEST(ThreadPool, GranulesFollowTheStaticRule) {
  for (int threads : {2, 3, 8}) {
    ThreadPool pool(threads);
    for (std::int64_t count :
         {std::int64_t{2}, std::int64_t{5}, std::int64_t{8}, std::int64_t{4097}, std::int64_t{100'003}}) {
      std::mutex mutex;
      std::vector<std::pair<std::int64_t, std::int64_t>> ranges;
      pool.forEachChunk(count, [&](std::int64_t begin, std::int64_t end) {
        const std::lock_guard<std::mutex> lock(mutex);
        ranges.emplace_back(begin, end);
      });
      std::sort(ranges.begin(), ranges.end());
      // OpenMP's schedule(static) twice: min(threads, count) lanes, the first
      // count % lanes of them one iteration longer, and each lane cut the same way into
      // one granule per kMinGranuleIterations, at most kGranulesPerLane.
      const auto lanes = std::min<std::int64_t>(threads, count);
      std::vector<std::pair<std::int64_t, std::int64_t>> expected;
      std::int64_t begin = 0;
      for (std::int64_t l = 0; l < lanes; ++l) {
        const std::int64_t laneSize = count / lanes + (l < count % lanes ? 1 : 0);
        const std::int64_t granules = std::clamp<std::int64_t>(laneSize / ThreadPool::kMinGranuleIterations,
                                                               1, ThreadPool::kGranulesPerLane);
        for (std::int64_t g = 0; g < granules; ++g) {
          const std::int64_t size = laneSize / granules + (g < laneSize % granules ? 1 : 0);
          expected.emplace_back(begin, begin + size);
          begin += size;
        }
      }
      EXPECT_EQ(begin, count);
      EXPECT_EQ(ranges, expected) << threads << " threads, count " << count;
    }
  }
}

TEST(ThreadPool, AThreadStuckInAGranuleLeavesTheRestToTheOthers) {
  // The first granule of the last lane waits until every other iteration is done: with
  // one chunk per thread its owner would hold the rest of its lane and this would hang
  // (a worker descheduled by another process is the real case).
  for (int threads : {2, 3}) {
    ThreadPool pool(threads);
    const std::int64_t count = 20'000;
    std::int64_t stuck = 0;
    std::int64_t stuckEnd = 0;
    ThreadPool::granuleRange(count, threads, threads - 1, 0, stuck, stuckEnd);
    std::atomic<std::int64_t> doneElsewhere{0};
    std::vector<std::atomic<int>> visits(count);
    pool.forEachChunk(count, [&](std::int64_t begin, std::int64_t end) {
      if (begin == stuck)
        while (doneElsewhere.load() != count - (stuckEnd - stuck)) std::this_thread::yield();
      for (std::int64_t i = begin; i < end; ++i) visits[static_cast<std::size_t>(i)]++;
      if (begin != stuck) doneElsewhere += end - begin;
    });
    for (const auto& v : visits) ASSERT_EQ(v.load(), 1);
  }
}

TEST(ThreadPool, ManyLoopsReuseTheSameWorkers) {
  ThreadPool pool(3);
  EXPECT_EQ(pool.startedWorkers(), 0);  // none before the first parallel loop
  std::vector<std::int64_t> sum(20'000, 0);
  for (int round = 0; round < 20'000; ++round) {
    std::vector<std::int64_t> perIndex(16, 0);
    parallelFor(&pool, 1, 16, [&](std::int64_t i) { perIndex[static_cast<std::size_t>(i)] = i + round; });
    for (std::int64_t v : perIndex) sum[static_cast<std::size_t>(round)] += v;
  }
  for (int round = 0; round < 20'000; ++round)
    ASSERT_EQ(sum[static_cast<std::size_t>(round)], 120 + 16 * round);
  EXPECT_LE(pool.startedWorkers(), 2);
}

TEST(ThreadPool, NestedLoopRunsInlineOnItsThread) {
  ThreadPool pool(3);
  std::vector<std::atomic<int>> visits(30 * 30);
  parallelFor(&pool, 1, 30, [&](std::int64_t i) {
    const std::thread::id outer = std::this_thread::get_id();
    parallelFor(&pool, 1, 30, [&](std::int64_t j) {
      EXPECT_EQ(std::this_thread::get_id(), outer);
      visits[static_cast<std::size_t>(30 * i + j)]++;
    });
  });
  for (const auto& v : visits) EXPECT_EQ(v.load(), 1);
}

TEST(ThreadPool, TwoCallersOnOnePoolBothFinish) {
  ThreadPool pool(2);
  std::vector<std::atomic<int>> a(50'000);
  std::vector<std::atomic<int>> b(50'000);
  auto loops = [&pool](std::vector<std::atomic<int>>& visits) {
    for (int round = 0; round < 200; ++round)
      parallelFor(&pool, 1, static_cast<std::int64_t>(visits.size()),
                  [&](std::int64_t i) { visits[static_cast<std::size_t>(i)]++; });
  };
  std::thread other(loops, std::ref(b));
  loops(a);
  other.join();
  for (const auto& v : a) ASSERT_EQ(v.load(), 200);
  for (const auto& v : b) ASSERT_EQ(v.load(), 200);
}

TEST(ThreadPool, RethrowsTheLowestThrowingChunkAndStaysUsable) {
  for (int threads : {2, 3, 8}) {
    ThreadPool pool(threads);
    const std::int64_t count = 8000;
    std::vector<std::atomic<int>> visits(count);
    // Lane 1 throws at its first iteration, the last lane at its last; 2 threads: both
    // are lane 1, whose first granule throws first.
    std::int64_t chunk1 = 0;
    std::int64_t chunk1End = 0;
    ThreadPool::chunkRange(count, threads, 1, chunk1, chunk1End);
    try {
      parallelFor(&pool, 1, count, [&](std::int64_t i) {
        if (i == chunk1) throw std::runtime_error("chunk 1");
        if (i == count - 1) throw std::logic_error("last chunk");
        visits[static_cast<std::size_t>(i)]++;
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "chunk 1");
    }
    // The granules that did not throw ran to their end.
    std::int64_t begin = 0;
    std::int64_t end = 0;
    ThreadPool::chunkRange(count, threads, 0, begin, end);
    for (std::int64_t i = begin; i < end; ++i) ASSERT_EQ(visits[static_cast<std::size_t>(i)].load(), 1);
    for (int c = 2; c + 1 < threads; ++c) {
      ThreadPool::chunkRange(count, threads, c, begin, end);
      for (std::int64_t i = begin; i < end; ++i) ASSERT_EQ(visits[static_cast<std::size_t>(i)].load(), 1);
    }
    // And the pool goes on.
    EXPECT_EQ(visitCounts(&pool, 1, 10'000), std::vector<int>(10'000, 1));
  }
}

TEST(ThreadPool, DestroyedAtAnyPointWithoutHanging) {
  for (int round = 0; round < 200; ++round) {
    { ThreadPool unused(4); }
    {
      ThreadPool once(4);
      EXPECT_EQ(visitCounts(&once, 1, 5), std::vector<int>(5, 1));
    }  // destroyed right after its first loop, workers possibly still spinning or not yet started
    {
      auto pool = std::make_unique<ThreadPool>(3);
      EXPECT_THROW(parallelFor(pool.get(), 1, 100, [](std::int64_t) { throw std::runtime_error("x"); }),
                   std::runtime_error);
      pool.reset();  // right after a throwing loop
    }
  }
}

TEST(ThreadPool, WorldsOneAfterAnotherAndInsideAPoolMatchOneThread) {
  const std::vector<char> snapshot = testing::densePacking(1, 100).serialize();
  World reference = World::deserialize(snapshot.data(), snapshot.size(), 1);
  reference.advance(200);
  const std::uint64_t expected = reference.stateHash();
  // One after another, each with its own pool, 2, 3 and 8 threads (8 oversubscribes
  // this machine: the waits must sleep, not spin).
  for (int threads : {2, 3, 8, 2}) {
    World world = World::deserialize(snapshot.data(), snapshot.size(), threads);
    world.setThreads(threads, 1);
    world.advance(200);
    EXPECT_EQ(world.stateHash(), expected) << threads << " threads";
  }
  // Worlds stepped inside another pool's loop: their own pools run beside it.
  ThreadPool outer(2);
  std::vector<std::uint64_t> hashes(4, 0);
  parallelFor(&outer, 1, 4, [&](std::int64_t k) {
    World world = World::deserialize(snapshot.data(), snapshot.size(), 2);
    world.setThreads(2, 1);
    world.advance(200);
    hashes[static_cast<std::size_t>(k)] = world.stateHash();
  });
  EXPECT_EQ(hashes, std::vector<std::uint64_t>(4, expected));
  // A copy shares its original's pool; stepped at once on two threads, both are right.
  World original = World::deserialize(snapshot.data(), snapshot.size(), 2);
  original.setThreads(2, 1);
  World copy = original;
  std::thread other([&copy] { copy.advance(200); });
  original.advance(200);
  other.join();
  EXPECT_EQ(original.stateHash(), expected);
  EXPECT_EQ(copy.stateHash(), expected);
}

}  // namespace
}  // namespace polydem
