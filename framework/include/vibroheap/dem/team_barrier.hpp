#pragma once
// The barrier a DEM step's threads meet at (docs/dem.md: the paragraph on DemSimulation::run).
//
// On this project's 2-core virtual machine (`build/bench/barrier_bench`, two threads and nothing
// else) libgomp's `#pragma omp barrier` costs 1.4 µs, also with OMP_WAIT_POLICY=active, and a
// parallel region opened and closed 3.2 µs, against 0.3-0.4 µs for this barrier: a counter and a
// generation on cache lines of their own. A step of the 2D bench heap (3691 grains) on two threads
// takes about 64 µs (`dem_bench HEAP --steps 20000 --threads 2 --fixed-team`: 1.27-1.29 s on
// ee276f1) and meets once. A waiting thread spins for a bounded time (kSpin) and then sleeps in
// the kernel (std::atomic::wait), so that a thread whose partner was descheduled for a time slice (another
// process on its core) hands its core back instead of burning it.
// The memory effects are those of an OpenMP barrier for the data the threads share: everything a
// thread wrote before it arrived is visible to every thread after it leaves.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>

namespace vibroheap::dem {

namespace detail {

// Longer than a balanced step's wait, far shorter than the time slice a descheduled partner
// misses. Measured (bench/README.md, item 14): spinning 1 ms, or yielding the core from 50 µs
// to 2 ms, made a fixed team of two next to a busy core no faster.
inline constexpr std::chrono::microseconds kSpin{50};

// Returns once `value` holds something other than `seen`: spins for kSpin, then sleeps.
inline void wait_while(const std::atomic<std::uint32_t>& value, std::uint32_t seen) {
  constexpr int kSpinsPerClockRead = 64;
  const auto started = std::chrono::steady_clock::now();
  for (;;) {
    for (int k = 0; k < kSpinsPerClockRead; ++k) {
      if (value.load(std::memory_order_acquire) != seen) return;
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();  // lets the other hyperthread of the core run while this one waits
#endif
    }
    if (std::chrono::steady_clock::now() - started > kSpin) break;
  }
  while (value.load(std::memory_order_acquire) == seen) value.wait(seen, std::memory_order_acquire);
}

}  // namespace detail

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
    detail::wait_while(generation_, generation);
  }

 private:
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<std::uint32_t> generation_{0};
};

// How many rounds (pair loops) each thread of a region has finished: a thread posts its own and
// waits for another's, where a barrier would make every thread wait for all. The forces a pair
// loop owes a later thread's grains, and the grains it reads there, are that thread's business
// only once the loop is over (DemSimulation::run_team): the later thread waits for it, the loop's
// own thread goes on. The memory effects are those of a barrier between the two threads: what the
// posting thread wrote before it posted is visible to the waiting thread after it returns.
class RoundMarks {
 public:
  RoundMarks() = default;
  RoundMarks(const RoundMarks&) {}  // meaningful only inside a region, like TeamBarrier
  RoundMarks& operator=(const RoundMarks&) { return *this; }

  // Outside any region: every thread's count back to zero.
  void reset(int threads) {
    if (threads > size_) marks_ = std::make_unique<Mark[]>(static_cast<std::size_t>(size_ = threads));
    for (int t = 0; t < threads; ++t) marks_[t].rounds.store(0, std::memory_order_relaxed);
  }
  // Called by `thread` when it has finished a round.
  void post(int thread) {
    std::atomic<std::uint32_t>& mine = marks_[thread].rounds;
    mine.store(mine.load(std::memory_order_relaxed) + 1, std::memory_order_release);
    mine.notify_all();  // a system call only when a thread sleeps on it
  }
  // The rounds `thread` has posted; exact when `thread` is the caller.
  std::uint32_t posted(int thread) const { return marks_[thread].rounds.load(std::memory_order_acquire); }
  // Returns once `thread` has posted `round` rounds. The count wraps after 2³² rounds: only the
  // difference is compared (the two threads are never a round apart).
  void wait_for(int thread, std::uint32_t round) const {
    const std::atomic<std::uint32_t>& theirs = marks_[thread].rounds;
    for (std::uint32_t seen; static_cast<std::int32_t>((seen = theirs.load(std::memory_order_acquire)) - round) < 0;)
      detail::wait_while(theirs, seen);
  }

 private:
  struct alignas(64) Mark {
    std::atomic<std::uint32_t> rounds{0};
  };
  std::unique_ptr<Mark[]> marks_;
  int size_ = 0;
};

}  // namespace vibroheap::dem
