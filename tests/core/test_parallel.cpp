// parallel_for, the loop every threaded stage of the reference path runs on: each index
// exactly once for any thread count, chunk boundaries that do not depend on the thread
// count, exceptions and cancellation that stop the loop and reach the caller, and a
// progress callback that is never called from two threads at once. The ThreadSanitizer
// job in .ci/run runs this program.
#include "core/parallel.hpp"

#include <pointjet/errors.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

using pointjet::Cancelled;
using pointjet::detail::parallel_for;
using pointjet::detail::resolve_threads;

namespace {

using Range = std::pair<std::size_t, std::size_t>;

// Thread counts: 0 (all hardware threads), one, a few, and more threads than chunks.
const int kThreadCounts[] = {0, 1, 2, 3, 8, 64};

// Runs the loop and returns how often each index was visited.
std::vector<int> visit_counts(std::size_t n, int threads, std::size_t chunk) {
  std::vector<std::atomic<int>> hits(n);
  parallel_for(
      n, threads,
      [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) hits[i].fetch_add(1, std::memory_order_relaxed);
      },
      {}, {}, chunk);
  std::vector<int> counts(n);
  for (std::size_t i = 0; i < n; ++i) counts[i] = hits[i].load();
  return counts;
}

// The (begin, end) ranges handed to the body, sorted.
std::vector<Range> ranges_of(std::size_t n, int threads, std::size_t chunk) {
  std::mutex m;
  std::vector<Range> ranges;
  parallel_for(
      n, threads,
      [&](std::size_t b, std::size_t e) {
        std::lock_guard<std::mutex> lock(m);
        ranges.emplace_back(b, e);
      },
      {}, {}, chunk);
  std::sort(ranges.begin(), ranges.end());
  return ranges;
}

// A value per index that is cheap but not trivially constant (splitmix64).
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

TEST(ResolveThreads, ZeroMeansEveryHardwareThreadAndPositiveCountsAreKept) {
  const unsigned hw = std::thread::hardware_concurrency();
  EXPECT_EQ(resolve_threads(0), hw == 0 ? 1 : int(hw));
  EXPECT_EQ(resolve_threads(1), 1);
  EXPECT_EQ(resolve_threads(5), 5);
}

TEST(ParallelFor, EveryIndexIsVisitedExactlyOnce) {
  for (std::size_t n : {std::size_t(1), std::size_t(7), std::size_t(511), std::size_t(512),
                        std::size_t(513), std::size_t(5000)}) {
    for (int threads : kThreadCounts) {
      for (std::size_t chunk : {std::size_t(1), std::size_t(7), std::size_t(512)}) {
        const std::vector<int> counts = visit_counts(n, threads, chunk);
        const auto bad = std::find_if(counts.begin(), counts.end(), [](int c) { return c != 1; });
        EXPECT_EQ(bad, counts.end())
            << "index " << (bad - counts.begin()) << " visited " << *bad << " times (n " << n
            << ", threads " << threads << ", chunk " << chunk << ")";
      }
    }
  }
}

TEST(ParallelFor, ChunkZeroIsTreatedAsOne) {
  const std::vector<int> counts = visit_counts(10, 4, 0);
  EXPECT_EQ(counts, std::vector<int>(10, 1));
  EXPECT_EQ(ranges_of(3, 4, 0), (std::vector<Range>{{0, 1}, {1, 2}, {2, 3}}));
}

TEST(ParallelFor, NothingToDoCallsNeitherBodyNorProgress) {
  for (int threads : kThreadCounts) {
    int body_calls = 0, progress_calls = 0;
    parallel_for(
        0, threads, [&](std::size_t, std::size_t) { ++body_calls; },
        [&](std::string_view, double) {
          ++progress_calls;
          return true;
        });
    EXPECT_EQ(body_calls, 0);
    EXPECT_EQ(progress_calls, 0);
  }
}

TEST(ParallelFor, ChunksAreTheSameForEveryThreadCount) {
  // Per-chunk partial results (sums, minima) are deterministic only if the chunks are.
  const std::size_t n = 1000, chunk = 64;
  std::vector<Range> expected;
  for (std::size_t b = 0; b < n; b += chunk) expected.emplace_back(b, std::min(n, b + chunk));
  for (int threads : kThreadCounts) {
    EXPECT_EQ(ranges_of(n, threads, chunk), expected) << "threads " << threads;
  }
}

TEST(ParallelFor, ResultsDoNotDependOnTheThreadCount) {
  const std::size_t n = 100000, chunk = 100;
  auto run = [&](int threads) {
    std::vector<std::uint64_t> out(n);
    const std::size_t chunks = (n + chunk - 1) / chunk;
    std::vector<std::uint64_t> chunk_sum(chunks);
    parallel_for(
        n, threads,
        [&](std::size_t b, std::size_t e) {
          std::uint64_t s = 0;
          for (std::size_t i = b; i < e; ++i) s += out[i] = mix(i);
          chunk_sum[b / chunk] = s;
        },
        {}, {}, chunk);
    return std::make_pair(out, chunk_sum);
  };
  const auto serial = run(1);
  EXPECT_EQ(serial.first[12345], mix(12345));
  for (int threads : kThreadCounts) EXPECT_EQ(run(threads), serial) << "threads " << threads;
}

