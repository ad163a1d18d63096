#pragma once
// The barrier a DEM step's threads meet at (docs/dem.md: the paragraph on DemSimulation::run).
//
// On this project's 2-core virtual machine (`build/bench/barrier_bench`, two threads and nothing
// else) libgomp's `#pragma omp barrier` costs 1.4 µs, also with OMP_WAIT_POLICY=active, and a
// parallel region opened and closed 3.2 µs, against 0.3-0.4 µs for this barrier: a counter and a
// generation on cache lines of their own. A step of the 2D bench heap (3691 grains) on two threads
// takes 72-76 µs (`dem_bench HEAP --steps 20000 --threads 2 --fixed-team`) and meets twice. A waiting thread spins for a bounded time (kSpin) and
// then sleeps in the kernel (std::atomic::wait), so that a thread whose partner was descheduled
// for a time slice (another process on its core) hands its core back instead of burning it.
// The memory effects are those of an OpenMP barrier for the data the threads share: everything a
// thread wrote before it arrived is visible to every thread after it leaves.
#include <atomic>
#include <chrono>
#include <cstdint>

namespace vibroheap::dem {

class TeamBarrier {
 public:
  TeamBarrier() = default;
  // A barrier's state means something only inside a parallel region; a copy starts afresh.
  TeamBarrier(const TeamBarrier&) {}
  TeamBarrier& operator=(const TeamBarrier&) { return *this; }

  // Called by each of the `threads` threads of a region; returns once all have called it.
  void wait(int threads) {
    if (threads <= 1) return;
    const std::uint32_t generation = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == threads) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.store(generation + 1, std::memory_order_release);
      generation_.notify_all();  // a system call only when a thread sleeps (libstdc++ counts them)
      return;
    }
    const auto started = std::chrono::steady_clock::now();
    for (;;) {
      for (int k = 0; k < kSpinsPerClockRead; ++k) {
        if (generation_.load(std::memory_order_acquire) != generation) return;
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();  // lets the other hyperthread of the core run while this one waits
#endif
      }
      if (std::chrono::steady_clock::now() - started > kSpin) break;
    }
    while (generation_.load(std::memory_order_acquire) == generation) generation_.wait(generation, std::memory_order_acquire);
  }

 private:
  static constexpr int kSpinsPerClockRead = 64;
  // Longer than a balanced step's wait, far shorter than the time slice a descheduled partner
  // misses. Measured (bench/README.md, item 14): spinning 1 ms, or yielding the core from 50 µs
  // to 2 ms, made a fixed team of two next to a busy core no faster.
  static constexpr std::chrono::microseconds kSpin{50};
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<std::uint32_t> generation_{0};
};

}  // namespace vibroheap::dem
