// parallel_for.h: the one way feaprep runs a loop on several threads. Plain std::threads,
// started per call and joined before it returns: no pool that spins between the many short
// parallel steps of a pass (OpenMP's default busy-wait made a busy 2-core machine ten times
// slower), and no state shared between calls. Work is handed out in chunks from an atomic
// counter; each index is processed exactly once, so results written per index do not depend on
// the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace feaprep {

// Threads to use for a request of `requested` (0 = all hardware threads).
inline int resolve_threads(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? static_cast<int>(hw) : 1;
}

// Calls body(i) for every i in [0, count), on up to `threads` threads, in chunks of `chunk`.
template <class Body>
void parallel_for(long count, int threads, long chunk, Body&& body) {
  if (count <= 0) return;
  const long chunks = (count + chunk - 1) / chunk;
  const int workers = static_cast<int>(std::min<long>(std::max(threads, 1), chunks));
  if (workers <= 1) {
    for (long i = 0; i < count; ++i) body(i);
    return;
  }
  std::atomic<long> next{0};
  auto work = [&] {
    for (;;) {
      const long c = next.fetch_add(1, std::memory_order_relaxed);
      if (c >= chunks) return;
      const long end = std::min(count, (c + 1) * chunk);
      for (long i = c * chunk; i < end; ++i) body(i);
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (int t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

}  // namespace feaprep
