#include "vibroheap/core/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>

#include "vibroheap/core/error.hpp"

namespace vibroheap {

namespace {
volatile std::sig_atomic_t g_interrupt = 0;  // the signal number, 0 while none arrived

// Partial files in fixed slots, so that a signal handler can walk them without allocating.
constexpr int kSlots = 32, kPathMax = 4096;
char g_partial[kSlots][kPathMax];
volatile std::sig_atomic_t g_partial_used[kSlots];
std::mutex g_partial_mutex;

void remove_partials() {
  for (int k = 0; k < kSlots; ++k)
    if (g_partial_used[k]) ::unlink(g_partial[k]);
}

extern "C" void on_signal(int signal) {
  if (g_interrupt) {  // the second one: the user means it
    remove_partials();
    const char text[] = "error: second signal: stopped at once; partial output removed\n";
    [[maybe_unused]] const auto n = ::write(STDERR_FILENO, text, sizeof text - 1);
    ::_exit(128 + signal);
  }
  g_interrupt = signal;
}

std::atomic<long long> g_read_started{0};  // steady-clock ns of the read in progress, 0 when none
std::string g_read_file;
char g_read_crash_message[kPathMax + 256];  // prepared outside the handler: it may only write()
std::once_flag g_watchdog_once;

// HDF5 1.10 can also crash on a damaged file (a corrupt global-heap length makes H5HG_read copy
// beyond its buffer: seen by the fuzz harness). Inside a read of an input file that is the file's
// fault, not vibroheap's: say so, remove the partial files, exit 5. Anywhere else the signal keeps
// its default action, so a crash in vibroheap's own code stays visible.
extern "C" void on_crash(int signal) {
  if (g_read_started.load() == 0) {
    std::signal(signal, SIG_DFL);
    ::raise(signal);
    return;
  }
  remove_partials();
  [[maybe_unused]] const auto n = ::write(STDERR_FILENO, g_read_crash_message, std::strlen(g_read_crash_message));
  ::_exit(static_cast<int>(ErrorCategory::kIo));
}

void install_crash_handlers() {
  static char alternate_stack[1 << 16];  // a crash may come from a stack that is already exhausted
  stack_t stack{};
  stack.ss_sp = alternate_stack;
  stack.ss_size = sizeof alternate_stack;
  ::sigaltstack(&stack, nullptr);
  struct sigaction action{};
  action.sa_handler = on_crash;
  action.sa_flags = SA_ONSTACK;
  sigemptyset(&action.sa_mask);
  for (int signal : {SIGSEGV, SIGBUS, SIGFPE}) ::sigaction(signal, &action, nullptr);
}

long long steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void read_watchdog(double limit) {
  while (true) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const long long started = g_read_started.load();
    if (started && (steady_ns() - started) * 1e-9 > limit) {
      const std::string text = "error: reading '" + g_read_file + "' has not ended after " + std::to_string(int(limit)) +
                               " s: the file is damaged (HDF5 loops on it)\n  check it with `h5dump -H`; the run is abandoned, partial output removed";
      abandon_run(static_cast<int>(ErrorCategory::kIo), text.c_str());
    }
  }
}

std::string duration_str(double seconds) {
  char buf[32];
  if (seconds < 60) std::snprintf(buf, sizeof buf, "%.0fs", seconds);
  else if (seconds < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", int(seconds) / 60, int(seconds) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", int(seconds) / 3600, (int(seconds) % 3600) / 60);
  return buf;
}
}  // namespace

void register_partial_file(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_partial_mutex);
  for (int k = 0; k < kSlots; ++k)
    if (!g_partial_used[k] && path.size() < kPathMax) {
      std::snprintf(g_partial[k], kPathMax, "%s", path.c_str());
      g_partial_used[k] = 1;
      return;
    }
}

void unregister_partial_file(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_partial_mutex);
  for (int k = 0; k < kSlots; ++k)
    if (g_partial_used[k] && path == g_partial[k]) g_partial_used[k] = 0;
}

void abandon_run(int exit_code, const char* message) {
  remove_partials();
  std::fprintf(stderr, "%s\n", message);
  std::fflush(stderr);
  ::_exit(exit_code);
}

ReadDeadline::ReadDeadline(const std::string& file) {
  std::call_once(g_watchdog_once, [] {
    const char* env = std::getenv("VIBROHEAP_READ_TIMEOUT");
    const double limit = env && std::atof(env) > 0 ? std::atof(env) : 60.0;
    std::thread(read_watchdog, limit).detach();
    install_crash_handlers();
  });
  g_read_file = file;
  std::snprintf(g_read_crash_message, sizeof g_read_crash_message,
                "error: reading '%s' crashed the HDF5 library: the file is damaged\n"
                "  check it with `h5dump -H`; the run is abandoned, partial output removed\n",
                file.c_str());
  g_read_started = steady_ns();
}

ReadDeadline::~ReadDeadline() { g_read_started = 0; }

void install_interrupt_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}
bool interrupt_requested() { return g_interrupt != 0; }
void clear_interrupt() { g_interrupt = 0; }
ErrorCategory interrupt_category() { return g_interrupt == SIGTERM ? ErrorCategory::kTerminated : ErrorCategory::kInterrupted; }
void throw_if_interrupted(const std::string& what) {
  if (!g_interrupt) return;
  throw Error(interrupt_category(), std::string(g_interrupt == SIGTERM ? "terminated by SIGTERM" : "interrupted by SIGINT") +
                                        (what.empty() ? "" : " during " + what) + "; partial output removed");
}

void Progress::start(std::string label, double total) {
  label_ = std::move(label);
  detail_.clear();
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
  char buf[512];
  const std::string label = detail_.empty() ? label_ : label_ + " (" + detail_ + ")";
  if (observer_) {
    observer_({label, fraction, elapsed, eta, false});
    printed_ = true;
    return;
  }
  int n = std::snprintf(buf, sizeof buf, "%s: %5.1f%%  elapsed %s  ETA %s", label.c_str(), 100 * fraction,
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
  if (quiet_ || (!printed_ && (!observer_ || label_.empty()))) return;  // an observer hears every finish, a terminal only after a line
  const double elapsed = std::chrono::duration<double>(Clock::now() - started_).count();
  if (observer_) {
    observer_({label_, 1.0, elapsed, 0.0, true});
    return;
  }
  std::fprintf(stderr, isatty(STDERR_FILENO) ? "\r%s: done in %s\033[K\n" : "%s: done in %s\n", label_.c_str(),
               duration_str(elapsed).c_str());
}

}  // namespace vibroheap
