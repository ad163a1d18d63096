#include "vibroheap/core/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>

#include "vibroheap/core/error.hpp"

namespace vibroheap {

namespace {
volatile std::sig_atomic_t g_interrupt = 0;  // the signal number, 0 while none arrived
extern "C" void on_signal(int signal) { g_interrupt = signal; }

std::string duration_str(double seconds) {
  char buf[32];
  if (seconds < 60) std::snprintf(buf, sizeof buf, "%.0fs", seconds);
  else if (seconds < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", int(seconds) / 60, int(seconds) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", int(seconds) / 3600, (int(seconds) % 3600) / 60);
  return buf;
}
}  // namespace

void install_interrupt_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}
bool interrupt_requested() { return g_interrupt != 0; }
ErrorCategory interrupt_category() { return g_interrupt == SIGTERM ? ErrorCategory::kTerminated : ErrorCategory::kInterrupted; }
void throw_if_interrupted(const std::string& what) {
  if (!g_interrupt) return;
  throw Error(interrupt_category(), std::string(g_interrupt == SIGTERM ? "terminated by SIGTERM" : "interrupted by SIGINT") +
                                        (what.empty() ? "" : " during " + what) + "; partial output removed");
}

void Progress::start(std::string label, double total) {
  label_ = std::move(label);
  total_ = total > 0 ? total : 1;
  started_ = last_print_ = Clock::now();
  printed_ = false;
}

void Progress::update(double done, std::uint64_t steps, std::uint64_t particles) {
  throw_if_interrupted(label_);
  if (quiet_) return;
  const auto now = Clock::now();
  if (now - last_print_ < std::chrono::milliseconds(500)) return;
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - started_).count();
  const double fraction = std::clamp(done / total_, 0.0, 1.0);
  const double eta = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0;
  char buf[256];
  int n = std::snprintf(buf, sizeof buf, "%s: %5.1f%%  elapsed %s  ETA %s", label_.c_str(), 100 * fraction,
                        duration_str(elapsed).c_str(), duration_str(eta).c_str());
  if (steps > 0 && elapsed > 0 && n > 0)
    n += std::snprintf(buf + n, sizeof buf - n, "  %.3g steps/s", steps / elapsed);
  if (particles > 0 && elapsed > 0 && n > 0)
    std::snprintf(buf + n, sizeof buf - n, "  %.3g particle-steps/s", double(steps) * particles / elapsed);
  // On a terminal, redraw one line; in a log, one line per update.
  std::fprintf(stderr, isatty(STDERR_FILENO) ? "\r%s\033[K" : "%s\n", buf);
  printed_ = true;
}

void Progress::finish() {
  if (quiet_ || !printed_) return;
  const double elapsed = std::chrono::duration<double>(Clock::now() - started_).count();
  std::fprintf(stderr, isatty(STDERR_FILENO) ? "\r%s: done in %s\033[K\n" : "%s: done in %s\n", label_.c_str(),
               duration_str(elapsed).c_str());
}

}  // namespace vibroheap
