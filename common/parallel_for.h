// parallel_for.h: the one way feaprep runs a loop on several threads. Work is handed out in
// chunks from an atomic counter; each index is processed exactly once, so results written per
// index do not depend on the thread count.
//
// The helper threads are kept between loops (LoopPool, below): a pass of the simplifier is a
// dozen short parallel steps, a thread started for each cost tens of microseconds, and Linux
// often started it on the caller's own CPU (see place_helpers). Between loops a helper first
// waits awake for a short while (kSpin), then sleeps: on this project's virtual machine a
// sleeping thread took 150-170 us to wake (a 200 us loop on two threads took 350 us), while
// the loops of a pass come a few hundred microseconds apart. The wait is bounded and yields
// the CPU to any other runnable thread, and there is none with more threads than CPUs:
// OpenMP's unbounded busy-wait made a busy 2-core machine ten times slower.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

namespace feaprep {

// Threads to use for a request of `requested` (0 = all hardware threads).
inline int resolve_threads(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? static_cast<int>(hw) : 1;
}

namespace detail {

// Helper threads shared by the loops of a process, one loop at a time: a loop that finds the
// pool in use (another thread's loop, or a loop inside a loop) starts threads of its own.
//
// A loop opens `helpers` places and wakes the helpers; a helper that wakes while a place is
// open takes it and runs the loop's work with the caller. The caller, done with its own share,
// closes the places and waits only for the helpers that took one: a helper that wakes late
// (tens of microseconds here) never holds up a loop it could no longer help with.
class LoopPool {
 public:
  static constexpr int kMaxHelpers = 0xffff;
  static LoopPool& instance() {
    static LoopPool* pool = new LoopPool;  // never destroyed: its helpers live to the exit
    return *pool;
  }

  // Runs work() on the calling thread, and on up to `helpers` pool threads that join in while
  // it runs; returns when all of them have returned. work() must not throw, and must allow
  // any number of threads to enter it, at any time until it returns on the caller. False, and
  // nothing run, when the pool is in use.
  bool run(int helpers, const std::function<void()>& work) {
    // (a child of fork() has none of its parent's helpers)
    if (helpers > kMaxHelpers || getpid() != pid_) return false;
    bool expected = false;
    if (!busy_.compare_exchange_strong(expected, true, std::memory_order_acquire)) return false;
    const std::uint64_t loop = (state_.load(std::memory_order_relaxed) >> 32) + 1;
    while (static_cast<int>(helpers_.size()) < helpers) {
      try {
        std::thread t([this, loop] { helper_main(loop - 1); });
        helpers_.push_back(t.native_handle());
        t.detach();
      } catch (const std::system_error&) {  // no more threads: run the loop another way
        busy_.store(false, std::memory_order_release);
        return false;
      }
      placed_caller_ = -1;  // place the new helper too
    }
    place_helpers(helpers);
    task_ = &work;
    {
      // open the places. Under the lock, so that a helper going to sleep either sees the new
      // loop or is woken by the notify; the release publishes task_.
      std::lock_guard<std::mutex> lock(mutex_);
      state_.store(loop << 32 | static_cast<std::uint64_t>(helpers) << 16, std::memory_order_release);
    }
    wake_.notify_all();
    work();
    // close the places that are still open, then wait for the helpers running work()
    std::uint64_t s = state_.load(std::memory_order_acquire);
    while (!state_.compare_exchange_weak(s, s & ~kPlaces, std::memory_order_acq_rel)) {
    }
    if ((s & kRunning) != 0) {
      // the helpers' shares end about when the caller's does: wait awake for them first
      wait_awake([&] { return (state_.load(std::memory_order_acquire) & kRunning) == 0; }, rest_.load());
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [&] { return (state_.load(std::memory_order_acquire) & kRunning) == 0; });
    }
    task_ = nullptr;
    busy_.store(false, std::memory_order_release);
    return true;
  }

  // Sends helpers that wait awake to sleep now: for a caller about to hand the CPUs to
  // threads of another runtime (the OpenCL backend's kernels on PoCL).
  void rest() { rest_.fetch_add(1, std::memory_order_relaxed); }

