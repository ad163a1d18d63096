#pragma once
// Progress of long runs on stderr: percentage of simulated time, ETA, steps/s and, for particle
// codes, particle-steps/s. At most two updates a second; silent with --quiet. update() is also
// where a SIGINT/SIGTERM is noticed: it throws Error(kInterrupted) so that the run unwinds,
// removing its partial output (or, for checkpointing studies, writing a checkpoint first).

#include <chrono>
#include <cstdint>
#include <string>

namespace vibroheap {

class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet) {}
  void start(std::string label, double total);
  void update(double done, std::uint64_t steps = 0, std::uint64_t particles = 0);
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  bool quiet_;
  std::string label_;
  double total_ = 1;
  Clock::time_point started_, last_print_;
  bool printed_ = false;
};

// Installs SIGINT/SIGTERM handlers that only set a flag (async-signal-safe).
void install_interrupt_handlers();
bool interrupt_requested();
// Throws Error(kInterrupted) when a signal arrived.
void throw_if_interrupted();

}  // namespace vibroheap
