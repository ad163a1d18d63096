#pragma once
// Progress of long runs on stderr: percentage of simulated time, ETA, steps/s and, for particle
// codes, particle-steps/s. At most two updates a second; silent with --quiet. update() is also
// where a SIGINT/SIGTERM is noticed: it throws Error(kInterrupted/kTerminated) so that the run unwinds,
// removing its partial output (or, for checkpointing studies, writing a checkpoint first).

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "vibroheap/core/error.hpp"

namespace vibroheap {

// One progress update as data, for a caller that shows progress its own way (Python's progress
// bar or callback) instead of the stderr line.
struct ProgressReport {
  std::string label;
  double fraction = 0;          // 0 … 1
  double elapsed_seconds = 0;
  double eta_seconds = 0;
  bool finished = false;
};
using ProgressObserver = std::function<void(const ProgressReport&)>;

class Progress {
 public:
  // With an observer, updates go to it (at most two a second, and once at finish) and nothing is
  // printed; `quiet` silences both.
  explicit Progress(bool quiet, ProgressObserver observer = {}) : quiet_(quiet), observer_(std::move(observer)) {}
  void start(std::string label, double total);
  void update(double done, std::uint64_t steps = 0, std::uint64_t particles = 0);
  // Shown in parentheses after the label, e.g. the threads a DEM step uses and why; may change
  // between updates.
  void set_detail(std::string detail) { detail_ = std::move(detail); }
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  bool quiet_;
  ProgressObserver observer_;
  std::string label_, detail_;
  double total_ = 1;
  Clock::time_point started_, last_print_;
  bool printed_ = false;
};

// Installs SIGINT/SIGTERM handlers that only record the signal (async-signal-safe). The CLI
// installs them before any verb runs, so every verb unwinds through its destructors (removing
// partial files) instead of dying where it stands.
void install_interrupt_handlers();
bool interrupt_requested();
// Forgets a recorded SIGINT/SIGTERM once it has been handled: a Python session goes on after a
// KeyboardInterrupt, where the command line would have exited.
void clear_interrupt();
// A second SIGINT/SIGTERM, or a read that never ends (a damaged HDF5 file can loop inside the
// library), does not wait for the run to unwind: the partial files registered here are removed and
// the process exits at once (128 + signal, or 5). Registration is async-signal-safe to read.
void register_partial_file(const std::string& path);
void unregister_partial_file(const std::string& path);
[[noreturn]] void abandon_run(int exit_code, const char* message);

// Runs while one HDF5 read is in progress; past VIBROHEAP_READ_TIMEOUT seconds (default 60) the
// read is taken to be stuck in a damaged file and the run is abandoned with exit 5, and a crash
// inside the read (SIGSEGV, SIGBUS, SIGFPE in the HDF5 library) is the same: exit 5, a message,
// no partial file.
class ReadDeadline {
 public:
  explicit ReadDeadline(const std::string& file);
  ~ReadDeadline();
  ReadDeadline(const ReadDeadline&) = delete;
  ReadDeadline& operator=(const ReadDeadline&) = delete;
};

// kInterrupted (exit 130) for SIGINT, kTerminated (exit 143) for SIGTERM.
ErrorCategory interrupt_category();
// Throws Error(interrupt_category()) when a signal arrived; `what` says what was interrupted.
void throw_if_interrupted(const std::string& what = "");

}  // namespace vibroheap
