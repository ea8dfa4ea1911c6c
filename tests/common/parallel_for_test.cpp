// parallel_for_test.cpp: every index exactly once, whatever the thread count, the chunk, the
// loops before it (the helpers are kept between loops), loops inside loops, loops of several
// callers at once, and exceptions from the body; helpers that wait awake between loops stop
// doing so soon, or at once when told to rest.
#include "common/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <ctime>
#include <stdexcept>
#include <thread>
#include <vector>

namespace feaprep {
namespace {

// How many times each index of [0, count) was visited.
std::vector<int> visits(long count, int threads, long chunk) {
  std::vector<std::atomic<int>> seen(static_cast<size_t>(count));
  parallel_for(count, threads, chunk, [&](long i) { seen[i].fetch_add(1, std::memory_order_relaxed); });
  std::vector<int> out(seen.size());
  for (size_t i = 0; i < seen.size(); ++i) out[i] = seen[i].load();
  return out;
}

TEST(ParallelFor, EveryIndexOnce) {
  for (long count : {0L, 1L, 2L, 7L, 1000L, 100003L})
    for (int threads : {1, 2, 3, 8})
      for (long chunk : {1L, 3L, 4096L}) {
        const std::vector<int> v = visits(count, threads, chunk);
        for (long i = 0; i < count; ++i)
          ASSERT_EQ(v[i], 1) << "index " << i << " of " << count << ", " << threads << " threads, chunk " << chunk;
      }
}

TEST(ParallelFor, ManyShortLoopsInARow) {
  // the pattern of a simplification pass: many small loops, the helpers asleep in between
  std::vector<long> sum(2000, 0);
  for (int loop = 0; loop < 2000; ++loop) {
    std::atomic<long> s{0};
    parallel_for(64, 2, 1, [&](long i) { s.fetch_add(i + loop, std::memory_order_relaxed); });
    sum[loop] = s.load();
  }
  for (int loop = 0; loop < 2000; ++loop) ASSERT_EQ(sum[loop], 64 * 63 / 2 + 64L * loop) << "loop " << loop;
}

TEST(ParallelFor, LoopInsideALoop) {
  std::vector<std::atomic<int>> seen(16 * 100);
  parallel_for(16, 2, 1, [&](long outer) {
    parallel_for(100, 2, 7, [&](long inner) { seen[outer * 100 + inner].fetch_add(1); });
  });
  for (size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i].load(), 1) << "index " << i;
}

TEST(ParallelFor, CallersSideBySide) {
  // four threads run loops at once: one of them gets the shared helpers, the others start
  // their own, and every loop is complete
  std::atomic<int> wrong{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 4; ++c)
    callers.emplace_back([&, c] {
      for (int loop = 0; loop < 200; ++loop) {
        const std::vector<int> v = visits(500 + c, 2, 5);
        for (int x : v)
          if (x != 1) wrong.fetch_add(1);
      }
    });
  for (auto& t : callers) t.join();
  EXPECT_EQ(wrong.load(), 0);
}

// CPU time of the whole process, in seconds (helpers included).
double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// A helper waits awake for the next loop only briefly (2 ms): over 200 ms without a loop the
// process uses at most a few milliseconds of CPU, not the 200 ms of a helper that spins on.
TEST(ParallelFor, HelpersDoNotStayAwakeBetweenLoops) {
  for (int round = 0; round < 3; ++round) {
    EXPECT_EQ(visits(1000, 2, 1), std::vector<int>(1000, 1));
    const double before = process_cpu_seconds();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    EXPECT_LT(process_cpu_seconds() - before, 0.05) << "round " << round;
  }
}

// Loops right after rest_helpers(), after a pause long enough for the helpers to sleep, and
// back to back (helpers still awake) all visit every index once.
TEST(ParallelFor, LoopsAfterRestAndAfterSleep) {
  for (int round = 0; round < 50; ++round) {
    if (round % 3 == 0) rest_helpers();
    if (round % 7 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(3));
    ASSERT_EQ(visits(257, 2, 1), std::vector<int>(257, 1)) << "round " << round;
    ASSERT_EQ(visits(257, 3, 16), std::vector<int>(257, 1)) << "round " << round;
  }
}

TEST(ParallelFor, ExceptionReachesTheCaller) {
  for (int threads : {1, 2, 4}) {
    std::atomic<int> done{0};
    EXPECT_THROW(parallel_for(1000, threads, 10,
                              [&](long i) {
                                if (i == 555) throw std::runtime_error("index 555");
                                done.fetch_add(1);
                              }),
                 std::runtime_error)
        << threads << " threads";
    // on one thread the loop stops there; on more, the chunk of index 555 (550..559) stops
    // there and every other chunk runs to its end
    EXPECT_EQ(done.load(), threads == 1 ? 555 : 999 - 4) << threads << " threads";
    // and the next loop runs normally
    const std::vector<int> v = visits(1000, threads, 10);
    for (int x : v) ASSERT_EQ(x, 1);
  }
}

}  // namespace
}  // namespace feaprep
