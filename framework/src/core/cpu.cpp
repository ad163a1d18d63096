#include "vibroheap/core/cpu.hpp"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

namespace vibroheap {

namespace {

// Idle and total jiffies of each CPU, from /proc/stat's "cpuN" lines.
std::map<int, std::pair<double, double>> cpu_times() {
  std::map<int, std::pair<double, double>> times;
  std::ifstream in("/proc/stat");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("cpu", 0) != 0 || line.size() < 4 || line[3] < '0' || line[3] > '9') continue;
    std::istringstream fields(line.substr(3));
    int cpu = 0;
    double user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
    fields >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal;
    times[cpu] = {idle + iowait, user + nice + system + idle + iowait + irq + softirq + steal};
  }
  return times;
}

}  // namespace

int usable_cores() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

double free_cores(double seconds) {
  cpu_set_t set;
  const bool masked = sched_getaffinity(0, sizeof set, &set) == 0;
  const auto before = cpu_times();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const auto after = cpu_times();
  double free = 0;
  int counted = 0;
  for (const auto& [cpu, now] : after) {
    if (masked && !CPU_ISSET(cpu, &set)) continue;
    const auto then = before.find(cpu);
    if (then == before.end()) continue;
    const double total = now.second - then->second.second;
    ++counted;
    // A CPU with no tick in the interval (rare: ticks are 10 ms) counts as idle.
    free += total > 0 ? (now.first - then->second.first) / total : 1.0;
  }
  return counted > 0 ? free : static_cast<double>(usable_cores());
}

}  // namespace vibroheap