TEST(ParallelFor, UsesNoMoreThreadsThanChunks) {
  for (int threads : {2, 8, 64}) {
    std::mutex m;
    std::set<std::thread::id> ids;
    parallel_for(
        3, threads,
        [&](std::size_t, std::size_t) {
          std::lock_guard<std::mutex> lock(m);
          ids.insert(std::this_thread::get_id());
        },
        {}, {}, 1);
    EXPECT_GE(ids.size(), 1u);
    EXPECT_LE(ids.size(), 3u) << "threads " << threads;
  }
  // One thread runs on the caller's thread.
  std::thread::id seen;
  parallel_for(10, 1, [&](std::size_t, std::size_t) { seen = std::this_thread::get_id(); });
  EXPECT_EQ(seen, std::this_thread::get_id());
}

TEST(ParallelFor, AnExceptionFromTheBodyReachesTheCallerWithItsType) {
  for (int threads : kThreadCounts) {
    try {
      parallel_for(
          10000, threads,
          [](std::size_t b, std::size_t e) {
            if (b <= 4321 && 4321 < e) throw pointjet::InputError("bad point 4321");
          },
          {}, {}, 16);
      ADD_FAILURE() << "no exception, threads " << threads;
    } catch (const pointjet::InputError& e) {
      EXPECT_STREQ(e.what(), "bad point 4321");
    }
  }
}

TEST(ParallelFor, AnExceptionStopsTheLoop) {
  // On one thread the chunks run in order, so none after the throwing one starts.
  std::size_t started = 0;
  EXPECT_THROW(parallel_for(
                   1000, 1,
                   [&](std::size_t b, std::size_t) {
                     ++started;
                     if (b == 300) throw std::runtime_error("stop");
                   },
                   {}, {}, 100),
               std::runtime_error);
  EXPECT_EQ(started, 4u);

  // When every chunk throws, the first exception wins and no other escapes.
  for (int threads : kThreadCounts) {
    EXPECT_THROW(
        parallel_for(
            1000, threads,
            [](std::size_t, std::size_t) { throw std::runtime_error("every chunk"); }, {}, {}, 1),
        std::runtime_error);
  }
}

TEST(ParallelFor, ProgressIsSerialisedNamesTheStageAndEndsAtOne) {
  for (int threads : kThreadCounts) {
    std::atomic<int> inside{0};
    int overlaps = 0, calls = 0;
    double largest = 0;
    bool stage_ok = true, in_range = true;
    parallel_for(
        20000, threads, [](std::size_t, std::size_t) {},
        [&](std::string_view stage, double f) {
          // Non-atomic counters are safe only because calls never overlap; TSan checks that.
          if (inside.fetch_add(1) != 0) ++overlaps;
          ++calls;
          stage_ok = stage_ok && stage == "jets";
          in_range = in_range && f > 0 && f <= 1;
          largest = std::max(largest, f);
          inside.fetch_sub(1);
          return true;
        },
        "jets", 100);
    EXPECT_EQ(overlaps, 0) << "threads " << threads;
    EXPECT_TRUE(stage_ok);
    EXPECT_TRUE(in_range);
    EXPECT_GE(calls, 1);
    EXPECT_LE(calls, 200);  // at most once per chunk
    // The thread that finishes the last chunk always reports; calls need not be in order.
    EXPECT_EQ(largest, 1.0) << "threads " << threads;
  }
}

TEST(ParallelFor, ProgressOnOneThreadCountsChunks) {
  std::vector<double> fractions;
  parallel_for(
      10, 1, [](std::size_t, std::size_t) {},
      [&](std::string_view, double f) {
        fractions.push_back(f);
        return true;
      },
      "knn", 4);
  EXPECT_EQ(fractions, (std::vector<double>{1.0 / 3, 2.0 / 3, 1.0}));
}

TEST(ParallelFor, ProgressReturningFalseCancels) {
  // One thread: exactly the chunks up to the cancelling call have run.
  std::size_t ran = 0;
  int calls = 0;
  EXPECT_THROW(parallel_for(
                   1000, 1, [&](std::size_t, std::size_t) { ++ran; },
                   [&](std::string_view, double) { return ++calls < 3; }, "normals", 10),
               Cancelled);
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(ran, 3u);

  // Several threads: the callback is not called again once it has said stop, and the
  // loop stops long before its end (the first call cancels; a thread still runs the chunk it
  // holds and whatever it ran while that call was in progress, a handful of chunks of 10^6).
  for (int threads : kThreadCounts) {
    std::atomic<std::size_t> chunks_run{0};
    std::atomic<int> calls_after_stop{0};
    std::atomic<bool> said_stop{false};
    EXPECT_THROW(parallel_for(
                     1000000, threads, [&](std::size_t, std::size_t) { chunks_run.fetch_add(1); },
                     [&](std::string_view, double) {
                       if (said_stop.load()) calls_after_stop.fetch_add(1);
                       said_stop = true;
                       return false;
                     },
                     "normals", 1),
                 Cancelled);
    EXPECT_EQ(calls_after_stop.load(), 0) << "threads " << threads;
    EXPECT_LT(chunks_run.load(), 500000u) << "threads " << threads;
  }
}

TEST(ParallelFor, AnExceptionFromProgressIsNotSwallowed) {
  // The callback is the caller's code: what it throws reaches the caller.
  for (int threads : {1, 4}) {
    EXPECT_THROW(parallel_for(
                     1000, threads, [](std::size_t, std::size_t) {},
                     [](std::string_view, double) -> bool { throw std::logic_error("callback"); },
                     "jets", 10),
                 std::logic_error);
  }
}

}  // namespace
