// bench_parallel_for.cpp: what a short parallel loop costs on this machine, with the pool's
// helpers awake (they wait awake for kSpin after a loop, common/parallel_for.h) and asleep
// (rest_helpers() before the serial part that precedes each loop: the wake-up a sleeping
// thread pays). The pattern is a simplification pass's: the caller works alone for a while
// (300 us), then runs a loop of two halves of `work` microseconds each on two threads. Ideal:
// the loop takes `work`.
//
//   bench_parallel_for [--benchmark_filter=...]
// Counters: loop_us (median wall time of one loop), ideal_us.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "common/parallel_for.h"

namespace {

using Clock = std::chrono::steady_clock;

void busy_us(double us) {
  const auto t0 = Clock::now();
  while (std::chrono::duration<double, std::micro>(Clock::now() - t0).count() < us) {
  }
}

void loop(benchmark::State& state, bool asleep) {
  const double work = static_cast<double>(state.range(0));
  std::vector<double> t;
  for (auto _ : state) {
    if (asleep) feaprep::rest_helpers();  // the helpers go to sleep during the serial part
    busy_us(300);                           // the caller's serial part between two loops
    const auto t0 = Clock::now();
    feaprep::parallel_for(2, 2, 1, [&](long) { busy_us(work); });
    t.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  state.counters["loop_us"] = t[t.size() / 2];
  state.counters["ideal_us"] = work;
}

void BM_awake(benchmark::State& state) { loop(state, false); }
void BM_asleep(benchmark::State& state) { loop(state, true); }

}  // namespace

BENCHMARK(BM_awake)->Arg(0)->Arg(50)->Arg(200)->Arg(1000)->Iterations(400);
BENCHMARK(BM_asleep)->Arg(0)->Arg(50)->Arg(200)->Arg(1000)->Iterations(400);
BENCHMARK_MAIN();