 private:
  // How long a thread waits awake for the next loop (a helper) or for the helpers' shares
  // (the caller) before it sleeps. On fandisk (2 threads) 1 ms took the simplification from
  // 47-52 to 42-43 ms, 5 ms to 38-44 ms; the passes' loops come well within 2 ms of each other.
  static constexpr std::chrono::microseconds kSpin{2000};
  // Waits awake until done() or kSpin has passed, rest() was called since `rested` was read,
  // or the helpers may not spin (more threads than CPUs). Yields the CPU now and then, so that
  // another runnable thread is not kept waiting.
  template <class Done>
  bool wait_awake(Done&& done, std::uint32_t rested) const {
    if (!spin_.load(std::memory_order_relaxed)) return done();
    const auto until = std::chrono::steady_clock::now() + kSpin;
    for (int i = 1;; ++i) {
      if (done()) return true;
      cpu_relax();
      if (i % 256 == 0) {
        if (rest_.load(std::memory_order_relaxed) != rested || std::chrono::steady_clock::now() > until) return done();
        sched_yield();
      }
    }
  }
  // A hint to the CPU that this thread is waiting (on x86 `pause`: it frees the core's
  // resources and saves power); nothing elsewhere.
  static void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  // state_: loop count << 32 | open places << 16 | helpers running the loop's work
  static constexpr std::uint64_t kRunning = 0xffff, kPlaces = 0xffffull << 16, kPlace = 1ull << 16;

  // On this project's 2-CPU virtual machine Linux often ran a woken or new helper on the
  // caller's own CPU while the other CPU was idle, and left it there: the loop's parts ran one
  // after the other (both halves of every apply step of fandisk on one CPU, run after run; a
  // plain two-thread test did the same in half of its runs). Likely the idle virtual CPU
  // counts as preempted by the host (vcpu_is_preempted) and the scheduler avoids it. So the
  // helpers are kept off the caller's CPU while there is a CPU for each thread; with more
  // threads than CPUs they go where the scheduler puts them.
  void place_helpers(int helpers) {
    const int caller = sched_getcpu();
    // placed so already: no system call (nearly every loop, the caller staying on its CPU)
    if (caller < 0 || (caller == placed_caller_ && helpers == placed_helpers_)) return;
    cpu_set_t cpus;
    if (sched_getaffinity(0, sizeof cpus, &cpus) != 0) return;
    placed_caller_ = caller;
    placed_helpers_ = helpers;
    spin_.store(helpers < CPU_COUNT(&cpus), std::memory_order_relaxed);
    if (helpers < CPU_COUNT(&cpus)) CPU_CLR(caller, &cpus);  // a CPU for each thread
    for (pthread_t h : helpers_) pthread_setaffinity_np(h, sizeof cpus, &cpus);
  }

  // A helper: asleep until a loop after `seen` begins; then it takes a place if one is open.
  void helper_main(std::uint64_t seen) {
    for (;;) {
      std::uint64_t s;
      auto begun = [&] { return ((s = state_.load(std::memory_order_acquire)) >> 32) != seen; };
      if (!wait_awake(begun, rest_.load(std::memory_order_relaxed))) {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, begun);
      }
      seen = s >> 32;
      // (the place may belong to a later loop than the one that woke it: then it helps that one)
      while ((s & kPlaces) != 0) {
        if (!state_.compare_exchange_weak(s, s - kPlace + 1, std::memory_order_acq_rel)) continue;
        (*task_)();
        if ((state_.fetch_sub(1, std::memory_order_acq_rel) & kRunning) == 1) {
          std::lock_guard<std::mutex> lock(mutex_);  // the caller checks state_ under it
          done_.notify_all();
        }
        break;
      }
    }
  }

  const pid_t pid_ = getpid();
  std::atomic<bool> busy_{false};
  std::vector<pthread_t> helpers_;  // grown on demand, detached
  std::atomic<bool> spin_{false};   // a CPU for each thread: waiting awake is allowed
  std::atomic<std::uint32_t> rest_{0};  // counts rest() calls
  int placed_caller_ = -1;          // the caller's CPU and the loop's helpers when the helpers
  int placed_helpers_ = 0;          // were last placed (-1: not placed)
  const std::function<void()>* task_ = nullptr;
  std::atomic<std::uint64_t> state_{0};
  std::mutex mutex_;
  std::condition_variable wake_, done_;
};

}  // namespace detail

// Helpers of parallel_for that wait awake between loops go to sleep now (see LoopPool::rest).
inline void rest_helpers() { detail::LoopPool::instance().rest(); }

// Calls body(i) for every i in [0, count), on up to `threads` threads, in chunks of `chunk`.
// An exception from body ends its chunk; on several threads the other chunks still run, then
// the first exception is rethrown here (on one thread it leaves at once).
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
  std::mutex error_mutex;
  std::exception_ptr error;
  auto work = [&] {
    for (;;) {
      const long c = next.fetch_add(1, std::memory_order_relaxed);
      if (c >= chunks) return;
      const long end = std::min(count, (c + 1) * chunk);
      try {
        for (long i = c * chunk; i < end; ++i) body(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  if (!detail::LoopPool::instance().run(workers - 1, work)) {
    std::vector<std::thread> pool;
    pool.reserve(workers - 1);
    for (int t = 1; t < workers; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace feaprep
